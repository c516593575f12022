//! Races and trials: run to results, or stepped from Python with external controls,
//! snapshotted, recorded to MCAP; recordings summarised and verified.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;
use std::sync::{Arc, Mutex, PoisonError};

use carsim_core::Controls;
use carsim_race::{Phase, PlayerDriver, RaceConfig, trial_config};
use carsim_telemetry::{CarStateMessage, Recorder, Recording, RecordingSession};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{event_to_py, to_py};
use crate::errors::{carsim_error, race_error, value_error};
use crate::track::{resolve, resolve_name};

fn player_driver(player: &str, skill: f64) -> PyResult<PlayerDriver> {
    match player {
        "external" => Ok(PlayerDriver::External),
        "autopilot" => Ok(PlayerDriver::Autopilot { skill }),
        other => Err(value_error(format!(
            "player must be \"external\" or \"autopilot\", not {other:?}"
        ))),
    }
}

/// The set-up of a race or trial from Python's arguments.
#[allow(clippy::too_many_arguments)]
fn config(
    mode: &str,
    length: f64,
    laps: u32,
    opponents: usize,
    seed: u64,
    rubber_band: bool,
    player: PlayerDriver,
    countdown: Option<f64>,
) -> PyResult<RaceConfig> {
    let mut config = match mode {
        "race" => RaceConfig::default()
            .with_laps(laps)
            .with_opponents(opponents)
            .with_seed(seed)
            .with_rubber_band(rubber_band)
            .with_player(player),
        "trial" => trial_config(laps, length, player, seed, 0.01, None),
        other => {
            return Err(value_error(format!(
                "mode must be \"race\" or \"trial\", not {other:?}"
            )));
        }
    };
    if let Some(c) = countdown {
        config.countdown = c;
    }
    Ok(config)
}

struct ActiveRecording {
    recorder: Recorder<BufWriter<File>>,
    /// Where the recording goes when it is closed.
    path: PathBuf,
    /// Where it is written meanwhile (a crash leaves it there, readable up to the cut).
    temporary: PathBuf,
    /// Replace an existing recording at `path`.
    force: bool,
    /// Holds `path` against other races of this process while recording.
    _claim: Claim,
}

/// The recordings being written by this process, so that two races never record to one file.
static RECORDING_TO: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// A path held in [`RECORDING_TO`] until dropped.
struct Claim(PathBuf);

impl Claim {
    fn take(path: &std::path::Path) -> PyResult<Claim> {
        let id = carsim_files::identity(path).unwrap_or_else(|| path.to_owned());
        let mut held = RECORDING_TO.lock().unwrap_or_else(PoisonError::into_inner);
        if held.contains(&id) {
            return Err(carsim_error(format!(
                "record={}: another carsim.Race of this program is recording to that file",
                path.display()
            )));
        }
        held.push(id.clone());
        Ok(Claim(id))
    }
}

impl Drop for Claim {
    fn drop(&mut self) {
        let mut held = RECORDING_TO.lock().unwrap_or_else(PoisonError::into_inner);
        held.retain(|p| *p != self.0);
    }
}

/// The files a race reads, which its recording may not replace: its track and car files.
fn inputs_of(track: Option<&Bound<'_, PyAny>>, car: Option<&Bound<'_, PyAny>>) -> Vec<PathBuf> {
    [track, car]
        .into_iter()
        .flatten()
        .filter_map(|arg| arg.extract::<String>().ok())
        .map(PathBuf::from)
        .filter(|p| p.is_file())
        .collect()
}

fn recording(slot: &mut Mutex<Option<ActiveRecording>>) -> Option<&mut ActiveRecording> {
    slot.get_mut()
        .unwrap_or_else(PoisonError::into_inner)
        .as_mut()
}

/// A race (or trial) stepped from Python. The player's car (car 0) is driven by
/// [`Race::set_controls`] (`player="external"`, the default) or by the autopilot.
#[pyclass(module = "carsim")]
pub(crate) struct Race {
    race: carsim_race::Race,
    /// In a mutex only because the recorder's channel is not `Sync` (Python may hand the
    /// object between threads); it is only ever used through `&mut self`.
    recording: Mutex<Option<ActiveRecording>>,
}

impl Drop for Race {
    /// A race dropped while recording (never closed, or collected early) puts what it recorded
    /// in place, as `close()` would, instead of leaving only a temporary file.
    fn drop(&mut self) {
        let _ = self.close();
    }
}

