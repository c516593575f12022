//! `carsim car`: the car's specification and dyno report.

use std::path::Path;

use anyhow::{Context, Result};
use carsim_core::drift::{DriftReport, drift_report};
use carsim_core::dyno::{DynoReport, DynoSetup, dyno_report};
use carsim_core::{CarModel, CarParams, Transmission};
use serde::Serialize;

/// Loads car parameters from a TOML file, or the bundled Boxster S.
pub fn load_params(path: Option<&Path>) -> Result<CarParams> {
    let Some(path) = path else {
        return Ok(CarParams::boxster_s());
    };
    let bytes = carsim_files::read_bounded(path, carsim_core::params::MAX_PARAMS_TEXT_BYTES as u64)
        .with_context(|| format!("cannot read car file {}", path.display()))?;
    let text = String::from_utf8(bytes)
        .with_context(|| format!("car file {}: not UTF-8 text", path.display()))?;
    Ok(CarParams::from_toml_str(
        &text,
        &path.display().to_string(),
    )?)
}

#[derive(Serialize)]
struct CarJson<'a> {
    params: &'a CarParams,
    dyno: &'a [DynoReport],
}

#[derive(Serialize)]
struct RoadTestJson<'a> {
    params: &'a CarParams,
    road_test: &'a DriftReport,
}

/// Prints the car's report: for the seed's model every dyno setup, for the tyre model its
/// road test. `model` overrides the car file's.
pub fn run(params_path: Option<&Path>, model: Option<CarModel>, json: bool) -> Result<()> {
    let mut params = load_params(params_path)?;
    if let Some(model) = model {
        params.model = model;
    }
    if params.model == CarModel::Std {
        let origin =
            params_path.map_or_else(|| "the Boxster S".to_owned(), |p| p.display().to_string());
        let report = drift_report(&params)
            .with_context(|| format!("{origin}: no road test of the tyre model"))?;
        if json {
            crate::json_out::print_object(
                "car",
                &RoadTestJson {
                    params: &params,
                    road_test: &report,
                },
            )?;
        } else {
            print_spec(&params);
            print_road_test(&report);
        }
        return Ok(());
    }
    let mut reports = Vec::new();
    for transmission in [Transmission::Automatic, Transmission::Manual] {
        for traction_limit in [true, false] {
            reports.push(dyno_report(
                &params,
                DynoSetup {
                    transmission,
                    traction_limit,
                },
            )?);
        }
    }
    if json {
        crate::json_out::print_object(
            "car",
            &CarJson {
                params: &params,
                dyno: &reports,
            },
        )?;
    } else {
        print_spec(&params);
        for report in &reports {
            print_report(report);
        }
    }
    Ok(())
}

fn print_spec(p: &CarParams) {
    let b = &p.body;
    println!("{}", crate::status::shown(&p.name));
    println!(
        "  mass {:.0} kg, C_D {:.2}, frontal area {:.2} m², wheelbase {:.2} m",
        b.mass, b.drag_coefficient, b.frontal_area, b.wheelbase
    );
    println!(
        "  engine: idle {:.0} rpm, redline {:.0} rpm, torque curve {}",
        p.engine.idle_rpm,
        p.engine.redline_rpm,
        p.engine
            .torque_curve
            .iter()
            .map(|s| format!("[≥{:.0} rpm: {}·Ω + {}]", s.from_rpm, s.b, s.d))
            .collect::<Vec<_>>()
            .join(" ")
    );
    let ratios: Vec<String> = p
        .drivetrain
        .gear_ratios
        .iter()
        .map(|r| format!("{r}"))
        .collect();
    println!(
        "  gears {} (R {}), final drive {}, wheel radius {} m",
        ratios.join(" / "),
        p.drivetrain.reverse_ratio,
        p.drivetrain.final_drive,
        p.tyres.wheel_radius
    );
    println!(
        "  tyres μ_s {} μ_k {} μ_r {}, brakes {} m/s²",
        p.tyres.static_friction,
        p.tyres.kinetic_friction,
        p.tyres.rolling_friction,
        p.brakes.deceleration
    );
}

fn opt(value: Option<f64>, decimals: usize, unit: &str) -> String {
    value.map_or_else(|| "—".to_owned(), |v| format!("{v:.decimals$} {unit}"))
}

fn print_report(r: &DynoReport) {
    let mode = match r.setup.transmission {
        Transmission::Automatic => "automatic gearbox",
        Transmission::Manual => "manual, shifting at the redline",
    };
    let traction = if r.setup.traction_limit {
        "traction limit on"
    } else {
        "traction limit off (book)"
    };
    println!("\nDyno: {mode}, {traction}");
    println!("  0–100 km/h          {}", opt(r.zero_to_100_s, 2, "s"));
    println!("  0–200 km/h          {}", opt(r.zero_to_200_s, 2, "s"));
    println!(
        "  quarter mile        {} at {}",
        opt(r.quarter_mile_s, 2, "s"),
        opt(r.quarter_mile_trap_kmh, 1, "km/h")
    );
    println!(
        "  top speed           {:.1} km/h in gear {} at {:.0} rpm",
        r.top_speed_kmh, r.top_speed_gear, r.top_speed_rpm
    );
    let per_gear: Vec<String> = r
        .gear_top_speeds
        .iter()
        .map(|g| {
            format!(
                "{}: {:.0}{}",
                g.gear,
                g.speed_kmh,
                if g.redline_limited { "" } else { " (drag)" }
            )
        })
        .collect();
    println!("  max speed per gear  {} km/h", per_gear.join(", "));
    println!(
        "  coast 100→50 km/h   {} over {}",
        opt(r.coast_100_50_s, 1, "s"),
        opt(r.coast_100_50_m, 0, "m")
    );
    println!("  braking 100→0 km/h  {}", opt(r.braking_100_0_m, 1, "m"));
    let shifts: Vec<String> = r
        .shift_points
        .iter()
        .map(|s| {
            format!(
                "{}→{} at {:.0} km/h / {:.0} rpm",
                s.from, s.to, s.speed_kmh, s.rpm
            )
        })
        .collect();
    println!("  shift points        {}", shifts.join("; "));
}

fn print_road_test(r: &DriftReport) {
    println!("\nRoad test: the tyre model (std), automatic gearbox");
    println!(
        "  0–100 km/h          {:.2} s (the rear tyres at up to {:.0} % of their grip, slip ratio {:.2})",
        r.zero_to_100,
        r.launch_grip_use * 100.0,
        r.launch_rear_slip
    );
    println!("  top speed           {:.1} km/h", r.top_speed_kmh);
    println!(
        "  braking 100→0 km/h  {:.1} m at the limit (pedal {:.0} %), {:.1} m with a full pedal{}",
        r.braking_100_0,
        r.threshold_pedal * 100.0,
        r.full_pedal_braking,
        if r.full_pedal_locks {
            ", wheels locked"
        } else {
            ""
        }
    );
    println!(
        "  skidpad             {:.2} g on a {:.0} m circle",
        r.skidpad_g, r.skidpad_radius
    );
}
