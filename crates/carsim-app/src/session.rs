//! A race or a time trial being played: the race stepped from the fixed-step clock with the
//! player's controls (the external-driver API, as any game loop would), poses kept for
//! interpolation, the session recorded, lap-time pop-ups, and the records and ghost of a trial.

use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use carsim_core::{CarParams, Controls};
use carsim_race::{
    PlayerDriver, Race, RaceConfig, RaceEvent, Role, Trial, TrialResults, timing::TimingEvent,
};
use carsim_telemetry::{LiveServer, Recorder, RecordingSession, ghost::TrialSetting};
use carsim_world::{CarId, CarInput, FixedStep, Pose3, Tick, TrackStatics, WorldEventKind};

use crate::AppError;

/// The most physics steps one frame may run (a quarter second): a longer frame (a window
/// dragged, a breakpoint) drops the rest instead of spiralling.
pub const MAX_STEPS_PER_FRAME: u32 = 25;
/// How long a lap pop-up shows, s.
const POPUP_SECONDS: f64 = 3.5;
/// How long a notice at the start of a session stays, s of race time.
const NOTICE_SECONDS: f64 = 5.0;
/// A time trial runs until the player stops it: as many laps as a race may have.
const TRIAL_LAPS: u32 = carsim_race::LAPS_RANGE.1;

/// Which mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// A race against the AI.
    Race,
    /// A time trial, optionally against the ghost of the best lap.
    Trial,
}

/// How a session is set up.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    /// The mode.
    pub mode: Mode,
    /// Laps of a race.
    pub laps: u32,
    /// AI opponents of a race.
    pub opponents: usize,
    /// Rubber-banding in a race.
    pub rubber_band: bool,
    /// Race the ghost of the best lap in a trial.
    pub ghost: bool,
    /// The manual gearbox.
    pub manual: bool,
    /// The car model that drives every car of the session.
    pub model: carsim_core::CarModel,
}

/// A track ready to drive: its shared statics and its file's text.
#[derive(Debug, Clone)]
pub struct TrackChoice {
    /// The name shown (bundled name or file path).
    pub name: String,
    /// The statics (built once, shared by every session on it).
    pub statics: Arc<TrackStatics>,
    /// The track file's text (recordings attach it).
    pub text: String,
}

/// Where a session keeps things.
#[derive(Debug, Clone, Default)]
pub struct Storage {
    /// The folder for recordings (`None`: not recorded).
    pub recordings: Option<PathBuf>,
    /// The records file (trials).
    pub records: Option<PathBuf>,
    /// Serve each session live on the Foxglove WebSocket protocol on 127.0.0.1 at this port.
    pub live: Option<u16>,
}

/// A lap's pop-up.
#[derive(Debug, Clone, PartialEq)]
pub struct Popup {
    /// What it says.
    pub text: String,
    /// Race time when it goes, s.
    pub until: f64,
    /// Whether it is good news (a best lap).
    pub good: bool,
}

/// What a session did, for the report at the end.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SessionReport {
    /// "race" or "trial".
    pub mode: String,
    /// The track's name.
    pub track: String,
    /// Physics steps driven.
    pub steps: u64,
    /// Distance the player's car drove, m.
    pub distance: f64,
    /// Laps the player completed.
    pub laps: u32,
    /// The recording, if the session was recorded.
    pub recording: Option<String>,
    /// The trial's records file and whether a record was set.
    pub record: Option<(String, bool)>,
    /// Problems saving (the session's results are kept nonetheless).
    pub problems: Vec<String>,
}

enum Run {
    Race(Race),
    Trial(Trial),
}

/// A session being played.
pub struct Session {
    run: Run,
    mode: Mode,
    track: TrackChoice,
    params: Arc<CarParams>,
    config: RaceConfig,
    clock: FixedStep,
    /// Every car's pose before and after the last step.
    previous: Vec<Pose3>,
    current: Vec<Pose3>,
    /// The chase camera's eased heading.
    camera_heading: f64,
    recorder: Option<(Recorder<BufWriter<File>>, PathBuf)>,
    live: Option<LiveServer>,
    problems: Vec<String>,
    /// The player's inputs from GO (a trial's ghost).
    inputs: Vec<CarInput>,
    popups: Vec<Popup>,
    best_lap: Option<f64>,
    /// The events of the steps of the last frame.
    events: Vec<RaceEvent>,
    storage: Storage,
    finished: bool,
}

