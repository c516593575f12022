//! What the drift car does on a test track: a full-throttle launch, its top speed, 100–0 km/h
//! braking at the limit and with a full pedal, and the steady lateral acceleration on a
//! skidpad, each driven by a simple robot so that the figures compare with road tests.

use nalgebra::Vector2;

use super::DriftCar;
use crate::error::ParamsError;
use crate::input::Controls;
use crate::params::CarParams;
use crate::{Ground, math};

/// The step the reports drive at, s (the world's).
const DT: f64 = 0.01;

/// The drift car's road test.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DriftReport {
    /// 0–100 km/h at full throttle with the automatic gearbox, s.
    pub zero_to_100: f64,
    /// The rear tyres' largest slip ratio during that launch (negative: spinning).
    pub launch_rear_slip: f64,
    /// The largest share of the rear tyres' peak friction the launch used in 1st gear: near
    /// 1, the tyres, not the engine, set the pace.
    pub launch_grip_use: f64,
    /// Top speed on the flat, km/h.
    pub top_speed_kmh: f64,
    /// 100–0 km/h with the brake held just below where a wheel locks, m.
    pub braking_100_0: f64,
    /// The pedal that gives it, 0..1.
    pub threshold_pedal: f64,
    /// 100–0 km/h with a full pedal, m, and whether a wheel locked.
    pub full_pedal_braking: f64,
    /// Whether the full pedal locked a wheel.
    pub full_pedal_locks: bool,
    /// Steady lateral acceleration on the skidpad, in g.
    pub skidpad_g: f64,
    /// The skidpad's radius, m.
    pub skidpad_radius: f64,
}

/// Runs the road test.
///
/// # Errors
/// As [`DriftCar::new`]: invalid parameters, or no `[chassis]`.
pub fn drift_report(params: &CarParams) -> Result<DriftReport, ParamsError> {
    let car = DriftCar::new(params.clone())?;
    let (zero_to_100, launch_rear_slip, launch_grip_use) = launch(car.clone());
    let (threshold_pedal, braking_100_0) = threshold_braking(&car);
    let (full_pedal_braking, full_pedal_locks) = braking(car.clone(), 1.0);
    Ok(DriftReport {
        zero_to_100,
        launch_rear_slip,
        launch_grip_use,
        top_speed_kmh: top_speed(car.clone()) * 3.6,
        braking_100_0,
        threshold_pedal,
        full_pedal_braking,
        full_pedal_locks,
        skidpad_g: skidpad(car, SKIDPAD_RADIUS),
        skidpad_radius: SKIDPAD_RADIUS,
    })
}

/// The skidpad's radius, m (the usual road-test circle).
pub const SKIDPAD_RADIUS: f64 = 60.0;

/// Full throttle from rest: the time to 100 km/h, the rear tyres' largest spin and the
/// largest share of their peak friction used in 1st gear.
fn launch(mut car: DriftCar) -> (f64, f64, f64) {
    let peak = car.params().tyres.magic_formula.p_dx1;
    let (mut slip, mut grip_use): (f64, f64) = (0.0, 0.0);
    for _ in 0..3000 {
        car.step(DT, &Controls::full_throttle(), &Ground::flat());
        let rear = car.tyres().rear;
        slip = slip.min(rear.slip_ratio);
        if car.state().gear == crate::Gear::Forward(1) && rear.load > 0.0 {
            grip_use = grip_use.max(rear.longitudinal_force / (peak * rear.load));
        }
        if car.state().speed >= 100.0 / 3.6 {
            return (car.state().time, slip, grip_use);
        }
    }
    (f64::INFINITY, slip, grip_use)
}

/// Full throttle until the speed stops rising, m/s.
fn top_speed(mut car: DriftCar) -> f64 {
    let mut best: f64 = 0.0;
    let mut since_best = 0.0;
    while since_best < 20.0 && car.state().time < 600.0 {
        car.step(DT, &Controls::full_throttle(), &Ground::flat());
        if car.state().speed > best + 1e-3 {
            best = car.state().speed;
            since_best = 0.0;
        } else {
            since_best += DT;
        }
    }
    best
}

