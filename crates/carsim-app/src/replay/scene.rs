//! A recording as scenes to draw and hear: at any step, each car's pose and look, the HUD of
//! any car, the standings, and what the mixer hears. `carsim render` draws its frames from
//! this, and the replay theatre its window.

use std::path::Path;
use std::sync::Arc;

use carsim_audio::CarSound;
use carsim_core::CarParams;
use carsim_render::{CarView, Hud, HudMode};
use carsim_telemetry::{CarStateMessage, EventMessage, Recording};
use carsim_world::{Pose3, Track, TrackStatics};
use nalgebra::Vector3;

/// Why a recording cannot be replayed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// The file cannot be read as a recording.
    #[error(transparent)]
    Read(#[from] carsim_telemetry::TelemetryError),
    /// The track it holds cannot be built.
    #[error("{origin}: its track cannot be built: {source}")]
    Track {
        /// The recording.
        origin: String,
        /// Why.
        #[source]
        source: carsim_world::TrackError,
    },
    /// The car it holds cannot be read.
    #[error("{origin}: its car cannot be read: {source}")]
    Car {
        /// The recording.
        origin: String,
        /// Why.
        #[source]
        source: carsim_core::ParamsError,
    },
    /// It holds no step to show.
    #[error("{0}: the recording holds no car states")]
    Empty(String),
}

/// The pose of a recorded state.
pub fn pose(s: &CarStateMessage) -> Pose3 {
    Pose3::from_angles(Vector3::new(s.x, s.y, s.z), s.heading, s.pitch, s.roll)
}

/// A car's lap clock, from its recorded lap events: when each lap began (lap 1 at its
/// `lap_started` event, each next one a lap time later, as the race timed it) and each
/// completed lap's time.
#[derive(Debug, Default, PartialEq)]
pub(crate) struct LapClock {
    starts: Vec<f64>,
    laps: Vec<f64>,
}

impl LapClock {
    pub(crate) fn of(events: &[EventMessage], car: usize) -> Self {
        let mut clock = LapClock::default();
        for event in events {
            match *event {
                EventMessage::LapStarted { car: c, time } if c == car => {
                    clock.starts = vec![time];
                    clock.laps.clear();
                }
                EventMessage::LapCompleted {
                    car: c, lap_time, ..
                } if c == car => {
                    if let Some(&start) = clock.starts.last() {
                        clock.starts.push(start + lap_time);
                        clock.laps.push(lap_time);
                    }
                }
                _ => {}
            }
        }
        clock
    }

    /// What a time trial's HUD shows at race time `now`, with `completed` laps done: the lap
    /// in progress (0 before the first lap begins) and the best lap so far.
    pub(crate) fn trial_hud(&self, completed: u32, now: f64) -> HudMode {
        let done = (completed as usize).min(self.laps.len());
        let current = self
            .starts
            .get(done)
            .or(self.starts.last())
            .map_or(0.0, |start| (now - start).max(0.0));
        HudMode::Trial {
            current,
            best: self.laps[..done].iter().copied().reduce(f64::min),
        }
    }
}

/// A car's place in the standings at a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Standing {
    /// The car (0 the player's).
    pub car: usize,
    /// Its position, 1-based.
    pub position: usize,
    /// Laps completed.
    pub laps: u32,
    /// Distance along the lap, m.
    pub distance: f64,
}

/// A recording ready to be shown.
pub struct ReplayScene {
    recording: Recording,
    statics: Arc<TrackStatics>,
    params: CarParams,
    steps: usize,
    /// How long the recorded countdown lasts before GO, s (0 without one).
    countdown: f64,
    /// Per car, how far its wheels have rolled by each step, m: their spin.
    rolled: Vec<Vec<f64>>,
    lap_clocks: Vec<LapClock>,
}

impl ReplayScene {
    /// Reads a recording file.
    ///
    /// # Errors
    /// As [`ReplayScene::new`], and a file that is not a recording.
    pub fn open(path: &Path) -> Result<Self, ReplayError> {
        let recording = Recording::load(path)?;
        ReplayScene::new(recording, &path.display().to_string())
    }