impl Session {
    /// Sets up a session on `track`.
    ///
    /// # Errors
    /// The race cannot be set up, or the recording cannot be started.
    pub fn new(
        setup: &Setup,
        track: TrackChoice,
        params: Arc<CarParams>,
        storage: Storage,
        ghost: Option<Arc<[CarInput]>>,
    ) -> Result<Session, AppError> {
        let statics = Arc::clone(&track.statics);
        let params = if params.model == setup.model {
            params
        } else {
            Arc::new(CarParams {
                model: setup.model,
                ..(*params).clone()
            })
        };
        let transmission = if setup.manual {
            carsim_core::Transmission::Manual
        } else {
            carsim_core::Transmission::Automatic
        };
        let (run, config) = match setup.mode {
            Mode::Race => {
                let config = RaceConfig::default()
                    .with_player(PlayerDriver::External)
                    .with_laps(setup.laps)
                    .with_opponents(setup.opponents)
                    .with_rubber_band(setup.rubber_band)
                    .with_seed(1)
                    .with_player_transmission(transmission);
                let race = Race::new(statics, Arc::clone(&params), config.clone())?;
                (Run::Race(race), config)
            }
            Mode::Trial => {
                let config = carsim_race::trial_config(
                    TRIAL_LAPS,
                    track.statics.track().length(),
                    PlayerDriver::External,
                    1,
                    0.01,
                    ghost.filter(|_| setup.ghost),
                )
                // A short countdown, so the player is ready.
                .with_countdown(2.0)
                .with_time_limit(Some(24.0 * 3600.0))
                .with_player_transmission(transmission);
                let trial = Trial::with_config(statics, Arc::clone(&params), config.clone())?;
                (Run::Trial(trial), config)
            }
        };
        let clock = FixedStep::new(config.dt, MAX_STEPS_PER_FRAME)?;
        let mut session = Session {
            run,
            mode: setup.mode,
            track,
            params,
            config,
            clock,
            previous: Vec::new(),
            current: Vec::new(),
            camera_heading: 0.0,
            recorder: None,
            live: None,
            problems: Vec::new(),
            inputs: Vec::new(),
            popups: Vec::new(),
            best_lap: None,
            events: Vec::new(),
            storage,
            finished: false,
        };
        session.current = session.poses();
        session.previous = session.current.clone();
        session.camera_heading = session.current.first().map_or(0.0, |p| p.heading);
        session.start_recording();
        if let Some(port) = session.storage.live {
            match LiveServer::start(session.race(), port) {
                Ok(live) => session.live = Some(live),
                // The error names the address and the reason.
                Err(e) => session.problems.push(format!("not served live: {e}")),
            }
        }
        Ok(session)
    }

    /// The port the session is served live on, if it is.
    pub fn live_port(&self) -> Option<u16> {
        self.live.as_ref().map(LiveServer::port)
    }

    fn start_recording(&mut self) {
        let Some(dir) = self.storage.recordings.clone() else {
            return;
        };
        let mode = match self.mode {
            Mode::Race => "race",
            Mode::Trial => "trial",
        };
        let stamp = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let name = format!(
            "play-{mode}-{}-{stamp}-{}.mcap",
            carsim_files::slug(self.track.statics.track().name()),
            std::process::id()
        );
        let path = dir.join(name);
        let started = (|| -> Result<_, AppError> {
            std::fs::create_dir_all(&dir)
                .map_err(|e| AppError::Io(dir.display().to_string(), e))?;
            let file =
                File::create(&path).map_err(|e| AppError::Io(path.display().to_string(), e))?;
            let session = RecordingSession {
                mode,
                track_name: self.track.statics.track().name(),
                track_text: &self.track.text,
                format: carsim_telemetry::RecordFormat::Protobuf,
            };
            Ok(Recorder::start(
                BufWriter::new(file),
                &path.display().to_string(),
                self.race(),
                session,
            )?)
        })();
        match started {
            Ok(recorder) => self.recorder = Some((recorder, path)),
            Err(e) => self.problems.push(format!("not recorded: {e}")),
        }
    }

