//! # carsim
//!
//! A 3D driving simulator whose car moves by real physical laws (a torque curve, a six-speed
//! automatic gearbox, drag, rolling friction, slopes, lateral force in curves, integrated with
//! RK4), on tracks with ray-cast ground contact and wall colliders, in races against AI
//! opponents with rubber-banding, deterministic to the last bit.
//!
//! This facade re-exports the workspace's crates, so an application depends on one package:
//!
//! | module | crate | what it is |
//! |---|---|---|
//! | [`core`] | `carsim-core` | the car model and its RK4 step (no I/O, clocks or randomness) |
//! | [`world`] | `carsim-world` | tracks, ground contact, walls, gates, the shared/dynamic world |
//! | [`race`] | `carsim-race` | lap timing, races and trials, AI, rubber-banding, records |
//! | `telemetry` | `carsim-telemetry` | MCAP recordings, verified replays, ghosts (feature `telemetry`, on by default) |
//! | `render` | `carsim-render` | the wgpu renderer (feature `render`) |
//! | `audio` | `carsim-audio` | the synthesised sound and the mixer (feature `audio`) |
//!
//! The [`prelude`] has what a game loop or an agent needs:
//!
//! ```
//! use carsim::prelude::*;
//!
//! let track = carsim::world::bundled_track("oval").expect("a bundled track");
//! let config = RaceConfig::default()
//!     .with_player(PlayerDriver::External)
//!     .with_countdown(0.0);
//! let mut race = Race::new(track, CarParams::boxster_s(), config)?;
//! let player = race.player();
//! race.set_controls(player, Controls::full_throttle())?;
//! for _ in 0..100 {
//!     race.step();
//! }
//! let speed = race.world().car(player)?.state().speed;
//! assert!(speed > 3.0, "{speed} m/s after 1 s");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The examples in `examples/` are whole programs: `game_loop` (keyboard-like controls through
//! the fixed-step clock, drawn interpolated), `agent_loop` (an agent that rewinds from a
//! snapshot) and `embed` (the core alone).
#![cfg_attr(docsrs, feature(doc_cfg))]
#![forbid(unsafe_code)]

#[cfg(feature = "audio")]
#[cfg_attr(docsrs, doc(cfg(feature = "audio")))]
pub use carsim_audio as audio;
pub use carsim_core as core;
pub use carsim_race as race;
#[cfg(feature = "render")]
#[cfg_attr(docsrs, doc(cfg(feature = "render")))]
pub use carsim_render as render;
#[cfg(feature = "telemetry")]
#[cfg_attr(docsrs, doc(cfg(feature = "telemetry")))]
pub use carsim_telemetry as telemetry;
pub use carsim_world as world;

/// The types most programs use.
pub mod prelude {
    pub use carsim_core::{Car, CarModel, CarParams, CarState, Controls, Ground, Vehicle};
    pub use carsim_race::{
        PHYSICS_VERSION, Phase, PlayerDriver, Race, RaceConfig, RaceEvent, RaceResults,
        RaceSnapshot, Role,
    };
    pub use carsim_world::{
        CarId, CarInput, FixedStep, Pose3, Tick, Track, TrackStatics, World, WorldState,
    };
}

// The Rust snippets of the embedding guide are compiled and run as doctests, so the guide
// cannot drift from the API.
#[cfg(doctest)]
#[doc = include_str!("../docs/embedding.md")]
struct EmbeddingGuide;
