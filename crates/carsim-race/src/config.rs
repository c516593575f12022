//! How a race is set up: laps, opponents, seed, who drives, and the limits of each setting.

use std::sync::Arc;

use carsim_core::Transmission;
use carsim_world::CarInput;
use serde::{Deserialize, Serialize};

use crate::script::ControlsScript;

/// Physics steps a race accepts, s.
pub const DT_RANGE: (f64, f64) = (0.001, 0.05);
/// Laps a race accepts, wherever it is set up (the CLI, the game's menu, Python). A time trial
/// runs until the driver stops it, or for at most this many laps.
pub const LAPS_RANGE: (u32, u32) = (1, 100);
/// The most AI opponents.
pub const MAX_OPPONENTS: usize = 7;
/// Autopilot skills accepted.
pub const SKILL_RANGE: (f64, f64) = (0.1, 1.0);
/// The longest countdown, s.
pub const MAX_COUNTDOWN: f64 = 60.0;

/// Who drives the player's car.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum PlayerDriver {
    /// The race AI (the opponents' driver, with a steady personality) drives the player's car
    /// at a skill from 0.1 to 1: a headless `carsim race`'s default, and how `run_race` drives
    /// from Python. (`carsim_world::follower::CentrelineFollower` is a simpler baseline, not this.)
    Autopilot {
        /// Skill.
        skill: f64,
    },
    /// A controls script.
    Script(Arc<ControlsScript>),
    /// Inputs recorded step by step from GO (a replay).
    Recorded(Arc<[CarInput]>),
    /// Whoever calls [`crate::Race::set_controls`] before each step: a person at a keyboard,
    /// a learning agent, a network peer.
    External,
}

/// After the winner finishes, the others have this share of the winner's time more, plus a
/// number of seconds, before they are out of time (DNF).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FinishGrace {
    /// Share of the winner's time.
    pub share: f64,
    /// Seconds.
    pub seconds: f64,
}

/// How a race is set up.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct RaceConfig {
    /// Laps to race (default 3).
    pub laps: u32,
    /// AI opponents, 0 to 7 (default 3).
    pub opponents: usize,
    /// Seed of all randomness (default 1).
    pub seed: u64,
    /// Whether rubber-banding is on (default on).
    pub rubber_band: bool,
    /// Who drives the player's car (default the autopilot at skill 0.8).
    pub player: PlayerDriver,
    /// Physics step, s (default 0.01).
    pub dt: f64,
    /// Countdown before GO, s (default 3).
    pub countdown: f64,
    /// The race ends this long after GO whatever happens, s; `None` for the default
    /// (a lap at 10 m/s per lap, plus a minute).
    pub time_limit: Option<f64>,
    /// How long the others may take after the winner finishes (default 25 % and 30 s);
    /// `None` waits for everyone until the time limit (a time trial).
    pub finish_grace: Option<FinishGrace>,
    /// A ghost: inputs recorded step by step from GO in an earlier session on the same track
    /// and car. It starts beside the player on pole and drives through the world with no
    /// presence for other cars.
    pub ghost: Option<Arc<[CarInput]>>,
    /// The player's gearbox (default automatic; manual shifts with the controls' flags).
    pub player_transmission: Transmission,
}

impl Default for RaceConfig {
    fn default() -> Self {
        RaceConfig {
            laps: 3,
            opponents: 3,
            seed: 1,
            rubber_band: true,
            player: PlayerDriver::Autopilot { skill: 0.8 },
            dt: 0.01,
            countdown: 3.0,
            time_limit: None,
            finish_grace: Some(FinishGrace {
                share: 0.25,
                seconds: 30.0,
            }),
            ghost: None,
            player_transmission: Transmission::Automatic,
        }
    }
}

/// Builder-style setters, for `RaceConfig::default().with_laps(1).with_seed(42)`.
impl RaceConfig {
    /// With `laps` laps.
    pub fn with_laps(mut self, laps: u32) -> Self {
        self.laps = laps;
        self
    }

    /// With `opponents` AI opponents.
    pub fn with_opponents(mut self, opponents: usize) -> Self {
        self.opponents = opponents;
        self
    }

    /// With this seed.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// With rubber-banding on or off.
    pub fn with_rubber_band(mut self, on: bool) -> Self {
        self.rubber_band = on;
        self
    }

    /// With this driver for the player's car.
    pub fn with_player(mut self, player: PlayerDriver) -> Self {
        self.player = player;
        self
    }

    /// With this physics step, s.
    pub fn with_dt(mut self, dt: f64) -> Self {
        self.dt = dt;
        self
    }

    /// With this countdown, s (0: start at once).
    pub fn with_countdown(mut self, countdown: f64) -> Self {
        self.countdown = countdown;
        self
    }

    /// With this time limit, s (`None`: the default).
    pub fn with_time_limit(mut self, limit: Option<f64>) -> Self {
        self.time_limit = limit;
        self
    }

    /// With this finish grace (`None`: wait for everyone).
    pub fn with_finish_grace(mut self, grace: Option<FinishGrace>) -> Self {
        self.finish_grace = grace;
        self
    }

    /// With a ghost driving these inputs.
    pub fn with_ghost(mut self, inputs: Option<Arc<[CarInput]>>) -> Self {
        self.ghost = inputs;
        self
    }

    /// With this gearbox for the player.
    pub fn with_player_transmission(mut self, transmission: Transmission) -> Self {
        self.player_transmission = transmission;
        self
    }
}

