//! Checking a car's parameters: each field within its physical range (the tables below),
//! the rules between fields (a wheelbase shorter than the car, gears that fall), and a short
//! trial run that must stay physical. Only the first problem is reported, named by its field.

use crate::error::{ParamsError, Short};
use crate::params::CarParams;

/// How a field is read from the parameters.
type Read = fn(&CarParams) -> f64;

/// What a field must be.
#[derive(Clone, Copy)]
enum Bound {
    /// Finite and within `low..=high`, in `unit`.
    Within(f64, f64, &'static str),
    /// Finite and within 0..=1.
    Fraction,
}

use Bound::{Fraction, Within};

/// Ranges wide enough for anything from a go-kart to a lorry.
#[rustfmt::skip]
const BODY: &[(&str, Read, Bound)] = &[
    ("body.mass", |p| p.body.mass, Within(50.0, 50_000.0, "kg")),
    ("body.frontal_area", |p| p.body.frontal_area, Within(0.1, 20.0, "m²")),
    ("body.drag_coefficient", |p| p.body.drag_coefficient, Within(0.0, 3.0, "")),
    ("body.air_density", |p| p.body.air_density, Within(0.0, 5.0, "kg/m³")),
    ("body.wheelbase", |p| p.body.wheelbase, Within(0.5, 10.0, "m")),
    ("body.track_width", |p| p.body.track_width, Within(0.5, 5.0, "m")),
    ("body.cg_height", |p| p.body.cg_height, Within(0.05, 3.0, "m")),
    ("body.rear_weight_fraction", |p| p.body.rear_weight_fraction, Fraction),
    ("body.length", |p| p.body.length, Within(1.0, 30.0, "m")),
    ("body.width", |p| p.body.width, Within(0.5, 5.0, "m")),
    ("body.height", |p| p.body.height, Within(0.3, 6.0, "m")),
];

#[rustfmt::skip]
const TYRES: &[(&str, Read, Bound)] = &[
    ("tyres.wheel_radius", |p| p.tyres.wheel_radius, Within(0.1, 2.0, "m")),
    ("tyres.static_friction", |p| p.tyres.static_friction, Within(0.05, 3.0, "")),
    ("tyres.kinetic_friction", |p| p.tyres.kinetic_friction, Within(0.05, 3.0, "")),
    ("tyres.rolling_friction", |p| p.tyres.rolling_friction, Within(0.0, 0.5, "")),
];

#[rustfmt::skip]
const DRIVETRAIN: &[(&str, Read, Bound)] = &[
    ("drivetrain.reverse_ratio", |p| p.drivetrain.reverse_ratio, Within(0.1, 20.0, "")),
    ("drivetrain.reverse_limit_kmh", |p| p.drivetrain.reverse_limit_kmh, Within(2.0, 200.0, "km/h")),
    ("drivetrain.final_drive", |p| p.drivetrain.final_drive, Within(0.5, 20.0, "")),
];

/// The shift reference value is in rpm, so its weights and bounds are rpm-sized.
#[rustfmt::skip]
const GEARBOX: &[(&str, Read, Bound)] = &[
    ("gearbox.srv_speed_weight", |p| p.gearbox.srv_speed_weight, Within(-1e3, 1e3, "rpm per m/s")),
    ("gearbox.srv_accel_weight", |p| p.gearbox.srv_accel_weight, Within(-1e4, 1e4, "rpm per m/s²")),
    ("gearbox.srv_slope_weight", |p| p.gearbox.srv_slope_weight, Within(-100.0, 100.0, "rpm per N")),
    ("gearbox.upshift_light", |p| p.gearbox.upshift_light, Within(100.0, 50_000.0, "rpm")),
    ("gearbox.upshift_full", |p| p.gearbox.upshift_full, Within(100.0, 50_000.0, "rpm")),
    ("gearbox.downshift_light", |p| p.gearbox.downshift_light, Within(0.0, 50_000.0, "rpm")),
    ("gearbox.downshift_full", |p| p.gearbox.downshift_full, Within(0.0, 50_000.0, "rpm")),
    ("gearbox.min_shift_interval", |p| p.gearbox.min_shift_interval, Within(0.0, 10.0, "s")),
];

/// Brakes up to 10 g (beyond any brake a tyre can use), and the steering lock.
#[rustfmt::skip]
const BRAKES_AND_LOCK: &[(&str, Read, Bound)] = &[
    ("brakes.deceleration", |p| p.brakes.deceleration, Within(0.5, 100.0, "m/s²")),
    ("steering.max_wheel_angle_deg", |p| p.steering.max_wheel_angle_deg, Within(1.0, 80.0, "°")),
];

/// The rest of the steering, and the input rates in full travel per second: from a 100 s lag
/// to an instant response.
#[rustfmt::skip]
const STEERING_AND_INPUTS: &[(&str, Read, Bound)] = &[
    ("steering.turn_drive_loss", |p| p.steering.turn_drive_loss, Fraction),
    ("steering.slide_yaw_margin", |p| p.steering.slide_yaw_margin, Within(0.0, 10.0, "")),
    ("steering.slip_relaxation_time", |p| p.steering.slip_relaxation_time, Within(0.001, 10.0, "s")),
    ("inputs.pedal_rise_rate", |p| p.inputs.pedal_rise_rate, Within(0.01, 1e4, "per s")),
    ("inputs.pedal_return_rate", |p| p.inputs.pedal_return_rate, Within(0.01, 1e4, "per s")),
    ("inputs.steer_rate", |p| p.inputs.steer_rate, Within(0.01, 1e4, "per s")),
    ("inputs.steer_return_rate", |p| p.inputs.steer_return_rate, Within(0.01, 1e4, "per s")),
    ("inputs.steer_speed_halving", |p| p.inputs.steer_speed_halving, Within(0.1, 1e4, "m/s")),
    ("inputs.reverse_hold_time", |p| p.inputs.reverse_hold_time, Within(0.0, 10.0, "s")),
];

impl CarParams {
    /// Checks that every value is physically possible; the error names the field and why.
    ///
    /// # Errors
    /// [`ParamsError::Invalid`] for the first impossible value, with its dotted field path.
    pub fn validate(&self) -> Result<(), ParamsError> {
        let mut check = Checker::default();
        check.ranges(self, BODY);
        let b = &self.body;
        if b.length.is_finite() && b.wheelbase.is_finite() && b.wheelbase >= b.length {
            check.fail(
                "body.wheelbase",
                format!(
                    "{} m is not shorter than the car ({} m)",
                    b.wheelbase, b.length
                ),
            );
        }
        check.ranges(self, TYRES);
        let t = &self.tyres;
        if t.kinetic_friction > t.static_friction {
            check.fail(
                "tyres.kinetic_friction",
                format!(
                    "{} exceeds the static friction {}; sliding grip cannot exceed static grip",
                    t.kinetic_friction, t.static_friction
                ),
            );
        }
        self.validate_engine(&mut check);
        self.validate_gear_ratios(&mut check);
        check.ranges(self, DRIVETRAIN);
        check.ranges(self, GEARBOX);
        let g = &self.gearbox;
        for (down, up, down_name, up_name) in [
            (
                g.downshift_light,
                g.upshift_light,
                "gearbox.downshift_light",
                "gearbox.upshift_light",
            ),
            (
                g.downshift_full,
                g.upshift_full,
                "gearbox.downshift_full",
                "gearbox.upshift_full",
            ),
        ] {
            if down >= up {
                check.fail(
                    down_name,
                    format!("{down} is not below {up_name} {up}; the gearbox would hunt"),
                );
            }
        }
        check.ranges(self, BRAKES_AND_LOCK);
        let lock = self.steering.max_wheel_angle_deg;
        if lock >= 80.0 {
            check.fail(
                "steering.max_wheel_angle_deg",
                format!("{lock}° is not below 80°"),
            );
        }
        check.ranges(self, STEERING_AND_INPUTS);
        self.validate_tyre_model(&mut check);
        if check.first.is_none() {
            self.check_derived(&mut check);
        }
        check.finish()
    }

