//! A race: the player, AI ghost racers and optionally a ghost of an earlier lap; a 3-2-1-GO
//! countdown, N laps, live standings and a results table.
//!
//! A race is stepped one physics step at a time by its caller: a headless run loops until it
//! is over, a game loop steps it from a fixed-step clock and feeds the player's controls
//! ([`PlayerDriver::External`], [`Race::set_controls`]), a learning agent does the same and
//! rewinds it with [`Race::snapshot`] and [`Race::restore`].

use std::sync::Arc;

use carsim_core::{CarParams, Controls};
use carsim_world::{
    CarId, CarInput, CarOptions, TrackStatics, World, WorldEventKind, WorldSettings, WorldState,
};
use serde::{Deserialize, Serialize};

use crate::ai::{AiDriver, AiState};
use crate::config::{FinishGrace, PlayerDriver, RaceConfig, RaceError};
use crate::digest::StateDigest;
use crate::personality::{self, Personality};
use crate::rng::SplitMix64;
use crate::script::ControlsScript;
use crate::standings::{self, Standing};
use crate::timing::{LapTimer, TimingEvent};

/// What a car is in a race.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Role {
    /// The player's car (whoever drives it).
    Player,
    /// The ghost of an earlier lap: no presence for other cars, and it does not hold the race
    /// open.
    Ghost,
    /// An AI opponent.
    Opponent,
}

/// A car of a race: its name and role.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Entrant {
    /// The driver's name, shown in the results (an opponent's is its colour).
    pub name: String,
    /// What the car is.
    pub role: Role,
    /// Its colour in the palette: 0 the player's red, then blue, green, yellow… by opponent.
    pub livery: usize,
}

/// The phase of the race.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
#[non_exhaustive]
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
    World(carsim_world::WorldEvent),
    /// The race is over.
    RaceOver,
}

/// One line of the results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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

/// Who drives a car, with whatever it remembers between steps.
#[derive(Debug, Clone, Serialize, Deserialize)]
enum Driver {
    Ai(AiDriver),
    Script(Arc<ControlsScript>),
    Recorded(Arc<[CarInput]>),
    /// The input set from outside, held until changed; a reset request lasts one step.
    External(CarInput),
}

impl Driver {
    fn kind(&self) -> &'static str {
        match self {
            Driver::Ai(_) => "the AI",
            Driver::Script(_) => "a script",
            Driver::Recorded(_) => "a recording",
            Driver::External(_) => "external",
        }
    }
}

/// The dynamic half of a race, besides its world.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct RaceState {
    drivers: Vec<Driver>,
    timers: Vec<LapTimer>,
    finish: Vec<Option<f64>>,
    resets: Vec<u32>,
    finishers: usize,
    phase: Phase,
    time: f64,
    steps: u64,
    last_countdown: u32,
    deadline: f64,
    digest: StateDigest,
    inputs: Vec<CarInput>,
    /// Cars in standing order, leader first.
    order: Vec<CarId>,
}

/// A race saved at one step: restore it into the same race to continue bit for bit.
/// Serialisable, so it can be kept on disk or sent to another process.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RaceSnapshot {
    world: WorldState,
    race: RaceState,
    /// The car parameters' digest of the race it was taken from.
    car: u64,
}

/// A race in progress.
#[derive(Debug, Clone)]
pub struct Race {
    world: World,
    config: RaceConfig,
    entrants: Vec<Entrant>,
    state: RaceState,
    events: Vec<RaceEvent>,
    /// Each car's standing key, rebuilt each step (kept to reuse its memory).
    keys: Vec<standings::Key>,
    /// A digest of the car parameters, so a snapshot of a race with another car is refused.
    car: u64,
    /// The player's car, the first one added.
    player: CarId,
}

/// A digest of car parameters: their text, hashed.
fn car_digest(params: &CarParams) -> u64 {
    let mut hash = carsim_core::util::Fnv1a64::new();
    hash.bytes(params.to_toml_string().as_bytes());
    hash.finish()
}

