//! Car parameters: every input of the model, loadable from TOML and checked for physical sense.
//!
//! The values of [`CarParams::boxster_s`] are those of Palmer's Boxster S (see
//! `shared/reference/boxster-s.md`) plus what the seed's model needs and the book lacks; the
//! bundled `assets/cars/boxster-s.toml` holds the same numbers.

use serde::{Deserialize, Serialize};

use crate::error::{ParamsError, Short, line_column};

/// The largest parameter text accepted, so a hostile file cannot exhaust memory.
pub const MAX_PARAMS_TEXT_BYTES: usize = 1 << 20;

/// Everything that defines a car.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CarParams {
    /// A human-readable name.
    pub name: String,
    /// Mass, dimensions and aerodynamics.
    pub body: BodyParams,
    /// Tyres and their friction with the road.
    pub tyres: TyreParams,
    /// The engine and its torque curve.
    pub engine: EngineParams,
    /// Gear ratios, final drive and traction.
    pub drivetrain: DrivetrainParams,
    /// When the automatic gearbox shifts.
    pub gearbox: GearboxParams,
    /// Brakes.
    pub brakes: BrakeParams,
    /// Steering geometry and the slide model.
    pub steering: SteeringParams,
    /// How raw driver inputs are weighted (the seed's "User Input" chapter).
    pub inputs: InputParams,
}

/// Mass, dimensions and aerodynamics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyParams {
    /// Mass including the driver, kg.
    pub mass: f64,
    /// Frontal area A, m².
    pub frontal_area: f64,
    /// Drag coefficient C_D.
    pub drag_coefficient: f64,
    /// Air density ρ, kg/m³.
    pub air_density: f64,
    /// Distance between the axles l, m.
    pub wheelbase: f64,
    /// Distance between the left and right wheels, m.
    pub track_width: f64,
    /// Height of the centre of mass above the road, m (for load transfer).
    pub cg_height: f64,
    /// Share of the static weight on the rear (driven) axle, 0..1.
    pub rear_weight_fraction: f64,
    /// Overall length, m (collision box).
    pub length: f64,
    /// Overall width, m (collision box).
    pub width: f64,
    /// Overall height, m (collision box).
    pub height: f64,
}

/// Tyres and their friction with the road.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TyreParams {
    /// Wheel radius r_w, m.
    pub wheel_radius: f64,
    /// Static friction μ_s (grip limit of the drive and brakes).
    pub static_friction: f64,
    /// Kinetic friction μ_k (lateral grip in curves, and a spinning wheel's traction).
    pub kinetic_friction: f64,
    /// Rolling friction μ_r.
    pub rolling_friction: f64,
}

/// The engine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineParams {
    /// Idle speed, rpm: the engine never turns slower while running.
    pub idle_rpm: f64,
    /// Redline, rpm: fuel is cut above it.
    pub redline_rpm: f64,
    /// The torque curve T_e = b·Ω_e + d as straight segments, in rising order of `from_rpm`;
    /// the first starts at 0 rpm.
    pub torque_curve: Vec<TorqueSegment>,
}

/// One straight piece of the torque curve, valid from `from_rpm` up to the next segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueSegment {
    /// Engine speed where this segment begins, rpm.
    pub from_rpm: f64,
    /// Slope b, N·m per rpm.
    pub b: f64,
    /// Intercept d, N·m.
    pub d: f64,
}

/// Gear ratios, final drive and traction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrivetrainParams {
    /// Forward gear ratios g_k, 1st first, strictly falling.
    pub gear_ratios: Vec<f64>,
    /// Reverse gear ratio (the book has none; 3.55 is the real Boxster S's).
    pub reverse_ratio: f64,
    /// Final drive ratio G.
    pub final_drive: f64,
    /// Limit the drive force to μ_s × the rear axle's load (wheelspin). Off reproduces the
    /// book's numbers, which ignore traction.
    pub traction_limit: bool,
}

