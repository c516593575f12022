//! `carsim race` and `carsim trial`.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use carsim_race::{
    ControlsScript, PlayerDriver, Race, RaceConfig, RaceResults, Records, Trial, TrialResults,
};
use indicatif::{ProgressBar, ProgressStyle};

use crate::SessionArgs;
use crate::car_report::load_params;

fn player(session: &SessionArgs) -> Result<PlayerDriver> {
    match session.player.as_str() {
        "script" => {
            let Some(path) = &session.script else {
                bail!("--player script needs --script FILE")
            };
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read controls script {}", path.display()))?;
            Ok(PlayerDriver::Script(ControlsScript::parse(
                &text,
                &path.display().to_string(),
            )?))
        }
        _ => {
            if !(0.1..=1.0).contains(&session.skill) {
                bail!(
                    "--skill {} is out of range; it must lie between 0.1 and 1",
                    session.skill
                );
            }
            Ok(PlayerDriver::Autopilot {
                skill: session.skill,
            })
        }
    }
}

fn check_dt(dt: f64) -> Result<()> {
    if !(0.001..=0.05).contains(&dt) {
        bail!("--dt {dt} is out of range; the physics step must lie between 0.001 and 0.05 s");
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
    t.map_or_else(
        || "—".to_owned(),
        |t| format!("{}:{:06.3}", (t / 60.0).floor() as u64, t % 60.0),
    )
}

/// Runs a race.
pub fn race(session: &SessionArgs, opponents: usize, rubber_band: bool) -> Result<()> {
    check_dt(session.dt)?;
    let track = crate::tracks::load(&session.track)?;
    let params = load_params(session.car.as_deref())?;
    let config = RaceConfig {
        laps: session.laps,
        opponents,
        seed: session.seed,
        rubber_band,
        player: player(session)?,
        dt: session.dt,
        ..RaceConfig::default()
    };
    let estimate = session.laps as f64 * track.length / 30.0;
    let mut race = Race::new(track, params, config)?;
    let bar = progress_bar(estimate);
    let started = std::time::Instant::now();
    let results = race.run(|r| {
        if r.world().time() as u64 != bar.position() {
            bar.set_position(r.time().max(0.0) as u64);
        }
    });
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    if session.json {
        println!("{}", serde_json::to_string_pretty(&results)?);
    } else {
        print_race(&results, wall);
    }
    Ok(())
}

fn print_race(r: &RaceResults, wall: f64) {
    println!(
        "{}: {} laps, seed {}, rubber-banding {}",
        r.track,
        r.laps,
        r.seed,
        if r.rubber_band { "on" } else { "off" }
    );
    println!(
        "{:>3}  {:<8} {:>11} {:>10} {:>9}  laps",
        "pos", "driver", "total", "best lap", "gap"
    );
    for row in &r.rows {
        let total = if row.finished {
            time(row.total_time)
        } else {
            format!("DNF ({} laps)", row.laps)
        };
        let gap = match (row.position, row.gap) {
            (1, _) => "—".to_owned(),
            (_, Some(g)) => format!("+{g:.3}"),
            _ => "—".to_owned(),
        };
        let laps: Vec<String> = row.lap_times.iter().map(|t| format!("{t:.2}")).collect();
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
        "{:.1} s of racing simulated in {:.3} s ({:.0}× real time); state digest {}",
        r.race_time,
        wall,
        r.race_time / wall.max(1e-9),
        r.state_digest
    );
}

fn records_path(explicit: Option<PathBuf>) -> Result<PathBuf> {
    if let Some(p) = explicit {
        return Ok(p);
    }
    let Some(dir) = dirs::data_dir() else {
        bail!("cannot find the user's data directory; give the records file with --records PATH");
    };
    Ok(dir.join("carsim").join("records.json"))
}

/// Runs a time trial and updates the records.
pub fn trial(session: &SessionArgs, records: Option<PathBuf>) -> Result<()> {
    check_dt(session.dt)?;
    let track = crate::tracks::load(&session.track)?;
    let params = load_params(session.car.as_deref())?;
    let path = records_path(records)?;
    let loaded = Records::load(&path)?;
    if let Some(warning) = &loaded.warning {
        eprintln!("warning: {warning}");
    }
    let mut book = loaded.records;
    let limit = session.laps as f64 * track.length / 5.0 + 60.0;
    let mut trial = Trial::new(track, params, player(session)?, session.seed, session.dt)?;
    let bar = progress_bar(session.laps as f64 * trial.world().track().length / 30.0);
    let results = trial.run(session.laps, limit, |t| bar.set_position(t.time() as u64));
    bar.finish_and_clear();
    let previous = book.best(&results.track, &results.car).map(|r| r.best_lap);
    let improved = results
        .best_lap
        .as_ref()
        .is_some_and(|lap| book.submit(&results.track, &results.car, lap.time, &lap.splits));
    if improved {
        book.save(&path)?;
    }
    if session.json {
        #[derive(serde::Serialize)]
        struct Out<'a> {
            #[serde(flatten)]
            results: &'a TrialResults,
            previous_record: Option<f64>,
            new_record: bool,
            records_file: String,
        }
        let out = Out {
            results: &results,
            previous_record: previous,
            new_record: improved,
            records_file: path.display().to_string(),
        };
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "{} — {}: time trial, {} laps",
            results.track,
            results.car,
            results.laps.len()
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
        match (improved, previous) {
            (true, Some(p)) => println!(
                "  new record! (was {}) saved to {}",
                time(Some(p)),
                path.display()
            ),
            (true, None) => println!("  first record, saved to {}", path.display()),
            (false, p) => println!("  record {}", time(p)),
        }
    }
    Ok(())
}