impl Race {
    /// Sets up a race on a track (a [`carsim_world::Track`], or statics shared with other
    /// races) with the player on pole, the ghost beside it, and the opponents behind. Each grid
    /// slot draws from its own random stream of the seed, so the opponents are the same
    /// whoever drives the player's car.
    ///
    /// # Errors
    /// [`RaceError::Setting`] for a setting out of range, [`RaceError::World`] for impossible
    /// car parameters.
    pub fn new(
        track: impl Into<Arc<TrackStatics>>,
        params: impl Into<Arc<CarParams>>,
        config: RaceConfig,
    ) -> Result<Self, RaceError> {
        config.validate()?;
        let (statics, params) = (track.into(), params.into());
        let mut world = World::shared(statics, WorldSettings::default());
        let mut entrants = Vec::new();
        let mut drivers = Vec::new();
        let ghost = CarOptions::ghost();
        let mut player = ghost;
        player.transmission = config.player_transmission;
        let player = world.add_car(Arc::clone(&params), 0, player)?;
        entrants.push(Entrant {
            name: "Player".to_owned(),
            role: Role::Player,
            livery: 0,
        });
        drivers.push(match &config.player {
            PlayerDriver::Autopilot { skill } => Driver::Ai(AiDriver::new(
                Personality::autopilot(*skill),
                false,
                &mut SplitMix64::stream(config.seed, 0),
                world.track(),
                &params,
            )),
            PlayerDriver::Script(script) => Driver::Script(Arc::clone(script)),
            PlayerDriver::Recorded(inputs) => Driver::Recorded(Arc::clone(inputs)),
            PlayerDriver::External => Driver::External(CarInput::default()),
        });
        if let Some(inputs) = &config.ghost {
            world.add_car(Arc::clone(&params), 0, ghost)?;
            entrants.push(Entrant {
                name: "Ghost".to_owned(),
                role: Role::Ghost,
                livery: 0,
            });
            drivers.push(Driver::Recorded(Arc::clone(inputs)));
        }
        for (k, p) in personality::opponents(config.opponents)
            .into_iter()
            .enumerate()
        {
            // The ghost shares pole with the player; opponents take the slots behind.
            world.add_car(Arc::clone(&params), k + 1, ghost)?;
            entrants.push(Entrant {
                name: p.name.clone(),
                role: Role::Opponent,
                livery: k + 1,
            });
            drivers.push(Driver::Ai(AiDriver::new(
                p,
                config.rubber_band,
                &mut SplitMix64::stream(config.seed, k as u64 + 1),
                world.track(),
                &params,
            )));
        }
        let n = drivers.len();
        let track = world.track();
        let deadline = config
            .time_limit
            .unwrap_or(config.laps as f64 * track.length() / 10.0 + 60.0);
        let state = RaceState {
            timers: (0..n).map(|_| LapTimer::new(track, config.laps)).collect(),
            drivers,
            finish: vec![None; n],
            resets: vec![0; n],
            finishers: 0,
            phase: if config.countdown > 0.0 {
                Phase::Countdown(config.countdown)
            } else {
                Phase::Running
            },
            time: -config.countdown,
            steps: 0,
            last_countdown: config.countdown.ceil() as u32 + 1,
            deadline,
            digest: StateDigest::new(),
            inputs: vec![CarInput::default(); n],
            order: world.car_ids().collect(),
        };
        let mut race = Race {
            world,
            config,
            entrants,
            keys: Vec::with_capacity(n),
            state,
            events: Vec::with_capacity(64),
            car: car_digest(&params),
            player,
        };
        race.rank();
        Ok(race)
    }

    /// The world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The phase.
    pub fn phase(&self) -> Phase {
        self.state.phase
    }

    /// Race time, s (negative during the countdown).
    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// The cars' names and roles, by car.
    pub fn entrants(&self) -> &[Entrant] {
        &self.entrants
    }

    /// The player's car.
    pub fn player(&self) -> CarId {
        self.player
    }

    /// The ghost's car, if a ghost drives.
    pub fn ghost(&self) -> Option<CarId> {
        self.entrants
            .iter()
            .position(|e| e.role == Role::Ghost)
            .and_then(|index| self.world.car_id(index).ok())
    }

