//! `carsim race` and `carsim trial`, with recording to MCAP and ghosts.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use carsim_race::{
    Phase, PlayerDriver, Race, RaceConfig, RaceResults, Trial, TrialResults,
    drivers::ControlsScript,
};
use carsim_telemetry::{LiveServer, Recorder, RecordingSession};
use indicatif::{ProgressBar, ProgressStyle};

use crate::car_report::load_params;
use crate::interrupt::Interrupted;
use crate::status::Usage;
use crate::{PlayerKind, SessionArgs};

fn player(session: &SessionArgs) -> Result<PlayerDriver> {
    let chosen = match (session.player, &session.script) {
        (Some(p), _) => p,
        (None, Some(_)) => PlayerKind::Script,
        (None, None) => PlayerKind::Autopilot,
    };
    match chosen {
        PlayerKind::Script => {
            let Some(path) = &session.script else {
                return Err(Usage("--player script needs --script FILE".into()).into());
            };
            let bytes =
                carsim_files::read_bounded(path, carsim_race::drivers::MAX_SCRIPT_BYTES as u64)
                    .with_context(|| format!("cannot read controls script {}", path.display()))?;
            let text = String::from_utf8(bytes)
                .with_context(|| format!("controls script {}: not UTF-8 text", path.display()))?;
            Ok(PlayerDriver::Script(Arc::new(ControlsScript::parse(
                &text,
                &path.display().to_string(),
            )?)))
        }
        PlayerKind::Autopilot => {
            if session.script.is_some() {
                return Err(Usage(
                    "--script FILE drives the player's car, so it cannot go with --player autopilot"
                        .into(),
                )
                .into());
            }
            if !(0.1..=1.0).contains(&session.skill) {
                return Err(Usage(format!(
                    "--skill {} is out of range; it must lie between 0.1 and 1",
                    carsim_core::util::Short(session.skill)
                ))
                .into());
            }
            Ok(PlayerDriver::Autopilot {
                skill: session.skill,
            })
        }
    }
}

fn check_dt(dt: f64) -> Result<()> {
    if !(0.001..=0.05).contains(&dt) {
        return Err(Usage(format!(
            "--dt {} is out of range; the physics step must lie between 0.001 and 0.05 s",
            carsim_core::util::Short(dt)
        ))
        .into());
    }
    Ok(())
}

/// A progress bar over simulated time, shown on a terminal only.
fn progress_bar(length: f64) -> ProgressBar {
    let bar = ProgressBar::new(length.max(1.0) as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} simulated {pos}/{len} s [{bar:30}] {elapsed_precise}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar
}

fn time(t: Option<f64>) -> String {
    match t {
        None => "—".to_owned(),
        // No race runs longer than a race's time limit allows; a stranger figure (from an
        // edited records file) is shown short rather than as hundreds of digits.
        Some(t) if !(0.0..1e6).contains(&t) => format!("{} s", carsim_core::util::Short(t)),
        Some(t) => format!("{}:{:06.3}", (t / 60.0).floor() as u64, t % 60.0),
    }
}

fn data_dir() -> Result<PathBuf> {
    let Some(dir) = dirs::data_dir() else {
        bail!("cannot find the user's data directory; give a path explicitly");
    };
    Ok(dir.join("carsim"))
}

/// Where `--record` without a path writes.
fn default_recording(mode: &str, track: &str, seed: u64) -> Result<PathBuf> {
    let slug = carsim_files::slug(track);
    Ok(data_dir()?
        .join("recordings")
        .join(format!("{mode}-{slug}-seed{seed}.mcap")))
}

/// A session's `--record`: being written, or given up after a write error (a full disk), which
/// is kept to be reported after the results: the session goes on and its results are printed.
enum Recording {
    Writing {
        recorder: Box<Recorder<BufWriter<File>>>,
        pending: crate::record_path::Pending,
    },
    Failed(anyhow::Error),
}

