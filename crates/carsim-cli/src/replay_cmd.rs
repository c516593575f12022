//! `carsim replay`, `carsim plot` and `carsim compare`.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use carsim_telemetry::{Recording, Summary, Verdict, verify_file};

/// Summarises a recording, and with `verify` re-simulates it and checks it bit for bit
/// (streamed from the file: the memory does not grow with its length).
pub fn replay(path: &Path, check: bool, json: bool) -> Result<()> {
    if check {
        return verify_recording(path, json);
    }
    let summary = Summary::load(path)?;
    let steps = summary.steps();
    let m = &summary.meta;
    if json {
        let out = serde_json::json!({
            "file": path.display().to_string(),
            "mode": m.mode,
            "track": m.track,
            "car": m.car,
            "laps": m.laps,
            "seed": m.seed,
            "cars": summary.cars,
            "steps": if summary.is_ghost() { summary.inputs[0] } else { steps },
            "dt": m.dt,
            "physics_version": m.physics_version,
            "record_format": summary.format.map(|f| f.name()),
            "ghost": summary.is_ghost(),
            "warning": summary.cut_off,
        });
        return crate::json_out::print_object("recording", &out);
    }
    if let Some(cut_off) = &summary.cut_off {
        eprintln!("warning: {}: {cut_off}", path.display());
    }
    if summary.is_ghost() {
        println!(
            "{}: the ghost of {} with the {}: its best lap as {} steps of inputs of {} s \
             (a ghost holds no states: `carsim trial --ghost` races it), physics version {}",
            path.display(),
            crate::status::shown(&m.track),
            crate::status::shown(&m.car),
            summary.inputs[0],
            m.dt,
            m.physics_version
        );
        return Ok(());
    }
    let format = summary.format.map_or(String::new(), |f| format!(" in {f}"));
    println!(
        "{}: {} on {} with the {}, {}, seed {}, {}, {steps} steps of {} s{format}, physics \
         version {}",
        path.display(),
        crate::status::shown(&m.mode),
        crate::status::shown(&m.track),
        crate::status::shown(&m.car),
        crate::status::count(m.laps, "lap", "laps"),
        m.seed,
        crate::status::count(summary.cars as u64, "car", "cars"),
        m.dt,
        m.physics_version
    );
    Ok(())
}