    /// The role of a car.
    pub fn role(&self, car: CarId) -> Option<Role> {
        self.entrants.get(car.index()).map(|e| e.role)
    }

    /// The lap timer of a car.
    pub fn timer(&self, car: CarId) -> Option<&LapTimer> {
        self.state.timers.get(car.index())
    }

    /// The timer of a car the race itself handed out (the player, the ghost).
    pub(crate) fn timer_of(&self, car: CarId) -> &LapTimer {
        &self.state.timers[car.index()]
    }

    /// An AI car's state (rubber-band effect and targets); `None` for other drivers.
    pub fn ai_state(&self, car: CarId) -> Option<&AiState> {
        match self.state.drivers.get(car.index())? {
            Driver::Ai(ai) => Some(ai.state()),
            _ => None,
        }
    }

    /// Steps taken since GO.
    pub fn steps(&self) -> u64 {
        self.state.steps
    }

    /// Whether a car is driven by the AI (its inputs are re-derived on replay, not recorded).
    pub fn is_ai(&self, car: CarId) -> bool {
        matches!(self.state.drivers.get(car.index()), Some(Driver::Ai(_)))
    }

    /// The inputs every car was driven with in the last step.
    pub fn last_inputs(&self) -> &[CarInput] {
        &self.state.inputs
    }

    /// The configuration.
    pub fn config(&self) -> &RaceConfig {
        &self.config
    }

    /// What happened in the last step.
    pub fn events(&self) -> &[RaceEvent] {
        &self.events
    }

    /// Sets the controls an externally driven car uses from the next step on (held, like a
    /// key, until changed).
    ///
    /// # Errors
    /// [`RaceError::NotExternal`] for a car its own driver drives (or no car at all).
    pub fn set_controls(&mut self, car: CarId, controls: Controls) -> Result<(), RaceError> {
        match self.state.drivers.get_mut(car.index()) {
            Some(Driver::External(input)) => {
                input.controls = controls;
                Ok(())
            }
            Some(other) => Err(RaceError::NotExternal(car.index(), other.kind())),
            None => Err(RaceError::NotExternal(
                car.index(),
                "none: there is no such car",
            )),
        }
    }

    /// Sets the whole input (controls and a reset request) an externally driven car uses in
    /// the next step: a recording's inputs fed one step at a time, as a verification that
    /// streams its file does.
    ///
    /// # Errors
    /// As [`Race::set_controls`].
    pub fn set_input(&mut self, car: CarId, input: CarInput) -> Result<(), RaceError> {
        match self.state.drivers.get_mut(car.index()) {
            Some(Driver::External(held)) => {
                *held = input;
                Ok(())
            }
            Some(other) => Err(RaceError::NotExternal(car.index(), other.kind())),
            None => Err(RaceError::NotExternal(
                car.index(),
                "none: there is no such car",
            )),
        }
    }

    /// Drives a car replayed from recorded inputs from outside instead, from the next step
    /// on ([`Race::set_input`]): the inputs then need not all be known when the race starts.
    ///
    /// # Errors
    /// [`RaceError::NotExternal`] for a car that is not replayed from inputs (or no car).
    pub fn take_over(&mut self, car: CarId) -> Result<(), RaceError> {
        match self.state.drivers.get_mut(car.index()) {
            Some(driver @ Driver::Recorded(_)) => {
                *driver = Driver::External(CarInput::default());
                Ok(())
            }
            Some(other) => Err(RaceError::NotExternal(car.index(), other.kind())),
            None => Err(RaceError::NotExternal(
                car.index(),
                "none: there is no such car",
            )),
        }
    }

    /// Asks the world to put an externally driven car back on the road at its last gate in
    /// the next step (a driver stuck against a wall pressing R).
    ///
    /// # Errors
    /// As [`Race::set_controls`].
    pub fn request_reset(&mut self, car: CarId) -> Result<(), RaceError> {
        match self.state.drivers.get_mut(car.index()) {
            Some(Driver::External(input)) => {
                input.reset = true;
                Ok(())
            }
            Some(other) => Err(RaceError::NotExternal(car.index(), other.kind())),
            None => Err(RaceError::NotExternal(
                car.index(),
                "none: there is no such car",
            )),
        }
    }