    /// What the tyre model reads: the chassis (required when the car file chooses that
    /// model) and a Magic Formula whose peak, shape and stiffness make a tyre.
    fn validate_tyre_model(&self, check: &mut Checker) {
        if let Some(c) = &self.chassis {
            check.within("chassis.yaw_inertia", c.yaw_inertia, 1.0, 1e6, "kg·m²");
            check.within(
                "chassis.front_wheel_inertia",
                c.front_wheel_inertia,
                0.01,
                1e3,
                "kg·m²",
            );
            check.within(
                "chassis.rear_wheel_inertia",
                c.rear_wheel_inertia,
                0.01,
                1e3,
                "kg·m²",
            );
            check.within(
                "chassis.engine_inertia",
                c.engine_inertia,
                0.0,
                100.0,
                "kg·m²",
            );
            check.within("chassis.brake_torque", c.brake_torque, 1.0, 1e6, "N·m");
            check.fraction("chassis.brake_front_share", c.brake_front_share);
        } else if self.model == crate::CarModel::Std {
            check.fail(
                "chassis",
                "the car chooses the tyre model (model = \"std\"), which needs a [chassis] section"
                    .to_owned(),
            );
        }
        let t = &self.tyres.magic_formula;
        for (name, value) in t.coefficients() {
            check.finite(&format!("tyres.magic_formula.{name}"), value);
        }
        check.within("tyres.magic_formula.p_dx1", t.p_dx1, 0.05, 5.0, "");
        check.within("tyres.magic_formula.p_dy1", t.p_dy1, 0.05, 5.0, "");
        check.within("tyres.magic_formula.p_cx1", t.p_cx1, 0.1, 3.0, "");
        check.within("tyres.magic_formula.p_cy1", t.p_cy1, 0.1, 3.0, "");
        check.within("tyres.magic_formula.p_kx1", t.p_kx1, 0.1, 1e3, "");
        check.within("tyres.magic_formula.p_ky1", t.p_ky1, -1e3, -0.1, "");
    }

