//! Car parameter files: every impossible value is refused with the field named, and TOML
//! errors name the origin, line and column.

use carsim_core::{CarParams, ParamsError};

fn invalid_field(params: &CarParams) -> String {
    match params.validate() {
        Err(ParamsError::Invalid { field, .. }) => field,
        other => panic!("expected an invalid-field error, got {other:?}"),
    }
}

#[test]
fn the_boxster_is_valid_and_survives_a_toml_round_trip() {
    let p = CarParams::boxster_s();
    p.validate().unwrap();
    let text = p.to_toml_string();
    assert_eq!(
        CarParams::from_toml_str(&text, "roundtrip.toml").unwrap(),
        p
    );
}

/// Makes one value of a valid parameter set impossible.
type Spoiler = Box<dyn Fn(&mut CarParams)>;

#[test]
fn impossible_values_name_their_field() {
    let cases: Vec<(&str, Spoiler)> = vec![
        ("body.mass", Box::new(|p| p.body.mass = 0.0)),
        // Merely positive is not enough: crafted values that gave NaN physics or panics.
        ("body.mass", Box::new(|p| p.body.mass = 1e-9)),
        ("body.length", Box::new(|p| p.body.length = 1e300)),
        ("body.width", Box::new(|p| p.body.width = 1e300)),
        ("body.frontal_area", Box::new(|p| p.body.frontal_area = 1e9)),
        ("body.air_density", Box::new(|p| p.body.air_density = 1e9)),
        ("body.wheelbase", Box::new(|p| p.body.wheelbase = 1e-300)),
        (
            "tyres.wheel_radius",
            Box::new(|p| p.tyres.wheel_radius = 1e-6),
        ),
        ("body.mass", Box::new(|p| p.body.mass = -5.0)),
        ("body.mass", Box::new(|p| p.body.mass = f64::NAN)),
        (
            "body.frontal_area",
            Box::new(|p| p.body.frontal_area = f64::INFINITY),
        ),
        (
            "drivetrain.gear_ratios[2]",
            Box::new(|p| p.drivetrain.gear_ratios[2] = 0.0),
        ),
        (
            "drivetrain.gear_ratios[3]",
            Box::new(|p| p.drivetrain.gear_ratios[3] = 1.6),
        ),
        (
            "drivetrain.gear_ratios",
            Box::new(|p| p.drivetrain.gear_ratios.clear()),
        ),
        (
            "drivetrain.reverse_ratio",
            Box::new(|p| p.drivetrain.reverse_ratio = -3.0),
        ),
        (
            "engine.redline_rpm",
            Box::new(|p| p.engine.redline_rpm = 900.0),
        ),
        (
            "engine.torque_curve[2]",
            Box::new(|p| p.engine.torque_curve[2].d = 480.0),
        ),
        (
            "engine.torque_curve[1].from_rpm",
            Box::new(|p| p.engine.torque_curve[1].from_rpm = 0.0),
        ),
        (
            "engine.torque_curve",
            Box::new(|p| {
                p.engine.torque_curve[2] = carsim_core::params::TorqueSegment {
                    from_rpm: 4600.0,
                    b: -0.2,
                    d: 1230.0,
                }
            }),
        ),
        (
            "tyres.kinetic_friction",
            Box::new(|p| p.tyres.kinetic_friction = 1.2),
        ),
        (
            "tyres.wheel_radius",
            Box::new(|p| p.tyres.wheel_radius = 0.0),
        ),
        (
            "body.rear_weight_fraction",
            Box::new(|p| p.body.rear_weight_fraction = 1.5),
        ),
        (
            "gearbox.downshift_full",
            Box::new(|p| p.gearbox.downshift_full = 8000.0),
        ),
        (
            "brakes.deceleration",
            Box::new(|p| p.brakes.deceleration = 0.0),
        ),
        (
            "steering.max_wheel_angle_deg",
            Box::new(|p| p.steering.max_wheel_angle_deg = 95.0),
        ),
        (
            "inputs.steer_rate",
            Box::new(|p| p.inputs.steer_rate = f64::NAN),
        ),
        // The engine, gearbox, brakes, steering and pedals have physical ranges too.
        ("engine.idle_rpm", Box::new(|p| p.engine.idle_rpm = 1e-300)),
        (
            "engine.torque_curve",
            Box::new(|p| {
                for seg in &mut p.engine.torque_curve {
                    seg.b *= 100.0;
                    seg.d *= 100.0;
                }
            }),
        ),
        (
            "gearbox.upshift_full",
            Box::new(|p| p.gearbox.upshift_full = 1e300),
        ),
        (
            "gearbox.srv_slope_weight",
            Box::new(|p| p.gearbox.srv_slope_weight = 1e9),
        ),
        (
            "gearbox.min_shift_interval",
            Box::new(|p| p.gearbox.min_shift_interval = 1e9),
        ),
        (
            "brakes.deceleration",
            Box::new(|p| p.brakes.deceleration = 1e6),
        ),
        (
            "steering.slip_relaxation_time",
            Box::new(|p| p.steering.slip_relaxation_time = 1e-300),
        ),
        (
            "inputs.pedal_rise_rate",
            Box::new(|p| p.inputs.pedal_rise_rate = 1e-300),
        ),
        (
            "inputs.steer_speed_halving",
            Box::new(|p| p.inputs.steer_speed_halving = 1e300),
        ),
    ];
    for (field, spoil) in cases {
        let mut p = CarParams::boxster_s();
        spoil(&mut p);
        assert_eq!(invalid_field(&p), field);
        assert!(
            carsim_core::Car::new(p).is_err(),
            "Car::new accepted a bad {field}"
        );
    }
}