/// A saved moment of a race, to go back to with `Race.restore`.
#[pyclass(module = "carsim", frozen)]
pub(crate) struct Snapshot {
    snapshot: carsim_race::RaceSnapshot,
}

#[allow(clippy::too_many_arguments)]
fn open_recording(
    path: &str,
    force: bool,
    inputs: &[PathBuf],
    mode: &str,
    track_name: &str,
    track_text: &str,
    race: &carsim_race::Race,
    format: &str,
) -> PyResult<ActiveRecording> {
    let format: carsim_telemetry::RecordFormat = format
        .parse()
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("record_format: {e}")))?;
    let path = PathBuf::from(path);
    // The CLI's rule: never an input, never a file of another kind or a device, an existing
    // recording only with force=True.
    carsim_files::Outputs::new(
        inputs.iter().map(PathBuf::as_path),
        force,
        carsim_files::Forcing::Keyword,
    )
    .claim("record=", &path, carsim_files::Kind::Recording)
    .map_err(carsim_error)?;
    let claim = Claim::take(&path)?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| carsim_error(format!("cannot create {}: {e}", dir.display())))?;
    }
    let temporary = carsim_files::temporary_beside(&path);
    let file = File::create(&temporary).map_err(|e| {
        carsim_error(format!(
            "cannot create the recording {}: {e}",
            path.display()
        ))
    })?;
    let session = RecordingSession {
        mode,
        track_name,
        track_text,
        format,
    };
    let recorder = Recorder::start(
        BufWriter::new(file),
        &path.display().to_string(),
        race,
        session,
    )
    .map_err(carsim_error)?;
    Ok(ActiveRecording {
        recorder,
        path,
        temporary,
        force,
        _claim: claim,
    })
}

/// Moves a finished recording from `temporary` into place at `path`: over an existing one only
/// when `force` (a recording that appeared meanwhile is not replaced; this one then stays
/// beside it, under its temporary name).
fn commit(temporary: &std::path::Path, path: &std::path::Path, force: bool) -> PyResult<()> {
    let placed = if force {
        std::fs::rename(temporary, path)
    } else {
        // A hard link fails where the name exists, so nothing is replaced by accident.
        std::fs::hard_link(temporary, path).and_then(|()| std::fs::remove_file(temporary))
    };
    placed.map_err(|e| {
        carsim_error(format!(
            "cannot put the recording in place as {} ({e}); it is kept as {}",
            path.display(),
            temporary.display()
        ))
    })
}