    /// 1 to 10 forward gears, each within range and below the one before.
    fn validate_gear_ratios(&self, check: &mut Checker) {
        let ratios = &self.drivetrain.gear_ratios;
        if ratios.is_empty() || ratios.len() > 10 {
            check.fail(
                "drivetrain.gear_ratios",
                format!("{} gears given; 1 to 10 are supported", ratios.len()),
            );
        }
        for (i, &ratio) in ratios.iter().enumerate() {
            let field = format!("drivetrain.gear_ratios[{i}]");
            check.within(&field, ratio, 0.1, 20.0, "");
            if i > 0 && ratio >= ratios[i - 1] {
                check.fail(
                    &field,
                    format!(
                        "gear {} has ratio {ratio}, not below gear {}'s {}; ratios must fall from 1st gear up",
                        i + 1,
                        i,
                        ratios[i - 1]
                    ),
                );
            }
        }
    }

    /// Figures derived from the values, each within range on its own, must still make sense:
    /// a short full-throttle run from standstill must stay finite and below a physical bound.
    fn check_derived(&self, check: &mut Checker) {
        let mut car = crate::Car::unchecked(std::sync::Arc::new(self.clone()));
        let ground = crate::Ground::flat();
        let controls = crate::Controls {
            throttle: 1.0,
            ..crate::Controls::default()
        };
        for _ in 0..200 {
            car.step(0.01, &controls, &ground);
        }
        let s = car.state();
        let speed = (s.speed * s.speed + s.lateral_slip * s.lateral_slip).sqrt();
        let finite = [speed, s.yaw_rate, s.rpm, s.position.x, s.position.y]
            .iter()
            .all(|v| v.is_finite());
        // 2 s of full throttle: no road car passes 150 m/s (540 km/h) by then.
        if !finite || speed > 150.0 {
            check.fail(
                "<car>",
                format!(
                    "the values give no physical car: after 2 s at full throttle it would move at {} m/s",
                    Short(speed)
                ),
            );
        }
    }

