//! The drift car (the tyre model) against the real Boxster S, hand calculations and the
//! behaviour a driver expects: launch, top speed, braking, skidpad, low speeds, slopes,
//! reverse, spins and lift-off oversteer.

use carsim_core::drift::{DriftCar, drift_report};
use carsim_core::engine::torque_at;
use carsim_core::forces::G;
use carsim_core::{CarModel, CarParams, Controls, Gear, Ground};

fn boxster() -> DriftCar {
    DriftCar::new(CarParams::boxster_s()).expect("the bundled Boxster has a chassis")
}

fn drive(car: &mut DriftCar, controls: &Controls, ground: &Ground, seconds: f64) {
    for _ in 0..(seconds / 0.01).round() as usize {
        car.step(0.01, controls, ground);
    }
}

fn analog(throttle: f64, brake: f64, steer: f64) -> Controls {
    Controls {
        throttle,
        brake,
        steer,
        analog: true,
        ..Controls::default()
    }
}

#[test]
fn the_road_test_matches_the_real_car() {
    let p = CarParams::boxster_s();
    let r = drift_report(&p).unwrap();
    // Road tests of the 986 Boxster S: 0–100 km/h in 5.7–5.9 s.
    assert!(
        (5.5..=6.0).contains(&r.zero_to_100),
        "0–100 in {:.2} s",
        r.zero_to_100
    );
    // The launch uses the rear tyres to the limit of their grip.
    assert!(
        r.launch_grip_use > 0.9,
        "the launch used {:.2} of the grip",
        r.launch_grip_use
    );
    // 100–0 km/h: 33–40 m at the limit (981 S: 33 m), never shorter than the tyres' peak
    // friction allows (v²/2μg, drag's help aside).
    let v = 100.0 / 3.6;
    let bound = v * v / (2.0 * p.tyres.magic_formula.p_dx1 * G);
    assert!(
        (33.0..=40.0).contains(&r.braking_100_0),
        "stops in {:.1} m",
        r.braking_100_0
    );
    assert!(
        r.braking_100_0 > 0.97 * bound,
        "{:.1} m beats the tyres' {bound:.1} m",
        r.braking_100_0
    );
    assert!(r.threshold_pedal < 1.0);
    // Brakes stronger than the grip lock the wheels, and a locked stop is longer.
    assert!(r.full_pedal_locks);
    assert!(r.full_pedal_braking > r.braking_100_0 + 2.0, "{r:?}");
    // 0.90–1.00 g on the 60 m skidpad, below the tyres' peak lateral friction.
    assert!((0.90..=1.00).contains(&r.skidpad_g), "{:.3} g", r.skidpad_g);
    assert!(r.skidpad_g < p.tyres.magic_formula.p_dy1);
}

/// Where the drive force in top gear equals drag and rolling resistance, by bisection on the
/// book's formulas: the top speed both models must reach, m/s.
fn top_speed_by_hand(p: &CarParams) -> f64 {
    let top = *p.drivetrain.gear_ratios.last().unwrap() * p.drivetrain.final_drive;
    let surplus = |v: f64| {
        let rpm = 60.0 * top * v / (2.0 * std::f64::consts::PI * p.tyres.wheel_radius);
        let drive = torque_at(&p.engine.torque_curve, rpm) * top / p.tyres.wheel_radius;
        let b = &p.body;
        drive
            - 0.5 * b.drag_coefficient * b.air_density * b.frontal_area * v * v
            - p.tyres.rolling_friction * b.mass * G
    };
    let (mut low, mut high) = (40.0, 120.0);
    for _ in 0..60 {
        let mid = 0.5 * (low + high);
        if surplus(mid) > 0.0 {
            low = mid
        } else {
            high = mid
        }
    }
    low
}

#[test]
fn the_top_speed_is_the_seed_models_within_one_percent() {
    let p = CarParams::boxster_s();
    let by_hand = top_speed_by_hand(&p) * 3.6;
    let tyres = drift_report(&p).unwrap().top_speed_kmh;
    let setup = carsim_core::dyno::DynoSetup {
        transmission: carsim_core::Transmission::Automatic,
        traction_limit: true,
    };
    let seed = carsim_core::dyno::dyno_report(&p, setup)
        .unwrap()
        .top_speed_kmh;
    assert!(
        (tyres / by_hand - 1.0).abs() < 0.01,
        "{tyres:.1} against {by_hand:.1} km/h"
    );
    assert!(
        (tyres / seed - 1.0).abs() < 0.01,
        "{tyres:.1} against the seed's {seed:.1} km/h"
    );
}