#[pymethods]
impl Race {
    /// A race on `track` (a `Track`, a bundled name or a track file): `laps`, `opponents`
    /// (0–7 AI cars), `seed`, rubber-banding; `mode="trial"` for a time trial (one car, no
    /// countdown); `player="autopilot"` lets carsim's autopilot drive car 0 at `skill`;
    /// `countdown` seconds before GO (default 3 in a race); `car` overrides car parameters
    /// (`{"body.mass": 1500}`); `record` a path to record every step to MCAP, its states and
    /// inputs in `record_format` (`"protobuf"`, or `"json"` for text).
    #[new]
    #[pyo3(signature = (track = None, *, laps = 3, opponents = 3, seed = 1, rubber_band = true,
        mode = "race", player = "external", skill = 0.8, countdown = None, car = None,
        model = None, record = None, force = false, record_format = "protobuf"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        track: Option<&Bound<'_, PyAny>>,
        laps: u32,
        opponents: usize,
        seed: u64,
        rubber_band: bool,
        mode: &str,
        player: &str,
        skill: f64,
        countdown: Option<f64>,
        car: Option<&Bound<'_, PyAny>>,
        model: Option<&str>,
        record: Option<&str>,
        force: bool,
        record_format: &str,
    ) -> PyResult<Self> {
        Race::open(
            track,
            RaceOptions {
                laps,
                opponents,
                seed,
                rubber_band,
                mode,
                player,
                skill,
                countdown,
                car,
                model,
                record,
                force,
                record_format,
            },
        )
    }

    /// The player's controls from now on: steer −1..1 (positive to the left), throttle and
    /// brake 0..1; `analog=True` applies the pedals as given (a gamepad), otherwise they are
    /// weighted as keys are. Manual shifts with `shift_up`/`shift_down`.
    #[pyo3(signature = (steer = 0.0, throttle = 0.0, brake = 0.0, *, analog = false))]
    fn set_controls(
        &mut self,
        steer: f64,
        throttle: f64,
        brake: f64,
        analog: bool,
    ) -> PyResult<()> {
        for (field, value, low) in [
            ("steer", steer, -1.0),
            ("throttle", throttle, 0.0),
            ("brake", brake, 0.0),
        ] {
            if !(value.is_finite() && (low..=1.0).contains(&value)) {
                return Err(value_error(format!(
                    "{field} must be a number from {low} to 1, not {}",
                    carsim_core::util::Short(value)
                )));
            }
        }
        let player = self.race.player();
        let controls = Controls {
            steer,
            throttle,
            brake,
            analog,
            ..Controls::default()
        };
        self.race.set_controls(player, controls).map_err(race_error)
    }

    /// Puts the player's car back on the road at its last gate on the next step.
    fn request_reset(&mut self) -> PyResult<()> {
        let player = self.race.player();
        self.race.request_reset(player).map_err(race_error)
    }

    /// Advances `n` physics steps (0.01 s each), stopping early at the finish; returns the
    /// events of those steps as dicts.
    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<Vec<Py<PyAny>>> {
        let mut events = Vec::new();
        for _ in 0..n {
            if self.race.phase() == Phase::Finished {
                break;
            }
            self.race.step();
            if let Some(r) = recording(&mut self.recording) {
                r.recorder.record(&self.race).map_err(carsim_error)?;
            }
            for e in self.race.events() {
                events.push(event_to_py(py, e)?);
            }
        }
        Ok(events)
    }

    /// Runs to the finish (the player's car must be driven by the autopilot, or it keeps its
    /// last controls) and returns the results.
    fn run(&mut self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        while self.race.phase() != Phase::Finished {
            self.race.step();
            if let Some(r) = recording(&mut self.recording) {
                r.recorder.record(&self.race).map_err(carsim_error)?;
            }
        }
        self.results(py)
    }

    /// Race time, s (negative during the countdown).
    #[getter]
    fn time(&self) -> f64 {
        self.race.time()
    }

    /// Physics steps so far.
    #[getter]
    fn steps(&self) -> u64 {
        self.race.steps()
    }

    /// "countdown", "running" or "finished".
    #[getter]
    fn phase(&self) -> &'static str {
        match self.race.phase() {
            Phase::Countdown(_) => "countdown",
            Phase::Running => "running",
            Phase::Finished => "finished",
        }
    }

    /// Whether the race is over.
    #[getter]
    fn finished(&self) -> bool {
        self.race.phase() == Phase::Finished
    }

    /// The cars' drivers, in grid order (car 0 is the player).
    #[getter]
    fn drivers(&self) -> Vec<String> {
        self.race
            .entrants()
            .iter()
            .map(|e| e.name.clone())
            .collect()
    }

    /// The state of car `car` (default the player's), with the field names and units of a
    /// recording's `/car/N/state` messages (`x`, `y`, `z`, `speed`, `gear` as a number and
    /// `gear_label`, `lap`, `position` in the race…), plus `lateral` (offset from the
    /// centreline, m, positive left), `yaw_rate` (rad/s), `sliding` and `driven` (metres
    /// driven along the track since the start).
    #[pyo3(signature = (car = 0))]
    fn car_state(&self, py: Python<'_>, car: usize) -> PyResult<Py<PyAny>> {
        let id = self.race.world().car_id(car).map_err(value_error)?;
        let wc = self.race.world().car(id).map_err(value_error)?;
        let state = to_py(py, &CarStateMessage::of(&self.race, id))?;
        let dict = state.bind(py).cast::<PyDict>()?.clone();
        dict.set_item("lateral", wc.track_point().lateral)?;
        dict.set_item("yaw_rate", wc.state().yaw_rate)?;
        dict.set_item("sliding", wc.state().sliding)?;
        dict.set_item("driven", wc.progress())?;
        Ok(dict.into_any().unbind())
    }

    /// The standings now, leader first: car, driver, laps, distance, finish time.
    fn standings(&self, py: Python<'_>) -> PyResult<Vec<Py<PyAny>>> {
        self.race
            .standings()
            .iter()
            .enumerate()
            .map(|(k, s)| {
                let dict = PyDict::new(py);
                dict.set_item("position", k + 1)?;
                dict.set_item("car", s.car.index())?;
                dict.set_item("driver", &self.race.entrants()[s.car.index()].name)?;
                dict.set_item("laps", s.laps)?;
                dict.set_item("distance", s.distance)?;
                dict.set_item("finish_time", s.finish_time)?;
                Ok(dict.into_any().unbind())
            })
            .collect()
    }

    /// The results so far (final once finished): rows with position, driver, total time,
    /// best lap, gap, lap times; the race time, steps and state digest.
    fn results(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.race.results())
    }

    /// Saves this moment (about a microsecond; a recorded race cannot go back).
    fn snapshot(&self) -> Snapshot {
        Snapshot {
            snapshot: self.race.snapshot(),
        }
    }

    /// Goes back to a snapshot of this race.
    fn restore(&mut self, snapshot: &Snapshot) -> PyResult<()> {
        if recording(&mut self.recording).is_some() {
            return Err(value_error(
                "a race being recorded cannot go back to a snapshot (the recording would lie)",
            ));
        }
        self.race.restore(&snapshot.snapshot).map_err(race_error)
    }

    /// Ends the recording, if any (at the finish, or stopped here), and returns its path.
    fn close(&mut self) -> PyResult<Option<String>> {
        let taken = self
            .recording
            .get_mut()
            .unwrap_or_else(PoisonError::into_inner)
            .take();
        let Some(r) = taken else {
            return Ok(None);
        };
        let mut out = if self.race.phase() == Phase::Finished {
            r.recorder.finish(&self.race.results())
        } else {
            r.recorder.stop(&self.race)
        }
        .map_err(carsim_error)?;
        out.flush().map_err(|e| {
            carsim_error(format!(
                "cannot write the recording {}: {e}",
                r.path.display()
            ))
        })?;
        drop(out);
        commit(&r.temporary, &r.path, r.force)?;
        Ok(Some(r.path.display().to_string()))
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(&mut self, _args: &Bound<'_, pyo3::types::PyTuple>) -> PyResult<bool> {
        self.close()?;
        Ok(false)
    }
}