    fn validate_engine(&self, check: &mut Checker) {
        let e = &self.engine;
        check.within("engine.idle_rpm", e.idle_rpm, 100.0, 10_000.0, "rpm");
        check.within("engine.redline_rpm", e.redline_rpm, 500.0, 25_000.0, "rpm");
        if e.redline_rpm <= e.idle_rpm {
            check.fail(
                "engine.redline_rpm",
                format!(
                    "{} rpm is not above the idle speed {} rpm",
                    e.redline_rpm, e.idle_rpm
                ),
            );
        }
        let curve = &e.torque_curve;
        if curve.is_empty() || curve.len() > 64 {
            check.fail(
                "engine.torque_curve",
                format!("{} segments given; 1 to 64 are supported", curve.len()),
            );
            return;
        }
        if curve[0].from_rpm != 0.0 {
            check.fail(
                "engine.torque_curve[0].from_rpm",
                format!(
                    "{} rpm; the first segment must start at 0 rpm",
                    curve[0].from_rpm
                ),
            );
        }
        for (i, seg) in curve.iter().enumerate() {
            check.finite(&format!("engine.torque_curve[{i}].b"), seg.b);
            check.finite(&format!("engine.torque_curve[{i}].d"), seg.d);
            check.non_negative(&format!("engine.torque_curve[{i}].from_rpm"), seg.from_rpm);
            if i == 0 {
                continue;
            }
            let prev = &curve[i - 1];
            let field = format!("engine.torque_curve[{i}]");
            if seg.from_rpm <= prev.from_rpm {
                check.fail(
                    &format!("{field}.from_rpm"),
                    format!(
                        "{} rpm does not follow the previous segment's start {} rpm",
                        seg.from_rpm, prev.from_rpm
                    ),
                );
                continue;
            }
            let left = prev.b * seg.from_rpm + prev.d;
            let right = seg.b * seg.from_rpm + seg.d;
            if (left - right).abs() > TORQUE_JUMP_TOLERANCE {
                check.fail(
                    &field,
                    format!(
                        "the torque jumps from {left:.2} to {right:.2} N·m at {} rpm; the curve must be continuous",
                        seg.from_rpm
                    ),
                );
            }
        }
        // Torque must stay positive over the running range, or the engine would brake at full throttle.
        for rpm in [e.idle_rpm, e.redline_rpm]
            .into_iter()
            .chain(curve.iter().map(|s| s.from_rpm))
        {
            if !(rpm.is_finite() && rpm <= e.redline_rpm) {
                continue;
            }
            let torque = crate::engine::torque_at(curve, rpm);
            if torque.is_finite() && torque <= 0.0 {
                check.fail(
                    "engine.torque_curve",
                    format!("the torque is {torque:.2} N·m at {rpm} rpm; it must be positive up to the redline"),
                );
                break;
            }
            // A lorry's engine gives about 3,000 N·m; 20,000 leaves room for any vehicle.
            if torque > MAX_ENGINE_TORQUE {
                check.fail(
                    "engine.torque_curve",
                    format!(
                        "the torque is {} N·m at {rpm} rpm, beyond the physical limit of {MAX_ENGINE_TORQUE} N·m",
                        Short(torque)
                    ),
                );
                break;
            }
        }
    }
}

/// The most torque an engine may give, N·m.
const MAX_ENGINE_TORQUE: f64 = 20_000.0;

/// Neighbouring torque segments must meet within this many N·m.
const TORQUE_JUMP_TOLERANCE: f64 = 0.5;

/// Collects the first failed check.
#[derive(Default)]
struct Checker {
    first: Option<(String, String)>,
}

impl Checker {
    /// Checks each field of a table.
    fn ranges(&mut self, p: &CarParams, table: &[(&str, Read, Bound)]) {
        for &(field, read, bound) in table {
            match bound {
                Within(low, high, unit) => self.within(field, read(p), low, high, unit),
                Fraction => self.fraction(field, read(p)),
            }
        }
    }

    fn fail(&mut self, field: &str, reason: String) {
        if self.first.is_none() {
            self.first = Some((field.to_owned(), reason));
        }
    }

    fn finite(&mut self, field: &str, value: f64) -> bool {
        if value.is_finite() {
            true
        } else {
            self.fail(field, format!("{} is not a finite number", Short(value)));
            false
        }
    }

    fn non_negative(&mut self, field: &str, value: f64) {
        if self.finite(field, value) && value < 0.0 {
            self.fail(field, format!("{} must not be negative", Short(value)));
        }
    }

    /// A physical quantity: finite and within `lo..=hi` (in the field's unit), so values that
    /// are merely positive (a mass of 1e-9 kg, a car 1e300 m long) cannot make the physics
    /// meaningless.
    fn within(&mut self, field: &str, value: f64, lo: f64, hi: f64, unit: &str) {
        if self.finite(field, value) && !(lo..=hi).contains(&value) {
            self.fail(
                field,
                format!(
                    "{} {unit} is outside the physical range {lo} to {hi} {unit}",
                    Short(value)
                ),
            );
        }
    }

    fn fraction(&mut self, field: &str, value: f64) {
        if self.finite(field, value) && !(0.0..=1.0).contains(&value) {
            self.fail(field, format!("{} must lie between 0 and 1", Short(value)));
        }
    }

    fn finish(self) -> Result<(), ParamsError> {
        match self.first {
            None => Ok(()),
            Some((field, reason)) => Err(ParamsError::Invalid {
                origin: "<parameters>".to_owned(),
                field,
                reason,
            }),
        }
    }
}
