//! Putting a car on the track: at a place (a new car, a test scenario) or back at its last
//! gate (a reset).

use nalgebra::{Vector2, Vector3};

use super::Ctx;
use super::car::WorldCar;
use carsim_core::math;

impl Ctx<'_> {
    /// Puts a car at rest at a position and heading, settled on the ground below.
    pub(super) fn place(&self, wc: &mut WorldCar, position: Vector3<f64>, heading: f64) {
        wc.car
            .set_pose(Vector2::new(position.x, position.y), heading);
        wc.car.reset_motion();
        wc.z = position.z + 0.5;
        wc.vertical_speed = 0.0;
        wc.slope_along = 0.0;
        wc.slope_across = 0.0;
        wc.wheel_triangles = [None; 4];
        wc.wheel_missing = [0.0; 4];
        wc.grounded = false;
        // Find the ground from 0.5 m above the given point, reaching 3 m down.
        if let Some(contact) = self.probe(wc, 3.5) {
            wc.z = contact.height;
            wc.slope_along = contact.along;
            wc.slope_across = contact.across;
            wc.grounded = contact.wheels >= 3;
            wc.surface = contact.surface;
        }
        wc.track_point = self.track.project(
            &Vector3::new(position.x, position.y, wc.z),
            Some(wc.track_point.index),
        );
        wc.progress_mark = wc.progress;
        wc.stuck_time = 0.0;
        wc.refresh_pose();
    }

    /// Puts a car back on the track at its last gate, at rest.
    pub(super) fn reset(&self, wc: &mut WorldCar) {
        let gate = self.track.gates[wc.gates.last_gate()];
        let heading = math::atan2(gate.direction.y, gate.direction.x);
        // Re-anchor the progress at the gate so it stays continuous for timing.
        let gap = self
            .track
            .signed_gap(wc.track_point.distance, gate.distance);
        wc.progress += gap;
        wc.track_point = self.track.project(&gate.centre, None);
        self.place(wc, gate.centre, heading);
        wc.passing_through = true;
    }
}