impl Race {
    /// A race set up with `options` (what the keyword arguments of `Race`, `run_race` and
    /// `run_trial` say).
    fn open(track: Option<&Bound<'_, PyAny>>, options: RaceOptions<'_, '_>) -> PyResult<Self> {
        let (statics, name, text) = match track {
            Some(t) => resolve(t)?,
            None => resolve_name(carsim_world::DEFAULT_TRACK)?,
        };
        let params = crate::track::car_of_model(options.car, options.model)?;
        let config = config(
            options.mode,
            statics.track().length(),
            options.laps,
            options.opponents,
            options.seed,
            options.rubber_band,
            player_driver(options.player, options.skill)?,
            options.countdown,
        )?;
        let race = carsim_race::Race::new(statics, Arc::new(params.clone()), config.clone())
            .map_err(race_error)?;
        let inputs = inputs_of(track, options.car);
        let recording = options
            .record
            .map(|path| {
                open_recording(
                    path,
                    options.force,
                    &inputs,
                    options.mode,
                    &name,
                    &text,
                    &race,
                    options.record_format,
                )
            })
            .transpose()?;
        Ok(Race {
            race,
            recording: Mutex::new(recording),
        })
    }
}

/// What a race is set up with: the keyword arguments of `Race`, of which `run_race` and
/// `run_trial` take some and fix the rest.
struct RaceOptions<'a, 'py> {
    laps: u32,
    opponents: usize,
    seed: u64,
    rubber_band: bool,
    mode: &'a str,
    player: &'a str,
    skill: f64,
    countdown: Option<f64>,
    car: Option<&'a Bound<'py, PyAny>>,
    /// `"seed"` or `"std"`, instead of the car file's model.
    model: Option<&'a str>,
    record: Option<&'a str>,
    force: bool,
    record_format: &'a str,
}

