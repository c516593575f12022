//! A dyno report: straight-line performance figures found by simulating the car on flat ground.

use serde::Serialize;

use crate::car::{Car, Ground};
use crate::gearbox::{Gear, Transmission};
use crate::input::Controls;
use crate::params::CarParams;

/// Integration step of the dyno runs, s.
pub const DYNO_STEP: f64 = 0.005;
/// A quarter mile, m.
pub const QUARTER_MILE: f64 = 402.336;
/// Longest full-throttle run, s.
const MAX_RUN_TIME: f64 = 300.0;

/// How the dyno drives the car.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct DynoSetup {
    /// Automatic gearbox, or manual shifting at the redline.
    pub transmission: Transmission,
    /// Whether the traction limit is on.
    pub traction_limit: bool,
}

/// A gear change of the full-throttle run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ShiftPoint {
    /// Gear before.
    pub from: Gear,
    /// Gear after.
    pub to: Gear,
    /// Road speed, km/h.
    pub speed_kmh: f64,
    /// Engine speed just before the shift, rpm.
    pub rpm: f64,
    /// Time since the start, s.
    pub time: f64,
}

/// The highest speed reachable in one gear held at full throttle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GearTopSpeed {
    /// The gear.
    pub gear: u8,
    /// Speed, km/h.
    pub speed_kmh: f64,
    /// Engine speed there, rpm.
    pub rpm: f64,
    /// True if the redline limits it, false if drag does.
    pub redline_limited: bool,
}

/// The figures of one dyno setup.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DynoReport {
    /// How the car was driven.
    pub setup: DynoSetup,
    /// 0–100 km/h, s.
    pub zero_to_100_s: Option<f64>,
    /// 0–200 km/h, s.
    pub zero_to_200_s: Option<f64>,
    /// Quarter-mile time from standstill, s.
    pub quarter_mile_s: Option<f64>,
    /// Speed at the end of the quarter mile, km/h.
    pub quarter_mile_trap_kmh: Option<f64>,
    /// Top speed of the full-throttle run, km/h.
    pub top_speed_kmh: f64,
    /// Gear at top speed.
    pub top_speed_gear: Gear,
    /// Engine speed at top speed, rpm.
    pub top_speed_rpm: f64,
    /// Highest speed in each gear.
    pub gear_top_speeds: Vec<GearTopSpeed>,
    /// Coasting (no throttle, no brake) from 100 to 50 km/h: time, s.
    pub coast_100_50_s: Option<f64>,
    /// Coasting from 100 to 50 km/h: distance, m.
    pub coast_100_50_m: Option<f64>,
    /// Full brake from 100 km/h to a stop (the pedal weighted as a driver's): distance, m.
    pub braking_100_0_m: Option<f64>,
    /// The gear changes of the full-throttle run.
    pub shift_points: Vec<ShiftPoint>,
}

/// Time or distance at which a rising quantity crosses `level`, interpolated inside the step.
fn crossing(level: f64, before: (f64, f64), after: (f64, f64)) -> f64 {
    let (x0, q0) = before;
    let (x1, q1) = after;
    if q1 == q0 {
        x1
    } else {
        x0 + (x1 - x0) * (level - q0) / (q1 - q0)
    }
}

/// Runs every figure for one setup. `params` must be valid.
///
/// # Errors
/// Impossible parameters, as [`crate::CarParams::validate`] finds them.
pub fn dyno_report(params: &CarParams, setup: DynoSetup) -> Result<DynoReport, crate::ParamsError> {
    let mut params = params.clone();
    params.drivetrain.traction_limit = setup.traction_limit;
    let fresh = || Car::new(params.clone()).map(|car| car.with_transmission(setup.transmission));

    let mut report = full_throttle_run(fresh()?, setup);
    report.gear_top_speeds = (1..=params.drivetrain.gear_ratios.len() as u8)
        .map(|gear| gear_top_speed(fresh(), gear))
        .collect::<Result<_, _>>()?;
    let (coast_s, coast_m) = slow_down(fresh()?, &Controls::default(), 50.0);
    report.coast_100_50_s = coast_s;
    report.coast_100_50_m = coast_m;
    report.braking_100_0_m = slow_down(fresh()?, &Controls::full_brake(), 0.0).1;
    Ok(report)
}

