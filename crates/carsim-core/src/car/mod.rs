//! The car: state, one fixed step of the model, and the slide model.
//!
//! # Coordinates
//! The car moves on a ground plane with `x` and `y` axes (metres); `heading` is measured from
//! `+x` toward `+y` (counter-clockwise seen from above, with `z` up). Speeds are along the road
//! surface; the horizontal motion is their projection (× cos of the slope). A world that places
//! the car in 3D adds the height.
//!
//! # Longitudinal model
//! The seed's `a = c1·v² + c2·v + c3 + c4`, evaluated force by force so that throttle scales the
//! engine's share, drag and rolling friction oppose motion whichever way the car moves, brakes
//! decelerate, reverse turns the engine's push around, and a car at rest stays at rest until the
//! drive (engine plus gravity along the slope) overcomes rolling friction and brakes (no creep).
//!
//! # Slide model
//! The yaw rate is the seed's `v / r_c` with `r_c = l / sin δ`. The tyres push sideways to hold
//! the curve and to damp any sideways velocity, up to the grip `μ_k·g·cosθ`. When the seed's
//! lateral force `m·v²/r_c − μ_k·m·g·cosθ` is positive that is not enough: the car slides outward
//! with the excess as sideways acceleration, and its heading may turn at most
//! `1 + slide_yaw_margin` times as fast as the grip-limited path. So a slide is a steady,
//! predictable drift that scrubs speed, never a spin; easing off the steering restores grip.
//! The front tyres' share of the side force acts at right angles to the steered wheels, so its
//! backward part `F_y · (1 − w_r) · sin δ` slows a car that turns hard (cornering drag).

use std::sync::Arc;

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::engine::rpm_after_shift;
use crate::error::ParamsError;
use crate::forces::G;
use crate::gearbox::{Gear, GearSelector, LeverInputs, Shift, Transmission};
use crate::input::{Controls, InputShaper};
use crate::math;
use crate::ode::rk4_step;
use crate::params::CarParams;

mod memo;
mod rhs;

use memo::{Derived, SinCosMemo};
use rhs::*;

/// The ground under the car for one step, as the caller (a world, a test) finds it.
///
/// Slopes are given as grades (rise over run, tan of the angle), which is what a world
/// measures (the plane through the wheel contacts), so no angle has to be computed and turned
/// back into its sine and cosine every step: `cos θ = 1/√(1 + g²)`, `sin θ = g·cos θ`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ground {
    /// Whether enough wheels touch the ground for the tyres to act.
    pub grounded: bool,
    /// Grade along the heading, tan θ, positive uphill (0.12 is a 12 % climb).
    pub grade: f64,
    /// Grade across the heading, tan φ of the bank, positive when the left side is higher.
    pub cross_grade: f64,
    /// Surface friction relative to dry asphalt (scales μ_s and μ_k).
    pub friction: f64,
    /// Rolling resistance the surface adds to the tyres' own μ_r: 0 on a paved road; loose
    /// gravel, which the tyres sink into, adds about 0.25 (it is what stops a car in a gravel
    /// trap).
    #[serde(default)]
    pub rolling_resistance: f64,
}

impl Ground {
    /// Flat dry asphalt.
    pub fn flat() -> Self {
        Ground {
            grounded: true,
            grade: 0.0,
            cross_grade: 0.0,
            friction: 1.0,
            rolling_resistance: 0.0,
        }
    }

    /// Dry asphalt sloping by `slope` radians along the heading (positive uphill).
    pub fn sloped(slope: f64) -> Self {
        Ground {
            grade: crate::math::tan(slope),
            ..Ground::flat()
        }
    }

    /// Dry asphalt banked by `bank` radians (positive when the left side is higher).
    pub fn banked(bank: f64) -> Self {
        Ground {
            cross_grade: crate::math::tan(bank),
            ..Ground::flat()
        }
    }

    /// The slope θ along the heading, radians.
    pub fn slope(&self) -> f64 {
        crate::math::atan(self.grade)
    }

