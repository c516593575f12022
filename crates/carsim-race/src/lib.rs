//! # carsim-race
//!
//! Racing on top of `carsim-world`: lap timing with ordered checkpoint gates (crossings found
//! between steps and timed inside them), time trials with persistent records, and races of the
//! player against AI ghost racers that drive the same car physics, with per-opponent
//! rubber-banding. Everything is seeded and deterministic, and a race can be driven from
//! outside one step at a time, snapshotted and restored.
//!
//! ```
//! use carsim_core::{CarParams, Controls};
//! use carsim_race::{PlayerDriver, Race, RaceConfig};
//!
//! let track = carsim_world::bundled_track("oval").expect("a bundled track");
//! let mut config = RaceConfig::default();
//! config.player = PlayerDriver::External;
//! config.countdown = 0.0;
//! let mut race = Race::new(track, CarParams::boxster_s(), config)?;
//! let player = race.player();
//! race.set_controls(player, Controls::full_throttle())?;
//! for _ in 0..200 {
//!     race.step();
//! }
//! let saved = race.snapshot();
//! race.step();
//! race.restore(&saved)?;
//! assert_eq!(race.steps(), 200);
//! # Ok::<(), carsim_race::RaceError>(())
//! ```
//!
//! ## Where to start
//!
//! | you want | look at |
//! |---|---|
//! | a race | [`Race::new`] with a [`RaceConfig`] (laps, opponents, who drives the player: [`PlayerDriver`]), then [`Race::step`] |
//! | what happened | [`Race::events`] ([`RaceEvent`]), [`Race::standings`], [`Race::results`] |
//! | a time trial with a ghost | [`Trial`] |
//! | best laps kept between runs | [`records`] |
//! | the AI and scripted drivers | [`drivers`] (the AI, its personalities, control scripts) |
//! | lap timing alone | [`timing`] |
//! | what a car could lap a track in | [`laptime`] (a quasi-steady estimate) |
//! | every setting's limits | [`config`] |
//!
//! Every change that alters simulated results bumps [`PHYSICS_VERSION`].
#![forbid(unsafe_code)]

mod ai;
pub mod config;
mod digest;
mod feel;
pub mod laptime;
mod personality;
mod race;
pub mod records;
mod rng;
mod script;
mod standings;
pub mod timing;
mod trial;

/// Version of the physics (the car, the world it drives in, and the race's drivers and
/// timing): bumped whenever a change alters simulated results, so stored replays from
/// another version are recognised as such. A golden test (`tests/golden.rs` at the root)
/// fails until it is bumped and the goldens are regenerated.
///
/// * 2: the terrain's outer edge got boundary walls.
/// * 3: every transcendental function of the step path is carsim's own or libm's (no more
///   platform libm), rapier's enhanced determinism; gates counted by the world.
/// * 4: the walls on one side of the road (whose axes are left-handed) had wrongly rotated
///   colliders wherever the road curves; now every wall collider is its box.
/// * 5: a grounded car's vertical speed is that of its velocity on the ground's plane, not the
///   height change over the step, so a push across a banked road no longer launches it; cars
///   overlap by a plan-view test (stacked cars had no horizontal push), are pushed apart by at
///   most 5 cm a step and never into a wall, and a reset car passes through the others until
///   it overlaps none.
/// * 6: the centreline through a track's points is a Hermite spline whose tangents keep
///   straights straight and arcs round (it was a Catmull-Rom spline, which swung the oval's road
///   0.66 m out before each turn); every track's road moved by up to 0.3 m.
/// * 7: a car's depth in a wall counts only the part of the car beside the wall, between its
///   ends; a corner past a wall's end (the inside of a chicane) pushed a car up to 0.85 m along
///   the road in one step; a car inside walls is pushed out of the deepest one at a time, not
///   out of all at once (which went twice as far at a joint), and the turn along a wall never
///   swings it into another; the AI plans its braking with the
///   friction circle and brakes harder for the same excess speed.
/// * 8: the real circuits have run-off (grass or gravel, 6–12 m) between their edges and
///   their walls; a gravel trap has its own grip and adds rolling resistance
///   (`Ground::rolling_resistance`). Scraping a wall costs Coulomb friction on the whole
///   normal impulse (the bounce and every push out of a wall included), with the track's
///   `wall_friction`, 0.8 for concrete (it was 0.3 on the impact alone, and riding the oval's
///   wall at full throttle won races). Reverse is governed to 30 km/h.
pub const PHYSICS_VERSION: u32 = 8;

pub use config::{LAPS_RANGE, PlayerDriver, RaceConfig, RaceError};
pub use race::{Entrant, Phase, Race, RaceEvent, RaceResults, RaceSnapshot, ResultRow, Role};
pub use standings::Standing;
pub use trial::{Trial, TrialResults, trial_config};

/// Who drives the cars: the AI (its driver, its state each step, the personalities of the
/// opponents and the seeded random numbers they draw), and scripted controls.
pub mod drivers {
    pub use crate::ai::{AiDriver, AiState};
    pub use crate::personality::{Personality, opponents};
    pub use crate::rng::SplitMix64;
    pub use crate::script::{ControlsScript, MAX_SCRIPT_BYTES, ScriptError};
}

/// The types nearly every user of the crate names: `use carsim_race::prelude::*;`.
pub mod prelude {
    pub use crate::{
        PHYSICS_VERSION, Phase, PlayerDriver, Race, RaceConfig, RaceError, RaceEvent, RaceResults,
        RaceSnapshot, Role, Trial,
    };
}