    /// Live standings, leader first: finished cars by finish time, then by gates passed and
    /// distance past the last of them.
    pub fn standings(&self) -> Vec<Standing> {
        self.state
            .order
            .iter()
            .map(|&car| self.standing(car))
            .collect()
    }

    /// The position of a car in the live standings, 1-based.
    pub fn position(&self, car: CarId) -> Option<usize> {
        self.state
            .order
            .iter()
            .position(|&c| c == car)
            .map(|k| k + 1)
    }

    fn standing(&self, car: CarId) -> Standing {
        let wc = &self.world.cars()[car.index()];
        Standing {
            car,
            laps: wc.gates().laps_completed(),
            gates: wc.gates().passages(),
            distance: wc.track_point().distance,
            finish_time: self.state.finish[car.index()],
        }
    }

    /// Re-sorts the standings (in place: a step allocates nothing).
    fn rank(&mut self) {
        let track = self.world.track();
        self.keys.clear();
        self.keys.extend(
            self.world
                .cars()
                .iter()
                .zip(self.world.car_ids())
                .enumerate()
                .map(|(i, (wc, car))| standings::Key {
                    finish_time: self.state.finish[i],
                    passages: wc.gates().passages(),
                    past_gate: standings::past_gate(track, wc.gates(), wc.track_point().distance),
                    car,
                }),
        );
        let keys = &self.keys;
        self.state
            .order
            .sort_unstable_by(|a, b| keys[a.index()].cmp(&keys[b.index()]));
    }

    /// Advances the race by one step; [`Race::events`] then says what happened.
    pub fn step(&mut self) {
        self.events.clear();
        let dt = self.config.dt;
        match self.state.phase {
            Phase::Finished => return,
            Phase::Countdown(_) => {
                self.count_down(dt);
                return;
            }
            Phase::Running => {}
        }
        self.drive(dt);
        let t0 = self.state.time;
        self.world.step(dt, &self.state.inputs);
        for event in self.world.events() {
            match event.kind {
                WorldEventKind::Gate(_) => {}
                WorldEventKind::Reset(_) => {
                    self.state.resets[event.car.index()] += 1;
                    self.events.push(RaceEvent::World(*event));
                }
                _ => self.events.push(RaceEvent::World(*event)),
            }
        }
        let state = &mut self.state;
        state.steps += 1;
        // Race time is counted in steps, so it carries no rounding drift from repeated sums.
        state.time = state.steps as f64 * dt;
        for ((i, wc), car) in self
            .world
            .cars()
            .iter()
            .enumerate()
            .zip(self.world.car_ids())
        {
            for event in self.world.events().iter().filter(|e| e.car == car) {
                if let WorldEventKind::Gate(change) = &event.kind {
                    state.timers[i].apply(change, t0, dt, |event| {
                        self.events.push(RaceEvent::Timing { car, event });
                    });
                }
            }
            let finished_now = state.timers[i]
                .time_at_laps(self.config.laps)
                .filter(|_| state.finish[i].is_none());
            if let Some(t) = finished_now {
                state.finish[i] = Some(t);
                state.finishers += 1;
                self.events.push(RaceEvent::Finished {
                    car,
                    time: t,
                    position: state.finishers,
                });
                if let (1, Some(FinishGrace { share, seconds })) =
                    (state.finishers, self.config.finish_grace)
                {
                    state.deadline = state.deadline.min(t + t * share + seconds);
                }
            }
            let (p, s) = (wc.position(), wc.state());
            for value in [p.x, p.y, p.z, s.heading, s.speed] {
                state.digest.add(value);
            }
        }
        self.rank();
        let state = &mut self.state;
        let racing_done = (0..state.timers.len())
            .all(|i| self.entrants[i].role == Role::Ghost || state.finish[i].is_some());
        if racing_done || state.time >= state.deadline {
            state.phase = Phase::Finished;
            self.events.push(RaceEvent::RaceOver);
        }
    }

