//! A race: the player and AI ghost racers, a 3-2-1-GO countdown, N laps, live standings and
//! a results table.

use carsim_core::{CarParams, ParamsError};
use carsim_world::{CarId, CarInput, CarOptions, Track, World, WorldEvent};
use nalgebra::Vector3;
use serde::Serialize;

use crate::ai::{AiDriver, AiState};
use crate::personality::{self, Personality};
use crate::rng::SplitMix64;
use crate::script::ControlsScript;
use crate::timing::{LapTimer, TimingEvent};

/// Who drives the player's car in a headless run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum PlayerDriver {
    /// The AI at a skill from 0.1 to 1.
    Autopilot {
        /// Skill.
        skill: f64,
    },
    /// A controls script.
    Script(ControlsScript),
    /// Raw controls recorded step by step from GO (a replay).
    Recorded(Vec<carsim_core::Controls>),
}

/// How a race is set up.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RaceConfig {
    /// Laps to race.
    pub laps: u32,
    /// AI opponents, 0 to 7.
    pub opponents: usize,
    /// Seed of all randomness.
    pub seed: u64,
    /// Whether rubber-banding is on.
    pub rubber_band: bool,
    /// Who drives the player's car.
    pub player: PlayerDriver,
    /// Physics step, s.
    pub dt: f64,
    /// Countdown before GO, s.
    pub countdown: f64,
    /// The race ends this long after GO whatever happens, s; `None` for the default
    /// (a lap at 10 m/s per lap, plus a minute).
    pub time_limit: Option<f64>,
    /// After the leader finishes, the others have this share of the leader's time more, plus
    /// `grace_seconds`, before they are DNF.
    pub grace_share: f64,
    /// See `grace_share`, s.
    pub grace_seconds: f64,
    /// A ghost: raw controls recorded step by step from GO in an earlier session on the same
    /// track and car. It starts beside the player on pole and drives through the world with no
    /// presence for other cars.
    pub ghost: Option<Vec<carsim_core::Controls>>,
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
            grace_share: 0.25,
            grace_seconds: 30.0,
            ghost: None,
        }
    }
}

/// The phase of the race.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Phase {
    /// Before GO; seconds left.
    Countdown(f64),
    /// Racing.
    Running,
    /// Every car finished or ran out of time.
    Finished,
}

/// Something that happened.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum RaceEvent {
    /// 3, 2, 1.
    Countdown(u32),
    /// The start.
    Go,
    /// A lap-timing event of a car.
    Timing {
        /// The car.
        car: CarId,
        /// What happened.
        event: TimingEvent,
    },
    /// A car finished its last lap.
    Finished {
        /// The car.
        car: CarId,
        /// Race time, s.
        time: f64,
        /// Finishing position, 1-based.
        position: usize,
    },
    /// A world event (wall hit, shift, reset…).
    World(WorldEvent),
    /// The race is over.
    RaceOver,
}

/// One entry of the live standings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Standing {
    /// The car.
    pub car: CarId,
    /// Laps completed.
    pub laps: u32,
    /// Net gates passed.
    pub gates: usize,
    /// Distance along the lap, m.
    pub distance: f64,
    /// Finish time, if finished.
    pub finish_time: Option<f64>,
}

/// One line of the results.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct ResultRow {
    /// Position, 1-based.
    pub position: usize,
    /// Driver's name.
    pub driver: String,
    /// Whether the car finished (false: DNF).
    pub finished: bool,
    /// Total race time from GO, s.
    pub total_time: Option<f64>,
    /// Best lap, s.
    pub best_lap: Option<f64>,
    /// Behind the winner, s.
    pub gap: Option<f64>,
    /// Laps completed.
    pub laps: u32,
    /// Every lap time, s.
    pub lap_times: Vec<f64>,
    /// Times the world reset the car.
    pub resets: u32,
}

/// The results of a race.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct RaceResults {
    /// Track name.
    pub track: String,
    /// Laps raced.
    pub laps: u32,
    /// The seed.
    pub seed: u64,
    /// Whether rubber-banding was on.
    pub rubber_band: bool,
    /// Rows in finishing order.
    pub rows: Vec<ResultRow>,
    /// Simulated time from GO to the end, s.
    pub race_time: f64,
    /// Physics steps taken.
    pub steps: u64,
    /// A digest of every car's state at every step: equal digests mean bit-identical runs.
    pub state_digest: String,
}

enum Driver {
    Ai(AiDriver),
    Script(ControlsScript),
    Recorded(Vec<carsim_core::Controls>),
}

/// A race in progress.
pub struct Race {
    world: World,
    config: RaceConfig,
    names: Vec<String>,
    drivers: Vec<Driver>,
    /// Ghosts do not hold the race open: it ends when every other car is done.
    ghosts: Vec<bool>,
    timers: Vec<LapTimer>,
    finish: Vec<Option<f64>>,
    resets: Vec<u32>,
    finishers: usize,
    phase: Phase,
    time: f64,
    steps: u64,
    last_countdown: u32,
    deadline: f64,
    digest: u64,
    inputs: Vec<CarInput>,
}