    /// The bank φ across the heading, radians.
    pub fn bank(&self) -> f64 {
        crate::math::atan(self.cross_grade)
    }

    /// No ground contact: only drag acts on the horizontal motion.
    pub fn airborne() -> Self {
        Ground {
            grounded: false,
            ..Ground::flat()
        }
    }
}

/// Everything observable about the car after a step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CarState {
    /// Simulated time, s.
    pub time: f64,
    /// Position on the ground plane, m.
    pub position: Vector2<f64>,
    /// Heading, radians from `+x` toward `+y`.
    pub heading: f64,
    /// Forward speed V_x along the heading, m/s (negative when reversing).
    pub speed: f64,
    /// Sideways velocity, m/s, positive to the left: the slide.
    pub lateral_slip: f64,
    /// Forward acceleration over the last step, m/s².
    pub acceleration: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate: f64,
    /// Engine speed Ω_e, rpm.
    pub rpm: f64,
    /// Current gear.
    pub gear: Gear,
    /// Shaped throttle, 0..1.
    pub throttle: f64,
    /// Shaped brake, 0..1.
    pub brake: f64,
    /// Shaped steering, −1..1 (positive left).
    pub steer: f64,
    /// Front-wheel angle δ, radians (positive left).
    pub wheel_angle: f64,
    /// The tyres could not hold the curve this step (the seed's lateral force was positive).
    pub sliding: bool,
    /// The drive force exceeded the rear tyres' grip this step.
    pub wheelspin: bool,
    /// Whether the car had ground contact this step.
    pub grounded: bool,
    /// Distance driven, m (odometer, always increasing).
    pub distance: f64,
}

impl CarState {
    /// Speed over the ground, m/s (forward and sideways together).
    pub fn ground_speed(&self) -> f64 {
        (self.speed * self.speed + self.lateral_slip * self.lateral_slip).sqrt()
    }

    /// Unit vector of the heading on the ground plane.
    pub fn forward(&self) -> Vector2<f64> {
        let (sin, cos) = crate::math::sin_cos(self.heading);
        Vector2::new(cos, sin)
    }

    /// Velocity on the ground plane, m/s: the forward speed along the heading plus the slide to
    /// its left.
    pub fn world_velocity(&self) -> Vector2<f64> {
        let (sin, cos) = crate::math::sin_cos(self.heading);
        Vector2::new(cos, sin) * self.speed + Vector2::new(-sin, cos) * self.lateral_slip
    }
}

/// What happened during one step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepOutcome {
    /// A gear change at the start of this step.
    pub shift: Option<Shift>,
}

/// A car: its parameters, gearbox and shaped inputs, and its state.
///
/// Cloning a car is cheap (the parameters are shared), so a world can snapshot its cars. A car
/// serialises (serde) to its parameters and its dynamic state; deserialising validates the
/// parameters again, so a snapshot from a file cannot smuggle in an impossible car.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(try_from = "CarSnapshot", into = "CarSnapshot")]
pub struct Car {
    params: Arc<CarParams>,
    derived: Derived,
    wheel_trig: SinCosMemo,
    transmission: Transmission,
    shaper: InputShaper,
    state: CarState,
    selector: GearSelector,
}

/// What a car is made of when serialised: everything but the memos and the derived constants,
/// which are rebuilt.
#[derive(Serialize, Deserialize)]
struct CarSnapshot {
    params: Arc<CarParams>,
    transmission: Transmission,
    shaper: InputShaper,
    state: CarState,
    since_shift: f64,
    direction_hold: f64,
    last_shift_up: bool,
    last_shift_down: bool,
}

impl From<Car> for CarSnapshot {
    fn from(car: Car) -> Self {
        CarSnapshot {
            params: car.params,
            transmission: car.transmission,
            shaper: car.shaper,
            state: car.state,
            since_shift: car.selector.since_shift,
            direction_hold: car.selector.direction_hold,
            last_shift_up: car.selector.last_shift_up,
            last_shift_down: car.selector.last_shift_down,
        }
    }
}