    /// A recording read already; `origin` names it in errors.
    ///
    /// # Errors
    /// A track or car that cannot be built from the recorded files, or no step recorded.
    pub fn new(recording: Recording, origin: &str) -> Result<Self, ReplayError> {
        let steps = recording.states.iter().map(Vec::len).min().unwrap_or(0);
        if steps == 0 {
            return Err(ReplayError::Empty(origin.to_owned()));
        }
        let track = Track::from_toml_str(&recording.track_toml, &format!("{origin}:track.toml"))
            .map_err(|source| ReplayError::Track {
                origin: origin.to_owned(),
                source,
            })?;
        let params = CarParams::from_toml_str(&recording.car_toml, &format!("{origin}:car.toml"))
            .map_err(|source| ReplayError::Car {
            origin: origin.to_owned(),
            source,
        })?;
        let dt = recording.meta.dt;
        let countdown = recording.meta.config.as_ref().map_or(0.0, |c| c.countdown);
        let rolled = recording
            .states
            .iter()
            .map(|states| {
                states
                    .iter()
                    .scan(0.0, |rolled, s| {
                        *rolled += s.speed * dt;
                        Some(*rolled)
                    })
                    .collect()
            })
            .collect();
        let lap_clocks = (0..recording.states.len())
            .map(|car| LapClock::of(&recording.events, car))
            .collect();
        Ok(ReplayScene {
            statics: TrackStatics::new(track),
            params,
            steps,
            countdown: (countdown / dt).round() * dt,
            rolled,
            lap_clocks,
            recording,
        })
    }

    /// The recording.
    pub fn recording(&self) -> &Recording {
        &self.recording
    }

    /// The recorded track, built.
    pub fn statics(&self) -> &Arc<TrackStatics> {
        &self.statics
    }

    /// The recorded car.
    pub fn params(&self) -> &CarParams {
        &self.params
    }

    /// The cars.
    pub fn cars(&self) -> usize {
        self.recording.states.len()
    }

    /// The steps every car has a state for.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The physics step, s.
    pub fn dt(&self) -> f64 {
        self.recording.meta.dt
    }

    /// How long the countdown before GO lasts, s (0 when none was recorded): a replay starts
    /// that long before GO.
    pub fn countdown(&self) -> f64 {
        self.countdown
    }

    /// How long the recording runs after GO, s.
    pub fn duration(&self) -> f64 {
        self.steps as f64 * self.dt()
    }

    /// What was lost at the end, when the recording was cut off (a crash, a kill).
    pub fn cut_off(&self) -> Option<&str> {
        self.recording.cut_off.as_deref()
    }

    /// The step shown at `time` s after GO: the recorded state nearest that race time (the
    /// first is one physics step after GO; before GO the cars stand on the grid, as the first
    /// step left them).
    pub fn step_at(&self, time: f64) -> usize {
        ((time.max(0.0) / self.dt()).round() as usize)
            .saturating_sub(1)
            .min(self.steps - 1)
    }

    /// The race time of a step's state, s after GO.
    pub fn time_of(&self, step: usize) -> f64 {
        (step.min(self.steps - 1) + 1) as f64 * self.dt()
    }

    /// Car `car`'s recorded state at `step`.
    pub fn state(&self, car: usize, step: usize) -> &CarStateMessage {
        let states = &self.recording.states[car.min(self.cars() - 1)];
        &states[step.min(self.steps - 1)]
    }

    /// Every car at `step`, as the renderer draws it.
    pub fn views(&self, step: usize) -> Vec<CarView> {
        (0..self.cars())
            .map(|car| {
                let s = self.state(car, step);
                CarView::new(
                    &self.params,
                    pose(s),
                    carsim_render::livery(car),
                    s.wheel_angle,
                    self.rolled[car][step.min(self.steps - 1)],
                )
                .braking(s.brake)
                .marking(carsim_render::tyre_marks(
                    s.lateral_slip,
                    s.wheelspin,
                    s.grounded,
                ))
            })
            .collect()
    }

