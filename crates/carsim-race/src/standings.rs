//! Race position: the one definition, used by the live standings, the results and the HUD.

use std::cmp::Ordering;

use carsim_world::{CarId, Track, gates::GateProgress};
use serde::{Deserialize, Serialize};

/// One entry of the live standings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Standing {
    /// The car.
    pub car: CarId,
    /// Laps completed.
    pub laps: u32,
    /// Net gates passed.
    pub gates: usize,
    /// Distance along the lap, m.
    pub distance: f64,
    /// Finish time, if finished.
    pub finish_time: Option<f64>,
}

/// Distance past the last gate passed, m, in [0, lap length): how far into its current
/// stretch a car is, so a car just behind a gate ranks behind one just past it.
/// Before its first passage a car is ranked by its distance to the start line (negative
/// behind it).
pub(crate) fn past_gate(track: &Track, gates: &GateProgress, distance: f64) -> f64 {
    if gates.passages() == 0 {
        return track.signed_gap(0.0, distance);
    }
    let gate = &track.gates()[gates.last_gate()];
    track.wrap(distance - gate.distance)
}

/// What orders two cars: finished cars first, by finish time; then more passages; then
/// farther past the last gate; ties by car number, so the order is total and deterministic.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Key {
    pub(crate) finish_time: Option<f64>,
    pub(crate) passages: usize,
    pub(crate) past_gate: f64,
    pub(crate) car: CarId,
}

impl Key {
    /// Leader first.
    pub(crate) fn cmp(&self, other: &Key) -> Ordering {
        let finish = match (self.finish_time, other.finish_time) {
            (Some(x), Some(y)) => x.total_cmp(&y),
            (Some(_), None) => Ordering::Less,
            (None, Some(_)) => Ordering::Greater,
            (None, None) => other
                .passages
                .cmp(&self.passages)
                .then(other.past_gate.total_cmp(&self.past_gate)),
        };
        finish.then(self.car.cmp(&other.car))
    }
}
