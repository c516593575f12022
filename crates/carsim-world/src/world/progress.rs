//! Progress along the track: the distance driven along the centreline (for the stuck timer),
//! the gates passed (the one rule, [`crate::gates`]), and when a car must be reset.

use nalgebra::Vector3;

use super::car::WorldCar;
use super::{CarInput, Ctx, ResetReason};
use crate::gates::GateChange;

/// A car must gain this much track to count as making progress, m.
const PROGRESS_STEP: f64 = 3.0;
/// A car whose up axis points less upward than this has flipped.
const FLIPPED_UP: f64 = 0.2;

impl Ctx<'_> {
    /// Distance along the track, gates passed and the stuck timer, after a step that moved the
    /// car from `from`.
    pub(super) fn track_progress(
        &self,
        wc: &mut WorldCar,
        from: &Vector3<f64>,
        dt: f64,
        input: &CarInput,
    ) -> Option<GateChange> {
        let to = wc.placed.position;
        let previous = wc.track_point;
        wc.track_point = self.track.project(&to, Some(previous.index));
        wc.progress += self
            .track
            .signed_gap(previous.distance, wc.track_point.distance);
        let along = wc.forward().dot(&wc.track_point.direction) * wc.car.state().speed;
        let change = wc.gates.update(self.track, from, &to, dt, along);
        if wc.progress > wc.progress_mark + PROGRESS_STEP {
            wc.progress_mark = wc.progress;
            wc.stuck_time = 0.0;
        } else {
            let c = &input.controls;
            let trying = c.throttle > 0.05 || c.brake > 0.05;
            if trying {
                wc.stuck_time += dt;
            }
        }
        change
    }

    /// Why the car must be put back on the track, if it must.
    pub(super) fn needs_reset(&self, wc: &WorldCar) -> Option<ResetReason> {
        if wc.z < self.track.elevation_range.0 - self.settings.fall_depth {
            return Some(ResetReason::FellOff);
        }
        if wc.placed.axes[2].z < FLIPPED_UP {
            return Some(ResetReason::Flipped);
        }
        if wc.stuck_time > self.settings.stuck_timeout {
            return Some(ResetReason::Stuck);
        }
        None
    }
}
