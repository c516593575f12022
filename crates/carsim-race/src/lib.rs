//! # carsim-race
//!
//! Racing on top of `carsim-world`: lap timing with ordered checkpoint gates (crossings found
//! between steps and timed inside them), time trials with persistent records, and races of the
//! player against AI ghost racers that drive the same car physics, with per-opponent
//! rubber-banding. Everything is seeded and deterministic.

pub mod ai;
pub mod personality;
pub mod race;
pub mod records;
pub mod rng;
pub mod script;
pub mod timing;
pub mod trial;

pub use ai::{AiDriver, AiState};
pub use personality::Personality;
pub use race::{
    Phase, PlayerDriver, Race, RaceConfig, RaceEvent, RaceResults, ResultRow, Standing,
};
pub use records::{Records, RecordsError};
pub use script::{ControlsScript, ScriptError};
pub use timing::{Lap, LapTimer, TimingEvent};
pub use trial::{Trial, TrialResults};
