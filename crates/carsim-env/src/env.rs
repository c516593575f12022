//! One environment: a race whose player's car the agent drives.

use carsim_core::Controls;
use carsim_race::{Phase, PlayerDriver, Race, RaceConfig, RaceEvent, trial_config};
use carsim_world::WorldEventKind;

use crate::config::{EnvConfig, EnvError, EnvMode, Shaping};
use crate::observe::{OBS_LEN, Rays, observe};

/// The physics step, s (the headless races' step).
const DT: f64 = 0.01;

/// What one step gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The observation after the step.
    pub obs: [f32; OBS_LEN],
    /// The reward of the step.
    pub reward: f64,
    /// The player's car finished its laps.
    pub terminated: bool,
    /// The time limit ran out first.
    pub truncated: bool,
    /// What happened, for logging.
    pub info: StepInfo,
}

/// What happened in a step, and where the episode stands.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepInfo {
    /// Race time, s.
    pub time: f64,
    /// Laps the player's car has completed.
    pub laps: u32,
    /// The player's position in the race, 1-based.
    pub position: usize,
    /// Metres gained along the track in this step.
    pub progress: f64,
    /// Wall hits in this step.
    pub wall_hits: u32,
    /// The hardest of them, m/s into the wall.
    pub impact_speed: f64,
    /// Resets onto the road in this step.
    pub resets: u32,
    /// The race time at the finish, once finished.
    pub finish_time: Option<f64>,
}

/// A race whose player's car is driven one action at a time.
pub struct Env {
    config: EnvConfig,
    rays: Rays,
    race: Race,
    obs: [f32; OBS_LEN],
    progress: f64,
    finish_time: Option<f64>,
    truncated: bool,
}

impl std::fmt::Debug for Env {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Env")
            .field("track", &self.config.track.track().name())
            .field("time", &self.race.time())
            .finish()
    }
}

fn race_config(config: &EnvConfig, seed: u64) -> RaceConfig {
    let mut race = match config.mode {
        EnvMode::Trial => trial_config(
            config.laps,
            config.track.track().length(),
            PlayerDriver::External,
            seed,
            DT,
            None,
        ),
        EnvMode::Race => {
            let mut race = RaceConfig::default()
                .with_laps(config.laps)
                .with_opponents(config.opponents)
                .with_seed(seed)
                .with_rubber_band(config.rubber_band)
                .with_player(PlayerDriver::External);
            race.countdown = 0.0;
            // The episode ends at the player's finish; the others may race on until then.
            race.finish_grace = None;
            race
        }
    };
    race.dt = DT;
    race.time_limit = Some(config.time_limit());
    race
}

impl Env {
    /// An environment, reset with seed 0.
    ///
    /// # Errors
    /// [`EnvError::Setting`] for a setting out of range, [`EnvError::Race`] where the race
    /// refuses it (laps, opponents, car parameters).
    pub fn new(config: EnvConfig) -> Result<Self, EnvError> {
        config.validate()?;
        let race = Race::new(
            std::sync::Arc::clone(&config.track),
            std::sync::Arc::clone(&config.params),
            race_config(&config, 0),
        )?;
        let mut env = Env {
            rays: Rays::new(config.ray_range),
            config,
            race,
            obs: [0.0; OBS_LEN],
            progress: 0.0,
            finish_time: None,
            truncated: false,
        };
        env.observe();
        Ok(env)
    }

    /// The set-up.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// The race underneath (world, cars, timers, standings).
    pub fn race(&self) -> &Race {
        &self.race
    }

    /// The last observation.
    pub fn obs(&self) -> &[f32; OBS_LEN] {
        &self.obs
    }

    /// Whether the episode is over (finished or out of time).
    pub fn done(&self) -> bool {
        self.finish_time.is_some() || self.truncated
    }

    /// Starts a new episode: the grid again, the opponents drawn from `seed` (a trial has
    /// nothing random: every seed gives the same start).
    ///
    /// # Errors
    /// As [`Env::new`] (cannot happen for a set-up that [`Env::new`] accepted).
    pub fn reset(&mut self, seed: u64) -> Result<[f32; OBS_LEN], EnvError> {
        self.race = Race::new(
            std::sync::Arc::clone(&self.config.track),
            std::sync::Arc::clone(&self.config.params),
            race_config(&self.config, seed),
        )?;
        self.progress = 0.0;
        self.finish_time = None;
        self.truncated = false;
        self.observe();
        Ok(self.obs)
    }

    fn observe(&mut self) {
        let world = self.race.world();
        let Ok(car) = world.car(self.race.player()) else {
            return;
        };
        let length = self.config.laps as f64 * world.track().length();
        observe(
            &mut self.obs,
            world.track(),
            world.walls(),
            &self.rays,
            car,
            length,
        );
    }

    /// One step: the action (`[steer, throttle, brake]`, steer positive to the left; values
    /// outside −1..1 and 0..1 are clamped, NaN counts as 0) held for `frame_skip` physics
    /// steps. After the end of an episode a step changes nothing and rewards nothing.
    pub fn step(&mut self, action: [f32; 3]) -> Step {
        let player = self.race.player();
        let mut info = StepInfo::default();
        let mut reward = 0.0;
        if !self.done() {
            let unit = |v: f32, lo: f32| if v.is_nan() { 0.0 } else { v.clamp(lo, 1.0) };
            let controls = Controls {
                steer: f64::from(unit(action[0], -1.0)),
                throttle: f64::from(unit(action[1], 0.0)),
                brake: f64::from(unit(action[2], 0.0)),
                analog: self.config.shaping == Shaping::Analog,
                ..Controls::default()
            };
            // The player is always External, so this cannot fail.
            let _ = self.race.set_controls(player, controls);
            let weights = self.config.reward;
            let start = self.race.time();
            for _ in 0..self.config.frame_skip {
                self.race.step();
                for event in self.race.events() {
                    match event {
                        RaceEvent::World(e) if e.car == player => match e.kind {
                            WorldEventKind::WallHit { impact_speed } => {
                                info.wall_hits += 1;
                                info.impact_speed = info.impact_speed.max(impact_speed);
                                reward -= weights.wall_hit * impact_speed;
                            }
                            WorldEventKind::Reset(_) => {
                                info.resets += 1;
                                reward -= weights.reset;
                            }
                            _ => {}
                        },
                        RaceEvent::Finished { car, time, .. } if *car == player => {
                            self.finish_time = Some(*time);
                            reward += weights.finish;
                        }
                        _ => {}
                    }
                }
                if self.finish_time.is_some() || self.race.phase() == Phase::Finished {
                    break;
                }
            }
            let progress = self
                .race
                .world()
                .car(player)
                .map_or(self.progress, |c| c.progress());
            info.progress = progress - self.progress;
            self.progress = progress;
            reward += weights.progress * info.progress - weights.time * (self.race.time() - start);
            self.truncated = self.finish_time.is_none()
                && (self.race.phase() == Phase::Finished
                    || self.race.time() >= self.config.time_limit());
            self.observe();
        }
        info.time = self.race.time();
        info.laps = self.race.timer(player).map_or(0, |t| t.laps_completed());
        info.position = self.race.position(player).unwrap_or(1);
        info.finish_time = self.finish_time;
        Step {
            obs: self.obs,
            reward,
            terminated: self.finish_time.is_some(),
            truncated: self.truncated,
            info,
        }
    }
}