#[test]
fn huge_values_are_shown_short() {
    let mut p = CarParams::boxster_s();
    p.body.length = 1e300;
    let message = p.validate().unwrap_err().to_string();
    assert!(message.contains("1e300 m is outside"), "{message}");
    assert!(message.len() < 200, "{message}");
}

#[test]
fn values_each_in_range_that_give_no_physical_car_are_refused() {
    // A light car with a lorry's engine and instant pedals: each value is possible, together
    // they launch the car past 150 m/s in 2 s.
    let mut p = CarParams::boxster_s();
    p.body.mass = 50.0;
    p.body.drag_coefficient = 0.0;
    p.tyres.static_friction = 3.0;
    p.drivetrain.traction_limit = false;
    p.drivetrain.final_drive = 0.5;
    for seg in &mut p.engine.torque_curve {
        seg.b *= 30.0;
        seg.d *= 30.0;
    }
    p.inputs.pedal_rise_rate = 1e4;
    let message = p.validate().unwrap_err().to_string();
    assert!(message.contains("no physical car"), "{message}");
}

#[test]
fn a_torque_jump_is_explained() {
    let mut p = CarParams::boxster_s();
    p.engine.torque_curve[2].d = 480.0;
    let message = p.validate().unwrap_err().to_string();
    assert!(
        message.contains("jumps from 310.00 to 332.80 N·m at 4600 rpm"),
        "{message}"
    );
}

#[test]
fn toml_errors_name_origin_line_and_column() {
    let good = CarParams::boxster_s().to_toml_string();
    // A syntax error on line 4.
    let broken = good.replacen("mass = 1393.0", "mass = = 1393.0", 1);
    let line = broken.lines().position(|l| l.contains("= =")).unwrap() + 1;
    match CarParams::from_toml_str(&broken, "cars/broken.toml") {
        Err(ParamsError::Syntax {
            origin,
            line: l,
            column,
            ..
        }) => {
            assert_eq!(origin, "cars/broken.toml");
            assert_eq!(l, line);
            assert_eq!(column, 8);
        }
        other => panic!("{other:?}"),
    }
    // A misspelt field is refused, not ignored.
    let typo = good.replacen("wheelbase", "wheelbse", 1);
    let message = CarParams::from_toml_str(&typo, "typo.toml")
        .unwrap_err()
        .to_string();
    assert!(
        message.starts_with("typo.toml:") && message.contains("wheelbse"),
        "{message}"
    );
    // A missing field is named.
    let missing = good.replacen("mass = 1393.0\n", "", 1);
    let message = CarParams::from_toml_str(&missing, "missing.toml")
        .unwrap_err()
        .to_string();
    assert!(message.contains("mass"), "{message}");
    // NaN written in the file is caught by validation, with the origin.
    let nan = good.replacen("mass = 1393.0", "mass = nan", 1);
    let message = CarParams::from_toml_str(&nan, "nan.toml")
        .unwrap_err()
        .to_string();
    assert!(
        message.starts_with("nan.toml: invalid car parameter `body.mass`"),
        "{message}"
    );
    // An absurdly large text is refused before parsing.
    let huge = " ".repeat(carsim_core::params::MAX_PARAMS_TEXT_BYTES + 1);
    assert!(CarParams::from_toml_str(&huge, "huge.toml").is_err());
}