impl TryFrom<CarSnapshot> for Car {
    type Error = ParamsError;

    fn try_from(s: CarSnapshot) -> Result<Self, ParamsError> {
        let mut car = Car::shared(s.params)?.with_transmission(s.transmission);
        car.shaper = s.shaper;
        car.state = s.state;
        car.selector = GearSelector {
            since_shift: s.since_shift,
            direction_hold: s.direction_hold,
            last_shift_up: s.last_shift_up,
            last_shift_down: s.last_shift_down,
        };
        Ok(car)
    }
}

impl Car {
    /// A car at rest at the origin, heading `+x`, in 1st gear with the automatic gearbox.
    ///
    /// # Errors
    /// The parameters are validated first: an impossible value is refused with the field named.
    pub fn new(params: CarParams) -> Result<Self, ParamsError> {
        Car::shared(Arc::new(params))
    }

    /// The same with parameters shared with other cars (a field of identical cars, or the
    /// cars of many worlds).
    ///
    /// # Errors
    /// As [`Car::new`].
    pub fn shared(params: Arc<CarParams>) -> Result<Self, ParamsError> {
        params.validate()?;
        Ok(Car::unchecked(params))
    }

    /// A car from parameters that are not validated (the validation's own trial run).
    pub(crate) fn unchecked(params: Arc<CarParams>) -> Self {
        let idle = params.engine.idle_rpm;
        Car {
            derived: Derived::new(&params),
            wheel_trig: SinCosMemo::default(),
            params,
            transmission: Transmission::Automatic,
            shaper: InputShaper::default(),
            state: CarState {
                time: 0.0,
                position: Vector2::zeros(),
                heading: 0.0,
                speed: 0.0,
                lateral_slip: 0.0,
                acceleration: 0.0,
                yaw_rate: 0.0,
                rpm: idle,
                gear: Gear::Forward(1),
                throttle: 0.0,
                brake: 0.0,
                steer: 0.0,
                wheel_angle: 0.0,
                sliding: false,
                wheelspin: false,
                grounded: true,
                distance: 0.0,
            },
            selector: GearSelector::default(),
        }
    }

    /// The same car with a different transmission mode.
    pub fn with_transmission(mut self, transmission: Transmission) -> Self {
        self.transmission = transmission;
        self
    }

    /// The car's parameters.
    pub fn params(&self) -> &CarParams {
        &self.params
    }

    /// The car's parameters, shared.
    pub fn shared_params(&self) -> &Arc<CarParams> {
        &self.params
    }

    /// The transmission mode.
    pub fn transmission(&self) -> Transmission {
        self.transmission
    }

    /// The state after the last step.
    pub fn state(&self) -> &CarState {
        &self.state
    }

    /// The weighted inputs.
    pub fn inputs(&self) -> &InputShaper {
        &self.shaper
    }

    /// Replaces the weighted inputs (to restore a saved car, or to start a test at full pedal).
    pub fn set_inputs(&mut self, inputs: InputShaper) {
        self.shaper = inputs.clamped();
    }

    /// Places the car (a world's reset or collision response); speeds are kept.
    pub fn set_pose(&mut self, position: Vector2<f64>, heading: f64) {
        self.state.position = position;
        self.state.heading = heading;
    }

    /// Sets the forward and sideways speeds (a world's collision response), m/s.
    pub fn set_velocity(&mut self, speed: f64, lateral_slip: f64) {
        self.state.speed = speed;
        self.state.lateral_slip = lateral_slip;
        self.refresh_rpm();
    }

    /// Sets the velocity on the ground plane, m/s: split into the forward speed along the
    /// heading and the slide to its left (the inverse of [`CarState::world_velocity`]).
    pub fn set_world_velocity(&mut self, velocity: Vector2<f64>) {
        let (sin, cos) = math::sin_cos(self.state.heading);
        let speed = velocity.dot(&Vector2::new(cos, sin));
        let slip = velocity.dot(&Vector2::new(-sin, cos));
        self.set_velocity(speed, slip);
    }

