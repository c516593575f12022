//! Helpers shared by the physics tests. The reference values are typed from
//! `shared/reference/boxster-s.md`, not read from the code.
#![allow(dead_code)]

use carsim_core::{Car, CarParams, Controls, Gear, Ground, Transmission, input::InputShaper};

pub const MASS: f64 = 1393.0;
pub const AREA: f64 = 1.94;
pub const CD: f64 = 0.31;
pub const RHO: f64 = 1.2;
pub const RW: f64 = 0.3186;
pub const RATIOS: [f64; 6] = [3.82, 2.20, 1.52, 1.22, 1.02, 0.84];
pub const FINAL: f64 = 3.44;
pub const MU_R: f64 = 0.015;
pub const G: f64 = 9.81;

/// The book's torque curve, written out again.
pub fn torque(rpm: f64) -> f64 {
    if rpm <= 1000.0 {
        220.0
    } else if rpm < 4600.0 {
        0.025 * rpm + 195.0
    } else {
        -0.032 * rpm + 457.2
    }
}

/// Ω_e = 60·g_k·G·v/(2π·r_w).
pub fn rpm(speed: f64, ratio: f64) -> f64 {
    60.0 * ratio * FINAL * speed / (2.0 * std::f64::consts::PI * RW)
}

/// Drag ½·C_D·ρ·A·v², N.
pub fn drag(speed: f64) -> f64 {
    0.5 * CD * RHO * AREA * speed * speed
}

/// A manual-gearbox car in `gear` at `speed` m/s with the pedal axis already at `pedal`.
pub fn car_at(speed: f64, gear: u8, pedal: f64, traction: bool) -> Car {
    let mut params = CarParams::boxster_s();
    params.drivetrain.traction_limit = traction;
    let mut car = Car::new(params)
        .unwrap()
        .with_transmission(Transmission::Manual);
    car.set_gear(Gear::Forward(gear));
    car.set_velocity(speed, 0.0);
    car.set_inputs(InputShaper {
        pedal_axis: pedal,
        steer_axis: 0.0,
    });
    car
}

/// Mean forward acceleration over one very short step.
pub fn instant_acceleration(car: &mut Car, controls: &Controls, ground: &Ground) -> f64 {
    let v0 = car.state().speed;
    let dt = 1e-5;
    car.step(dt, controls, ground);
    (car.state().speed - v0) / dt
}

/// Runs `seconds` of the same controls.
pub fn run(car: &mut Car, seconds: f64, dt: f64, controls: &Controls, ground: &Ground) {
    let steps = (seconds / dt).round() as usize;
    for _ in 0..steps {
        car.step(dt, controls, ground);
    }
}