fn full_throttle_run(mut car: Car, setup: DynoSetup) -> DynoReport {
    let flat = Ground::flat();
    let top_gear = car.params().drivetrain.gear_ratios.len() as u8;
    let redline = car.params().engine.redline_rpm;
    let mut report = DynoReport {
        setup,
        zero_to_100_s: None,
        zero_to_200_s: None,
        quarter_mile_s: None,
        quarter_mile_trap_kmh: None,
        top_speed_kmh: 0.0,
        top_speed_gear: car.state().gear,
        top_speed_rpm: 0.0,
        gear_top_speeds: Vec::new(),
        coast_100_50_s: None,
        coast_100_50_m: None,
        braking_100_0_m: None,
        shift_points: Vec::new(),
    };
    let mut steady_for = 0.0;
    while car.state().time < MAX_RUN_TIME && steady_for < 2.0 {
        let before = *car.state();
        let mut controls = Controls::full_throttle();
        if setup.transmission == Transmission::Manual {
            // Shift at the redline, as the book's straight-line runs do.
            controls.shift_up =
                before.rpm >= redline * 0.995 && before.gear != Gear::Forward(top_gear);
        }
        let outcome = car.step(DYNO_STEP, &controls, &flat);
        let after = *car.state();
        if let Some(shift) = outcome.shift {
            report.shift_points.push(ShiftPoint {
                from: shift.from,
                to: shift.to,
                speed_kmh: before.speed * 3.6,
                rpm: shift.rpm_before,
                time: before.time,
            });
        }
        let kmh = |s: &crate::CarState| s.speed * 3.6;
        for (level, slot) in [
            (100.0, &mut report.zero_to_100_s),
            (200.0, &mut report.zero_to_200_s),
        ] {
            if slot.is_none() && kmh(&after) >= level {
                *slot = Some(crossing(
                    level,
                    (before.time, kmh(&before)),
                    (after.time, kmh(&after)),
                ));
            }
        }
        if report.quarter_mile_s.is_none() && after.distance >= QUARTER_MILE {
            let span = (before.distance, after.distance);
            report.quarter_mile_s = Some(crossing(
                QUARTER_MILE,
                (before.time, span.0),
                (after.time, span.1),
            ));
            report.quarter_mile_trap_kmh = Some(crossing(
                QUARTER_MILE,
                (kmh(&before), span.0),
                (kmh(&after), span.1),
            ));
        }
        steady_for = if after.time > 10.0 && after.acceleration.abs() < 1e-3 {
            steady_for + DYNO_STEP
        } else {
            0.0
        };
    }
    let end = car.state();
    report.top_speed_kmh = end.speed * 3.6;
    report.top_speed_gear = end.gear;
    report.top_speed_rpm = end.rpm;
    report
}

fn gear_top_speed(
    car: Result<Car, crate::ParamsError>,
    gear: u8,
) -> Result<GearTopSpeed, crate::ParamsError> {
    let mut car = car?.with_transmission(Transmission::Manual);
    car.set_gear(Gear::Forward(gear));
    let redline = car.params().engine.redline_rpm;
    let mut steady_for = 0.0;
    while car.state().time < MAX_RUN_TIME && steady_for < 1.0 {
        car.step(DYNO_STEP, &Controls::full_throttle(), &Ground::flat());
        steady_for = if car.state().acceleration.abs() < 1e-3 && car.state().time > 1.0 {
            steady_for + DYNO_STEP
        } else {
            0.0
        };
    }
    let s = car.state();
    Ok(GearTopSpeed {
        gear,
        speed_kmh: s.speed * 3.6,
        rpm: s.rpm,
        redline_limited: s.rpm >= redline,
    })
}

/// From 100 km/h with `controls` until `target_kmh`: (time, distance), interpolated.
fn slow_down(mut car: Car, controls: &Controls, target_kmh: f64) -> (Option<f64>, Option<f64>) {
    car.set_velocity(100.0 / 3.6, 0.0);
    if car.transmission() == Transmission::Manual {
        car.set_gear(Gear::Forward(
            car.params().drivetrain.gear_ratios.len() as u8
        ));
    }
    let target = target_kmh / 3.6;
    while car.state().time < MAX_RUN_TIME {
        let before = *car.state();
        car.step(DYNO_STEP, controls, &Ground::flat());
        let after = *car.state();
        if after.speed <= target {
            // Speeds fall, so interpolate on the negated speed.
            let t = crossing(
                -target,
                (before.time, -before.speed),
                (after.time, -after.speed),
            );
            let d = crossing(
                -target,
                (before.distance, -before.speed),
                (after.distance, -after.speed),
            );
            return (Some(t), Some(d));
        }
    }
    (None, None)
}
