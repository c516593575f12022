//! The race's events, as recorded.

use carsim_race::{RaceEvent, RaceResults, timing::TimingEvent};
use carsim_world::WorldEventKind;
use serde::{Deserialize, Serialize};

/// Something that happened.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum EventMessage {
    /// 3, 2, 1.
    Countdown {
        /// The number shown.
        count: u32,
    },
    /// The start.
    Go,
    /// A car passed its next gate.
    GatePassed {
        /// Car index.
        car: usize,
        /// Gate index.
        gate: usize,
        /// Interpolated time, s.
        time: f64,
    },
    /// A car crossed its last gate backward.
    GateRevoked {
        /// Car index.
        car: usize,
        /// Gate index.
        gate: usize,
    },
    /// A car began lap 1.
    LapStarted {
        /// Car index.
        car: usize,
        /// Interpolated time, s.
        time: f64,
    },
    /// A car completed a lap.
    LapCompleted {
        /// Car index.
        car: usize,
        /// Lap number.
        lap: u32,
        /// Lap time, s.
        lap_time: f64,
        /// Sector splits, s.
        splits: Vec<f64>,
    },
    /// A gear change.
    Shift {
        /// Car index.
        car: usize,
        /// Gear before.
        from: String,
        /// Gear after.
        to: String,
        /// Engine speed before, rpm.
        rpm: f64,
    },
    /// A wall hit.
    WallHit {
        /// Car index.
        car: usize,
        /// Speed into the wall, m/s.
        impact_speed: f64,
    },
    /// A car was reset onto the track.
    Reset {
        /// Car index.
        car: usize,
        /// Why.
        reason: String,
    },
    /// A car finished.
    Finished {
        /// Car index.
        car: usize,
        /// Race time, s.
        time: f64,
        /// Position.
        position: usize,
    },
    /// The race is over, with its results.
    RaceFinished {
        /// The results.
        results: Box<RaceResults>,
    },
    /// The session was stopped before the race was over (a player quit or restarted): the
    /// recording ends here, and a verification re-simulates up to here.
    Stopped {
        /// Race steps run (countdown steps included), as [`Recorder::record`] saw them.
        ///
        /// [`Recorder::record`]: crate::Recorder::record
        frames: u64,
        /// Race time, s.
        time: f64,
    },
}

impl EventMessage {
    /// The recorded form of a race event, if it is one that is recorded. (Every message is
    /// made from what it records with `of`: [`CarStateMessage::of`](crate::CarStateMessage::of),
    /// [`InputMessage::of`](crate::InputMessage::of).)
    pub fn of(event: &RaceEvent) -> Option<Self> {
        Some(match event {
            RaceEvent::Countdown(count) => EventMessage::Countdown { count: *count },
            RaceEvent::Go => EventMessage::Go,
            RaceEvent::Timing { car, event } => match event {
                TimingEvent::GatePassed { gate, time } => EventMessage::GatePassed {
                    car: car.index(),
                    gate: *gate,
                    time: *time,
                },
                TimingEvent::GateRevoked { gate } => EventMessage::GateRevoked {
                    car: car.index(),
                    gate: *gate,
                },
                TimingEvent::LapStarted { time } => EventMessage::LapStarted {
                    car: car.index(),
                    time: *time,
                },
                TimingEvent::LapCompleted(lap) => EventMessage::LapCompleted {
                    car: car.index(),
                    lap: lap.number,
                    lap_time: lap.time,
                    splits: lap.splits.clone(),
                },
                _ => return None,
            },
            RaceEvent::Finished {
                car,
                time,
                position,
            } => EventMessage::Finished {
                car: car.index(),
                time: *time,
                position: *position,
            },
            RaceEvent::World(e) => match e.kind {
                WorldEventKind::Shift(s) => EventMessage::Shift {
                    car: e.car.index(),
                    from: s.from.to_string(),
                    to: s.to.to_string(),
                    rpm: s.rpm_before,
                },
                WorldEventKind::WallHit { impact_speed } => EventMessage::WallHit {
                    car: e.car.index(),
                    impact_speed,
                },
                WorldEventKind::Reset(reason) => EventMessage::Reset {
                    car: e.car.index(),
                    reason: format!("{reason:?}"),
                },
                _ => return None,
            },
            _ => return None,
        })
    }
}
