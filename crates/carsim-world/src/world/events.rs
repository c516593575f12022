//! What a world step reports.

use carsim_core::gearbox::Shift;
use serde::{Deserialize, Serialize};

use super::CarId;
use crate::gates::GateChange;

/// Why a car was reset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum ResetReason {
    /// The driver asked.
    Requested,
    /// Below the world.
    FellOff,
    /// Upside down.
    Flipped,
    /// No progress while the driver tried.
    Stuck,
}

/// Something that happened in a step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum WorldEventKind {
    /// The car hit a wall; the speed into the wall, m/s.
    WallHit {
        /// Speed into the wall at impact, m/s.
        impact_speed: f64,
    },
    /// Two cars touched.
    CarHit {
        /// The other car.
        other: CarId,
        /// Closing speed, m/s.
        impact_speed: f64,
    },
    /// The car left the ground.
    Airborne,
    /// The car landed.
    Landed {
        /// Downward speed at touchdown, m/s.
        vertical_speed: f64,
    },
    /// The gearbox shifted.
    Shift(Shift),
    /// The car was put back on the track.
    Reset(ResetReason),
    /// The car's gate count changed (see [`crate::gates::GateProgress`]).
    Gate(GateChange),
}

/// An event with its car and time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WorldEvent {
    /// The car.
    pub car: CarId,
    /// World time at the end of the step, s.
    pub time: f64,
    /// What happened.
    pub kind: WorldEventKind,
}