/// When the automatic gearbox shifts. The shift reference value is the seed's
/// `SRV = rpm + w_v·V_x + w_a·α − w_g·F_gp`; the bounds it is compared with rise with throttle,
/// from `*_light` at zero throttle to `*_full` at full throttle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearboxParams {
    /// w_v, rpm per m/s of forward speed (the seed's 1.5).
    pub srv_speed_weight: f64,
    /// w_a, rpm per m/s² of forward acceleration.
    pub srv_accel_weight: f64,
    /// w_g, rpm per newton of gravity along the slope (the seed's 0.35).
    pub srv_slope_weight: f64,
    /// Upshift when the SRV exceeds this at zero throttle.
    pub upshift_light: f64,
    /// Upshift when the SRV exceeds this at full throttle.
    pub upshift_full: f64,
    /// Downshift when the SRV falls below this at zero throttle.
    pub downshift_light: f64,
    /// Downshift when the SRV falls below this at full throttle (kick-down).
    pub downshift_full: f64,
    /// Minimum time between two shifts, s (no hunting).
    pub min_shift_interval: f64,
}

/// Brakes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrakeParams {
    /// Deceleration at full brake, m/s², before the tyres' grip limit μ_s·g applies.
    pub deceleration: f64,
}

/// Steering geometry and the slide model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteeringParams {
    /// Front-wheel angle δ at full lock, degrees.
    pub max_wheel_angle_deg: f64,
    /// Share of the drive force lost at full lock (the seed: turning reduces acceleration).
    pub turn_drive_loss: f64,
    /// While sliding, the heading may turn this fraction faster than the grip-limited path
    /// (a small, steady drift angle instead of a spin).
    pub slide_yaw_margin: f64,
    /// Time constant with which grip removes sideways velocity, s.
    pub slip_relaxation_time: f64,
}

/// How raw driver inputs are weighted, in units of full travel per second.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputParams {
    /// Throttle/brake axis rate toward a pressed pedal.
    pub pedal_rise_rate: f64,
    /// Throttle/brake axis rate back to neutral when released.
    pub pedal_return_rate: f64,
    /// Steering rate toward the pressed direction at standstill.
    pub steer_rate: f64,
    /// Steering self-centring rate at standstill.
    pub steer_return_rate: f64,
    /// Speed at which the steering rates have halved, m/s: rate(v) = rate / (1 + v / this).
    pub steer_speed_halving: f64,
    /// With the automatic gearbox, holding the brake this long at standstill engages reverse
    /// (and holding the throttle in reverse engages 1st), s.
    pub reverse_hold_time: f64,
}

impl CarParams {
    /// The Porsche Boxster S of Palmer's book, completed with the seed's and carsim's values.
    pub fn boxster_s() -> Self {
        CarParams {
            name: "Porsche Boxster S".to_owned(),
            body: BodyParams {
                mass: 1393.0,
                frontal_area: 1.94,
                drag_coefficient: 0.31,
                air_density: 1.2,
                wheelbase: 2.43,
                track_width: 1.49,
                cg_height: 0.46,
                rear_weight_fraction: 0.54,
                length: 4.32,
                width: 1.78,
                height: 1.28,
            },
            tyres: TyreParams {
                wheel_radius: 0.3186,
                static_friction: 1.0,
                kinetic_friction: 0.8,
                rolling_friction: 0.015,
            },
            engine: EngineParams {
                idle_rpm: 1000.0,
                redline_rpm: 7200.0,
                torque_curve: vec![
                    TorqueSegment {
                        from_rpm: 0.0,
                        b: 0.0,
                        d: 220.0,
                    },
                    TorqueSegment {
                        from_rpm: 1000.0,
                        b: 0.025,
                        d: 195.0,
                    },
                    TorqueSegment {
                        from_rpm: 4600.0,
                        b: -0.032,
                        d: 457.2,
                    },
                ],
            },
            drivetrain: DrivetrainParams {
                gear_ratios: vec![3.82, 2.20, 1.52, 1.22, 1.02, 0.84],
                reverse_ratio: 3.55,
                final_drive: 3.44,
                traction_limit: true,
            },
            gearbox: GearboxParams {
                srv_speed_weight: 1.5,
                srv_accel_weight: 50.0,
                srv_slope_weight: 0.35,
                upshift_light: 2800.0,
                upshift_full: 7250.0,
                downshift_light: 1300.0,
                downshift_full: 3400.0,
                min_shift_interval: 0.6,
            },
            brakes: BrakeParams { deceleration: 9.0 },
            steering: SteeringParams {
                max_wheel_angle_deg: 30.0,
                turn_drive_loss: 0.4,
                slide_yaw_margin: 0.15,
                slip_relaxation_time: 0.12,
            },
            inputs: InputParams {
                pedal_rise_rate: 3.0,
                pedal_return_rate: 2.5,
                steer_rate: 2.5,
                steer_return_rate: 3.0,
                steer_speed_halving: 20.0,
                reverse_hold_time: 0.3,
            },
        }
    }

