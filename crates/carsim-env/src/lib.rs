//! # carsim-env
//!
//! carsim as a reinforcement-learning environment, in Rust (the Python package `carsim`
//! and its Gymnasium environments are thin bindings over it): an [`Env`] is one race whose
//! player's car an agent drives, an [`EnvConfig`] its set-up, and a [`VecEnv`] many of them
//! stepped at once on a thread pool, sharing one track's static data.
//!
//! * An action is `[steer, throttle, brake]`: steer in −1..1, **positive to the left**
//!   (carsim's convention, as the lateral offset), pedals in 0..1. With
//!   [`Shaping::Analog`] (the default) the pedals act as given and the steering follows at
//!   the core's speed-dependent rate, as from a gamepad; [`Shaping::Keys`] applies the core's
//!   whole keyboard weighting (pedal ramps too), as a headless script does.
//! * An observation is [`OBS_LEN`] `f32`s, described field by field by [`OBS_FIELDS`], each
//!   within [`obs_bounds`].
//! * The reward is progress along the track, less the time taken and penalties for wall hits
//!   and resets, plus a bonus at the finish ([`Reward`]); an episode is `terminated` when the player finishes
//!   its laps and `truncated` at the time limit.
//!
//! Everything is deterministic: the same seed and actions give the same observations bit
//! for bit.
//!
//! ```
//! use carsim_env::{Env, EnvConfig};
//! let track = carsim_world::bundled_track("oval").expect("a bundled track");
//! let mut env = Env::new(EnvConfig::new(track))?;
//! let first = env.reset(7)?;
//! let step = env.step([0.0, 1.0, 0.0]);
//! assert!(step.obs[0] > first[0], "full throttle: faster");
//! # Ok::<(), carsim_env::EnvError>(())
//! ```
#![forbid(unsafe_code)]

mod config;
mod env;
mod observe;
mod top_view;
mod vector;

pub use config::{EnvConfig, EnvError, EnvMode, Reward, Shaping};
pub use env::{Env, Step, StepInfo};
pub use observe::{OBS_FIELDS, OBS_LEN, obs_bounds};
pub use vector::{MAX_ENVS, VecEnv};