/// The Boxster with a manual gearbox, which never engages reverse by itself.
fn manual_boxster() -> DriftCar {
    boxster().with_transmission(carsim_core::Transmission::Manual)
}

#[test]
fn a_light_pedal_brakes_as_its_torque_says() {
    // 30 % of 6500 N·m on wheels of 0.3186 m slow the car and everything that turns with
    // its wheels: 1393 kg plus (I_f + I_r + I_e·N²)/r² for the wheels and the engine in 4th
    // (N = 1.22 × 3.44), 78 kg. Rolling resistance adds its share and drag up to 0.19 m/s²:
    // from 100 km/h the stop is 86–90 m.
    let p = CarParams::boxster_s();
    let c = p.chassis.clone().unwrap();
    let r = p.tyres.wheel_radius;
    let n = p.drivetrain.gear_ratios[3] * p.drivetrain.final_drive;
    let spinning = c.front_wheel_inertia + c.rear_wheel_inertia + c.engine_inertia * n * n;
    let mass = p.body.mass + spinning / (r * r);
    let a = (0.3 * c.brake_torque / r + p.tyres.rolling_friction * G * p.body.mass) / mass;
    let v: f64 = 100.0 / 3.6;
    let drag = 0.5 * 0.31 * 1.2 * 1.94 * v * v / mass;
    let (short, long) = (v * v / (2.0 * (a + drag)), v * v / (2.0 * a));
    let mut car = manual_boxster();
    car.set_gear(Gear::Forward(4));
    car.set_velocity(v, 0.0);
    car.set_inputs(carsim_core::input::InputShaper {
        pedal_axis: -0.3,
        steer_axis: 0.0,
    });
    let mut locked = false;
    while car.state().speed > 0.0 && car.state().time < 30.0 {
        car.step(0.01, &analog(0.0, 0.3, 0.0), &Ground::flat());
        locked |= car.tyres().omega_front == 0.0 && car.state().speed > 1.0;
    }
    let d = car.state().distance;
    assert!(!locked);
    assert!(
        d > short * 0.99 && d < long * 1.01,
        "{d:.1} m, expected {short:.1}–{long:.1} m"
    );
}

#[test]
fn slow_cars_stay_stable_and_stop() {
    for v in [0.3, 0.8, 1.5, 2.0, 2.5, 4.0, 8.0] {
        for steer in [0.0, 0.6, -1.0] {
            let mut car = manual_boxster();
            car.set_velocity(v, 0.0);
            drive(&mut car, &analog(0.0, 0.0, steer), &Ground::flat(), 3.0);
            let s = *car.state();
            let finite = [s.speed, s.lateral_slip, s.yaw_rate, s.position.x, s.rpm]
                .iter()
                .all(|x| x.is_finite());
            assert!(
                finite && s.ground_speed() <= v + 0.05,
                "{v} m/s steer {steer}: {s:?}"
            );
            drive(&mut car, &analog(0.0, 0.5, steer), &Ground::flat(), 5.0);
            let s = *car.state();
            assert_eq!(
                (s.speed, s.lateral_slip),
                (0.0, 0.0),
                "{v} m/s steer {steer}: {s:?}"
            );
            let t = car.tyres();
            assert!(
                t.omega_front < 1e-3 && t.omega_rear < 1e-3,
                "the wheels turn on: {t:?}"
            );
        }
    }
}

#[test]
fn brakes_hold_the_car_on_a_hill_and_it_rolls_back_without_them() {
    let hill = Ground {
        grade: 0.10,
        ..Ground::flat()
    };
    let mut car = manual_boxster();
    drive(&mut car, &analog(0.0, 0.5, 0.0), &hill, 2.0);
    assert_eq!(car.state().speed, 0.0);
    drive(&mut car, &analog(0.0, 0.0, 0.0), &hill, 2.0);
    // g·sin θ ≈ 0.98 m/s² less rolling resistance 0.15: about −1.6 m/s after 2 s.
    let v = car.state().speed;
    assert!((-1.9..=-1.3).contains(&v), "rolled back at {v} m/s");
}