    /// The race.
    pub fn race(&self) -> &Race {
        match &self.run {
            Run::Race(r) => r,
            Run::Trial(t) => t.race(),
        }
    }

    fn race_mut(&mut self) -> &mut Race {
        match &mut self.run {
            Run::Race(r) => r,
            Run::Trial(t) => t.race_mut(),
        }
    }

    /// The mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The track.
    pub fn track(&self) -> &TrackChoice {
        &self.track
    }

    fn poses(&self) -> Vec<Pose3> {
        self.race()
            .world()
            .cars()
            .iter()
            .map(|c| c.pose())
            .collect()
    }

    /// Runs the physics for a frame of `elapsed` wall time with the player's `controls`
    /// (`reset` puts the car back on the road); `each_step` sees the race after every step.
    /// Returns the clock's tick (the steps run and the interpolation factor).
    pub fn advance(
        &mut self,
        elapsed: Duration,
        controls: Controls,
        reset: bool,
        mut each_step: impl FnMut(&Race),
    ) -> Tick {
        self.events.clear();
        let tick = self.clock.advance(elapsed);
        let player = self.race().player();
        // Controls read before the steps drive the very next step.
        let _ = self.race_mut().set_controls(player, controls);
        if reset {
            let _ = self.race_mut().request_reset(player);
        }
        for _ in 0..tick.steps {
            if self.finished {
                break;
            }
            self.previous.clone_from(&self.current);
            let before = self.race().steps();
            match &mut self.run {
                Run::Race(r) => r.step(),
                Run::Trial(t) => t.step(),
            }
            if let Some((recorder, _)) = &mut self.recorder
                && let Err(e) = recorder.record(match &self.run {
                    Run::Race(r) => r,
                    Run::Trial(t) => t.race(),
                })
            {
                // The error names the file.
                self.problems.push(format!("recording stopped: {e}"));
                self.recorder = None;
            }
            if let Some(live) = &mut self.live {
                live.publish(match &self.run {
                    Run::Race(r) => r,
                    Run::Trial(t) => t.race(),
                });
            }
            let race = match &self.run {
                Run::Race(r) => r,
                Run::Trial(t) => t.race(),
            };
            if race.steps() > before {
                self.inputs.push(race.last_inputs()[player.index()]);
            }
            self.events.extend(race.events().iter().cloned());
            self.collect_popups();
            each_step(self.race());
            self.current = self.poses();
            if self.race().phase() == carsim_race::Phase::Finished {
                self.finished = true;
            }
        }
        let now = self.race().time();
        self.popups.retain(|p| p.until > now);
        tick
    }

    /// Says `text` in a pop-up for the first seconds of the session.
    pub fn announce(&mut self, text: String) {
        let now = self.race().time().max(0.0);
        self.popups.push(Popup {
            text,
            until: now + NOTICE_SECONDS,
            good: false,
        });
    }

    fn collect_popups(&mut self) {
        let player = self.race().player();
        let now = self.race().time();
        let race_events = self.race().events().to_vec();
        for event in &race_events {
            if let RaceEvent::Timing {
                car,
                event: TimingEvent::LapCompleted(lap),
            } = event
                && *car == player
            {
                let (text, good) = match self.best_lap {
                    Some(best) if lap.time < best => (
                        format!(
                            "Lap {}  {}  best −{:.2}",
                            lap.number,
                            lap_time(lap.time),
                            best - lap.time
                        ),
                        true,
                    ),
                    Some(best) => (
                        format!(
                            "Lap {}  {}  +{:.2}",
                            lap.number,
                            lap_time(lap.time),
                            lap.time - best
                        ),
                        false,
                    ),
                    None => (format!("Lap {}  {}", lap.number, lap_time(lap.time)), true),
                };
                self.best_lap = Some(self.best_lap.map_or(lap.time, |b| b.min(lap.time)));
                self.popups.push(Popup {
                    text,
                    until: now + POPUP_SECONDS,
                    good,
                });
            }
        }
    }

