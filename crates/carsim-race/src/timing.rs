//! Lap timing: the times of a car's gate passages, and its laps and splits.
//!
//! The world decides which crossings count ([`carsim_world::gates::GateProgress`], the one rule for
//! progress); the timer turns each change into a time, interpolated inside the step at the
//! fraction where the gate was crossed, and keeps the laps.

use carsim_world::{Track, gates::GateChange};
use serde::{Deserialize, Serialize};

/// A lap and its sector splits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Lap {
    /// 1-based lap number.
    pub number: u32,
    /// Lap time, s.
    pub time: f64,
    /// Time from each gate to the next, s (as many as there are gates).
    pub splits: Vec<f64>,
}

/// What a gate change meant for the timing.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub enum TimingEvent {
    /// The expected gate was passed.
    GatePassed {
        /// Gate index.
        gate: usize,
        /// Interpolated time, s.
        time: f64,
    },
    /// The last passed gate was crossed backward and no longer counts.
    GateRevoked {
        /// Gate index.
        gate: usize,
    },
    /// The first crossing of the line: lap 1 begins.
    LapStarted {
        /// Interpolated time, s.
        time: f64,
    },
    /// A lap was completed.
    LapCompleted(Lap),
}

/// The lap timer of one car.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LapTimer {
    gate_count: usize,
    /// Times of the valid passages, in order: index 0 is the first crossing of the line.
    passages: Vec<f64>,
}

impl LapTimer {
    /// A timer for a track's gates, with room for `laps` laps (it grows if more are driven).
    pub fn new(track: &Track, laps: u32) -> Self {
        let gate_count = track.gates().len().max(1);
        LapTimer {
            gate_count,
            passages: Vec::with_capacity(laps as usize * gate_count + 2),
        }
    }

    /// Net valid gate passages.
    pub fn passages(&self) -> usize {
        self.passages.len()
    }

    /// Completed laps.
    pub fn laps_completed(&self) -> u32 {
        (self.passages.len().saturating_sub(1) / self.gate_count) as u32
    }

    /// Time the current lap began, if it has.
    pub fn lap_start(&self) -> Option<f64> {
        self.passages
            .get(self.laps_completed() as usize * self.gate_count)
            .copied()
    }

    /// Every completed lap.
    pub fn laps(&self) -> Vec<Lap> {
        (1..=self.laps_completed()).map(|k| self.lap(k)).collect()
    }

    fn lap(&self, number: u32) -> Lap {
        let n = self.gate_count;
        let start = (number as usize - 1) * n;
        let splits = (0..n)
            .map(|j| self.passages[start + j + 1] - self.passages[start + j])
            .collect();
        Lap {
            number,
            time: self.passages[start + n] - self.passages[start],
            splits,
        }
    }

    /// The time of the fastest completed lap, and its number.
    pub fn best(&self) -> Option<(u32, f64)> {
        let n = self.gate_count;
        (1..=self.laps_completed())
            .map(|k| {
                let start = (k as usize - 1) * n;
                (k, self.passages[start + n] - self.passages[start])
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// The fastest completed lap.
    pub fn best_lap(&self) -> Option<Lap> {
        self.best().map(|(k, _)| self.lap(k))
    }

    /// Time of the moment the car completed `laps` laps, if it has.
    pub fn time_at_laps(&self, laps: u32) -> Option<f64> {
        self.passages.get(laps as usize * self.gate_count).copied()
    }

    /// Applies a gate change of a step that began at `t0` and took `dt`, reporting what it
    /// meant to `emit` (a passage, and a lap started or completed; or a revocation).
    pub fn apply(
        &mut self,
        change: &GateChange,
        t0: f64,
        dt: f64,
        mut emit: impl FnMut(TimingEvent),
    ) {
        match *change {
            GateChange::Passed { gate, fraction, .. } => {
                let time = t0 + fraction * dt;
                self.passages.push(time);
                emit(TimingEvent::GatePassed { gate, time });
                if gate == 0 {
                    if self.passages.len() == 1 {
                        emit(TimingEvent::LapStarted { time });
                    } else {
                        emit(TimingEvent::LapCompleted(self.lap(self.laps_completed())));
                    }
                }
            }
            GateChange::Revoked { gate } => {
                self.passages.pop();
                emit(TimingEvent::GateRevoked { gate });
            }
            _ => {}
        }
    }
}