fn verify_recording(path: &Path, json: bool) -> Result<()> {
    let verified = verify_file(path);
    // A ghost holds no states to compare: say what it is rather than "does not verify".
    let at_once = match &verified {
        Ok((Verdict::Mismatch { step, .. }, _)) => *step <= 1,
        Ok(_) => false,
        Err(_) => true,
    };
    if at_once && Summary::load(path).is_ok_and(|s| s.is_ghost()) {
        bail!(
            "{}: this is a ghost (a time trial's best lap, kept as inputs only), so it has no \
             states to verify; verify the trial's recording instead",
            path.display()
        );
    }
    let (verdict, cut_off) = verified?;
    if let Some(cut_off) = &cut_off {
        eprintln!("warning: {}: {cut_off}", path.display());
    }
    if json {
        crate::json_out::print_object("verdict", &verdict_json(path, &verdict))?;
    }
    match verdict {
        Verdict::Verified {
            steps,
            cars,
            laps,
            finished,
        } => {
            if !json {
                let stopped = match (finished, &cut_off) {
                    (true, _) => "",
                    (false, Some(_)) => " (the recording is cut off; verified up to the cut)",
                    (false, None) => {
                        " (the session was stopped before the finish; verified up to there)"
                    }
                };
                println!(
                    "{}: verified — {} of {} and {} re-simulated bit for bit{stopped}",
                    path.display(),
                    crate::status::count(steps, "step", "steps"),
                    crate::status::count(cars as u64, "car", "cars"),
                    crate::status::count(laps as u64, "lap time", "lap times"),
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

/// The verdict as a flat JSON object: its serialisation (`status` "verified", "mismatch" or
/// "other_physics_version", and that verdict's fields), with the file.
fn verdict_json(path: &Path, verdict: &Verdict) -> serde_json::Value {
    let mut json = serde_json::to_value(verdict).unwrap_or_default();
    if let Some(object) = json.as_object_mut() {
        object.insert("file".into(), path.display().to_string().into());
    }
    json
}

/// Refuses an output name that does not end in `.png`.
fn must_be_png(out: &Path) -> Result<()> {
    let png = out
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !png {
        return Err(crate::status::Usage(format!(
            "-o {}: the plot is a PNG, so its name must end in .png",
            out.display()
        ))
        .into());
    }
    Ok(())
}

/// Refuses a car the recording holds no states of, listing those it has.
fn must_have_car(path: &Path, rec: &Recording, car: usize, asked: &str) -> Result<()> {
    let cars: Vec<usize> = (0..rec.states.len())
        .filter(|&k| !rec.states[k].is_empty())
        .collect();
    if !cars.contains(&car) {
        let have = match (cars.first(), cars.last()) {
            (Some(a), Some(b)) if a == b => format!("only car {a}"),
            (Some(a), Some(b)) => format!("cars {a} to {b}"),
            _ => "no car states at all".to_owned(),
        };
        return Err(crate::status::Usage(format!("{asked}: {} has {have}", path.display())).into());
    }
    Ok(())
}

/// Plots one car of a recording to a PNG.
pub fn plot(path: &Path, car: usize, out: &Path) -> Result<()> {
    must_be_png(out)?;
    let rec = Recording::load(path)?;
    crate::status::warn_cut_off(path, &rec);
    must_have_car(path, &rec, car, &format!("--car {car}"))?;
    carsim_telemetry::plot::plot(&rec, car, out)?;
    crate::status!(
        "plotted car {car} of {} to {}",
        path.display(),
        out.display()
    );
    Ok(())
}

/// A lap as `compare` takes it: `FILE[:CAR[:LAP]]`. A name that is an existing file is taken
/// whole, so a file whose name holds colons still works.
fn lap_spec(spec: &str) -> (PathBuf, usize, Option<u32>) {
    if Path::new(spec).exists() {
        return (spec.into(), 0, None);
    }
    let parts: Vec<&str> = spec.rsplitn(3, ':').collect();
    if let [lap, car, file] = parts[..]
        && let (Ok(car), Ok(lap)) = (car.parse(), lap.parse())
    {
        return (file.into(), car, Some(lap));
    }
    match spec.rsplit_once(':') {
        Some((file, car)) if car.parse::<usize>().is_ok() => {
            (file.into(), car.parse().unwrap_or(0), None)
        }
        _ => (spec.into(), 0, None),
    }
}

/// The recording a `compare` lap names.
pub fn lap_file(spec: &str) -> PathBuf {
    lap_spec(spec).0
}

/// Loads one side of a comparison: the recording, its car, and its lap (the fastest if none
/// was asked for).
fn compare_side(spec: &str) -> Result<(PathBuf, Recording, usize, u32)> {
    let (path, car, lap) = lap_spec(spec);
    let rec = Recording::load(&path)?;
    crate::status::warn_cut_off(&path, &rec);
    must_have_car(&path, &rec, car, spec)?;
    let laps = carsim_telemetry::plot::completed_laps(&rec, car);
    let (Some(first), Some(last)) = (laps.first(), laps.last()) else {
        return Err(crate::status::Usage(format!(
            "{spec}: car {car} completed no lap in {}",
            path.display()
        ))
        .into());
    };
    let lap = match lap {
        Some(n) if laps.iter().any(|l| l.0 == n) => n,
        Some(n) => {
            return Err(crate::status::Usage(format!(
                "{spec}: car {car} completed laps {} to {} in {}; there is no lap {n}",
                first.0,
                last.0,
                path.display()
            ))
            .into());
        }
        None => laps
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(first.0, |l| l.0),
    };
    Ok((path, rec, car, lap))
}

/// Draws two laps against each other into one PNG.
pub fn compare(a: &str, b: &str, out: &Path) -> Result<()> {
    must_be_png(out)?;
    let (path_a, rec_a, car_a, lap_a) = compare_side(a)?;
    let (path_b, rec_b, car_b, lap_b) = compare_side(b)?;
    let label = |p: &Path| {
        p.file_name().map_or_else(
            || p.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        )
    };
    let (label_a, label_b) = (label(&path_a), label(&path_b));
    let side = |recording, label, car, lap| carsim_telemetry::plot::LapChoice {
        recording,
        label,
        car,
        lap,
    };
    carsim_telemetry::plot::compare(
        &side(&rec_a, &label_a, car_a, lap_a),
        &side(&rec_b, &label_b, car_b, lap_b),
        out,
    )?;
    crate::status!(
        "compared lap {lap_b} of car {car_b} in {} with lap {lap_a} of car {car_a} in {} in {}",
        path_b.display(),
        path_a.display(),
        out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lap_is_named_file_car_lap_with_the_last_two_optional() {
        let spec = |s| lap_spec(s);
        assert_eq!(spec("a.mcap"), ("a.mcap".into(), 0, None));
        assert_eq!(spec("a.mcap:2"), ("a.mcap".into(), 2, None));
        assert_eq!(spec("a.mcap:2:3"), ("a.mcap".into(), 2, Some(3)));
        assert_eq!(
            spec("dir:x/a.mcap:1:2"),
            ("dir:x/a.mcap".into(), 1, Some(2))
        );
        assert_eq!(spec("dir:x/a.mcap:1"), ("dir:x/a.mcap".into(), 1, None));
        assert_eq!(spec("a.mcap:x"), ("a.mcap:x".into(), 0, None));
    }
}