impl Recording {
    /// Records the step just made; a failure removes the partial file and stops recording.
    fn record(recording: &mut Option<Recording>, race: &Race) {
        if let Some(Recording::Writing { recorder, .. }) = recording.as_mut()
            && let Err(e) = recorder.record(race)
            && let Some(Recording::Writing { pending, .. }) = recording.take()
        {
            pending.abandon();
            *recording = Some(Recording::Failed(e.into()));
        }
    }

    /// Writes the end of the recording and moves it into place.
    fn finish(self, results: &RaceResults) -> Result<PathBuf> {
        self.close(|recorder| recorder.finish(results))
    }

    /// Closes the recording of a session stopped before its end and moves it into place.
    fn stop(self, race: &Race) -> Result<PathBuf> {
        self.close(|recorder| recorder.stop(race))
    }

    fn close(
        self,
        end: impl FnOnce(
            Recorder<BufWriter<File>>,
        ) -> Result<BufWriter<File>, carsim_telemetry::TelemetryError>,
    ) -> Result<PathBuf> {
        let (recorder, pending) = match self {
            Recording::Writing { recorder, pending } => (recorder, pending),
            Recording::Failed(e) => return Err(e),
        };
        let written = end(*recorder)
            .map_err(anyhow::Error::from)
            .and_then(|mut file| {
                std::io::Write::flush(&mut file).with_context(|| {
                    format!("cannot write the recording {}", pending.path.display())
                })
            });
        match written {
            Ok(()) => pending.commit(),
            Err(e) => {
                pending.abandon();
                Err(e)
            }
        }
    }
}

