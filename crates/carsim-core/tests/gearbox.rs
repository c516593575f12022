//! The automatic gearbox: the seed's shift reference value, shift points near the top of the
//! power band, kick-down, slope awareness, and no hunting.

// Reference values come from the platform's own functions, independently of carsim's math.
#![allow(clippy::disallowed_methods)]

mod common;

use carsim_core::gearbox::{ShiftInputs, automatic_choice, shift_reference_value};
use carsim_core::{Car, CarParams, Controls, Gear, Ground};
use common::*;

#[test]
fn the_shift_reference_value_is_the_seeds_formula() {
    let p = CarParams::boxster_s();
    let inputs = ShiftInputs {
        rpm: 4000.0,
        speed: 30.0,
        acceleration: 2.0,
        gravity_parallel: 1000.0,
        throttle: 0.5,
    };
    let expected = 4000.0 + 1.5 * 30.0 + 50.0 * 2.0 - 0.35 * 1000.0;
    assert_eq!(shift_reference_value(&p.gearbox, &inputs), expected);
}

#[test]
fn uphill_holds_the_gear_that_flat_ground_would_leave() {
    let p = CarParams::boxster_s();
    // Bounds at throttle 0.2: up = 2800 + 0.2·(7250 − 2800) = 3690.
    let flat = ShiftInputs {
        rpm: 3800.0,
        speed: 20.0,
        acceleration: 1.0,
        gravity_parallel: 0.0,
        throttle: 0.2,
    };
    // SRV = 3800 + 30 + 50 = 3880 > 3690: upshift.
    assert_eq!(
        automatic_choice(&p.gearbox, &p.drivetrain, 7200.0, 2, &flat),
        Some(3)
    );
    // 10 % grade: F_gp = 1393·9.81·sin(atan 0.1) ≈ 1360 N, SRV ≈ 3880 − 476 = 3404: stay.
    let theta = 0.1_f64.atan();
    let uphill = ShiftInputs {
        gravity_parallel: MASS * G * theta.sin(),
        ..flat
    };
    assert_eq!(
        automatic_choice(&p.gearbox, &p.drivetrain, 7200.0, 2, &uphill),
        None
    );
}

#[test]
fn a_full_throttle_run_shifts_in_order_near_the_power_peak() {
    // Power T·Ω on the last segment peaks at Ω = 457.2 / (2·0.032) ≈ 7144 rpm.
    let mut car = Car::new(CarParams::boxster_s()).unwrap();
    let mut shifts = Vec::new();
    while car.state().time < 60.0 {
        let t = car.state().time;
        if let Some(s) = car
            .step(0.01, &Controls::full_throttle(), &Ground::flat())
            .shift
        {
            shifts.push((t, s));
        }
    }
    let gears: Vec<Gear> = shifts.iter().map(|(_, s)| s.to).collect();
    assert_eq!(gears, (2..=6).map(Gear::Forward).collect::<Vec<_>>());
    for (_, s) in &shifts {
        assert!(
            (6800.0..=7200.0).contains(&s.rpm_before),
            "shift {}→{} at {:.0} rpm",
            s.from,
            s.to,
            s.rpm_before
        );
    }
    for pair in shifts.windows(2) {
        assert!(
            pair[1].0 - pair[0].0 >= 0.6,
            "shifts closer than the minimum interval"
        );
    }
}

#[test]
fn kick_down_drops_gears_for_power_and_then_holds() {
    let mut car = Car::new(CarParams::boxster_s()).unwrap();
    car.set_gear(Gear::Forward(6));
    car.set_velocity(100.0 / 3.6, 0.0);
    run(
        &mut car,
        2.0,
        0.01,
        &Controls::full_throttle(),
        &Ground::flat(),
    );
    let Gear::Forward(g) = car.state().gear else {
        panic!("not in a forward gear")
    };
    assert!(
        g <= 4,
        "still in gear {g} after 2 s of full throttle at 100 km/h"
    );
}

#[test]
fn the_gearbox_does_not_hunt() {
    // Steady part throttle on a rolling grade, the case where a naive gearbox oscillates.
    for throttle in [0.2, 0.35, 0.6, 1.0] {
        let mut car = Car::new(CarParams::boxster_s()).unwrap();
        let controls = Controls {
            throttle,
            ..Controls::default()
        };
        let mut last: Option<(f64, Gear, Gear)> = None;
        let mut shifts = 0;
        for i in 0..12_000 {
            let slope = 0.08 * (i as f64 * 0.01 / 20.0).sin();
            if let Some(s) = car.step(0.01, &controls, &Ground::sloped(slope)).shift {
                shifts += 1;
                let t = car.state().time;
                if let Some((t0, from, to)) = last {
                    let reversed = from == s.to && to == s.from;
                    assert!(
                        !(reversed && t - t0 < 2.0),
                        "throttle {throttle}: {from}→{to} then back within {:.2} s",
                        t - t0
                    );
                }
                last = Some((t, s.from, s.to));
            }
        }
        assert!(shifts < 30, "throttle {throttle}: {shifts} shifts in 120 s");
    }
}

#[test]
fn manual_mode_shifts_only_on_command_through_neutral_to_reverse() {
    let mut car = Car::new(CarParams::boxster_s())
        .unwrap()
        .with_transmission(carsim_core::Transmission::Manual);
    run(
        &mut car,
        3.0,
        0.01,
        &Controls::full_throttle(),
        &Ground::flat(),
    );
    assert_eq!(
        car.state().gear,
        Gear::Forward(1),
        "manual mode must not shift by itself"
    );
    let down = Controls {
        shift_down: true,
        ..Controls::default()
    };
    let up = Controls {
        shift_up: true,
        ..Controls::default()
    };
    // A held button is one shift, not one per step: 1st → N, and reverse is refused at speed.
    run(&mut car, 2.0, 0.01, &down, &Ground::flat());
    assert_eq!(car.state().gear, Gear::Neutral);
    let pulse = |car: &mut Car, c: &Controls| {
        run(car, 0.7, 0.01, c, &Ground::flat());
        run(car, 0.01, 0.01, &Controls::default(), &Ground::flat());
    };
    pulse(&mut car, &up);
    pulse(&mut car, &up);
    assert_eq!(car.state().gear, Gear::Forward(2));
    // Stopped, two downshifts from 1st reach reverse.
    run(
        &mut car,
        10.0,
        0.01,
        &Controls::full_brake(),
        &Ground::flat(),
    );
    pulse(&mut car, &down);
    pulse(&mut car, &down);
    pulse(&mut car, &down);
    assert_eq!(car.state().gear, Gear::Reverse);
}