    /// The HUD of car `car` at `time` s after GO: speed, rpm, gear, and its lap and place (a
    /// race) or its lap clock (a trial), with the countdown's banner.
    pub fn hud(&self, car: usize, time: f64) -> Hud {
        let s = self.state(car, self.step_at(time));
        let mode = if self.recording.meta.mode == "trial" {
            self.lap_clocks[car.min(self.cars() - 1)].trial_hud(s.lap, s.time)
        } else {
            HudMode::Race {
                lap: (s.lap + 1).min(self.recording.meta.laps),
                laps: self.recording.meta.laps,
                // The race's own standings, as recorded.
                position: s.position,
                cars: self.cars(),
            }
        };
        Hud {
            speed_kmh: s.speed * 3.6,
            rpm: s.rpm,
            gear: s.gear_label.to_string(),
            throttle: s.throttle,
            mode,
            banner: if self.countdown > 0.0 {
                carsim_render::countdown_banner(time)
            } else {
                None
            },
        }
    }

    /// The standings at `step`, first place first, as the race kept them.
    pub fn standings(&self, step: usize) -> Vec<Standing> {
        let mut standings: Vec<Standing> = (0..self.cars())
            .map(|car| {
                let s = self.state(car, step);
                Standing {
                    car,
                    position: s.position,
                    laps: s.lap,
                    distance: s.distance,
                }
            })
            .collect();
        standings.sort_by_key(|s| (s.position, s.car));
        standings
    }

    /// What the mixer hears of each car at `step`.
    pub fn sounds(&self, step: usize) -> Vec<CarSound> {
        (0..self.cars())
            .map(|car| car_sound(self.state(car, step)))
            .collect()
    }

    /// The recorded events logged after `from` and up to `to`, s after GO.
    pub fn events_between(&self, from: f64, to: f64) -> impl Iterator<Item = &EventMessage> {
        // Event times are from the recording's start, the countdown's first step.
        let ns = |t: f64| ((t + self.countdown) * 1e9).round();
        let (from, to) = (ns(from), ns(to));
        self.recording
            .events
            .iter()
            .zip(&self.recording.event_times)
            .filter(move |&(_, &at)| (at as f64) > from && (at as f64) <= to)
            .map(|(e, _)| e)
    }
}

/// What the mixer hears of a recorded state.
pub fn car_sound(s: &CarStateMessage) -> CarSound {
    let (sin, cos) = carsim_core::math::sin_cos(s.heading);
    CarSound {
        position: Vector3::new(s.x, s.y, s.z),
        velocity: Vector3::new(cos, sin, 0.0) * s.speed,
        rpm: s.rpm,
        throttle: s.throttle,
        lateral_slip: s.lateral_slip,
        wheelspin: s.wheelspin,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trials_hud_shows_the_lap_in_progress_and_the_best_lap_so_far() {
        let lap = |lap, lap_time| EventMessage::LapCompleted {
            car: 0,
            lap,
            lap_time,
            splits: Vec::new(),
        };
        let events = [
            EventMessage::Go,
            EventMessage::LapStarted { car: 1, time: 2.0 },
            EventMessage::LapStarted { car: 0, time: 4.5 },
            lap(1, 64.0),
            EventMessage::LapCompleted {
                car: 1,
                lap: 1,
                lap_time: 50.0,
                splits: Vec::new(),
            },
            lap(2, 62.5),
            lap(3, 63.0),
        ];
        let clock = LapClock::of(&events, 0);
        let trial = |current, best| HudMode::Trial { current, best };
        // On the way from the grid to the line: no lap yet.
        assert_eq!(clock.trial_hud(0, 3.0), trial(0.0, None));
        // 10 s into lap 1, which began at 4.5 s.
        assert_eq!(clock.trial_hud(0, 14.5), trial(10.0, None));
        // Lap 2 began at 4.5 + 64 = 68.5 s; the best so far is lap 1's.
        assert_eq!(clock.trial_hud(1, 70.5), trial(2.0, Some(64.0)));
        // Lap 4 began at 68.5 + 62.5 + 63 = 194 s; the best is lap 2's, not car 1's 50 s.
        assert_eq!(clock.trial_hud(3, 200.0), trial(6.0, Some(62.5)));
    }
}