/// FNV-1a over 64-bit words.
fn fnv(mut hash: u64, word: u64) -> u64 {
    for byte in word.to_le_bytes() {
        hash ^= u64::from(byte);
        hash = hash.wrapping_mul(0x0000_0100_0000_01B3);
    }
    hash
}

impl Race {
    /// Sets up a race on `track` with the player on pole and the opponents behind.
    pub fn new(track: Track, params: CarParams, config: RaceConfig) -> Result<Self, ParamsError> {
        let mut rng = SplitMix64::new(config.seed);
        let ghost = CarOptions {
            collides_with_cars: false,
            auto_reset: true,
        };
        let mut world = World::new(track);
        let mut names = vec!["Player".to_owned()];
        let mut drivers = Vec::new();
        world.add_car(params.clone(), 0, ghost)?;
        drivers.push(match &config.player {
            PlayerDriver::Autopilot { skill } => Driver::Ai(AiDriver::new(
                Personality::autopilot(*skill),
                false,
                &mut rng.fork(),
                world.track(),
                &params,
            )),
            PlayerDriver::Script(script) => Driver::Script(script.clone()),
            PlayerDriver::Recorded(inputs) => Driver::Recorded(inputs.clone()),
        });
        if let Some(inputs) = &config.ghost {
            world.add_car(params.clone(), 0, ghost)?;
            names.push("Ghost".to_owned());
            drivers.push(Driver::Recorded(inputs.clone()));
        }
        for (k, p) in personality::opponents(config.opponents.min(7))
            .into_iter()
            .enumerate()
        {
            // The ghost shares pole with the player; opponents take the slots behind.
            world.add_car(params.clone(), k + 1, ghost)?;
            names.push(p.name.clone());
            drivers.push(Driver::Ai(AiDriver::new(
                p,
                config.rubber_band,
                &mut rng.fork(),
                world.track(),
                &params,
            )));
        }
        let n = drivers.len();
        let has_ghost = config.ghost.is_some();
        let track = world.track();
        let timers = (0..n).map(|_| LapTimer::new(track)).collect();
        let deadline = config
            .time_limit
            .unwrap_or(config.laps as f64 * track.length / 10.0 + 60.0);
        Ok(Race {
            world,
            phase: if config.countdown > 0.0 {
                Phase::Countdown(config.countdown)
            } else {
                Phase::Running
            },
            time: -config.countdown,
            last_countdown: config.countdown.ceil() as u32 + 1,
            config,
            names,
            ghosts: (0..n).map(|i| i == 1 && has_ghost).collect(),
            drivers,
            timers,
            finish: vec![None; n],
            resets: vec![0; n],
            finishers: 0,
            steps: 0,
            deadline,
            digest: 0xCBF2_9CE4_8422_2325,
            inputs: vec![CarInput::default(); n],
        })
    }

    /// The world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Race time, s (negative during the countdown).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Drivers' names, by car.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The lap timer of a car.
    pub fn timer(&self, car: CarId) -> &LapTimer {
        &self.timers[car.0]
    }

    /// An AI car's state (rubber-band effect and targets); `None` for a scripted player.
    pub fn ai_state(&self, car: CarId) -> Option<&AiState> {
        match &self.drivers[car.0] {
            Driver::Ai(ai) => Some(ai.state()),
            Driver::Script(_) | Driver::Recorded(_) => None,
        }
    }

    /// Steps taken since GO.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Whether a car is driven by the AI (its inputs are re-derived on replay, not recorded).
    pub fn is_ai(&self, car: CarId) -> bool {
        matches!(self.drivers[car.0], Driver::Ai(_))
    }

    /// The raw inputs of the last step.
    pub fn last_inputs(&self) -> &[CarInput] {
        &self.inputs
    }

    /// The configuration.
    pub fn config(&self) -> &RaceConfig {
        &self.config
    }

    /// Live standings, leader first: finished cars by finish time, then by gates passed and
    /// distance along the lap.
    pub fn standings(&self) -> Vec<Standing> {
        let mut rows: Vec<Standing> = (0..self.timers.len())
            .map(|i| {
                let car = self.world.car(CarId(i));
                Standing {
                    car: CarId(i),
                    laps: self.timers[i].laps_completed(),
                    gates: self.timers[i].passages(),
                    distance: car.track_point().distance,
                    finish_time: self.finish[i],
                }
            })
            .collect();
        let length = self.world.track().length;
        let gate_spacing = length / self.world.track().gates.len() as f64;
        rows.sort_by(|a, b| match (a.finish_time, b.finish_time) {
            (Some(x), Some(y)) => x.total_cmp(&y),
            (Some(_), None) => std::cmp::Ordering::Less,
            (None, Some(_)) => std::cmp::Ordering::Greater,
            (None, None) => {
                // Distance past the last passed gate, so a car just behind a gate ranks behind.
                let gate_count = self.world.track().gates.len();
                let past = |s: &Standing| {
                    let last = s.gates.checked_sub(1).map_or(0, |g| g % gate_count);
                    (s.distance - last as f64 * gate_spacing).rem_euclid(length)
                };
                b.gates.cmp(&a.gates).then(past(b).total_cmp(&past(a)))
            }
        });
        rows
    }

