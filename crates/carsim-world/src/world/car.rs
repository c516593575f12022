//! A car in the world: the core car and everything the world keeps about it between steps.

use carsim_core::{CarState, Vehicle, math};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::settings::CarOptions;
use crate::gates::GateProgress;
use crate::ground::TriangleRef;
use crate::mesh::SurfaceKind;
use crate::pose::{Pose3, axes_of};
use crate::track::TrackPoint;
use crate::walls::OrientedBox;

/// Height of the bottom of the car's box above the road, m.
pub(super) const BOX_CLEARANCE: f64 = 0.12;

/// Counters for tests and diagnostics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ContactStats {
    /// Wheel rays answered by the cached triangle or its neighbours.
    pub cached: u64,
    /// …by a search of all the ground's triangles (snapshots before it was renamed call it
    /// `pipeline`).
    #[serde(alias = "pipeline")]
    pub searched: u64,
    /// …by the neighbours of the last triangle after the search missed.
    pub neighbours: u64,
    /// Misses bridged by the last contact of a grounded wheel.
    pub bridged_misses: u64,
}

/// A car's pose without its pitch and roll angles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(super) struct Placement {
    pub(super) position: Vector3<f64>,
    pub(super) heading: f64,
    pub(super) axes: [Vector3<f64>; 3],
}

/// A car in the world. It is small and `Clone` (the car's parameters are shared), and
/// serialisable: a world's cars are its snapshot.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WorldCar {
    pub(super) car: Vehicle,
    pub(super) options: CarOptions,
    pub(super) z: f64,
    pub(super) vertical_speed: f64,
    /// tan pitch and tan roll: the ground plane's slopes along and across the heading (the
    /// angles are worked out only when someone asks for the pose).
    pub(super) slope_along: f64,
    pub(super) slope_across: f64,
    /// Where the car is after the last step (kept, as it is read many times per step).
    pub(super) placed: Placement,
    pub(super) grounded: bool,
    pub(super) surface: SurfaceKind,
    pub(super) wheel_triangles: [Option<TriangleRef>; 4],
    pub(super) wheel_heights: [f64; 4],
    pub(super) wheel_missing: [f64; 4],
    pub(super) track_point: TrackPoint,
    pub(super) progress: f64,
    pub(super) progress_mark: f64,
    pub(super) stuck_time: f64,
    /// Set by a reset: the car passes through other cars until it overlaps none, so cars reset
    /// onto the same gate are not stacked and pushed apart, jumping (as games ghost a car
    /// that respawns).
    #[serde(default)]
    pub(super) passing_through: bool,
    /// Scratch of the car-to-car pass: whether the car overlapped another this step.
    #[serde(skip)]
    pub(super) overlaps_a_car: bool,
    pub(super) gates: GateProgress,
    pub(super) stats: ContactStats,
    /// The sine and cosine of the last heading asked for: a pure memo (the same heading always
    /// gives the same values), as the pose and the wheel rays both need them each step.
    #[serde(skip)]
    pub(super) heading_trig: Option<(f64, f64, f64)>,
}

impl WorldCar {
    /// The core car (state, parameters).
    pub fn car(&self) -> &Vehicle {
        &self.car
    }

    /// Whether the car passes through other cars, as it does after a reset until it overlaps
    /// none.
    pub fn passing_through(&self) -> bool {
        self.passing_through
    }

    /// The core car's state.
    pub fn state(&self) -> &CarState {
        self.car.state()
    }

    /// The car's 3D pose.
    pub fn pose(&self) -> Pose3 {
        let p = &self.placed;
        Pose3 {
            position: p.position,
            heading: p.heading,
            pitch: math::atan(self.slope_along),
            roll: math::atan(self.slope_across),
            axes: p.axes,
        }
    }

    /// The reference point of the car's pose (cheaper than the whole pose), m.
    pub fn position(&self) -> Vector3<f64> {
        self.placed.position
    }

    /// Recomputes the kept pose from the state.
    pub(super) fn refresh_pose(&mut self) {
        let axes = self.axes_now();
        let s = self.car.state();
        self.placed = Placement {
            position: Vector3::new(s.position.x, s.position.y, self.z),
            heading: s.heading,
            axes,
        };
    }

    /// The unit vector of the car's heading on the ground plane.
    pub fn forward(&self) -> nalgebra::Vector2<f64> {
        let heading = self.car.state().heading;
        match self.heading_trig {
            Some((h, s, c)) if h.to_bits() == heading.to_bits() => nalgebra::Vector2::new(c, s),
            _ => self.car.state().forward(),
        }
    }

    /// Forward, left and up for the car's current heading and ground slopes.
    pub(super) fn axes_now(&mut self) -> [Vector3<f64>; 3] {
        let heading = self.car.state().heading;
        let (s, c) = match self.heading_trig {
            Some((h, s, c)) if h.to_bits() == heading.to_bits() => (s, c),
            _ => {
                let (s, c) = math::sin_cos(heading);
                self.heading_trig = Some((heading, s, c));
                (s, c)
            }
        };
        axes_of(s, c, self.slope_along, self.slope_across)
    }

    /// Vertical speed, m/s.
    pub fn vertical_speed(&self) -> f64 {
        self.vertical_speed
    }

    /// Whether the wheels touch the ground.
    pub fn grounded(&self) -> bool {
        self.grounded
    }

    /// What the car stands on.
    pub fn surface(&self) -> SurfaceKind {
        self.surface
    }

    /// The car's place relative to the centreline.
    pub fn track_point(&self) -> &TrackPoint {
        &self.track_point
    }

    /// Distance driven along the track since the car was placed, m (backward counts negative).
    pub fn progress(&self) -> f64 {
        self.progress
    }

    /// The car's progress through the gates: passages, laps, the next and last gate.
    pub fn gates(&self) -> &GateProgress {
        &self.gates
    }

    /// The car's options.
    pub fn options(&self) -> CarOptions {
        self.options
    }

    /// Time the driver has pressed a pedal without progress, s.
    pub fn stuck_time(&self) -> f64 {
        self.stuck_time
    }

    /// Contact statistics.
    pub fn contact_stats(&self) -> ContactStats {
        self.stats
    }

    /// The car's collision box.
    pub fn collision_box(&self) -> OrientedBox {
        let pose = &self.placed;
        let b = &self.car.params().body;
        let half_height = 0.5 * (b.height - BOX_CLEARANCE);
        OrientedBox {
            centre: pose.position + pose.axes[2] * (BOX_CLEARANCE + half_height),
            axes: pose.axes,
            half_extents: Vector3::new(0.5 * b.length, 0.5 * b.width, half_height),
        }
    }

    /// Wheel offsets (forward, left) from the car's centre, m: FL, FR, RL, RR.
    pub(super) fn wheel_offsets(&self) -> [(f64, f64); 4] {
        let b = &self.car.params().body;
        let (a, w) = (0.5 * b.wheelbase, 0.5 * b.track_width);
        [(a, w), (a, -w), (-a, w), (-a, -w)]
    }
}
