//! Time trial: one car, laps until stopped (headless: a number of laps), current and best lap.

use carsim_core::{CarParams, ParamsError};
use carsim_world::{CarId, CarInput, CarOptions, Track, World, WorldEvent};
use nalgebra::Vector3;
use serde::Serialize;

use crate::ai::AiDriver;
use crate::personality::Personality;
use crate::race::PlayerDriver;
use crate::rng::SplitMix64;
use crate::script::ControlsScript;
use crate::timing::{Lap, LapTimer, TimingEvent};

/// The results of a time trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialResults {
    /// Track name.
    pub track: String,
    /// Car name.
    pub car: String,
    /// Completed laps.
    pub laps: Vec<Lap>,
    /// The fastest of them.
    pub best_lap: Option<Lap>,
    /// Simulated time, s.
    pub time: f64,
}

/// A time trial in progress.
pub struct Trial {
    world: World,
    timer: LapTimer,
    ai: Option<AiDriver>,
    script: Option<ControlsScript>,
    dt: f64,
    time: f64,
    input: CarInput,
}

impl Trial {
    /// A trial with the car on the grid's pole slot.
    pub fn new(
        track: Track,
        params: CarParams,
        player: PlayerDriver,
        seed: u64,
        dt: f64,
    ) -> Result<Self, ParamsError> {
        let mut world = World::new(track);
        world.add_car(params, 0, CarOptions::default())?;
        let timer = LapTimer::new(world.track());
        let mut rng = SplitMix64::new(seed);
        let (ai, script) = match player {
            PlayerDriver::Autopilot { skill } => (
                Some(AiDriver::new(
                    Personality::autopilot(skill),
                    false,
                    &mut rng,
                    world.track(),
                    world.car(CarId(0)).car().params(),
                )),
                None,
            ),
            PlayerDriver::Script(s) => (None, Some(s)),
        };
        Ok(Trial {
            world,
            timer,
            ai,
            script,
            dt,
            time: 0.0,
            input: CarInput::default(),
        })
    }

    /// The world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The lap timer.
    pub fn timer(&self) -> &LapTimer {
        &self.timer
    }

    /// Trial time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The raw input of the last step.
    pub fn last_input(&self) -> CarInput {
        self.input
    }

    /// One step.
    pub fn step(&mut self) -> (Vec<WorldEvent>, Vec<TimingEvent>) {
        let car = self.world.car(CarId(0));
        let controls = match (&mut self.ai, &self.script) {
            (Some(ai), _) => ai.drive(self.world.track(), car, 0.0, self.dt),
            (None, Some(script)) => script.controls_at(self.time),
            (None, None) => Default::default(),
        };
        self.input = CarInput {
            controls,
            reset: false,
        };
        let before: Vector3<f64> = car.pose().position;
        let world_events = self.world.step(self.dt, &[self.input]);
        let t0 = self.time;
        self.time += self.dt;
        let car = self.world.car(CarId(0));
        let s = car.state();
        let along = nalgebra::Vector2::new(s.heading.cos(), s.heading.sin())
            .dot(&car.track_point().direction)
            * s.speed;
        let timing = self.timer.update(
            self.world.track(),
            &before,
            &car.pose().position,
            t0,
            self.dt,
            along,
        );
        (world_events, timing)
    }

    /// Runs until `laps` laps are done or `time_limit` seconds have passed.
    pub fn run(
        &mut self,
        laps: u32,
        time_limit: f64,
        mut progress: impl FnMut(&Trial),
    ) -> TrialResults {
        while self.timer.laps_completed() < laps && self.time < time_limit {
            self.step();
            progress(self);
        }
        self.results()
    }

    /// The results so far.
    pub fn results(&self) -> TrialResults {
        TrialResults {
            track: self.world.track().name.clone(),
            car: self.world.car(CarId(0)).car().params().name.clone(),
            laps: self.timer.laps(),
            best_lap: self.timer.best_lap(),
            time: self.time,
        }
    }
}
