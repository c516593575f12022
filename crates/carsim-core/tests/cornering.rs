//! Cornering: turn radius, yaw rate, the seed's lateral force, the slide model and the cost of
//! turning on acceleration.

// Reference values come from the platform's own functions, independently of carsim's math.
#![allow(clippy::disallowed_methods)]

mod common;

use carsim_core::{Car, CarParams, Controls, Ground, forces, input::InputShaper};
use common::*;

const WHEELBASE: f64 = 2.43;
const MU_K: f64 = 0.8;

fn steered_car(speed: f64, steer_axis: f64) -> Car {
    let mut car = car_at(speed, 3, 0.0, true);
    car.set_inputs(InputShaper {
        pedal_axis: 0.0,
        steer_axis,
    });
    car
}

fn hold_steer(car: &mut Car, steer: f64, throttle: f64, seconds: f64) {
    let controls = Controls {
        steer,
        throttle,
        ..Controls::default()
    };
    run(car, seconds, 0.01, &controls, &Ground::flat());
}

#[test]
fn the_seeds_formulas_for_radius_and_lateral_force() {
    let delta = 10_f64.to_radians();
    let r = WHEELBASE / delta.sin(); // ≈ 13.99 m
    assert!((forces::turn_radius(WHEELBASE, delta) - r).abs() < 1e-12);
    assert!((r - 13.994).abs() < 1e-3);
    // At 15 m/s: m·v²/r − μ_k·m·g ≈ 1393·225/13.994 − 0.8·1393·9.81 ≈ 22397 − 10932 = 11465 N.
    let f = forces::lateral_force(MASS, 15.0, r, MU_K, 0.0);
    assert!((f - (MASS * 225.0 / r - MU_K * MASS * G)).abs() < 1e-6);
    assert!((f - 11465.0).abs() < 5.0, "{f}");
}

#[test]
fn in_grip_the_yaw_rate_is_speed_over_turn_radius() {
    // δ = 0.2·30° = 6°: r_c ≈ 23.25 m; at 10 m/s v²/r ≈ 4.3 m/s², below the grip μ_k·g ≈ 7.85.
    let mut car = steered_car(10.0, 0.2);
    hold_steer(&mut car, 0.2, 0.0, 3.0);
    let s = car.state();
    let r = WHEELBASE / 6_f64.to_radians().sin();
    assert!(
        (s.yaw_rate - s.speed / r).abs() < 1e-9,
        "{} vs {}",
        s.yaw_rate,
        s.speed / r
    );
    assert!(!s.sliding);
    assert!(
        s.lateral_slip.abs() < 1e-6,
        "grip leaves no sideways speed: {}",
        s.lateral_slip
    );
}

#[test]
fn beyond_the_grip_the_car_slides_outward_steadily_and_loses_speed() {
    let grip = MU_K * G;
    let mut sliding = steered_car(30.0, 0.5);
    let mut straight = steered_car(30.0, 0.0);
    for _ in 0..200 {
        sliding.step(
            0.01,
            &Controls {
                steer: 0.5,
                ..Controls::default()
            },
            &Ground::flat(),
        );
        straight.step(0.01, &Controls::default(), &Ground::flat());
        let s = sliding.state();
        // The seed's lateral force is positive: the tyres cannot hold r_c.
        let r = WHEELBASE / s.wheel_angle.sin();
        assert!(forces::lateral_force(MASS, s.speed, r, MU_K, 0.0) > 0.0);
        assert!(s.sliding);
        // The heading turns at most 15 % faster than the grip-limited path: no spin.
        assert!(
            s.yaw_rate.abs() <= 1.15 * grip / s.speed.abs() + 1e-9,
            "yaw {}",
            s.yaw_rate
        );
        assert!(
            s.lateral_slip <= 0.0,
            "a left turn slides to the right: {}",
            s.lateral_slip
        );
    }
    // At least the cornering drag of the saturated front tyres, μ_k·g·(1 − 0.54)·sin δ, over 2 s.
    let cornering_drag = grip * (1.0 - 0.54) * 15_f64.to_radians().sin();
    let scrub = straight.state().speed - sliding.state().ground_speed();
    assert!(
        scrub > 0.95 * cornering_drag * 2.0,
        "a slide scrubs speed: {scrub} m/s"
    );
    // Easing off the steering restores grip within a second.
    hold_steer(&mut sliding, 0.0, 0.0, 1.5);
    assert!(!sliding.state().sliding);
    assert!(
        sliding.state().lateral_slip.abs() < 0.05,
        "{}",
        sliding.state().lateral_slip
    );
}

#[test]
fn circling_at_full_lock_never_reaches_top_speed() {
    let mut car = Car::new(CarParams::boxster_s()).unwrap();
    hold_steer(&mut car, 1.0, 1.0, 60.0);
    let v = car.state().ground_speed();
    assert!(v * 3.6 < 60.0, "{} km/h at full lock", v * 3.6);
    // The drive is reduced while turning: 40 % less at full lock, and the saturated front tyres
    // at δ = 30° add a cornering drag of μ_k·g·(1 − 0.54)·sin 30°.
    let mut straight = car_at(15.0, 2, 1.0, true);
    let mut turning = car_at(15.0, 2, 1.0, true);
    turning.set_inputs(InputShaper {
        pedal_axis: 1.0,
        steer_axis: 1.0,
    });
    let a_straight =
        instant_acceleration(&mut straight, &Controls::full_throttle(), &Ground::flat());
    let a_turning = instant_acceleration(
        &mut turning,
        &Controls {
            steer: 1.0,
            throttle: 1.0,
            ..Controls::default()
        },
        &Ground::flat(),
    );
    let engine = torque(rpm(15.0, 2.2)) * 2.2 * FINAL / RW;
    let cornering_drag = MU_K * G * (1.0 - 0.54) * 0.5;
    let expected = 0.4 * engine / MASS + cornering_drag;
    assert!(
        (a_straight - a_turning - expected).abs() < 1e-3,
        "{a_straight} {a_turning} {expected}"
    );
}

#[test]
fn a_car_parked_on_a_banked_road_stays_put() {
    let mut car = Car::new(CarParams::boxster_s()).unwrap();
    let banked = Ground::banked(0.15);
    run(&mut car, 20.0, 0.01, &Controls::default(), &banked);
    assert_eq!(car.state().position, nalgebra::Vector2::zeros());
}