    /// Stops the car dead and centres its controls (a reset onto the track).
    pub fn reset_motion(&mut self) {
        self.set_velocity(0.0, 0.0);
        self.state.acceleration = 0.0;
        self.state.yaw_rate = 0.0;
        self.shaper = InputShaper::default();
        if self.transmission == Transmission::Automatic {
            self.state.gear = Gear::Forward(1);
        }
        self.refresh_rpm();
    }

    /// Puts the gearbox in a gear (for tests and manual-mode embedders).
    ///
    /// # Panics
    /// For a forward gear the gearbox does not have (0, or above the top gear).
    pub fn set_gear(&mut self, gear: Gear) {
        crate::gearbox::assert_gear_exists(gear, &self.params.drivetrain);
        self.state.gear = gear;
        self.refresh_rpm();
    }

    /// Engine speed at the current speed and gear: from the wheels, never below idle.
    fn refresh_rpm(&mut self) {
        self.state.rpm = self.engine_rpm(self.state.speed, self.state.gear, self.state.throttle);
    }

    fn engine_rpm(&self, speed: f64, gear: Gear, throttle: f64) -> f64 {
        let e = &self.params.engine;
        let d = &self.params.drivetrain;
        match gear {
            // A free-revving engine follows the throttle.
            Gear::Neutral => e.idle_rpm + throttle * (e.redline_rpm - e.idle_rpm),
            // Ω_e = 60·g_k·G·v/(2π·r_w), with the constant part precomputed.
            _ => max(
                speed.abs() * gear.ratio(d) * self.derived.rpm_per_speed_per_ratio,
                e.idle_rpm,
            ),
        }
    }