    /// Nothing moves before GO: the world is not stepped at all.
    fn count_down(&mut self, dt: f64) {
        let state = &mut self.state;
        state.time += dt;
        let left = -state.time;
        let shown = left.ceil().max(0.0) as u32;
        if shown < state.last_countdown && shown > 0 {
            state.last_countdown = shown;
            self.events.push(RaceEvent::Countdown(shown));
        }
        if state.time >= -1e-9 {
            state.time = 0.0;
            state.phase = Phase::Running;
            self.events.push(RaceEvent::Go);
        } else {
            state.phase = Phase::Countdown(left);
        }
    }

    /// Every driver's input for this step.
    fn drive(&mut self, dt: f64) {
        let player_speed = self.world.cars()[self.player().index()].state().speed;
        let state = &mut self.state;
        let cars = self.world.cars();
        let track = self.world.track();
        for ((driver, car), input) in state.drivers.iter_mut().zip(cars).zip(&mut state.inputs) {
            *input = match driver {
                Driver::Ai(ai) => ai.drive(track, car, player_speed, dt).into(),
                Driver::Script(script) => script.controls_at(state.time).into(),
                Driver::Recorded(inputs) => inputs
                    .get(state.steps as usize)
                    .copied()
                    .unwrap_or_default(),
                Driver::External(held) => {
                    let now = *held;
                    held.reset = false;
                    now
                }
            };
        }
    }

    /// Runs to the end, calling `progress` after each step.
    pub fn run(&mut self, mut progress: impl FnMut(&Race)) -> RaceResults {
        while self.state.phase != Phase::Finished {
            self.step();
            progress(self);
        }
        self.results()
    }

    /// The whole dynamic state (world and race) at this step.
    pub fn snapshot(&self) -> RaceSnapshot {
        RaceSnapshot {
            world: self.world.snapshot(),
            race: self.state.clone(),
            car: self.car,
        }
    }

    /// Continues from a snapshot of this race (the same track, car and set-up).
    ///
    /// # Errors
    /// [`RaceError::OtherRace`] when the snapshot has another number of cars or comes from
    /// another track or another car.
    pub fn restore(&mut self, snapshot: &RaceSnapshot) -> Result<(), RaceError> {
        if snapshot.car != self.car {
            return Err(RaceError::OtherRace(
                "a race with other car parameters".to_owned(),
            ));
        }
        let n = self.entrants.len();
        if snapshot.race.drivers.len() != n || snapshot.world.cars().len() != n {
            return Err(RaceError::OtherRace(format!(
                "{} cars, this race has {n}",
                snapshot.race.drivers.len()
            )));
        }
        self.world
            .restore(&snapshot.world)
            .map_err(|e| RaceError::OtherRace(e.to_string()))?;
        self.state.clone_from(&snapshot.race);
        self.events.clear();
        Ok(())
    }

    /// The results so far (final once the race is over).
    pub fn results(&self) -> RaceResults {
        let standings = self.standings();
        let winner = standings.first().and_then(|s| s.finish_time);
        let rows = standings
            .iter()
            .enumerate()
            .map(|(k, s)| {
                let timer = &self.state.timers[s.car.index()];
                ResultRow {
                    position: k + 1,
                    driver: self.entrants[s.car.index()].name.clone(),
                    finished: s.finish_time.is_some(),
                    total_time: s.finish_time,
                    best_lap: timer.best().map(|(_, t)| t),
                    gap: s.finish_time.zip(winner).map(|(t, w)| t - w),
                    laps: s.laps.min(self.config.laps),
                    lap_times: timer
                        .laps()
                        .iter()
                        .take(self.config.laps as usize)
                        .map(|l| l.time)
                        .collect(),
                    resets: self.state.resets[s.car.index()],
                }
            })
            .collect();
        RaceResults {
            track: self.world.track().name().to_owned(),
            laps: self.config.laps,
            seed: self.config.seed,
            rubber_band: self.config.rubber_band,
            rows,
            race_time: self.state.time.max(0.0),
            steps: self.state.steps,
            state_digest: format!("{:016x}", self.state.digest.finish()),
        }
    }
}
