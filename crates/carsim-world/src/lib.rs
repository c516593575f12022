//! # carsim-world
//!
//! The world the car of `carsim-core` drives in: tracks loaded from TOML files and meshed into a
//! road, terrain and walls; ground contact by ray casts from the four wheels (parry, through
//! rapier's query pipeline); walls as rapier colliders, hit by a swept box so no wall is
//! tunnelled; a collision response that never stops a car dead or traps it; gates that count a
//! lap only when it was driven; and recovery of cars that fall off, flip or get stuck.
//!
//! A world is two halves: the static track ([`TrackStatics`], built once and shared behind an
//! `Arc` by any number of worlds) and the dynamic cars ([`WorldState`], small, `Clone` and
//! serialisable, so a world can be snapshotted and restored bit for bit).
//!
//! ```
//! use std::sync::Arc;
//! use carsim_core::{CarParams, Controls};
//! use carsim_world::{CarInput, CarOptions, World, bundled_track};
//!
//! let track = bundled_track("oval").expect("a bundled track");
//! let mut world = World::new(track);
//! let car = world.add_car(Arc::new(CarParams::boxster_s()), 0, CarOptions::default())?;
//! let input = CarInput::from(Controls::full_throttle());
//! for _ in 0..300 {
//!     world.step(0.01, &[input]);
//! }
//! let speed = world.car(car)?.state().speed;
//! assert!(speed > 12.0, "3 s of full throttle: {speed:.1} m/s");
//! # Ok::<(), carsim_world::WorldError>(())
//! ```
#![forbid(unsafe_code)]

mod follower;

mod clock;
mod colliders;
mod convert;
mod error;
mod gates;

mod grid;
mod ground;
mod mesh;
mod pose;

mod statics;
mod track;

mod wall_grid;
mod walls;
mod world;

pub use clock::{FixedStep, StepError, Tick};
pub use error::TrackError;
pub use follower::{CentrelineFollower, Pursuit, pure_pursuit};
pub use gates::{GATE_MARGIN, GateChange, GateProgress};
pub use ground::{GroundHit, GroundIndex, HitSource, TriangleRef};
pub use mesh::{
    BOUNDARY_CLEARANCE, BOUNDARY_HEIGHT, Mesh, SurfaceKind, TERRAIN_DROP, TrackGeometry,
    WALL_FOOTING, WallBox, build_geometry,
};
pub use pose::{Pose3, shortest_turn};
pub use statics::TrackStatics;
pub use track::bundled::{
    BUNDLED_CIRCUITS, BUNDLED_TRACKS, Circuit, DEFAULT_TRACK, bundled_circuit, bundled_names,
    bundled_title, bundled_track, load_track,
};
pub use track::grades::{Steepest, SteepestGrades};
pub use track::track_file::{ControlPoint, Scenery, TrackFile};
pub use track::tum::{TumImport, import_tum, is_tum_csv, parse_racing_line};
pub use track::{
    BRIDGE_CLEARANCE, Gate, GridSlot, MAX_CONTROL_POINTS, MAX_LAP_LENGTH, MAX_SAMPLES,
    MAX_TRACK_FILE_BYTES, Sample, Track, TrackPoint, WALL_THICKNESS, read_track_text,
};
pub use walls::{OrientedBox, Penetration, SweepHit, WallIndex, box_overlap};
pub use world::{
    CarId, CarInput, CarOptions, ContactStats, ResetReason, World, WorldCar, WorldError,
    WorldEvent, WorldEventKind, WorldSettings, WorldState,
};
