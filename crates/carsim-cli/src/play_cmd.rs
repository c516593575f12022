//! `carsim play`: the game in a window (carsim-app), and what it did printed when it closes.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use carsim_app::{PlayOptions, PlayReport};

/// The flags of `carsim play`, parsed.
pub struct PlayArgs {
    /// Options passed to the game.
    pub options: PlayOptions,
    /// Where to write the JSON report (the window benchmark and tests read it).
    pub report: Option<PathBuf>,
}

/// Plays until the window closes, then prints what was recorded and kept.
pub fn run(args: PlayArgs) -> Result<()> {
    match args.options.live {
        // Each session picks its own free port, and the game names it as the session starts.
        Some(0) => crate::status!(
            "each race and trial is served live on a free port, named when it starts: in \
             Foxglove, Open connection → Foxglove WebSocket"
        ),
        Some(port) => crate::status!(
            "each race and trial is served live on ws://127.0.0.1:{port} while it runs: in \
             Foxglove, Open connection → Foxglove WebSocket"
        ),
        None => {}
    }
    let report = carsim_app::run(args.options)?;
    print_report(&report);
    if let Some(path) = &args.report {
        write_report(path, &report)?;
    }
    Ok(())
}

fn print_report(report: &PlayReport) {
    for session in &report.sessions {
        let mut line = format!(
            "{} on {}: {} laps, {:.0} m in {} steps",
            session.mode, session.track, session.laps, session.distance, session.steps
        );
        if let Some(recording) = &session.recording {
            line.push_str(&format!("; recorded to {recording}"));
        }
        if let Some((records, true)) = &session.record {
            line.push_str(&format!("; a new best lap kept in {records}"));
        }
        eprintln!("{line}");
        for problem in &session.problems {
            eprintln!("  {problem}");
        }
    }
    if report.racing_frames > 0 {
        eprintln!(
            "{} frames while racing at {:.1} FPS on {}",
            report.racing_frames,
            report.racing_fps,
            report.adapter.as_deref().unwrap_or("an unknown adapter")
        );
        eprintln!(
            "quality {}: render scale {:.2} at the end (motion blur {}, sun shadows {}, ground texture {}), {:.2} at the lowest",
            report.quality,
            report.render_scale,
            if report.motion_blur { "on" } else { "off" },
            if report.sun_shadows { "on" } else { "off" },
            if report.ground_texture { "on" } else { "off" },
            report.lowest_render_scale
        );
        if let Some(t) = &report.racing_frame_times {
            eprintln!(
                "frame times while racing: median {:.1} ms, 95th percentile {:.1} ms, 99th {:.1} ms, longest {:.1} ms",
                t.median_ms, t.p95_ms, t.p99_ms, t.longest_ms
            );
        }
    }
}

fn write_report(path: &Path, report: &PlayReport) -> Result<()> {
    let text = serde_json::to_string_pretty(report).context("the play report")?;
    carsim_files::write_atomically(path, text.as_bytes())
        .with_context(|| format!("{}: cannot write the play report", path.display()))
}