/// Ends a recording after the results are printed: a failure is reported then, and the
/// results are not lost. A session stopped by Ctrl-C (`race` is where it stopped) is recorded
/// up to there, and then ends with [`Interrupted`].
fn finish_recording(
    recording: Option<Recording>,
    results: &RaceResults,
    race: &Race,
) -> Result<()> {
    let interrupted = crate::interrupt::requested();
    if let Some(r) = recording {
        let closed = if interrupted {
            r.stop(race)
        } else {
            r.finish(results)
        };
        let path =
            closed.context("the results above stand, but the recording could not be saved")?;
        if interrupted {
            crate::status!("recorded up to {:.1} s to {}", race.time(), path.display());
        } else {
            crate::status!("recorded to {}", path.display());
        }
    }
    if interrupted {
        let when = if race.time() > 0.0 {
            format!("at {:.1} s of racing", race.time())
        } else {
            "during the countdown".to_owned()
        };
        return Err(Interrupted(format!(
            "interrupted by Ctrl-C {when}: the results above are those so far"
        ))
        .into());
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn start_recording(
    record: &Option<String>,
    mode: &str,
    session: &SessionArgs,
    track_name: &str,
    track_text: &str,
    race: &Race,
    inputs: &[&Path],
    force: bool,
) -> Result<Option<Recording>> {
    let Some(path) = record else { return Ok(None) };
    let path = if path.is_empty() {
        carsim_files::next_free(&default_recording(mode, track_name, session.seed)?)
    } else {
        let path = PathBuf::from(path);
        crate::outputs::CommandOutputs::new(inputs, force).claim_suggesting(
            "--record",
            &path,
            carsim_files::Kind::Recording,
        )?;
        path
    };
    let (pending, file) = crate::record_path::Pending::create(path)?;
    let path = pending.path.clone();
    let recorder = match Recorder::start(
        BufWriter::new(file),
        &path.display().to_string(),
        race,
        RecordingSession {
            mode,
            track_name,
            track_text,
            format: session.record_format.format(),
        },
    ) {
        Ok(r) => r,
        Err(e) => {
            pending.abandon();
            return Err(e.into());
        }
    };
    Ok(Some(Recording::Writing {
        recorder: Box::new(recorder),
        pending,
    }))
}

/// A run served live (`--live`), paced to a multiple of real time.
struct Live {
    server: LiveServer,
    speed: f64,
    started: Instant,
    frames: u64,
}

impl Live {
    /// Starts serving `race` if the session asks for it, and says where.
    fn start(session: &SessionArgs, race: &Race) -> Result<Option<Live>> {
        let Some(port) = session.live else {
            return Ok(None);
        };
        if !(0.1..=1000.0).contains(&session.live_speed) {
            return Err(crate::status::Usage(format!(
                "--live-speed {} is out of range (0.1 to 1000)",
                carsim_core::util::Short(session.live_speed)
            ))
            .into());
        }
        let server = LiveServer::start(race, port)?;
        crate::status!(
            "live on ws://127.0.0.1:{} at {}× real time: in Foxglove, Open connection → \
             Foxglove WebSocket",
            server.port(),
            carsim_core::util::Short(session.live_speed)
        );
        Ok(Some(Live {
            server,
            speed: session.live_speed,
            started: Instant::now(),
            frames: 0,
        }))
    }

    /// Sends the step just taken, then waits until it is due.
    fn step(live: &mut Option<Live>, race: &Race) {
        let Some(live) = live.as_mut() else {
            return;
        };
        live.server.publish(race);
        live.frames += 1;
        let due = live.frames as f64 * race.config().dt / live.speed;
        let ahead = due - live.started.elapsed().as_secs_f64();
        if ahead > 0.0 {
            std::thread::sleep(Duration::from_secs_f64(ahead));
        }
    }

    fn finish(live: Option<Live>, results: &RaceResults) {
        if let Some(live) = live {
            live.server.finish(results);
        }
    }
}

/// Steps a race to its end, recording and serving each step if asked.
fn drive(
    race: &mut Race,
    recording: &mut Option<Recording>,
    live: &mut Option<Live>,
) -> RaceResults {
    let bar = progress_bar(race.config().laps as f64 * race.world().track().length() / 30.0);
    while race.phase() != Phase::Finished && !crate::interrupt::requested() {
        race.step();
        Recording::record(recording, race);
        Live::step(live, race);
        bar.set_position(race.time().max(0.0) as u64);
    }
    bar.finish_and_clear();
    race.results()
}

/// Runs a race.
pub fn race(
    session: &SessionArgs,
    opponents: usize,
    rubber_band: bool,
    record: &Option<String>,
    force: bool,
) -> Result<()> {
    check_dt(session.dt)?;
    let (track, track_text) = crate::tracks::load_with_text(&session.track)?;
    let params = session_params(session)?;
    let mut config = RaceConfig::default();
    config.laps = session.laps;
    config.opponents = opponents;
    config.seed = session.seed;
    config.rubber_band = rubber_band;
    config.player = player(session)?;
    config.dt = session.dt;
    let track_name = track.name().to_owned();
    let mut race = Race::new(track, params.clone(), config.clone())?;
    let inputs = session_inputs(session);
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    let mut recording = start_recording(
        record,
        "race",
        session,
        &track_name,
        &track_text,
        &race,
        &inputs,
        force,
    )?;
    let mut live = Live::start(session, &race)?;
    crate::interrupt::catch();
    let started = std::time::Instant::now();
    let results = drive(&mut race, &mut recording, &mut live);
    let wall = started.elapsed().as_secs_f64();
    Live::finish(live, &results);
    if session.json {
        crate::json_out::print_object("race", &results)?;
    } else if session.csv {
        race_csv(&results)?;
    } else {
        print_race(&results, wall);
    }
    finish_recording(recording, &results, &race)
}

/// The results as CSV: one row per car, times in seconds, one column per lap.
fn race_csv(r: &RaceResults) -> Result<()> {
    let laps = r
        .rows
        .iter()
        .map(|row| row.lap_times.len())
        .max()
        .unwrap_or(0);
    let mut out = csv::Writer::from_writer(std::io::stdout().lock());
    let mut header: Vec<String> = [
        "position",
        "driver",
        "finished",
        "total_s",
        "best_lap_s",
        "gap_s",
        "laps",
        "resets",
    ]
    .map(str::to_owned)
    .to_vec();
    header.extend((1..=laps).map(|k| format!("lap{k}_s")));
    out.write_record(&header)?;
    let num = |v: Option<f64>| v.map(|t| format!("{t:.3}")).unwrap_or_default();
    for row in &r.rows {
        let mut fields = vec![
            row.position.to_string(),
            row.driver.clone(),
            row.finished.to_string(),
            num(row.total_time),
            num(row.best_lap),
            num(row.gap),
            row.laps.to_string(),
            row.resets.to_string(),
        ];
        fields.extend(row.lap_times.iter().map(|t| format!("{t:.3}")));
        fields.resize(header.len(), String::new());
        out.write_record(&fields)?;
    }
    out.flush()?;
    Ok(())
}

/// The files a session reads: its track, car and script files.
fn session_inputs(session: &SessionArgs) -> Vec<PathBuf> {
    let mut inputs: Vec<PathBuf> = session.car.iter().chain(&session.script).cloned().collect();
    let track = Path::new(&session.track);
    if track.exists() {
        inputs.push(track.to_owned());
    }
    inputs
}

fn print_race(r: &RaceResults, wall: f64) {
    // Rubber-banding paces opponents, so without any it is neither on nor off.
    let pacing = if r.rows.len() < 2 {
        "no opponents"
    } else if r.rubber_band {
        "rubber-banding on"
    } else {
        "rubber-banding off"
    };
    println!(
        "{}: {}, seed {}, {pacing}",
        crate::status::shown(&r.track),
        crate::status::count(r.laps, "lap", "laps"),
        r.seed,
    );
    println!(
        "{:>3}  {:<8} {:>11} {:>10} {:>9}  laps",
        "pos", "driver", "total", "best lap", "gap"
    );
    for row in &r.rows {
        let total = if row.finished {
            time(row.total_time)
        } else {
            format!("DNF ({})", crate::status::count(row.laps, "lap", "laps"))
        };
        let gap = match (row.position, row.gap) {
            (1, _) => "—".to_owned(),
            (_, Some(g)) => format!("+{g:.3}"),
            _ => "—".to_owned(),
        };
        let laps: Vec<String> = row.lap_times.iter().map(|&t| time(Some(t))).collect();
        println!(
            "{:>3}  {:<8} {:>11} {:>10} {:>9}  {}",
            row.position,
            row.driver,
            total,
            time(row.best_lap),
            gap,
            laps.join(" ")
        );
    }
    println!(
        "total: from GO to the finish, so it includes the run from the grid to the line before lap 1"
    );
    let factor = r.race_time / wall.max(1e-9);
    // A paced (`--live`) run goes at about real time: a whole number would say 0× or 1×.
    let digits = if factor < 10.0 { 1 } else { 0 };
    println!(
        "{:.1} s of racing simulated in {:.3} s ({factor:.digits$}× real time); state digest {}",
        r.race_time, wall, r.state_digest
    );
}

fn records_path(explicit: Option<PathBuf>) -> Result<PathBuf> {
    match explicit {
        Some(p) => Ok(p),
        None => Ok(data_dir()?.join("records.json")),
    }
}

/// A records file named with `--records` is read and replaced whole, so it must be a carsim
/// records file or nothing yet: a device, FIFO or folder, or a file of
/// another kind, is refused before anything touches it (no lock beside it, no read, no rename).
fn check_records_path(path: &Path) -> Result<()> {
    let usage = |why: String| -> anyhow::Error {
        crate::status::Usage(format!("--records {}: {why}", path.display())).into()
    };
    // Nothing there yet: the trial makes it (and its folder).
    if let Ok(meta) = std::fs::metadata(path) {
        if let Some(what) = carsim_files::non_regular(&meta) {
            return Err(usage(format!(
                "that is {what}, not a records file; records are kept in a regular file"
            )));
        }
        if !carsim_files::Kind::Records.holds(path) {
            return Err(usage(
                "the file is not a carsim records file, and is left as it is; \
                     name a new file or an existing records file"
                    .to_owned(),
            ));
        }
    }
    Ok(())
}

/// Runs a time trial, updates the records and keeps the best lap as a ghost.
pub fn trial(
    session: &SessionArgs,
    records: Option<PathBuf>,
    ghost: bool,
    record: &Option<String>,
    force: bool,
) -> Result<()> {
    check_dt(session.dt)?;
    let (track, track_text) = crate::tracks::load_with_text(&session.track)?;
    let params = session_params(session)?;
    if let Some(explicit) = &records {
        check_records_path(explicit)?;
    }
    let path = records_path(records)?;
    let key = carsim_telemetry::ghost::record_key(&track_text, &params);
    let ghost_file = carsim_telemetry::ghost::ghost_path(&path, track.name(), &params.name, &key);
    let ghost_inputs = if ghost {
        if !ghost_file.exists() {
            bail!(
                "no ghost yet for {} with the {}: drive a trial first (it keeps the best lap at {})",
                track.name(),
                params.name,
                ghost_file.display()
            );
        }
        let (inputs, mismatch) = carsim_telemetry::ghost::read_ghost_for(&ghost_file, &key)?;
        if let Some(why) = mismatch {
            eprintln!(
                "warning: {}: {why}; the ghost may leave the road",
                ghost_file.display()
            );
        }
        Some(Arc::from(inputs))
    } else {
        None
    };
    let track_name = track.name().to_owned();
    let mut trial = Trial::new(
        track,
        params.clone(),
        player(session)?,
        session.seed,
        session.dt,
        session.laps,
        ghost_inputs,
    )?;
    let config = trial.race().config().clone();
    let mut protected = session_inputs(session);
    protected.extend([path.clone(), ghost_file.clone()]);
    let protected: Vec<&Path> = protected.iter().map(PathBuf::as_path).collect();
    let mut recording = start_recording(
        record,
        "trial",
        session,
        &track_name,
        &track_text,
        trial.race(),
        &protected,
        force,
    )?;
    let mut inputs = Vec::new();
    let mut live = Live::start(session, trial.race())?;
    crate::interrupt::catch();
    // Stopped by Ctrl-C, the laps completed so far still count.
    while !trial.finished() && !crate::interrupt::requested() {
        trial.step();
        Recording::record(&mut recording, trial.race());
        Live::step(&mut live, trial.race());
        if trial.race().steps() as usize > inputs.len() {
            inputs.push(trial.race().last_inputs()[trial.race().player().index()]);
        }
    }
    Live::finish(live, &trial.race().results());
    let results = trial.results();
    let kept = carsim_telemetry::ghost::keep_best_lap(
        &path,
        &results,
        &inputs,
        carsim_telemetry::ghost::TrialSetting {
            track_name: &track_name,
            track_text: &track_text,
            params: &params,
            config: &config,
        },
    );
    let race_results = trial.race().results();
    match kept {
        Ok(kept) => {
            if let Some(warning) = &kept.warning {
                eprintln!("warning: {warning}");
            }
            if let Some(note) = &kept.other_version {
                crate::status!("note: {note}");
            }
            let outcome = RecordOutcome {
                previous: kept.previous,
                improved: kept.improved,
                ghost: &kept.ghost_file,
            };
            print_trial(session.json, session.csv, &results, Some(outcome), &path)?;
            finish_recording(recording, &race_results, trial.race())
        }
        Err(e) => {
            // The lap times first: a records file that cannot be written loses nothing else.
            print_trial(session.json, session.csv, &results, None, &path)?;
            // Both can fail on a full disk: the recording's error is told first, then the
            // record's ends the run.
            if let Err(lost) = finish_recording(recording, &race_results, trial.race()) {
                eprintln!("error: {}", crate::status::one_line(&lost));
            }
            Err(anyhow::Error::from(e)
                .context("the lap times above stand, but the record could not be saved"))
        }
    }
}

/// What became of the records file after a trial.
struct RecordOutcome<'a> {
    previous: Option<f64>,
    improved: bool,
    ghost: &'a Path,
}

/// Prints a trial's laps and, where the records file was updated (`kept`), the record.
fn print_trial(
    json: bool,
    csv_out: bool,
    results: &TrialResults,
    kept: Option<RecordOutcome<'_>>,
    path: &Path,
) -> Result<()> {
    if csv_out {
        let mut out = csv::Writer::from_writer(std::io::stdout().lock());
        let sectors = results
            .laps
            .iter()
            .map(|l| l.splits.len())
            .max()
            .unwrap_or(0);
        let mut header: Vec<String> = ["lap", "time_s"].map(str::to_owned).to_vec();
        header.extend((1..=sectors).map(|k| format!("sector{k}_s")));
        out.write_record(&header)?;
        for lap in &results.laps {
            let mut fields = vec![lap.number.to_string(), format!("{:.3}", lap.time)];
            fields.extend(lap.splits.iter().map(|s| format!("{s:.3}")));
            fields.resize(header.len(), String::new());
            out.write_record(&fields)?;
        }
        out.flush()?;
        return Ok(());
    }
    if json {
        #[derive(serde::Serialize)]
        struct Out<'a> {
            #[serde(flatten)]
            results: &'a TrialResults,
            previous_record: Option<f64>,
            new_record: bool,
            record_saved: bool,
            records_file: String,
            ghost_file: Option<String>,
        }
        let out = Out {
            results,
            previous_record: kept.as_ref().and_then(|k| k.previous),
            new_record: kept.as_ref().is_some_and(|k| k.improved),
            record_saved: kept.is_some(),
            records_file: path.display().to_string(),
            ghost_file: kept.as_ref().map(|k| k.ghost.display().to_string()),
        };
        crate::json_out::print_object("trial", &out)?;
        return Ok(());
    }
    println!(
        "{} — {}: time trial, {}",
        crate::status::shown(&results.track),
        crate::status::shown(&results.car),
        crate::status::count(results.laps.len() as u64, "lap", "laps")
    );
    for lap in &results.laps {
        let splits: Vec<String> = lap.splits.iter().map(|s| format!("{s:.2}")).collect();
        println!(
            "  lap {:>2}  {}   sectors {}",
            lap.number,
            time(Some(lap.time)),
            splits.join(" ")
        );
    }
    println!(
        "  best     {}",
        time(results.best_lap.as_ref().map(|l| l.time))
    );
    if let Some(g) = results.ghost_best_lap {
        println!("  ghost    {}", time(Some(g)));
    }
    let Some(RecordOutcome {
        previous,
        improved,
        ghost,
    }) = kept
    else {
        return Ok(());
    };
    match (improved, previous) {
        (true, Some(p)) => println!(
            "  new record! (was {}) saved to {}; ghost kept at {}",
            time(Some(p)),
            path.display(),
            ghost.display()
        ),
        (true, None) => println!(
            "  first record, saved to {}; ghost kept at {}",
            path.display(),
            ghost.display()
        ),
        (false, p) => println!("  record {}", time(p)),
    }
    Ok(())
}

/// The session's car: its file (or the Boxster) with `--model` applied.
fn session_params(session: &SessionArgs) -> Result<carsim_core::CarParams> {
    let mut params = load_params(session.car.as_deref())?;
    if let Some(model) = session.model {
        params.model = model.into();
        // The car file was valid for its own model; the other one may need more of it.
        params.validate().with_context(|| {
            format!(
                "--model {}: the car cannot be driven by it",
                params.model.name()
            )
        })?;
    }
    Ok(params)
}
