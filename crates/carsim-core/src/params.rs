//! Car parameters: every input of the model, loadable from TOML and checked for physical sense.
//!
//! The values of [`CarParams::boxster_s`] are those of Palmer's Boxster S (see
//! `shared/reference/boxster-s.md`) plus what the seed's model needs and the book lacks; the
//! bundled `assets/cars/boxster-s.toml` holds the same numbers.

use serde::{Deserialize, Serialize};

use crate::drift::PacejkaTyre;
use crate::error::{ParamsError, line_column};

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
    /// Which model drives the car unless a caller chooses another (`model = "std"`). Left
    /// out of the text when it is the seed's, so that a seed car's text is what it was before
    /// there were two models (its records and ghosts are keyed by it).
    #[serde(default, skip_serializing_if = "CarModel::is_seed")]
    pub model: CarModel,
    /// What the tyre model needs beyond the body: inertias and the brakes' torque. Car files
    /// for the seed's model alone may leave it out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chassis: Option<ChassisParams>,
}

/// The two models a car can be driven by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CarModel {
    /// The seed's model ("arcade"): a traction limit and a predictable slide, no tyre curve.
    #[default]
    Seed,
    /// The single-track drift model with Pacejka tyres ("simulation"): wheel speeds, yaw
    /// inertia and load transfer ([`crate::drift::DriftCar`]).
    Std,
}

impl CarModel {
    /// Whether it is the seed's model.
    pub fn is_seed(&self) -> bool {
        *self == CarModel::Seed
    }

    /// The name a car file and `--model` use.
    pub fn name(self) -> &'static str {
        match self {
            CarModel::Seed => "seed",
            CarModel::Std => "std",
        }
    }
}

impl std::str::FromStr for CarModel {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "seed" => Ok(CarModel::Seed),
            "std" => Ok(CarModel::Std),
            other => Err(format!(
                "no car model \"{other}\"; the models are seed and std"
            )),
        }
    }
}

/// What the tyre model ([`CarModel::Std`]) needs beyond [`BodyParams`]; the axle distances
/// come from the wheelbase and the weight split, the centre of gravity's height from the body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChassisParams {
    /// Yaw moment of inertia about the centre of gravity, kg·m².
    pub yaw_inertia: f64,
    /// Spin inertia of the front axle's two wheels, kg·m².
    pub front_wheel_inertia: f64,
    /// Spin inertia of the rear axle's two wheels with their drive shafts, kg·m².
    pub rear_wheel_inertia: f64,
    /// Spin inertia of the engine's crankshaft, flywheel and clutch, kg·m². In gear it turns
    /// with the rear wheels, (gear ratio × final drive)² times as heavy there.
    pub engine_inertia: f64,
    /// Braking torque of the four brakes together at full pedal, N·m.
    pub brake_torque: f64,
    /// Share of the braking torque on the front axle.
    pub brake_front_share: f64,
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
    /// The Magic Formula the tyre model uses (`[tyres.magic_formula]`): coefficients a car
    /// file leaves out are CommonRoad's ([`PacejkaTyre::commonroad`]). The seed's model
    /// does not read it; its text leaves the set out when it is CommonRoad's.
    #[serde(default, skip_serializing_if = "PacejkaTyre::is_commonroad")]
    pub magic_formula: PacejkaTyre,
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
    /// Top speed in reverse, km/h: the throttle fades out over the last 3.6 km/h below it.
    #[serde(default = "default_reverse_limit_kmh")]
    pub reverse_limit_kmh: f64,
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
                magic_formula: PacejkaTyre::commonroad(),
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
                reverse_limit_kmh: 30.0,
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
            model: CarModel::Seed,
            chassis: Some(ChassisParams {
                yaw_inertia: 1840.0,
                front_wheel_inertia: 2.0,
                rear_wheel_inertia: 2.4,
                engine_inertia: 0.2,
                brake_torque: 6500.0,
                brake_front_share: 0.66,
            }),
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

    /// The parameters the model that drives the car reads: for the seed's model, without the
    /// tyre model's `[chassis]` (records and ghosts are kept per car by this text, so a seed
    /// car's key is what it was before there were two models).
    pub fn as_driven(&self) -> CarParams {
        let mut p = self.clone();
        if p.model == CarModel::Seed {
            p.chassis = None;
        }
        p
    }

    /// The parameters as TOML text (the format of `assets/cars/*.toml`).
    pub fn to_toml_string(&self) -> String {
        // Serialising plain structs of numbers, strings and vectors cannot fail.
        toml::to_string_pretty(self).unwrap_or_default()
    }
}

/// Reverse's top speed when a car file gives none, km/h.
fn default_reverse_limit_kmh() -> f64 {
    30.0
}