    /// Parses TOML text; `origin` (a file path, say) is named in every error.
    /// The result is validated.
    ///
    /// # Errors
    /// [`ParamsError::Syntax`] with the line and column for text that is not the car format,
    /// [`ParamsError::Invalid`] naming the field for an impossible value.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ParamsError> {
        if text.len() > MAX_PARAMS_TEXT_BYTES {
            return Err(ParamsError::Invalid {
                origin: origin.to_owned(),
                field: "<file>".to_owned(),
                reason: format!(
                    "the text is {} bytes; car files are at most {MAX_PARAMS_TEXT_BYTES} bytes",
                    text.len()
                ),
            });
        }
        let params: CarParams = toml::from_str(text).map_err(|e| {
            let (line, column) = e
                .span()
                .map_or((1, 1), |span| line_column(text, span.start));
            ParamsError::Syntax {
                origin: origin.to_owned(),
                line,
                column,
                message: e.message().to_owned(),
            }
        })?;
        params.validate().map_err(|e| e.with_origin(origin))?;
        Ok(params)
    }

    /// The parameters as TOML text (the format of `assets/cars/*.toml`).
    pub fn to_toml_string(&self) -> String {
        // Serialising plain structs of numbers, strings and vectors cannot fail.
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// Checks that every value is physically possible; the error names the field and why.
    ///
    /// # Errors
    /// [`ParamsError::Invalid`] for the first impossible value, with its dotted field path.
    pub fn validate(&self) -> Result<(), ParamsError> {
        let mut check = Checker::default();
        let b = &self.body;
        // Ranges wide enough for anything from a go-kart to a lorry.
        check.within("body.mass", b.mass, 50.0, 50_000.0, "kg");
        check.within("body.frontal_area", b.frontal_area, 0.1, 20.0, "m²");
        check.within("body.drag_coefficient", b.drag_coefficient, 0.0, 3.0, "");
        check.within("body.air_density", b.air_density, 0.0, 5.0, "kg/m³");
        check.within("body.wheelbase", b.wheelbase, 0.5, 10.0, "m");
        check.within("body.track_width", b.track_width, 0.5, 5.0, "m");
        check.within("body.cg_height", b.cg_height, 0.05, 3.0, "m");
        check.fraction("body.rear_weight_fraction", b.rear_weight_fraction);
        check.within("body.length", b.length, 1.0, 30.0, "m");
        check.within("body.width", b.width, 0.5, 5.0, "m");
        check.within("body.height", b.height, 0.3, 6.0, "m");
        if b.length.is_finite() && b.wheelbase.is_finite() && b.wheelbase >= b.length {
            check.fail(
                "body.wheelbase",
                format!(
                    "{} m is not shorter than the car ({} m)",
                    b.wheelbase, b.length
                ),
            );
        }

        let t = &self.tyres;
        check.within("tyres.wheel_radius", t.wheel_radius, 0.1, 2.0, "m");
        check.within("tyres.static_friction", t.static_friction, 0.05, 3.0, "");
        check.within("tyres.kinetic_friction", t.kinetic_friction, 0.05, 3.0, "");
        check.within("tyres.rolling_friction", t.rolling_friction, 0.0, 0.5, "");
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

        let d = &self.drivetrain;
        if d.gear_ratios.is_empty() || d.gear_ratios.len() > 10 {
            check.fail(
                "drivetrain.gear_ratios",
                format!("{} gears given; 1 to 10 are supported", d.gear_ratios.len()),
            );
        }
        for (i, &ratio) in d.gear_ratios.iter().enumerate() {
            let field = format!("drivetrain.gear_ratios[{i}]");
            check.within(&field, ratio, 0.1, 20.0, "");
            if i > 0 && ratio >= d.gear_ratios[i - 1] {
                check.fail(
                    &field,
                    format!(
                        "gear {} has ratio {ratio}, not below gear {}'s {}; ratios must fall from 1st gear up",
                        i + 1,
                        i,
                        d.gear_ratios[i - 1]
                    ),
                );
            }
        }
        check.within("drivetrain.reverse_ratio", d.reverse_ratio, 0.1, 20.0, "");
        check.within("drivetrain.final_drive", d.final_drive, 0.5, 20.0, "");

        let g = &self.gearbox;
        // The shift reference value is in rpm, so its weights and bounds are rpm-sized.
        check.within(
            "gearbox.srv_speed_weight",
            g.srv_speed_weight,
            -1e3,
            1e3,
            "rpm per m/s",
        );
        check.within(
            "gearbox.srv_accel_weight",
            g.srv_accel_weight,
            -1e4,
            1e4,
            "rpm per m/s²",
        );
        check.within(
            "gearbox.srv_slope_weight",
            g.srv_slope_weight,
            -100.0,
            100.0,
            "rpm per N",
        );
        check.within(
            "gearbox.upshift_light",
            g.upshift_light,
            100.0,
            50_000.0,
            "rpm",
        );
        check.within(
            "gearbox.upshift_full",
            g.upshift_full,
            100.0,
            50_000.0,
            "rpm",
        );
        check.within(
            "gearbox.downshift_light",
            g.downshift_light,
            0.0,
            50_000.0,
            "rpm",
        );
        check.within(
            "gearbox.downshift_full",
            g.downshift_full,
            0.0,
            50_000.0,
            "rpm",
        );
        check.within(
            "gearbox.min_shift_interval",
            g.min_shift_interval,
            0.0,
            10.0,
            "s",
        );
        if g.downshift_light >= g.upshift_light {
            check.fail(
                "gearbox.downshift_light",
                format!(
                    "{} is not below gearbox.upshift_light {}; the gearbox would hunt",
                    g.downshift_light, g.upshift_light
                ),
            );
        }
        if g.downshift_full >= g.upshift_full {
            check.fail(
                "gearbox.downshift_full",
                format!(
                    "{} is not below gearbox.upshift_full {}; the gearbox would hunt",
                    g.downshift_full, g.upshift_full
                ),
            );
        }

        // Up to 10 g: beyond any brake a tyre can use.
        check.within(
            "brakes.deceleration",
            self.brakes.deceleration,
            0.5,
            100.0,
            "m/s²",
        );

        let s = &self.steering;
        check.within(
            "steering.max_wheel_angle_deg",
            s.max_wheel_angle_deg,
            1.0,
            80.0,
            "°",
        );
        if s.max_wheel_angle_deg >= 80.0 {
            check.fail(
                "steering.max_wheel_angle_deg",
                format!("{}° is not below 80°", s.max_wheel_angle_deg),
            );
        }
        check.fraction("steering.turn_drive_loss", s.turn_drive_loss);
        check.within(
            "steering.slide_yaw_margin",
            s.slide_yaw_margin,
            0.0,
            10.0,
            "",
        );
        check.within(
            "steering.slip_relaxation_time",
            s.slip_relaxation_time,
            0.001,
            10.0,
            "s",
        );

        // Rates in full travel per second: from a 100 s lag to an instant response.
        let i = &self.inputs;
        check.within(
            "inputs.pedal_rise_rate",
            i.pedal_rise_rate,
            0.01,
            1e4,
            "per s",
        );
        check.within(
            "inputs.pedal_return_rate",
            i.pedal_return_rate,
            0.01,
            1e4,
            "per s",
        );
        check.within("inputs.steer_rate", i.steer_rate, 0.01, 1e4, "per s");
        check.within(
            "inputs.steer_return_rate",
            i.steer_return_rate,
            0.01,
            1e4,
            "per s",
        );
        check.within(
            "inputs.steer_speed_halving",
            i.steer_speed_halving,
            0.1,
            1e4,
            "m/s",
        );
        check.within(
            "inputs.reverse_hold_time",
            i.reverse_hold_time,
            0.0,
            10.0,
            "s",
        );

        if check.first.is_none() {
            self.check_derived(&mut check);
        }
        check.finish()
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