/// Runs a race headless to its end (the player's car driven by the autopilot) and returns
/// the results; `record` a path to record it to MCAP. Same arguments as `Race`.
#[pyfunction]
#[pyo3(signature = (track = None, *, laps = 3, opponents = 3, seed = 1, rubber_band = true,
    skill = 0.8, car = None, model = None, record = None, force = false,
    record_format = "protobuf"))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_race(
    py: Python<'_>,
    track: Option<&Bound<'_, PyAny>>,
    laps: u32,
    opponents: usize,
    seed: u64,
    rubber_band: bool,
    skill: f64,
    car: Option<&Bound<'_, PyAny>>,
    model: Option<&str>,
    record: Option<&str>,
    force: bool,
    record_format: &str,
) -> PyResult<Py<PyAny>> {
    let options = RaceOptions {
        laps,
        opponents,
        seed,
        rubber_band,
        mode: "race",
        player: "autopilot",
        skill,
        countdown: None,
        car,
        model,
        record,
        force,
        record_format,
    };
    let mut race = Race::open(track, options)?;
    finish(py, &mut race)
}

/// Runs a time trial headless (the autopilot drives) and returns the results.
#[pyfunction]
#[pyo3(signature = (track = None, *, laps = 3, seed = 1, skill = 0.8, car = None,
    model = None, record = None, force = false, record_format = "protobuf"))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_trial(
    py: Python<'_>,
    track: Option<&Bound<'_, PyAny>>,
    laps: u32,
    seed: u64,
    skill: f64,
    car: Option<&Bound<'_, PyAny>>,
    model: Option<&str>,
    record: Option<&str>,
    force: bool,
    record_format: &str,
) -> PyResult<Py<PyAny>> {
    let options = RaceOptions {
        laps,
        opponents: 0,
        seed,
        rubber_band: false,
        mode: "trial",
        player: "autopilot",
        skill,
        countdown: None,
        car,
        model,
        record,
        force,
        record_format,
    };
    let mut race = Race::open(track, options)?;
    finish(py, &mut race)
}

/// Runs with the GIL released (other Python threads go on), then the results.
fn finish(py: Python<'_>, race: &mut Race) -> PyResult<Py<PyAny>> {
    let outcome: Result<(), carsim_telemetry::TelemetryError> = py.detach(|| {
        while race.race.phase() != Phase::Finished {
            race.race.step();
            if let Some(r) = recording(&mut race.recording) {
                r.recorder.record(&race.race)?;
            }
        }
        Ok(())
    });
    outcome.map_err(carsim_error)?;
    let results = race.results(py)?;
    if let Some(path) = race.close()? {
        results.bind(py).set_item("recording", path)?;
    }
    Ok(results)
}

/// Re-simulates a recording from its set-up and inputs and compares every state and lap
/// time bit for bit, streaming the file: `{"status": "verified", "steps", "cars", "laps",
/// "finished"}`, `{"status": "mismatch", "step", "detail"}` or `{"status":
/// "other_physics_version", "recorded", "current"}` (the CLI's `replay --verify --json`),
/// with `"cut_off"` saying what was lost of a recording cut off by a crash (`None`
/// otherwise).
#[pyfunction]
pub(crate) fn verify(py: Python<'_>, path: PathBuf) -> PyResult<Py<PyAny>> {
    let verified = py.detach(|| carsim_telemetry::verify_file(&path));
    let (verdict, cut_off) = verified.map_err(carsim_error)?;
    let dict = to_py(py, &verdict)?;
    dict.bind(py)
        .cast::<PyDict>()?
        .set_item("cut_off", cut_off)?;
    Ok(dict)
}

/// What a recording holds: its session (`meta`: mode, track, seed, set-up, physics version),
/// the number of cars and recorded steps, how its states are encoded (`record_format`:
/// `"protobuf"` or `"json"`, `None` without states), and its events.
#[pyfunction]
pub(crate) fn summary(py: Python<'_>, path: PathBuf) -> PyResult<Py<PyAny>> {
    let rec = py.detach(|| Recording::load(&path)).map_err(carsim_error)?;
    let dict = PyDict::new(py);
    dict.set_item("meta", to_py(py, &rec.meta)?)?;
    // A state channel's schema says: protobuf's descriptor or a JSON Schema.
    let format = rec
        .channels
        .iter()
        .find(|(topic, ..)| topic.ends_with("/state"))
        .map(|(_, _, encoding, _)| {
            if encoding == "protobuf" {
                "protobuf"
            } else {
                "json"
            }
        });
    dict.set_item("record_format", format)?;
    dict.set_item("cars", rec.states.len())?;
    dict.set_item("steps", rec.states.first().map_or(0, Vec::len))?;
    dict.set_item("events", to_py(py, &rec.events)?)?;
    Ok(dict.into_any().unbind())
}
