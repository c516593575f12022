//! # carsim-world
//!
//! The world the car of `carsim-core` drives in: tracks loaded from TOML files and meshed into a
//! road, terrain and walls; ground contact by ray casts from the four wheels (parry, through
//! rapier's query pipeline); walls as rapier colliders, hit by a swept box so no wall is
//! tunnelled; a collision response that never stops a car dead or traps it; and recovery of
//! cars that fall off, flip or get stuck.

pub mod autopilot;
pub mod bundled;
mod colliders;
pub(crate) mod convert;
pub mod error;
pub mod ground;
pub mod mesh;
pub(crate) mod spline;
pub mod track;
pub mod track_file;
pub mod walls;
pub mod world;

pub use bundled::{DEFAULT_TRACK, bundled_names, bundled_track};
pub use error::TrackError;
pub use track::{Gate, GridSlot, Sample, Track, TrackPoint};
pub use track_file::{ControlPoint, TrackFile};
pub use world::{
    CarId, CarInput, CarOptions, Pose3, ResetReason, World, WorldCar, WorldEvent, WorldEventKind,
    WorldSettings,
};
