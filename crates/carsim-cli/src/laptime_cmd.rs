//! `carsim laptime`: the autopilot's best flying lap beside a quasi-steady-state estimate of
//! what the car could do, written apart from the race code (`carsim_race::quasi_steady_lap`).

use std::path::Path;

use anyhow::Context;
use anyhow::Result;
use carsim_race::{PlayerDriver, Race, RaceConfig, quasi_steady_lap, quasi_steady_lap_on_line};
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

/// Runs `carsim laptime`.
/// The points of a TUM racing line (`x_m,y_m` lines, `#` comments).
fn racing_line(path: &Path) -> Result<Vec<(f64, f64)>> {
    let text = carsim_world::read_track_text(path)?;
    let mut points = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let values: Vec<f64> = line
            .split(',')
            .map(|v| v.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect::<Option<_>>()
            .filter(|v: &Vec<f64>| v.len() >= 2)
            .with_context(|| {
                format!(
                    "{}: line {}: not two numbers x_m,y_m",
                    path.display(),
                    k + 1
                )
            })?;
        points.push((values[0], values[1]));
    }
    if points.len() < 4 {
        anyhow::bail!(
            "{}: {} points; a racing line needs at least 4",
            path.display(),
            points.len()
        );
    }
    Ok(points)
}

pub fn run(track: &str, car: Option<&Path>, raceline: Option<&Path>, json: bool) -> Result<()> {
    let (track_data, _) = crate::tracks::load_with_text(track)?;
    let params = crate::car_report::load_params(car)?;
    let (estimate, line) = match raceline {
        Some(path) => (
            quasi_steady_lap_on_line(&racing_line(path)?, track_data.friction, &params),
            path.display().to_string(),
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
        track: track_data.name.clone(),
        car: params.name.clone(),
        length_m: track_data.length,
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