    /// Advances the car by `dt` seconds with the driver's raw `controls` on `ground`.
    pub fn step(&mut self, dt: f64, controls: &Controls, ground: &Ground) -> StepOutcome {
        let mut outcome = StepOutcome::default();
        if !(dt > 0.0 && dt.is_finite()) {
            return outcome;
        }
        let p = &self.params;
        self.shaper
            .update(&p.inputs, controls, self.state.speed, dt);
        let shift = self.choose_gear(controls, ground, dt);
        if let Some(shift) = shift {
            self.selector.since_shift = 0.0;
            self.state.gear = shift.to;
            self.state.rpm = shift.rpm_after;
            outcome.shift = Some(shift);
        } else {
            self.selector.since_shift += dt;
        }

        let p = &self.params;
        let (throttle, brake) = pedals(self.shaper.pedal_axis, self.state.gear, self.transmission);
        let throttle = if self.state.gear == Gear::Reverse {
            reverse_governor(
                throttle,
                self.state.speed,
                p.drivetrain.reverse_limit_kmh / 3.6,
            )
        } else {
            throttle
        };
        let derived = self.derived;
        let wheel_angle = self.shaper.steer_axis * derived.max_wheel_angle;
        let sin_wheel_angle = self.wheel_trig.get(wheel_angle).0;
        let friction = if ground.friction.is_finite() {
            ground.friction.max(0.0)
        } else {
            1.0
        };
        let grounded = ground.grounded;
        // A surface cannot push the car along: negative or non-finite extra resistance is none.
        let surface_rolling = if ground.rolling_resistance.is_finite() {
            ground.rolling_resistance.max(0.0)
        } else {
            0.0
        };
        let grade = if grounded {
            finite_or_zero(ground.grade)
        } else {
            0.0
        };
        let cross_grade = if grounded {
            finite_or_zero(ground.cross_grade)
        } else {
            0.0
        };
        let (sin_slope, cos_slope) = grade_sin_cos(grade);
        let (sin_bank, cos_bank) = grade_sin_cos(cross_grade);
        let mass = p.body.mass;
        let mu_s = p.tyres.static_friction * friction;
        let normal = mass * G * cos_slope * cos_bank;
        let turn_share = sin_wheel_angle.abs() * derived.inverse_sin_max_wheel_angle;
        let traction_limit = if p.drivetrain.traction_limit {
            // Rear-axle load with the transfer that the drive force itself causes:
            // N_r = m·g·cosθ·w_r + F·h/l and F ≤ μ_s·N_r give F ≤ μ_s·m·g·cosθ·w_r / (1 − μ_s·h/l).
            let transfer = (mu_s * derived.cg_over_wheelbase).min(0.9);
            mu_s * normal * p.body.rear_weight_fraction / (1.0 - transfer)
        } else {
            f64::INFINITY
        };
        let brake_force = (brake * p.brakes.deceleration * mass).min(mu_s * normal);
        let (sin_heading0, cos_heading0) = math::sin_cos(self.state.heading);
        let lateral_grip = p.tyres.kinetic_friction * friction * G * cos_slope * cos_bank;
        let gear_ratio = self.state.gear.ratio(&p.drivetrain);
        let curve = &p.engine.torque_curve;
        let start_rpm = self.state.rpm;
        let window = curve
            .iter()
            .rposition(|seg| seg.from_rpm <= start_rpm)
            .unwrap_or(0);
        let window_to = curve
            .get(window + 1)
            .map_or(f64::INFINITY, |next| next.from_rpm);
        let mut constants = StepConstants {
            torque_curve: &p.engine.torque_curve,
            drag_per_v2: derived.drag_per_v2,
            grounded,
            cos_slope,
            cos_bank,
            inverse_mass: derived.inverse_mass,
            gravity_along: mass * G * sin_slope,
            direction: self.state.gear.direction(),
            rpm_per_speed: gear_ratio * derived.rpm_per_speed_per_ratio,
            idle_rpm: p.engine.idle_rpm,
            redline_rpm: p.engine.redline_rpm,
            cut_end_rpm: p.engine.redline_rpm * 1.01,
            inverse_cut_width: derived.inverse_cut_width,
            window_from: curve[window].from_rpm,
            window_to,
            window_b: curve[window].b,
            window_d: curve[window].d,
            force_per_torque: gear_ratio
                * derived.force_per_torque_per_ratio
                * throttle
                * (1.0 - p.steering.turn_drive_loss * turn_share)
                * self.state.gear.direction().abs(),
            traction_limit,
            // Rolling friction μ_r·m·g·cosθ (cosφ for the bank), the surface's share added to
            // the tyres', plus the brakes.
            resistance: (p.tyres.rolling_friction + surface_rolling) * normal + brake_force,
            curvature_per_speed: sin_wheel_angle * derived.inverse_wheelbase,
            cornering_drag: (1.0 - p.body.rear_weight_fraction) * sin_wheel_angle.abs(),
            lateral_grip,
            slide_lateral_limit: (1.0 + p.steering.slide_yaw_margin) * lateral_grip,
            gravity_side: -G * sin_bank * cos_slope,
            inverse_relaxation: derived.inverse_relaxation,
            held: false,
            heading0: self.state.heading,
            sin_heading0,
            cos_heading0,
        };
        let v0 = self.state.speed;
        constants.held =
            grounded && v0 == 0.0 && constants.drive_at_rest().abs() <= constants.resistance;

        let y0 = Vector5::new(
            self.state.position.x,
            self.state.position.y,
            self.state.heading,
            v0,
            self.state.lateral_slip,
        );
        let y1 = rk4_step(&constants, self.state.time, &y0, dt);

        let mut v1 = y1[SPEED];
        let mut slip1 = y1[SLIP];
        if grounded {
            // Crossing zero speed: stop there if static friction can hold the car.
            let crossed = v0 != 0.0 && (v1 == 0.0 || v1.signum() != v0.signum());
            if crossed && constants.drive_at_rest().abs() <= constants.resistance {
                v1 = 0.0;
            }
            if v1 == 0.0 && slip1.abs() < STILL_SLIP {
                slip1 = 0.0;
            }
        }

        let s = &mut self.state;
        s.time += dt;
        s.position = Vector2::new(y1[X], y1[Y]);
        s.heading = wrap_angle(y1[HEADING]);
        s.distance += (y1 - y0).fixed_rows::<2>(0).norm();
        s.speed = v1;
        s.lateral_slip = slip1;
        s.acceleration = (v1 - v0) / dt;
        s.throttle = throttle;
        s.brake = brake;
        s.steer = self.shaper.steer_axis;
        s.wheel_angle = wheel_angle;
        s.grounded = grounded;
        let demand = constants.engine_force(v1);
        s.wheelspin = grounded && demand > traction_limit;
        s.yaw_rate = if grounded {
            constants.yaw_rate(v1)
        } else {
            0.0
        };
        s.sliding =
            grounded && (v1 * v1 * constants.curvature_per_speed).abs() > constants.lateral_grip;
        self.refresh_rpm();
        outcome
    }