/// A car rolling straight at 100 km/h.
fn at_100(car: &DriftCar) -> DriftCar {
    let mut car = car.clone();
    car.set_gear(crate::Gear::Forward(4));
    car.set_velocity(100.0 / 3.6, 0.0);
    car
}

/// Braking from 100 km/h with the pedal held at `pedal`: the distance to a stop, m, and
/// whether a wheel locked (stopped turning while the car still moved).
fn braking(car: DriftCar, pedal: f64) -> (f64, bool) {
    let mut car = at_100(&car);
    car.set_inputs(crate::input::InputShaper {
        pedal_axis: -pedal,
        steer_axis: 0.0,
    });
    let controls = Controls {
        brake: pedal,
        analog: true,
        ..Controls::default()
    };
    let start = car.state().distance;
    let mut locked = false;
    for _ in 0..2000 {
        car.step(DT, &controls, &Ground::flat());
        let t = car.tyres();
        if car.state().speed > 2.0 && (t.omega_front == 0.0 || t.omega_rear == 0.0) {
            locked = true;
        }
        if car.state().speed <= 0.0 {
            break;
        }
    }
    (car.state().distance - start, locked)
}

/// The shortest stop from 100 km/h with no wheel locked, found by bisecting the pedal: the
/// pedal and the distance.
fn threshold_braking(car: &DriftCar) -> (f64, f64) {
    let (mut low, mut high) = (0.2, 1.0);
    if !braking(car.clone(), high).1 {
        return (high, braking(car.clone(), high).0);
    }
    for _ in 0..20 {
        let mid = 0.5 * (low + high);
        if braking(car.clone(), mid).1 {
            high = mid;
        } else {
            low = mid;
        }
    }
    (low, braking(car.clone(), low).0)
}

/// The steady lateral acceleration, in g, of a robot driving a circle of `radius` m at slowly
/// rising speed: the most v²/R it holds for 3 s within half a metre of the circle.
fn skidpad(mut car: DriftCar, radius: f64) -> f64 {
    // The circle's centre is to the car's left; the car starts on it at 30 km/h.
    let centre = Vector2::new(0.0, radius);
    car.set_gear(crate::Gear::Forward(2));
    car.set_velocity(30.0 / 3.6, 0.0);
    let l = car.params().body.wheelbase;
    let max_angle = car.params().steering.max_wheel_angle_deg.to_radians();
    let mut target = 30.0 / 3.6;
    let mut radius_integral = 0.0;
    let mut speed_integral = 0.0;
    let mut held = 0.0;
    let mut best: f64 = 0.0;
    for _ in 0..60_000 {
        let s = *car.state();
        let offset = s.position - centre;
        let distance = offset.norm();
        // Positive when the car is outside the circle.
        let error = distance - radius;
        // The heading along the circle (counter-clockwise) and the car's error from it.
        let tangent = math::atan2(offset.x, -offset.y);
        let heading_error = wrap(s.heading - tangent);
        radius_integral += error * DT;
        let curvature = 1.0 / radius + 0.02 * error + 0.004 * radius_integral - 0.1 * heading_error;
        let wheel_angle = math::atan(l * curvature);
        let steer = (wheel_angle / max_angle).clamp(-1.0, 1.0);
        let speed_error = target - s.speed;
        speed_integral = (speed_integral + speed_error * DT).clamp(-5.0, 5.0);
        let pedal = (0.5 * speed_error + 0.3 * speed_integral).clamp(-1.0, 1.0);
        let controls = Controls {
            throttle: pedal.max(0.0),
            brake: (-pedal).max(0.0),
            steer,
            analog: true,
            ..Controls::default()
        };
        car.step(DT, &controls, &Ground::flat());
        let s = car.state();
        let on_circle = error.abs() < 0.5 && (s.speed - target).abs() < 0.3;
        if on_circle {
            held += DT;
            if held >= 3.0 {
                best = best.max(s.speed * s.speed / radius);
            }
            target += 0.05 * DT;
        } else {
            held = 0.0;
            if best > 0.0 && error > 3.0 {
                break;
            }
        }
    }
    best / crate::forces::G
}

/// An angle in (−π, π].
fn wrap(angle: f64) -> f64 {
    crate::car::wrap_angle(angle)
}