    /// The wall hits of the player's car in the last frame (for a gamepad's rumble), m/s.
    pub fn player_hits(&self) -> impl Iterator<Item = f64> + '_ {
        let player = self.race().player();
        self.events.iter().filter_map(move |e| match e {
            RaceEvent::World(w) if w.car == player => match w.kind {
                WorldEventKind::WallHit { impact_speed } => Some(impact_speed),
                _ => None,
            },
            _ => None,
        })
    }

    /// Every car's pose `alpha` of the way from the step before to the last one, and the chase
    /// camera's heading eased toward the player's (0.4 s time constant) over `elapsed`.
    pub fn drawn_poses(&mut self, alpha: f64, elapsed: Duration) -> (Vec<Pose3>, f64) {
        let poses: Vec<Pose3> = self
            .previous
            .iter()
            .zip(&self.current)
            .map(|(a, b)| a.lerp(b, alpha))
            .collect();
        if let Some(player) = poses.first() {
            let k = 1.0 - (-elapsed.as_secs_f64() / 0.4).exp();
            self.camera_heading +=
                carsim_world::pose::shortest_turn(self.camera_heading, player.heading) * k;
        }
        (poses, self.camera_heading)
    }

    /// Physics steps run since the session began, the countdown's included: ⌊time / step⌋ of
    /// the frame time given to [`Session::advance`], less what long frames dropped.
    pub fn frames(&self) -> u64 {
        self.clock.total_steps()
    }

    /// The lap pop-ups showing now.
    pub fn popups(&self) -> &[Popup] {
        &self.popups
    }

    /// Whether the race is over.
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// Forgets the time since the last frame (after a pause), so the race does not jump ahead.
    pub fn resume(&mut self) {
        self.clock.reset();
    }

    /// The ghost's car, if one drives.
    pub fn ghost(&self) -> Option<CarId> {
        self.race().ghost()
    }

    /// The role of each car.
    pub fn roles(&self) -> Vec<Role> {
        self.race().entrants().iter().map(|e| e.role).collect()
    }

    /// The best lap of this session, s.
    pub fn best_lap(&self) -> Option<f64> {
        self.best_lap
    }

    /// Ends the session: finishes the recording, keeps a trial's best lap and ghost.
    pub fn end(mut self) -> SessionReport {
        let race_results = self.race().results();
        if let Some(live) = self.live.take() {
            live.finish(&race_results);
        }
        let mut recording = None;
        if let Some((recorder, path)) = self.recorder.take() {
            let closed = if self.finished {
                recorder.finish(&race_results)
            } else {
                recorder.stop(self.race())
            };
            match closed {
                Ok(mut file) => {
                    if let Err(e) = std::io::Write::flush(&mut file) {
                        self.problems.push(format!("{}: {e}", path.display()));
                    } else {
                        recording = Some(path.display().to_string());
                    }
                }
                Err(e) => self.problems.push(e.to_string()),
            }
        }
        let mut record = None;
        if let (Run::Trial(trial), Some(records)) = (&self.run, &self.storage.records) {
            let results: TrialResults = trial.results();
            if results.best_lap.is_some() {
                let track = self.track.statics.track();
                match carsim_telemetry::ghost::keep_best_lap(
                    records,
                    &results,
                    &self.inputs,
                    TrialSetting {
                        track_name: track.name(),
                        track_text: &self.track.text,
                        params: &self.params,
                        config: &self.config,
                    },
                ) {
                    Ok(kept) => {
                        if let Some(w) = kept.warning {
                            self.problems.push(w);
                        }
                        if let Some(note) = kept.other_version {
                            self.problems.push(note);
                        }
                        record = Some((kept.records_file.display().to_string(), kept.improved));
                    }
                    Err(e) => self.problems.push(format!("the lap was not saved: {e}")),
                }
            }
        }
        let race = self.race();
        let player = &race.world().cars()[race.player().index()];
        SessionReport {
            mode: match self.mode {
                Mode::Race => "race".to_owned(),
                Mode::Trial => "trial".to_owned(),
            },
            track: race.world().track().name().to_owned(),
            steps: race.steps(),
            distance: player.state().distance,
            laps: player.gates().laps_completed(),
            recording,
            record,
            problems: self.problems,
        }
    }
}

/// A lap time as m:ss.ss.
pub fn lap_time(t: f64) -> String {
    format!("{}:{:05.2}", (t / 60.0).floor() as u64, t % 60.0)
}
