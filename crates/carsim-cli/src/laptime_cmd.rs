//! `carsim laptime`: the autopilot's best flying lap beside a quasi-steady-state estimate of
//! what the car could do, written apart from the race code (`carsim_race::laptime::quasi_steady_lap`).

use std::path::Path;

use anyhow::Result;
use carsim_race::{
    PlayerDriver, Race, RaceConfig,
    laptime::{quasi_steady_lap, quasi_steady_lap_on_line},
};
use serde::Serialize;

/// Laps the autopilot drives; the best of them, a flying lap, is reported.
const LAPS: u32 = 3;

#[derive(Serialize)]
struct LapTimes {
    track: String,
    car: String,
    length_m: f64,
    /// What the estimate follows: `centre line` or the racing line's file.
    line: String,
    estimate_s: f64,
    estimate_top_speed_kmh: f64,
    estimate_min_speed_kmh: f64,
    autopilot_best_lap_s: Option<f64>,
    /// How much slower the autopilot is than the estimate, %.
    gap_percent: Option<f64>,
}

/// A m:ss.sss time.
fn clock(t: f64) -> String {
    let minutes = (t / 60.0).floor();
    format!("{}:{:06.3}", minutes as u64, t - 60.0 * minutes)
}

/// A racing line's points (x, y, m) and where it came from, in words.
type RacingLine = (Vec<(f64, f64)>, String);

/// The racing line to estimate along: the file given, else a bundled circuit's own.
fn racing_line(track: &str, file: Option<&Path>) -> Result<Option<RacingLine>> {
    if let Some(path) = file {
        let text = carsim_world::track::read_track_text(path)?;
        let origin = path.display().to_string();
        return Ok(Some((
            carsim_world::track::parse_racing_line(&text, &origin)?,
            origin,
        )));
    }
    let Some(circuit) = carsim_world::track::bundled_circuit(track) else {
        return Ok(None);
    };
    let line =
        carsim_world::track::parse_racing_line(circuit.racing_line, circuit.racing_line_origin)?;
    Ok(Some((line, "TUM racing line".to_owned())))
}

/// Runs `carsim laptime`.
pub fn run(track: &str, car: Option<&Path>, raceline: Option<&Path>, json: bool) -> Result<()> {
    let (track_data, _) = crate::tracks::load_with_text(track)?;
    let params = crate::car_report::load_params(car)?;
    let (estimate, line) = match racing_line(track, raceline)? {
        Some((points, origin)) => (
            quasi_steady_lap_on_line(&points, track_data.friction(), &params),
            origin,
        ),
        None => (
            quasi_steady_lap(&track_data, &params),
            "centre line".to_owned(),
        ),
    };
    let config = RaceConfig::default()
        .with_laps(LAPS)
        .with_opponents(0)
        .with_player(PlayerDriver::Autopilot { skill: 1.0 });
    let mut race = Race::new(track_data.clone(), params.clone(), config)?;
    let results = race.run(|_| {});
    let best = results.rows.first().and_then(|r| r.best_lap);
    let report = LapTimes {
        track: track_data.name().to_owned(),
        car: params.name.clone(),
        length_m: track_data.length(),
        line,
        estimate_s: estimate.lap_time,
        estimate_top_speed_kmh: estimate.top_speed * 3.6,
        estimate_min_speed_kmh: estimate.min_speed * 3.6,
        autopilot_best_lap_s: best,
        gap_percent: best.map(|b| 100.0 * (b / estimate.lap_time - 1.0)),
    };
    if json {
        return crate::json_out::print_object("laptime", &report);
    }
    println!(
        "{} ({:.0} m) with the {}",
        report.track, report.length_m, report.car
    );
    println!(
        "  estimate along the {} (quasi-steady, grip-limited corners): {}  top {:.0} km/h, \
         slowest corner {:.0} km/h",
        report.line,
        clock(report.estimate_s),
        report.estimate_top_speed_kmh,
        report.estimate_min_speed_kmh
    );
    match (report.autopilot_best_lap_s, report.gap_percent) {
        (Some(best), Some(gap)) => println!(
            "  autopilot's best of {LAPS} laps:                  {}  {gap:+.1} %",
            clock(best)
        ),
        _ => println!("  autopilot: no lap completed"),
    }
    Ok(())
}