    /// The gear change, if any, at the start of this step.
    fn choose_gear(&mut self, controls: &Controls, ground: &Ground, dt: f64) -> Option<Shift> {
        let gear = self.state.gear;
        let sin_slope = grade_sin_cos(finite_or_zero(ground.grade)).0;
        let lever = LeverInputs {
            shift_up: controls.shift_up,
            shift_down: controls.shift_down,
            pedal_axis: self.shaper.pedal_axis,
            throttle: pedals(self.shaper.pedal_axis, gear, self.transmission).0,
            gear,
            speed: self.state.speed,
            rpm: self.state.rpm,
            acceleration: self.state.acceleration,
            grounded: ground.grounded,
            sin_slope,
        };
        let target = self
            .selector
            .target(&self.params, self.transmission, &lever, dt)?;
        let p = &self.params;
        let rpm_before = self.state.rpm;
        let d = &p.drivetrain;
        let rpm_after = match (gear, target) {
            (Gear::Forward(_), Gear::Forward(_)) => {
                rpm_after_shift(rpm_before, gear.ratio(d), target.ratio(d)).max(p.engine.idle_rpm)
            }
            _ => self.engine_rpm(self.state.speed, target, self.state.throttle),
        };
        Some(Shift {
            from: gear,
            to: target,
            rpm_before,
            rpm_after,
        })
    }
}

/// The sine and cosine of the angle whose tangent is `grade`.
pub(crate) fn grade_sin_cos(grade: f64) -> (f64, f64) {
    let cos = 1.0 / (1.0 + grade * grade).sqrt();
    (grade * cos, cos)
}

fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() { x } else { 0.0 }
}

/// The throttle reverse leaves at `speed` (m/s, negative backwards) under a top speed of
/// `limit` m/s: all of it up to a metre per second below the limit, then less, none at it.
/// Real cars' reverse is geared and governed for manoeuvring, not for speed.
pub(crate) fn reverse_governor(throttle: f64, speed: f64, limit: f64) -> f64 {
    throttle * (limit - speed.abs()).clamp(0.0, 1.0)
}

/// Throttle and brake from the pedal axis. With the automatic gearbox in reverse the pedals swap
/// roles, so the brake pedal drives backward and the throttle pedal brakes (arcade convention).
pub(crate) fn pedals(axis: f64, gear: Gear, transmission: Transmission) -> (f64, f64) {
    let forward = (axis.max(0.0), (-axis).max(0.0));
    match (transmission, gear) {
        (Transmission::Automatic, Gear::Reverse) => (forward.1, forward.0),
        _ => forward,
    }
}

/// An angle in (−π, π].
pub(crate) fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if angle > -PI && angle <= PI {
        angle
    } else {
        let wrapped = (angle + PI).rem_euclid(TAU) - PI;
        if wrapped == -PI { PI } else { wrapped }
    }
}