/// Why a race could not be set up or driven.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RaceError {
    /// A setting is out of its range.
    #[error("invalid race setting `{setting}`: {reason}")]
    Setting {
        /// The setting, as the config names it.
        setting: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The car parameters or a car id were refused by the world.
    #[error(transparent)]
    World(#[from] carsim_world::WorldError),
    /// Controls were given for a car that its own driver drives.
    #[error("car {0} is not driven from outside (its driver is {1})")]
    NotExternal(usize, &'static str),
    /// A snapshot of another race.
    #[error("the snapshot is of another race ({0})")]
    OtherRace(String),
}

fn setting(setting: &'static str, reason: String) -> RaceError {
    RaceError::Setting { setting, reason }
}

impl RaceConfig {
    /// Checks every setting against its range.
    ///
    /// # Errors
    /// [`RaceError::Setting`] names the first setting out of range and the range.
    pub fn validate(&self) -> Result<(), RaceError> {
        let within = |name, v: f64, (lo, hi): (f64, f64)| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(setting(
                    name,
                    format!(
                        "{} is not between {lo} and {hi}",
                        carsim_core::util::Short(v)
                    ),
                ))
            }
        };
        within("dt", self.dt, DT_RANGE)?;
        if !(LAPS_RANGE.0..=LAPS_RANGE.1).contains(&self.laps) {
            return Err(setting(
                "laps",
                format!(
                    "{} is not between {} and {}",
                    self.laps, LAPS_RANGE.0, LAPS_RANGE.1
                ),
            ));
        }
        if self.opponents > MAX_OPPONENTS {
            return Err(setting(
                "opponents",
                format!("{} is more than {MAX_OPPONENTS}", self.opponents),
            ));
        }
        within("countdown", self.countdown, (0.0, MAX_COUNTDOWN))?;
        if let Some(limit) = self.time_limit {
            within("time_limit", limit, (0.0, 1e6))?;
        }
        if let Some(g) = self.finish_grace {
            within("finish_grace.share", g.share, (0.0, 100.0))?;
            within("finish_grace.seconds", g.seconds, (0.0, 1e6))?;
        }
        if let PlayerDriver::Autopilot { skill } = self.player {
            within("player.skill", skill, SKILL_RANGE)?;
        }
        Ok(())
    }

    /// The set-up as a recording keeps it: every setting, and who drove (the inputs of cars
    /// not driven by the AI are recorded step by step beside it).
    pub fn recorded(&self) -> RecordedConfig {
        // Destructured in full, so that a new setting cannot be forgotten here.
        let RaceConfig {
            laps,
            opponents,
            seed,
            rubber_band,
            ref player,
            dt,
            countdown,
            time_limit,
            finish_grace,
            ref ghost,
            player_transmission,
        } = *self;
        RecordedConfig {
            laps,
            opponents,
            seed,
            rubber_band,
            player: match player {
                PlayerDriver::Autopilot { skill } => RecordedDriver::Autopilot { skill: *skill },
                _ => RecordedDriver::Inputs,
            },
            dt,
            countdown,
            time_limit,
            finish_grace,
            ghost: ghost.is_some(),
            player_transmission,
        }
    }

    /// The set-up a recording was made with, given the recorded inputs of the player (when
    /// it was not the autopilot) and of the ghost.
    pub fn from_recorded(
        r: &RecordedConfig,
        player_inputs: Option<Arc<[CarInput]>>,
        ghost_inputs: Option<Arc<[CarInput]>>,
    ) -> Self {
        RaceConfig {
            laps: r.laps,
            opponents: r.opponents,
            seed: r.seed,
            rubber_band: r.rubber_band,
            player: match r.player {
                RecordedDriver::Autopilot { skill } => PlayerDriver::Autopilot { skill },
                RecordedDriver::Inputs => {
                    PlayerDriver::Recorded(player_inputs.unwrap_or_else(|| Arc::from([])))
                }
            },
            dt: r.dt,
            countdown: r.countdown,
            time_limit: r.time_limit,
            finish_grace: r.finish_grace,
            ghost: if r.ghost {
                Some(ghost_inputs.unwrap_or_else(|| Arc::from([])))
            } else {
                None
            },
            player_transmission: r.player_transmission,
        }
    }
}

/// Who drove the player's car, as a recording keeps it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecordedDriver {
    /// The autopilot at a skill: re-simulated.
    Autopilot {
        /// Skill.
        skill: f64,
    },
    /// Anyone else (a script, a person, an agent): the recorded inputs are replayed.
    Inputs,
}

/// A race set-up as recordings keep it (JSON in the recording's metadata).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordedConfig {
    /// Laps.
    pub laps: u32,
    /// AI opponents.
    pub opponents: usize,
    /// Seed.
    pub seed: u64,
    /// Rubber-banding on.
    pub rubber_band: bool,
    /// Who drove the player's car.
    pub player: RecordedDriver,
    /// Physics step, s.
    pub dt: f64,
    /// Countdown, s.
    pub countdown: f64,
    /// Time limit, s.
    pub time_limit: Option<f64>,
    /// Finish grace.
    pub finish_grace: Option<FinishGrace>,
    /// Whether a ghost drove (its inputs are recorded).
    pub ghost: bool,
    /// The player's gearbox.
    #[serde(default)]
    pub player_transmission: Transmission,
}
