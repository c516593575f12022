//! The set-up of an environment, checked before use.

use std::sync::Arc;

use carsim_core::CarParams;
use carsim_race::RaceError;
use carsim_world::{Track, TrackStatics};

/// How an action's controls reach the car.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Shaping {
    /// As from a gamepad: the pedals act as given, the steering follows the action at the
    /// core's speed-dependent rate (`carsim_core::Controls::analog`).
    #[default]
    Analog,
    /// As from a keyboard or a headless script: the core's whole weighting (pedals ramp up
    /// and back, switching pedals drops the old one, steering ramps and self-centres).
    Keys,
}

/// A race against AI cars, or a time trial alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EnvMode {
    /// The player's car against `opponents` AI cars (with rubber-banding if on).
    #[default]
    Race,
    /// The player's car alone.
    Trial,
}

/// The reward's terms. Per step: `progress × metres gained along the track − time ×
/// simulated seconds of the step − wall_hit × impact speed (m/s) of each wall hit − reset for
/// each time the car was put back on the road`; `finish` once at the finish. The time term
/// is what makes a faster lap worth more than a slower one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reward {
    /// Per metre of progress along the track (backward counts negative).
    pub progress: f64,
    /// Per simulated second.
    pub time: f64,
    /// Per m/s of impact speed into a wall.
    pub wall_hit: f64,
    /// Per reset onto the road (stuck, off the road, wrong way).
    pub reset: f64,
    /// At the finish of the last lap.
    pub finish: f64,
}

impl Default for Reward {
    fn default() -> Self {
        Reward {
            progress: 0.1,
            time: 1.0,
            wall_hit: 0.1,
            reset: 10.0,
            finish: 100.0,
        }
    }
}

/// An environment's set-up. [`EnvConfig::new`] gives the defaults; change fields, then
/// [`crate::Env::new`] checks them.
#[derive(Debug, Clone)]
pub struct EnvConfig {
    /// The track (shared: many environments use one copy).
    pub track: Arc<TrackStatics>,
    /// The car.
    pub params: Arc<CarParams>,
    /// Race or trial (default race).
    pub mode: EnvMode,
    /// Laps to finish (default 1).
    pub laps: u32,
    /// AI opponents in a race, 0 to 7 (default 0).
    pub opponents: usize,
    /// Rubber-banding of the opponents (default on).
    pub rubber_band: bool,
    /// Physics steps per environment step (default 2: 50 decisions a second at the 0.01 s
    /// physics step).
    pub frame_skip: u32,
    /// The episode is truncated after this many simulated seconds (default: the laps at an
    /// average of 10 m/s, plus a minute).
    pub max_time: Option<f64>,
    /// How actions reach the car (default [`Shaping::Analog`]).
    pub shaping: Shaping,
    /// How far the wall-distance rays see, m (default 100).
    pub ray_range: f64,
    /// The reward's terms.
    pub reward: Reward,
}

impl EnvConfig {
    /// The defaults on `track` with carsim's car (the Boxster S).
    pub fn new(track: impl Into<Arc<TrackStatics>>) -> Self {
        EnvConfig {
            track: track.into(),
            params: Arc::new(CarParams::boxster_s()),
            mode: EnvMode::Race,
            laps: 1,
            opponents: 0,
            rubber_band: true,
            frame_skip: 2,
            max_time: None,
            shaping: Shaping::Analog,
            ray_range: 100.0,
            reward: Reward::default(),
        }
    }

    /// The same set-up on a track given as a [`Track`].
    pub fn on(track: Track) -> Self {
        EnvConfig::new(TrackStatics::new(track))
    }

    /// The simulated time after which an episode is truncated, s.
    pub fn time_limit(&self) -> f64 {
        self.max_time
            .unwrap_or(self.laps as f64 * self.track.track().length() / 10.0 + 60.0)
    }

    pub(crate) fn validate(&self) -> Result<(), EnvError> {
        let bad = |name: &'static str, value: f64, expected: &'static str| {
            Err(EnvError::Setting {
                name,
                value,
                expected,
            })
        };
        if !(1..=1000).contains(&self.frame_skip) {
            return bad("frame_skip", self.frame_skip as f64, "1 to 1000");
        }
        if !(self.ray_range.is_finite() && self.ray_range > 0.0 && self.ray_range <= 1000.0) {
            return bad(
                "ray_range",
                self.ray_range,
                "more than 0 and at most 1000 m",
            );
        }
        if let Some(t) = self.max_time
            && !(t.is_finite() && t > 0.0)
        {
            return bad("max_time", t, "a positive number of seconds");
        }
        if self.mode == EnvMode::Trial && self.opponents > 0 {
            return bad("opponents", self.opponents as f64, "0 in a time trial");
        }
        let r = self.reward;
        for (name, v) in [
            ("reward.progress", r.progress),
            ("reward.time", r.time),
            ("reward.wall_hit", r.wall_hit),
            ("reward.reset", r.reset),
            ("reward.finish", r.finish),
        ] {
            if !v.is_finite() {
                return bad(name, v, "a finite number");
            }
        }
        Ok(())
    }
}

/// Why an environment could not be set up.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EnvError {
    /// A setting out of range.
    #[error("{name} = {} is out of range: expected {expected}", carsim_core::util::Short(*value))]
    Setting {
        /// Which.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it may be.
        expected: &'static str,
    },
    /// The race underneath refused the set-up (laps, opponents, car parameters).
    #[error(transparent)]
    Race(#[from] RaceError),
    /// Actions for a vector of environments of another size.
    #[error("expected {expected} values ({envs} environments × {per_env}), got {got}")]
    Shape {
        /// Values expected.
        expected: usize,
        /// Environments.
        envs: usize,
        /// Values per environment.
        per_env: usize,
        /// Values given.
        got: usize,
    },
}
