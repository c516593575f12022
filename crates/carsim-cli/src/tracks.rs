//! `carsim tracks`, and loading a track by name or path.

use anyhow::Result;
use carsim_world::Track;
use serde::Serialize;

/// A bundled track by name, or a track file by path.
pub fn load(name_or_path: &str) -> Result<Track> {
    Ok(load_with_text(name_or_path)?.0)
}

/// The same, with the track file's text (recordings keep it to re-simulate the run).
pub fn load_with_text(name_or_path: &str) -> Result<(Track, String)> {
    Ok(carsim_world::load_track(name_or_path)?)
}

#[derive(Serialize)]
struct TrackInfo {
    name: &'static str,
    title: String,
    description: String,
    length_m: f64,
    elevation_min_m: f64,
    elevation_max_m: f64,
    max_grade_percent: f64,
    checkpoints: usize,
    grid_slots: usize,
}

/// Lists the bundled tracks.
pub fn list(json: bool) -> Result<()> {
    let mut infos = Vec::new();
    for name in carsim_world::bundled_names() {
        let t = load(name)?;
        infos.push(TrackInfo {
            name,
            title: t.name.clone(),
            description: t.description.clone(),
            length_m: t.length,
            // Adding +0.0 turns a −0.0 into 0.0 for printing.
            elevation_min_m: t.elevation_range.0 + 0.0,
            elevation_max_m: t.elevation_range.1,
            max_grade_percent: 100.0
                * t.samples
                    .iter()
                    .map(|s| s.slope.tan().abs())
                    .fold(0.0, f64::max),
            checkpoints: t.gates.len(),
            grid_slots: t.grid.len(),
        });
    }
    if json {
        crate::json_out::print_list("tracks", "tracks", &infos)?;
        return Ok(());
    }
    println!(
        "{:<9} {:<14} {:>8} {:>15} {:>9}  description",
        "name", "title", "length", "elevation", "grade"
    );
    for i in &infos {
        let default = if i.name == carsim_world::DEFAULT_TRACK {
            " (default)"
        } else {
            ""
        };
        println!(
            "{:<9} {:<14} {:>6.0} m {:>5.1}–{:<5.1} m {:>7.1} %  {}{default}",
            i.name,
            i.title,
            i.length_m,
            i.elevation_min_m,
            i.elevation_max_m,
            i.max_grade_percent,
            i.description
        );
    }
    Ok(())
}
