//! A car's pose in 3D, and its interpolation between two physics steps.

use carsim_core::math;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// A car's pose in 3D.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose3 {
    /// Reference point: the centre of the car on the ground plane of its wheels, m.
    pub position: Vector3<f64>,
    /// Heading, rad (from +x toward +y).
    pub heading: f64,
    /// Pitch, rad (nose up positive).
    pub pitch: f64,
    /// Roll, rad (left side up positive).
    pub roll: f64,
    /// Unit forward, left and up axes.
    pub axes: [Vector3<f64>; 3],
}

impl Pose3 {
    /// The pose at `position` with a heading, pitch and roll, rad.
    pub fn from_angles(position: Vector3<f64>, heading: f64, pitch: f64, roll: f64) -> Self {
        Pose3 {
            position,
            heading,
            pitch,
            roll,
            axes: axes(heading, math::tan(pitch), math::tan(roll)),
        }
    }

    /// The pose a share `t` (0..1) of the way from `self` to `next`: for drawing a fixed-step
    /// simulation at any frame rate. The position is interpolated linearly and the angles the
    /// short way round (a heading from 179° to −179° turns 2°, not 358°); the axes are rebuilt
    /// from the angles, so they stay orthonormal.
    pub fn lerp(&self, next: &Pose3, t: f64) -> Pose3 {
        let t = t.clamp(0.0, 1.0);
        let angle = |a: f64, b: f64| a + shortest_turn(a, b) * t;
        Pose3::from_angles(
            self.position + (next.position - self.position) * t,
            wrap_angle(angle(self.heading, next.heading)),
            angle(self.pitch, next.pitch),
            angle(self.roll, next.roll),
        )
    }
}

/// The smallest turn from angle `from` to angle `to`, rad, in [−π, π).
pub fn shortest_turn(from: f64, to: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    (to - from + PI).rem_euclid(TAU) - PI
}

/// An angle brought into (−π, π].
fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::PI;
    let turned = shortest_turn(0.0, angle);
    if turned == -PI { PI } else { turned }
}

/// Forward, left and up axes from a heading and the ground plane's slopes along the heading
/// (`along` = tan pitch) and across it (`across` = tan roll).
pub(crate) fn axes(heading: f64, along: f64, across: f64) -> [Vector3<f64>; 3] {
    let (s, c) = math::sin_cos(heading);
    axes_of(s, c, along, across)
}

/// The same from the heading's sine and cosine.
pub(crate) fn axes_of(s: f64, c: f64, along: f64, across: f64) -> [Vector3<f64>; 3] {
    // forward = f/|f| with f = (c, s, along); up = (f × l)/|f × l| with l = (−s, c, across),
    // in which |f| cancels, so the two square roots do not wait for each other (this runs
    // twice per car and step).
    let f = Vector3::new(c, s, along);
    let u = Vector3::new(
        s * across - along * c,
        -(along * s + c * across),
        c * c + s * s,
    );
    let inverse_f = 1.0 / f.norm();
    let inverse_u = 1.0 / u.norm();
    let forward = f * inverse_f;
    let up = u * inverse_u;
    let left = up.cross(&forward);
    [forward, left, up]
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn lerp_ends_at_both_poses_and_turns_the_short_way() {
        let a = Pose3::from_angles(Vector3::new(0.0, 0.0, 0.0), 179_f64.to_radians(), 0.1, 0.0);
        let b = Pose3::from_angles(Vector3::new(2.0, 4.0, 1.0), -179_f64.to_radians(), 0.0, 0.2);
        assert_eq!(a.lerp(&b, 0.0).position, a.position);
        assert!((a.lerp(&b, 1.0).heading - b.heading).abs() < 1e-12);
        let mid = a.lerp(&b, 0.5);
        assert_eq!(mid.position, Vector3::new(1.0, 2.0, 0.5));
        // Halfway between 179° and −179° is 180°, not 0°.
        assert!((mid.heading.abs() - PI).abs() < 1e-12, "{}", mid.heading);
        assert!((mid.pitch - 0.05).abs() < 1e-12 && (mid.roll - 0.1).abs() < 1e-12);
        for axis in mid.axes {
            assert!((axis.norm() - 1.0).abs() < 1e-12);
        }
        assert!(mid.axes[0].dot(&mid.axes[1]).abs() < 1e-12);
        assert!(mid.axes[0].dot(&mid.axes[2]).abs() < 1e-12);
    }

    #[test]
    fn shortest_turn_is_within_half_a_turn() {
        assert!((shortest_turn(0.1, 0.3) - 0.2).abs() < 1e-15);
        assert!((shortest_turn(3.0, -3.0) - (2.0 * PI - 6.0)).abs() < 1e-12);
        assert!((shortest_turn(-3.0, 3.0) + (2.0 * PI - 6.0)).abs() < 1e-12);
    }
}
