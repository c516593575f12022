//! The observation: what the agent sees of its car, the road ahead and the walls.

use carsim_core::Gear;
use carsim_core::math::{atan2, sin_cos};
use carsim_world::{Track, WorldCar, walls::WallIndex};
use nalgebra::{Vector2, Vector3};

/// Distances ahead along the centreline at which its curvature is observed, m.
const LOOKAHEAD: [f64; 4] = [10.0, 30.0, 60.0, 100.0];

/// Directions of the wall-distance rays from the car's heading, degrees, positive to the left.
const RAY_ANGLES: [f64; 7] = [-90.0, -45.0, -15.0, 0.0, 15.0, 45.0, 90.0];

/// Height of the rays above the car's reference point on the ground, m (walls are 1.2 m).
const RAY_HEIGHT: f64 = 0.5;

/// Number of values in an observation.
pub const OBS_LEN: usize = 5 + LOOKAHEAD.len() + RAY_ANGLES.len() + 1;

/// Each value of an observation: its name and unit, in order.
pub const OBS_FIELDS: [&str; OBS_LEN] = [
    "speed (m/s, forward; negative in reverse)",
    "engine rpm",
    "gear (-1 reverse, 0 neutral, 1-6)",
    "lateral offset from the centreline (m, positive to the left)",
    "heading error to the centreline's direction (rad, positive to the left)",
    "centreline curvature 10 m ahead (1/m, positive turning left)",
    "centreline curvature 30 m ahead (1/m)",
    "centreline curvature 60 m ahead (1/m)",
    "centreline curvature 100 m ahead (1/m)",
    "wall distance 90° right (m, the ray range where none)",
    "wall distance 45° right (m)",
    "wall distance 15° right (m)",
    "wall distance straight ahead (m)",
    "wall distance 15° left (m)",
    "wall distance 45° left (m)",
    "wall distance 90° left (m)",
    "race progress (0 at the start, 1 at the finish of the last lap)",
];

/// The bounds of each value: `(low, high)`; observations are clamped into them.
pub fn obs_bounds(ray_range: f64) -> ([f32; OBS_LEN], [f32; OBS_LEN]) {
    let mut low = [0.0f32; OBS_LEN];
    let mut high = [0.0f32; OBS_LEN];
    let pi = std::f32::consts::PI;
    let fixed = [
        (-50.0, 150.0),
        (0.0, 12_000.0),
        (-1.0, 6.0),
        (-200.0, 200.0),
        (-pi, pi),
    ];
    for (k, (lo, hi)) in fixed.into_iter().enumerate() {
        low[k] = lo;
        high[k] = hi;
    }
    for k in 5..5 + LOOKAHEAD.len() {
        low[k] = -1.0;
        high[k] = 1.0;
    }
    for k in 5 + LOOKAHEAD.len()..OBS_LEN - 1 {
        low[k] = 0.0;
        high[k] = ray_range as f32;
    }
    low[OBS_LEN - 1] = 0.0;
    high[OBS_LEN - 1] = 1.0;
    (low, high)
}

/// The rays' directions relative to the heading, as (cos, sin), computed once.
#[derive(Debug, Clone)]
pub(crate) struct Rays {
    turns: [(f64, f64); RAY_ANGLES.len()],
    range: f64,
    low: [f32; OBS_LEN],
    high: [f32; OBS_LEN],
}

impl Rays {
    pub(crate) fn new(range: f64) -> Self {
        let turns = RAY_ANGLES.map(|deg| {
            let (s, c) = sin_cos(deg.to_radians());
            (c, s)
        });
        let (low, high) = obs_bounds(range);
        Rays {
            turns,
            range,
            low,
            high,
        }
    }
}

fn gear_number(gear: Gear) -> f32 {
    match gear {
        Gear::Reverse => -1.0,
        Gear::Neutral => 0.0,
        Gear::Forward(k) => f32::from(k),
    }
}

/// Writes the observation of `car` into `out`.
pub(crate) fn observe(
    out: &mut [f32; OBS_LEN],
    track: &Track,
    walls: &WallIndex,
    rays: &Rays,
    car: &WorldCar,
    race_length: f64,
) {
    let state = car.state();
    let point = car.track_point();
    let forward = car.forward();
    let along = point.direction;
    let heading_error = atan2(
        along.x * forward.y - along.y * forward.x,
        along.x * forward.x + along.y * forward.y,
    );
    out[0] = state.speed as f32;
    out[1] = state.rpm as f32;
    out[2] = gear_number(state.gear);
    out[3] = point.lateral as f32;
    out[4] = heading_error as f32;
    for (k, ahead) in LOOKAHEAD.iter().enumerate() {
        out[5 + k] = track.sample_near(point.distance + ahead).curvature as f32;
    }
    let origin = car.position() + Vector3::new(0.0, 0.0, RAY_HEIGHT);
    for (k, (c, s)) in rays.turns.iter().enumerate() {
        let d = Vector2::new(forward.x * c - forward.y * s, forward.x * s + forward.y * c);
        let hit = walls.cast_ray(&origin, &Vector3::new(d.x, d.y, 0.0), rays.range);
        out[5 + LOOKAHEAD.len() + k] = hit.unwrap_or(rays.range) as f32;
    }
    out[OBS_LEN - 1] = (car.progress() / race_length) as f32;
    for ((value, low), high) in out.iter_mut().zip(rays.low).zip(rays.high) {
        *value = value.clamp(low, high);
    }
}
