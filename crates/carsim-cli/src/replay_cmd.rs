//! `carsim replay` and `carsim plot`.

use std::path::Path;

use anyhow::{Result, bail};
use carsim_telemetry::{Recording, Verdict, verify};

/// Summarises a recording, and with `verify` re-simulates it and checks it bit for bit.
pub fn replay(path: &Path, check: bool, json: bool) -> Result<()> {
    let rec = Recording::load(path)?;
    let steps = rec.states.iter().map(Vec::len).max().unwrap_or(0);
    if !check {
        let m = &rec.meta;
        println!(
            "{}: {} on {} with the {}, {} laps, seed {}, {} cars, {steps} steps of {} s, physics version {}",
            path.display(),
            m.mode,
            m.track,
            m.car,
            m.laps,
            m.seed,
            rec.states.len(),
            m.dt,
            m.physics_version
        );
        return Ok(());
    }
    let verdict = verify(&rec)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&verdict)?);
    }
    match verdict {
        Verdict::Verified {
            steps,
            cars,
            laps,
            finished,
        } => {
            if !json {
                let stopped = if finished {
                    ""
                } else {
                    " (the session was stopped before the finish; verified up to there)"
                };
                println!(
                    "{}: verified — {steps} steps of {cars} cars and {laps} lap times re-simulated bit for bit{stopped}",
                    path.display()
                );
            }
            Ok(())
        }
        Verdict::Mismatch { step, detail } => bail!(
            "{}: does not verify: first difference at step {step}: {detail}",
            path.display()
        ),
        Verdict::OtherPhysicsVersion { recorded, current } => {
            Err(crate::status::OtherPhysicsVersion(format!(
                "{}: recorded with physics version {recorded}; this carsim has physics version {current}, so it cannot be re-simulated here (this is not a mismatch)",
                path.display()
            ))
            .into())
        }
    }
}

/// Plots one car of a recording to a PNG.
pub fn plot(path: &Path, car: usize, out: &Path) -> Result<()> {
    let rec = Recording::load(path)?;
    carsim_telemetry::plot(&rec, car, out)?;
    crate::status!(
        "plotted car {car} of {} to {}",
        path.display(),
        out.display()
    );
    Ok(())
}
