//! A simple centreline follower: pure pursuit toward a point ahead, and a speed limited by the
//! curvature ahead: a baseline that drives any track without set-up, for benchmarks, tests
//! and `carsim play --autodrive`. The race AI (`carsim_race`), which also drives the player's
//! car in a headless `carsim race`, is another driver.

use carsim_core::{Controls, math};
use nalgebra::Vector2;

use crate::track::Track;
use crate::world::WorldCar;

/// Steering toward a target point by pure pursuit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pursuit {
    /// The steering input, −1..1 (positive left).
    pub steer: f64,
    /// Whether the target lies behind the car (more than 90° off its heading).
    pub behind: bool,
}

/// Pure pursuit: the wheel angle `δ = atan(2·l·sin α / L)` that puts the car on a circle
/// through `target`, for a wheelbase `l`, a bearing `α` to the target and a distance `L`,
/// as a steering input for the car's maximum wheel angle. `sin α` is the cross product of the
/// heading and the unit vector to the target, so no angle is computed.
pub fn pure_pursuit(car: &WorldCar, target: Vector2<f64>) -> Pursuit {
    let s = car.state();
    let to_target = target - s.position;
    let heading = car.forward();
    let distance = to_target.norm();
    let sin_bearing = if distance > 0.0 {
        heading.perp(&to_target) / distance
    } else {
        0.0
    };
    let params = car.car().params();
    let max_angle = params.steering.max_wheel_angle_deg.to_radians();
    let delta = math::atan(2.0 * params.body.wheelbase * sin_bearing / distance.max(1.0));
    Pursuit {
        steer: (delta / max_angle).clamp(-1.0, 1.0),
        behind: heading.dot(&to_target) < 0.0,
    }
}

/// Settings of the follower.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CentrelineFollower {
    /// Share of the tyres' lateral grip used in curves.
    pub grip_use: f64,
    /// Highest speed it aims for, m/s.
    pub max_speed: f64,
    /// Lateral offset from the centreline it follows, m (positive left).
    pub lane: f64,
}

impl Default for CentrelineFollower {
    fn default() -> Self {
        CentrelineFollower {
            grip_use: 0.75,
            max_speed: 75.0,
            lane: 0.0,
        }
    }
}

impl CentrelineFollower {
    /// Controls for one step.
    pub fn drive(&self, track: &Track, car: &WorldCar) -> Controls {
        let s = car.state();
        let tp = car.track_point();
        let v = s.speed.max(0.0);
        let look = 6.0 + 0.5 * v;
        let (centre, direction, _) = track.at_distance(tp.distance + look);
        let left = Vector2::new(-direction.y, direction.x);
        let target = centre.xy() + left * self.lane;
        let params = car.car().params();
        let steer = pure_pursuit(car, target).steer;
        // Speed for the sharpest curve within braking distance.
        let grip =
            params.tyres.kinetic_friction * track.friction * carsim_core::forces::G * self.grip_use;
        let brake_look = 20.0 + v * v / (2.0 * 7.0);
        let kappa = track.max_curvature_ahead(tp.distance, brake_look).max(1e-4);
        let target_speed = (grip / kappa).sqrt().min(self.max_speed);
        let error = target_speed - v;
        let (throttle, brake) = if error > 0.0 {
            ((error * 0.5).min(1.0), 0.0)
        } else if error < -1.5 {
            (0.0, (-error * 0.3).min(1.0))
        } else {
            (0.0, 0.0)
        };
        Controls {
            throttle,
            brake,
            steer,
            ..Controls::default()
        }
    }
}