    /// Advances the race by one step.
    pub fn step(&mut self) -> Vec<RaceEvent> {
        let mut events = Vec::new();
        let dt = self.config.dt;
        match self.phase {
            Phase::Finished => return events,
            Phase::Countdown(_) => {
                // Nothing moves before GO: the world is not stepped at all.
                self.time += dt;
                let left = -self.time;
                let shown = left.ceil().max(0.0) as u32;
                if shown < self.last_countdown && shown > 0 {
                    self.last_countdown = shown;
                    events.push(RaceEvent::Countdown(shown));
                }
                if self.time >= -1e-9 {
                    self.time = 0.0;
                    self.phase = Phase::Running;
                    events.push(RaceEvent::Go);
                } else {
                    self.phase = Phase::Countdown(left);
                }
                return events;
            }
            Phase::Running => {}
        }
        let player_speed = self.world.car(CarId(0)).state().speed;
        for (i, driver) in self.drivers.iter_mut().enumerate() {
            let car = self.world.car(CarId(i));
            let controls = match driver {
                Driver::Ai(ai) => ai.drive(self.world.track(), car, player_speed, dt),
                Driver::Script(script) => script.controls_at(self.time),
                Driver::Recorded(inputs) => {
                    inputs.get(self.steps as usize).copied().unwrap_or_default()
                }
            };
            self.inputs[i] = CarInput {
                controls,
                reset: false,
            };
        }
        let before: Vec<Vector3<f64>> = self
            .world
            .cars()
            .iter()
            .map(|c| c.pose().position)
            .collect();
        let t0 = self.time;
        for event in self.world.step(dt, &self.inputs) {
            if let carsim_world::WorldEventKind::Reset(_) = event.kind {
                self.resets[event.car.0] += 1;
            }
            events.push(RaceEvent::World(event));
        }
        self.steps += 1;
        // Race time is counted in steps, so it carries no rounding drift from repeated sums.
        self.time = self.steps as f64 * dt;
        for (i, start) in before.iter().enumerate() {
            let car = self.world.car(CarId(i));
            let after = car.pose().position;
            let s = car.state();
            let along = nalgebra::Vector2::new(s.heading.cos(), s.heading.sin())
                .dot(&car.track_point().direction)
                * s.speed;
            for event in self.timers[i].update(self.world.track(), start, &after, t0, dt, along) {
                events.push(RaceEvent::Timing {
                    car: CarId(i),
                    event,
                });
            }
            let finished_now = self.timers[i]
                .time_at_laps(self.config.laps)
                .filter(|_| self.finish[i].is_none());
            if let Some(t) = finished_now {
                self.finish[i] = Some(t);
                self.finishers += 1;
                events.push(RaceEvent::Finished {
                    car: CarId(i),
                    time: t,
                    position: self.finishers,
                });
                if self.finishers == 1 {
                    let grace = t * self.config.grace_share + self.config.grace_seconds;
                    self.deadline = self.deadline.min(t + grace);
                }
            }
            for word in [
                after.x.to_bits(),
                after.y.to_bits(),
                after.z.to_bits(),
                s.heading.to_bits(),
                s.speed.to_bits(),
            ] {
                self.digest = fnv(self.digest, word);
            }
        }
        let racing_done =
            (0..self.timers.len()).all(|i| self.ghosts[i] || self.finish[i].is_some());
        if racing_done || self.time >= self.deadline {
            self.phase = Phase::Finished;
            events.push(RaceEvent::RaceOver);
        }
        events
    }

    /// Runs to the end, calling `progress` with the race time after each step.
    pub fn run(&mut self, mut progress: impl FnMut(&Race)) -> RaceResults {
        while self.phase != Phase::Finished {
            self.step();
            progress(self);
        }
        self.results()
    }

    /// The results so far (final once the race is over).
    pub fn results(&self) -> RaceResults {
        let standings = self.standings();
        let winner = standings.first().and_then(|s| s.finish_time);
        let rows = standings
            .iter()
            .enumerate()
            .map(|(k, s)| {
                let timer = &self.timers[s.car.0];
                let laps = timer.laps();
                ResultRow {
                    position: k + 1,
                    driver: self.names[s.car.0].clone(),
                    finished: s.finish_time.is_some(),
                    total_time: s.finish_time,
                    best_lap: timer.best_lap().map(|l| l.time),
                    gap: s.finish_time.zip(winner).map(|(t, w)| t - w),
                    laps: s.laps.min(self.config.laps),
                    lap_times: laps
                        .iter()
                        .take(self.config.laps as usize)
                        .map(|l| l.time)
                        .collect(),
                    resets: self.resets[s.car.0],
                }
            })
            .collect();
        RaceResults {
            track: self.world.track().name.clone(),
            laps: self.config.laps,
            seed: self.config.seed,
            rubber_band: self.config.rubber_band,
            rows,
            race_time: self.time.max(0.0),
            steps: self.steps,
            state_digest: format!("{:016x}", self.digest),
        }
    }
}