#[test]
fn holding_the_brake_at_standstill_engages_reverse_and_backs_up_to_its_limit() {
    let mut car = boxster();
    drive(&mut car, &Controls::full_brake(), &Ground::flat(), 10.0);
    assert_eq!(car.state().gear, Gear::Reverse);
    let v = car.state().speed * 3.6;
    assert!((-30.5..=-25.0).contains(&v), "reversing at {v:.1} km/h");
}

#[test]
fn a_spin_ends_and_the_car_drives_on() {
    let mut car = boxster();
    car.set_gear(Gear::Forward(4));
    car.set_velocity(110.0 / 3.6, 0.0);
    // Far more steering than the grip at 110 km/h can follow.
    drive(&mut car, &analog(0.6, 0.0, 0.12), &Ground::flat(), 2.5);
    let spun = car.tyres().side_slip.abs();
    assert!(spun > 1.0, "side-slip {spun:.2} rad: the car did not spin");
    drive(&mut car, &analog(0.6, 0.0, 0.0), &Ground::flat(), 6.0);
    let s = car.state();
    assert!(s.speed > 5.0 && car.tyres().side_slip.abs() < 0.05, "{s:?}");
}

#[test]
fn lifting_in_a_fast_corner_tightens_the_line() {
    // A steady corner at 65 km/h and about 0.75 g, the speed held by the throttle, then the
    // throttle lifted: load moves to the front tyres, the rear ones slide more and the car
    // turns in (lift-off oversteer), without spinning.
    let mut car = boxster();
    car.set_gear(Gear::Forward(3));
    let target = 65.0 / 3.6;
    car.set_velocity(target, 0.0);
    for _ in 0..800 {
        let throttle = (0.3 + 0.5 * (target - car.state().speed)).clamp(0.0, 1.0);
        car.step(0.01, &analog(throttle, 0.0, 0.12), &Ground::flat());
    }
    let s = *car.state();
    let lateral = s.speed * s.yaw_rate / G;
    assert!(
        (0.6..0.9).contains(&lateral),
        "the corner holds {lateral:.2} g"
    );
    let before = (s.yaw_rate, car.tyres().side_slip);
    let (mut yaw_rate, mut side_slip) = before;
    for _ in 0..150 {
        car.step(0.01, &analog(0.0, 0.0, 0.12), &Ground::flat());
        yaw_rate = yaw_rate.max(car.state().yaw_rate);
        side_slip = side_slip.min(car.tyres().side_slip);
    }
    assert!(
        yaw_rate > 1.1 * before.0,
        "yaw rate {:.3} → {yaw_rate:.3} rad/s",
        before.0
    );
    assert!(
        side_slip < before.1 - 0.005,
        "side-slip {:.3} → {side_slip:.3} rad",
        before.1
    );
    assert!(
        side_slip > -0.3,
        "the car spun: side-slip {side_slip:.3} rad"
    );
}

#[test]
fn the_same_inputs_give_the_same_bits() {
    let run = || {
        let mut car = boxster();
        let mut trace = Vec::new();
        for i in 0..2000 {
            let steer = if (i / 300) % 2 == 0 { 0.4 } else { -0.3 };
            car.step(0.01, &analog(0.8, 0.0, steer), &Ground::flat());
            trace.push(car.state().position.x.to_bits() ^ car.tyres().omega_rear.to_bits());
        }
        trace
    };
    assert_eq!(run(), run());
}

#[test]
fn a_car_without_a_chassis_cannot_take_the_tyre_model() {
    let mut p = CarParams::boxster_s();
    p.chassis = None;
    let e = DriftCar::new(p.clone()).unwrap_err().to_string();
    assert!(e.contains("chassis"), "{e}");
    p.model = CarModel::Std;
    let e = p.validate().unwrap_err().to_string();
    assert!(e.contains("chassis"), "{e}");
    // A model the car file names that does not exist is a syntax error naming the file.
    let text = format!(
        "model = \"tyres\"\n{}",
        CarParams::boxster_s().to_toml_string()
    );
    let e = CarParams::from_toml_str(&text, "mine.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("mine.toml:1") && e.contains("tyres"), "{e}");
}
