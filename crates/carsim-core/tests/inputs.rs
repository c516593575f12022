//! The seed's weighted inputs: ramps, gradual return, the pedal flip, steering that never flips
//! and slows with speed. Expected timings follow from the rates in the Boxster file.

use carsim_core::params::InputParams;
use carsim_core::{CarParams, Controls, input::InputShaper};

fn params() -> InputParams {
    CarParams::boxster_s().inputs
}

fn hold(shaper: &mut InputShaper, controls: &Controls, speed: f64, seconds: f64) {
    let dt = 0.01;
    for _ in 0..(seconds / dt).round() as usize {
        shaper.update(&params(), controls, speed, dt);
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn the_pedal_ramps_up_and_returns_gradually() {
    let p = params();
    assert_eq!((p.pedal_rise_rate, p.pedal_return_rate), (3.0, 2.5));
    let mut s = InputShaper::default();
    hold(&mut s, &Controls::full_throttle(), 0.0, 0.2);
    assert!(close(s.pedal_axis, 0.6), "{}", s.pedal_axis); // 3/s × 0.2 s
    hold(&mut s, &Controls::full_throttle(), 0.0, 0.2);
    assert_eq!(s.pedal_axis, 1.0); // full after 1/3 s, and clamped
    hold(&mut s, &Controls::default(), 0.0, 0.2);
    assert!(close(s.pedal_axis, 0.5), "{}", s.pedal_axis); // 2.5/s × 0.2 s back
    hold(&mut s, &Controls::default(), 0.0, 0.3);
    assert_eq!(s.pedal_axis, 0.0);
}

#[test]
fn switching_pedals_jumps_to_neutral_at_once() {
    let mut s = InputShaper {
        pedal_axis: 1.0,
        steer_axis: 0.0,
    };
    s.update(&params(), &Controls::full_brake(), 30.0, 0.01);
    assert!(close(s.pedal_axis, -0.03), "{}", s.pedal_axis);
    let mut b = InputShaper {
        pedal_axis: -1.0,
        steer_axis: 0.0,
    };
    b.update(&params(), &Controls::full_throttle(), 30.0, 0.01);
    assert!(close(b.pedal_axis, 0.03), "{}", b.pedal_axis);
}

#[test]
fn steering_ramps_never_flips_and_centres_itself() {
    let left = Controls {
        steer: 1.0,
        ..Controls::default()
    };
    let right = Controls {
        steer: -1.0,
        ..Controls::default()
    };
    let mut s = InputShaper::default();
    hold(&mut s, &left, 0.0, 0.2);
    assert!(close(s.steer_axis, 0.5), "{}", s.steer_axis); // 2.5/s at standstill
    hold(&mut s, &left, 0.0, 0.3);
    assert_eq!(s.steer_axis, 1.0);
    // Reversing the input sweeps back through the centre; it does not jump.
    s.update(&params(), &right, 0.0, 0.01);
    assert!(close(s.steer_axis, 0.975), "{}", s.steer_axis);
    // Released, it returns to the centre at 3/s.
    let mut c = InputShaper {
        pedal_axis: 0.0,
        steer_axis: 1.0,
    };
    hold(&mut c, &Controls::default(), 0.0, 0.2);
    assert!(close(c.steer_axis, 0.4), "{}", c.steer_axis);
    hold(&mut c, &Controls::default(), 0.0, 0.2);
    assert_eq!(c.steer_axis, 0.0);
}

#[test]
fn steering_rate_falls_as_speed_rises() {
    let left = Controls {
        steer: 1.0,
        ..Controls::default()
    };
    // rate(v) = 2.5 / (1 + v/20): 1.25/s at 20 m/s, 0.5/s at 80 m/s.
    for (speed, expected) in [(20.0, 0.25), (80.0, 0.1), (-20.0, 0.25)] {
        let mut s = InputShaper::default();
        hold(&mut s, &left, speed, 0.2);
        assert!(
            close(s.steer_axis, expected),
            "{speed} m/s: {}",
            s.steer_axis
        );
    }
}

#[test]
fn out_of_range_and_nan_inputs_are_tamed() {
    let wild = Controls {
        throttle: f64::NAN,
        brake: 7.0,
        steer: f64::INFINITY,
        ..Controls::default()
    };
    let mut s = InputShaper::default();
    hold(&mut s, &wild, 0.0, 2.0);
    assert_eq!((s.pedal_axis, s.steer_axis), (-1.0, 1.0));
}

#[test]
fn analogue_pedals_are_not_ramped_but_analogue_steering_is_rate_limited() {
    let mut s = InputShaper::default();
    let trigger = Controls {
        throttle: 0.37,
        steer: 1.0,
        analog: true,
        ..Controls::default()
    };
    s.update(&params(), &trigger, 30.0, 0.01);
    assert_eq!(
        s.pedal_axis, 0.37,
        "a trigger's pedal goes straight through"
    );
    // The steering still follows the stick at the speed-dependent rate, as with keys.
    let mut keys = InputShaper::default();
    keys.update(
        &params(),
        &Controls {
            analog: false,
            ..trigger
        },
        30.0,
        0.01,
    );
    assert_eq!(s.steer_axis, keys.steer_axis);
    assert!(s.steer_axis < 0.1, "{}", s.steer_axis);
    // Letting go of the trigger releases the pedal at once, too.
    s.update(
        &params(),
        &Controls {
            analog: true,
            ..Controls::default()
        },
        30.0,
        0.01,
    );
    assert_eq!(s.pedal_axis, 0.0);
}
