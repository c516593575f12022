//! Lap timing with ordered checkpoint gates.
//!
//! A car's lap count comes from one number: its net count of valid gate passages. Crossing the
//! *next* gate forward adds one; crossing the last passed gate backward takes one away (and its
//! time). Every other crossing changes nothing. So a lap counts only when every gate was passed
//! in order and in the right direction; circling the finish line, reversing over it, or skipping
//! a gate through a shortcut gains nothing. Crossings are found on the segment between a car's
//! positions at two steps, so none is missed at any speed, and their times are interpolated
//! inside the step.

use carsim_world::{Gate, Track};
use nalgebra::{Vector2, Vector3};
use serde::Serialize;

/// Gates reach this far past the road edge, m (the walls' thickness and a margin), so a car
/// anywhere between the walls crosses them.
const GATE_MARGIN: f64 = 1.0;
/// A car more than this far above or below a gate passes over or under it (bridges), m.
const GATE_HEIGHT: f64 = 3.0;
/// Moving against the track this fast for this long is driving the wrong way (m/s, s).
const WRONG_WAY_SPEED: f64 = 2.0;
const WRONG_WAY_TIME: f64 = 1.0;

/// A lap and its sector splits.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Lap {
    /// 1-based lap number.
    pub number: u32,
    /// Lap time, s.
    pub time: f64,
    /// Time from each gate to the next, s (as many as there are gates).
    pub splits: Vec<f64>,
}

/// What a crossing did.
#[derive(Debug, Clone, PartialEq, Serialize)]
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
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LapTimer {
    gate_count: usize,
    /// Times of the valid passages, in order: index 0 is the first crossing of the line.
    passages: Vec<f64>,
    wrong_way_time: f64,
    wrong_way: bool,
}

/// Where the segment p0→p1 crosses a gate: the fraction along the segment, and whether it
/// goes forward (in the direction of travel).
pub fn gate_crossing(gate: &Gate, p0: &Vector3<f64>, p1: &Vector3<f64>) -> Option<(f64, bool)> {
    let left = Vector2::new(-gate.direction.y, gate.direction.x);
    let half = gate.half_width + GATE_MARGIN;
    let c = gate.centre.xy();
    // Signed distances of the two points from the gate line, along the direction of travel.
    let d0 = (p0.xy() - c).dot(&gate.direction);
    let d1 = (p1.xy() - c).dot(&gate.direction);
    if (d0 < 0.0) == (d1 < 0.0) {
        return None;
    }
    let u = d0 / (d0 - d1);
    let at = p0 + (p1 - p0) * u;
    if (at.xy() - c).dot(&left).abs() > half || (at.z - gate.centre.z).abs() > GATE_HEIGHT {
        return None;
    }
    Some((u, d1 > d0))
}

impl LapTimer {
    /// A timer for a track's gates.
    pub fn new(track: &Track) -> Self {
        LapTimer {
            gate_count: track.gates.len(),
            passages: Vec::new(),
            wrong_way_time: 0.0,
            wrong_way: false,
        }
    }

    /// The gate the car must cross next.
    pub fn next_gate(&self) -> usize {
        self.passages.len() % self.gate_count
    }

    /// Net valid gate passages (the race's primary progress measure).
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

    /// The fastest completed lap.
    pub fn best_lap(&self) -> Option<Lap> {
        self.laps()
            .into_iter()
            .min_by(|a, b| a.time.total_cmp(&b.time))
    }

    /// Time of the moment the car completed `laps` laps, if it has.
    pub fn time_at_laps(&self, laps: u32) -> Option<f64> {
        self.passages.get(laps as usize * self.gate_count).copied()
    }

    /// Whether the car is driving the wrong way.
    pub fn wrong_way(&self) -> bool {
        self.wrong_way
    }

    /// Checks the step from `p0` at `t0` to `p1` at `t0 + dt` against the gates; `along` is the
    /// car's velocity along the track (for wrong-way detection).
    pub fn update(
        &mut self,
        track: &Track,
        p0: &Vector3<f64>,
        p1: &Vector3<f64>,
        t0: f64,
        dt: f64,
        along: f64,
    ) -> Vec<TimingEvent> {
        let mut events = Vec::new();
        // Gates are far apart compared with a step's travel, so a step crosses at most one.
        let expected = self.next_gate();
        let last_passed = self
            .passages
            .len()
            .checked_sub(1)
            .map(|i| i % self.gate_count);
        if let Some((u, true)) = gate_crossing(&track.gates[expected], p0, p1) {
            let time = t0 + u * dt;
            self.passages.push(time);
            events.push(TimingEvent::GatePassed {
                gate: expected,
                time,
            });
            if expected == 0 {
                if self.passages.len() == 1 {
                    events.push(TimingEvent::LapStarted { time });
                } else {
                    events.push(TimingEvent::LapCompleted(self.lap(self.laps_completed())));
                }
            }
        } else if let Some(gate) = last_passed
            .filter(|&g| matches!(gate_crossing(&track.gates[g], p0, p1), Some((_, false))))
        {
            self.passages.pop();
            events.push(TimingEvent::GateRevoked { gate });
        }
        if along < -WRONG_WAY_SPEED {
            self.wrong_way_time += dt;
        } else {
            self.wrong_way_time = 0.0;
        }
        self.wrong_way = self.wrong_way_time >= WRONG_WAY_TIME;
        events
    }
}
