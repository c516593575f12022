//! Time trial: one car, laps until stopped (headless: a number of laps), current and best lap,
//! optionally against the ghost of an earlier session. It is a race of one car with no
//! countdown, so timing, recording and replay are the race's own.

use std::sync::Arc;

use carsim_core::CarParams;
use carsim_world::{CarInput, TrackStatics};
use serde::Serialize;

use crate::config::{PlayerDriver, RaceConfig, RaceError};
use crate::race::{Race, RaceEvent};
use crate::timing::{Lap, TimingEvent};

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
    ghost: Option<Arc<[CarInput]>>,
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
        finish_grace: None,
        ghost,
        player_transmission: carsim_core::Transmission::Automatic,
    }
}

/// A time trial in progress.
pub struct Trial {
    race: Race,
    best_end_step: Option<u64>,
}

impl Trial {
    /// A trial of `laps` laps (see [`trial_config`]).
    ///
    /// # Errors
    /// As [`Race::new`].
    pub fn new(
        track: impl Into<Arc<TrackStatics>>,
        params: impl Into<Arc<CarParams>>,
        player: PlayerDriver,
        seed: u64,
        dt: f64,
        laps: u32,
        ghost: Option<Arc<[CarInput]>>,
    ) -> Result<Self, RaceError> {
        let statics = track.into();
        let config = trial_config(laps, statics.track().length(), player, seed, dt, ghost);
        Trial::with_config(statics, params, config)
    }

    /// A trial with a set-up of its own (from [`trial_config`], changed).
    ///
    /// # Errors
    /// As [`Race::new`].
    pub fn with_config(
        track: impl Into<Arc<TrackStatics>>,
        params: impl Into<Arc<CarParams>>,
        config: RaceConfig,
    ) -> Result<Self, RaceError> {
        Ok(Trial {
            race: Race::new(track, params, config)?,
            best_end_step: None,
        })
    }

    /// The race underneath, to drive from outside.
    pub fn race_mut(&mut self) -> &mut Race {
        &mut self.race
    }

    /// The race underneath (world, timers, inputs).
    pub fn race(&self) -> &Race {
        &self.race
    }

    /// One step; [`Race::events`] says what happened.
    pub fn step(&mut self) {
        self.race.step();
        let player = self.race.player();
        let best = self.race.timer_of(player).best().map(|(number, _)| number);
        let best_just_ended = self.race.events().iter().any(|event| {
            matches!(event, RaceEvent::Timing { car, event: TimingEvent::LapCompleted(lap) }
                if *car == player && best == Some(lap.number))
        });
        if best_just_ended {
            self.best_end_step = Some(self.race.steps());
        }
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
        let player = self.race.player();
        let timer = self.race.timer_of(player);
        let ghost = self
            .race
            .ghost()
            .and_then(|g| self.race.timer_of(g).best())
            .map(|(_, t)| t);
        TrialResults {
            track: self.race.world().track().name().to_owned(),
            car: self.race.world().cars()[player.index()]
                .car()
                .params()
                .name
                .clone(),
            laps: timer.laps(),
            best_lap: timer.best_lap(),
            best_lap_end_step: self.best_end_step,
            ghost_best_lap: ghost,
            time: self.race.time(),
        }
    }
}
