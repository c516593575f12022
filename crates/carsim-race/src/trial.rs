//! Time trial: one car, laps until stopped (headless: a number of laps), current and best lap,
//! optionally against the ghost of an earlier session. It is a race of one car with no
//! countdown, so timing, recording and replay are the race's own.

use carsim_core::{CarParams, ParamsError};
use carsim_world::{CarId, Track};
use serde::Serialize;

use crate::race::{PlayerDriver, Race, RaceConfig, RaceEvent};
use crate::timing::Lap;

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
    /// The step (from the start) at which the best lap ended.
    pub best_lap_end_step: Option<u64>,
    /// The ghost's fastest lap, when racing one.
    pub ghost_best_lap: Option<f64>,
    /// Simulated time, s.
    pub time: f64,
}

/// The race set-up of a time trial: one car, no countdown, a generous time limit (5 m/s on
/// average), an optional ghost.
pub fn trial_config(
    laps: u32,
    track_length: f64,
    player: PlayerDriver,
    seed: u64,
    dt: f64,
    ghost: Option<Vec<carsim_core::Controls>>,
) -> RaceConfig {
    RaceConfig {
        laps,
        opponents: 0,
        seed,
        rubber_band: false,
        player,
        dt,
        countdown: 0.0,
        time_limit: Some(laps as f64 * track_length / 5.0 + 60.0),
        grace_share: f64::INFINITY,
        grace_seconds: f64::INFINITY,
        ghost,
    }
}

/// A time trial in progress.
pub struct Trial {
    race: Race,
    best_end_step: Option<u64>,
}

impl Trial {
    /// A trial of `laps` laps (see [`trial_config`]).
    pub fn new(
        track: Track,
        params: CarParams,
        player: PlayerDriver,
        seed: u64,
        dt: f64,
        laps: u32,
        ghost: Option<Vec<carsim_core::Controls>>,
    ) -> Result<Self, ParamsError> {
        let config = trial_config(laps, track.length, player, seed, dt, ghost);
        Ok(Trial {
            race: Race::new(track, params, config)?,
            best_end_step: None,
        })
    }

    /// The race underneath (world, timers, inputs).
    pub fn race(&self) -> &Race {
        &self.race
    }

    /// One step.
    pub fn step(&mut self) -> Vec<RaceEvent> {
        let events = self.race.step();
        let best = self.race.timer(CarId(0)).best_lap().map(|l| l.number);
        let best_just_ended = events.iter().any(|event| {
            matches!(event, RaceEvent::Timing { car: CarId(0), event: crate::timing::TimingEvent::LapCompleted(lap) }
                if best == Some(lap.number))
        });
        if best_just_ended {
            self.best_end_step = Some(self.race.steps());
        }
        events
    }

    /// Whether the trial is over.
    pub fn finished(&self) -> bool {
        self.race.phase() == crate::race::Phase::Finished
    }

    /// Runs to the end.
    pub fn run(&mut self, mut progress: impl FnMut(&Trial)) -> TrialResults {
        while !self.finished() {
            self.step();
            progress(self);
        }
        self.results()
    }

    /// The results so far.
    pub fn results(&self) -> TrialResults {
        let timer = self.race.timer(CarId(0));
        let ghost = (self.race.names().len() > 1)
            .then(|| self.race.timer(CarId(1)).best_lap().map(|l| l.time))
            .flatten();
        TrialResults {
            track: self.race.world().track().name.clone(),
            car: self.race.world().car(CarId(0)).car().params().name.clone(),
            laps: timer.laps(),
            best_lap: timer.best_lap(),
            best_lap_end_step: self.best_end_step,
            ghost_best_lap: ghost,
            time: self.race.time(),
        }
    }
}
