//! The drift car: the single-track drift model driven by the seed's car. Its engine torque
//! curve, gearbox and final drive turn the rear wheels, its brakes act on both axles with the
//! chassis' balance, and the seed's drag, rolling resistance and slopes act on the body, so the
//! two models differ only where the tyres do.

use std::sync::Arc;

use nalgebra::Vector2;

use super::car_rhs::{
    AxleForces, OMEGA_FRONT, OMEGA_REAR, SIDE_SLIP, SPEED, STEER, StepConstants, V_BLEND, Vector9,
    X, Y, YAW, YAW_RATE, stiffness,
};
use crate::car::{grade_sin_cos, pedals, reverse_governor, wrap_angle};
use crate::error::ParamsError;
use crate::forces::G;
use crate::gearbox::{Gear, GearSelector, LeverInputs, Transmission};
use crate::input::{Controls, InputShaper};
use crate::ode::rk4_step;
use crate::params::{CarParams, ChassisParams};
use crate::{CarState, Ground, StepOutcome, math};

/// The most substeps one step takes: the stiffest state (just above the blend speed) needs
/// about 14 at the world's 10 ms step.
const MAX_SUBSTEPS: u32 = 32;
/// Decay rate × substep the integrator keeps to (RK4 is stable to 2.78).
const STABLE_DECAY: f64 = 2.0;
/// Slip beyond which a tyre is past its peak (CommonRoad's set peaks near 0.15 in slip ratio
/// and 0.15 rad in slip angle): the car's `wheelspin` and `sliding`.
const PAST_PEAK: f64 = 0.15;
/// Load transfer follows the acceleration with this time constant, s: the body pitching on
/// its springs.
const PITCH_LAG: f64 = 0.1;

/// The tyres' state after a step, for telemetry and sound.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct TyreState {
    /// The front axle.
    pub front: AxleForces,
    /// The rear axle.
    pub rear: AxleForces,
    /// Side-slip angle at the centre of gravity, rad (positive when the car moves to the left
    /// of its heading).
    pub side_slip: f64,
    /// Front and rear wheel speed, rad/s.
    pub omega_front: f64,
    /// Rear wheel speed, rad/s.
    pub omega_rear: f64,
}

/// A car driven by the single-track drift model ([`crate::CarModel::Std`]): the same
/// controls, ground and [`CarState`] as [`crate::Car`], with wheel speeds, yaw inertia, load
/// transfer and Pacejka tyres.
///
/// ```
/// use carsim_core::drift::DriftCar;
/// use carsim_core::{CarParams, Controls, Ground};
///
/// let mut car = DriftCar::new(CarParams::boxster_s()).expect("the Boxster has a chassis");
/// for _ in 0..300 {
///     car.step(0.01, &Controls::full_throttle(), &Ground::flat());
/// }
/// // A full-throttle launch spins the rear tyres: they turn faster than the road.
/// assert!(car.tyres().rear.slip_ratio < 0.0);
/// ```
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "DriftSnapshot", into = "DriftSnapshot")]
pub struct DriftCar {
    params: Arc<CarParams>,
    chassis: ChassisParams,
    transmission: Transmission,
    shaper: InputShaper,
    selector: GearSelector,
    /// The integrator's state.
    y: Vector9,
    /// The longitudinal acceleration the load transfer follows, m/s².
    transfer_acceleration: f64,
    state: CarState,
    tyres: TyreState,
}

/// What a drift car is made of when serialised; its parameters are validated again when it
/// is read.
#[derive(serde::Serialize, serde::Deserialize)]
struct DriftSnapshot {
    params: Arc<CarParams>,
    transmission: Transmission,
    shaper: InputShaper,
    state: CarState,
    /// The integrator's nine states in CommonRoad's order (its name also tells a drift car's
    /// snapshot from a seed car's).
    drift_state: [f64; 9],
    transfer_acceleration: f64,
    tyres: TyreState,
    since_shift: f64,
    direction_hold: f64,
    last_shift_up: bool,
    last_shift_down: bool,
}

impl From<DriftCar> for DriftSnapshot {
    fn from(car: DriftCar) -> Self {
        DriftSnapshot {
            params: car.params,
            transmission: car.transmission,
            shaper: car.shaper,
            state: car.state,
            drift_state: car.y.into(),
            transfer_acceleration: car.transfer_acceleration,
            tyres: car.tyres,
            since_shift: car.selector.since_shift,
            direction_hold: car.selector.direction_hold,
            last_shift_up: car.selector.last_shift_up,
            last_shift_down: car.selector.last_shift_down,
        }
    }
}

impl TryFrom<DriftSnapshot> for DriftCar {
    type Error = ParamsError;

    fn try_from(s: DriftSnapshot) -> Result<Self, ParamsError> {
        let mut car = DriftCar::shared(s.params)?.with_transmission(s.transmission);
        car.shaper = s.shaper;
        car.state = s.state;
        car.y = Vector9::from(s.drift_state);
        car.transfer_acceleration = s.transfer_acceleration;
        car.tyres = s.tyres;
        car.selector = GearSelector {
            since_shift: s.since_shift,
            direction_hold: s.direction_hold,
            last_shift_up: s.last_shift_up,
            last_shift_down: s.last_shift_down,
        };
        Ok(car)
    }
}

impl DriftCar {
    /// A car at rest at the origin, heading `+x`, in 1st gear with the automatic gearbox.
    ///
    /// # Errors
    /// The parameters are validated; a car without a `[chassis]` section is refused, naming
    /// what it lacks.
    pub fn new(params: CarParams) -> Result<Self, ParamsError> {
        DriftCar::shared(Arc::new(params))
    }

    /// The same with shared parameters.
    ///
    /// # Errors
    /// As [`DriftCar::new`].
    pub fn shared(params: Arc<CarParams>) -> Result<Self, ParamsError> {
        params.validate()?;
        let Some(chassis) = params.chassis.clone() else {
            return Err(ParamsError::Invalid {
                origin: params.name.clone(),
                field: "chassis".to_owned(),
                reason: "the tyre model (std) needs a [chassis] section: yaw_inertia, \
                         front_wheel_inertia, rear_wheel_inertia, engine_inertia, brake_torque, \
                         brake_front_share"
                    .to_owned(),
            });
        };
        let seed = crate::Car::shared(params.clone())?;
        Ok(DriftCar {
            chassis,
            transmission: Transmission::Automatic,
            shaper: InputShaper::default(),
            selector: GearSelector::default(),
            y: Vector9::zeros(),
            transfer_acceleration: 0.0,
            state: *seed.state(),
            tyres: TyreState::default(),
            params,
        })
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

    /// The weighted inputs.
    pub fn inputs(&self) -> &InputShaper {
        &self.shaper
    }

    /// The state after the last step, as the seed's car reports it.
    pub fn state(&self) -> &CarState {
        &self.state
    }

    /// The tyres after the last step.
    pub fn tyres(&self) -> &TyreState {
        &self.tyres
    }

    /// Places the car; speeds are kept.
    pub fn set_pose(&mut self, position: Vector2<f64>, heading: f64) {
        self.y[X] = position.x;
        self.y[Y] = position.y;
        self.y[YAW] = heading;
        self.publish(None);
    }

    /// Sets the velocity along the heading and to its left, m/s (a world's collision
    /// response, a test's start). The wheels keep their slip: they scale with the forward
    /// speed, and roll with it from rest.
    pub fn set_velocity(&mut self, speed: f64, lateral_slip: f64) {
        let old_forward = self.state.speed;
        let v = (speed * speed + lateral_slip * lateral_slip).sqrt();
        if speed >= 0.0 {
            self.y[SPEED] = v;
            self.y[SIDE_SLIP] = math::atan2(lateral_slip, speed);
        } else {
            // Backwards is reversing: a negative speed at the side-slip of the mirrored motion.
            self.y[SPEED] = -v;
            self.y[SIDE_SLIP] = math::atan2(-lateral_slip, -speed);
        }
        let forward = speed.max(0.0);
        let r = self.params.tyres.wheel_radius;
        for omega in [OMEGA_FRONT, OMEGA_REAR] {
            self.y[omega] = if old_forward > 0.1 && forward > 0.0 {
                self.y[omega] * forward / old_forward
            } else {
                forward / r
            };
        }
        self.publish(None);
    }

    /// Sets the velocity on the ground plane, m/s (the inverse of
    /// [`CarState::world_velocity`]).
    pub fn set_world_velocity(&mut self, velocity: Vector2<f64>) {
        let (sin, cos) = math::sin_cos(self.y[YAW]);
        let speed = velocity.dot(&Vector2::new(cos, sin));
        let slip = velocity.dot(&Vector2::new(-sin, cos));
        self.set_velocity(speed, slip);
    }

    /// Stops the car dead and centres its controls (a reset onto the track).
    pub fn reset_motion(&mut self) {
        for i in [SPEED, YAW_RATE, SIDE_SLIP, OMEGA_FRONT, OMEGA_REAR, STEER] {
            self.y[i] = 0.0;
        }
        self.transfer_acceleration = 0.0;
        self.state.acceleration = 0.0;
        self.state.yaw_rate = 0.0;
        self.shaper = InputShaper::default();
        if self.transmission == Transmission::Automatic {
            self.state.gear = Gear::Forward(1);
        }
        self.tyres = TyreState::default();
        self.publish(None);
    }

    /// Puts the gearbox in a gear (for tests and manual-mode embedders).
    ///
    /// # Panics
    /// For a forward gear the gearbox does not have.
    pub fn set_gear(&mut self, gear: Gear) {
        crate::gearbox::assert_gear_exists(gear, &self.params.drivetrain);
        self.state.gear = gear;
        self.publish(None);
    }

    /// Replaces the weighted inputs (to start a test at full pedal).
    pub fn set_inputs(&mut self, inputs: InputShaper) {
        self.shaper = inputs.clamped();
    }

    /// Advances the car by `dt` seconds with the driver's raw `controls` on `ground`.
    pub fn step(&mut self, dt: f64, controls: &Controls, ground: &Ground) -> StepOutcome {
        let mut outcome = StepOutcome::default();
        if !(dt > 0.0 && dt.is_finite()) {
            return outcome;
        }
        let p = self.params.clone();
        self.shaper
            .update(&p.inputs, controls, self.state.speed, dt);
        if let Some(to) = self.choose_gear(controls, ground, dt) {
            self.selector.since_shift = 0.0;
            let (from, rpm_before) = (self.state.gear, self.state.rpm);
            self.state.gear = to;
            outcome.shift = Some(crate::gearbox::Shift {
                from,
                to,
                rpm_before,
                rpm_after: self.engine_rpm(),
            });
        } else {
            self.selector.since_shift += dt;
        }

        let gear = self.state.gear;
        let (throttle, brake) = pedals(self.shaper.pedal_axis, gear, self.transmission);
        let forward = self.y[SPEED] * math::cos(self.y[SIDE_SLIP]);
        let throttle = if gear == Gear::Reverse {
            reverse_governor(throttle, forward, p.drivetrain.reverse_limit_kmh / 3.6)
        } else {
            throttle
        };
        let max_wheel_angle = p.steering.max_wheel_angle_deg.to_radians();
        let wheel_angle = self.shaper.steer_axis * max_wheel_angle;
        let constants = self.constants(&p, ground, dt, throttle, brake, wheel_angle);

        let y0 = self.y;
        let load = constants.weight_normal.max(0.0) * p.body.rear_weight_fraction.max(0.5)
            + constants.mass * constants.transfer_acceleration.abs() * constants.cg_height
                / constants.wheelbase;
        let rate = stiffness(&constants, y0[SPEED], load);
        // A whole number of substeps between 1 and the maximum (rate·dt is finite and ≥ 0).
        let substeps = ((rate * dt / STABLE_DECAY).ceil()).clamp(1.0, f64::from(MAX_SUBSTEPS));
        let h = dt / substeps;
        let mut y = y0;
        for _ in 0..substeps as u32 {
            y = rk4_step(&constants, 0.0, &y, h);
            // A wheel does not spin backwards while the car rolls forward.
            y[OMEGA_FRONT] = y[OMEGA_FRONT].max(0.0);
            y[OMEGA_REAR] = y[OMEGA_REAR].max(0.0);
        }
        y[STEER] = wheel_angle;
        if ground.grounded && y0[SPEED] != 0.0 && y[SPEED].signum() != y0[SPEED].signum() {
            // Crossing zero speed: stop there when the brakes and rolling hold the car.
            let still = StepConstants {
                held: false,
                ..constants
            };
            if still.holds_at_rest() {
                y[SPEED] = 0.0;
            }
        }
        if y[SPEED] == 0.0 {
            // A car at rest does not turn.
            y[YAW_RATE] = 0.0;
        }
        if y[SPEED].abs() < V_BLEND && y[SIDE_SLIP].abs() > std::f64::consts::FRAC_PI_2 {
            // A slow car moving backwards is reversing, which the kinematic model that rules
            // here knows: the same velocity, as a negative speed at the opposite side-slip.
            y[SPEED] = -y[SPEED];
            y[SIDE_SLIP] = wrap_angle(y[SIDE_SLIP] + std::f64::consts::PI);
        }
        y[SIDE_SLIP] = wrap_angle(y[SIDE_SLIP]);
        y[YAW] = wrap_angle(y[YAW]);
        let evaluation = constants.evaluate(&y);
        let acceleration = (y[SPEED] - y0[SPEED]) / dt;
        self.transfer_acceleration +=
            (acceleration - self.transfer_acceleration) * (dt / PITCH_LAG).min(1.0);
        let s = &mut self.state;
        s.time += dt;
        let (dx, dy) = (y[X] - y0[X], y[Y] - y0[Y]);
        s.distance += (dx * dx + dy * dy).sqrt();
        s.acceleration = acceleration;
        s.throttle = throttle;
        s.brake = brake;
        s.steer = self.shaper.steer_axis;
        s.wheel_angle = wheel_angle;
        s.grounded = ground.grounded;
        self.y = y;
        self.tyres.front = evaluation.front;
        self.tyres.rear = evaluation.rear;
        self.publish(Some(evaluation.derivative[YAW]));
        outcome
    }

    /// The step's constants.
    fn constants<'a>(
        &self,
        p: &'a CarParams,
        ground: &Ground,
        dt: f64,
        throttle: f64,
        brake: f64,
        wheel_angle: f64,
    ) -> StepConstants<'a> {
        let grounded = ground.grounded;
        let finite = |x: f64| if x.is_finite() && grounded { x } else { 0.0 };
        let (sin_slope, cos_slope) = grade_sin_cos(finite(ground.grade));
        let (sin_bank, cos_bank) = grade_sin_cos(finite(ground.cross_grade));
        let grip = if ground.friction.is_finite() {
            ground.friction.max(0.0)
        } else {
            1.0
        };
        let surface_rolling = if ground.rolling_resistance.is_finite() {
            ground.rolling_resistance.max(0.0)
        } else {
            0.0
        };
        let b = &p.body;
        let c = &self.chassis;
        let gear = self.state.gear;
        let ratio = gear.ratio(&p.drivetrain);
        let turn_share =
            math::sin(wheel_angle.abs()) / math::sin(p.steering.max_wheel_angle_deg.to_radians());
        let brake_torque = brake * c.brake_torque;
        let mut constants = StepConstants {
            tyre: &p.tyres.magic_formula,
            torque_curve: &p.engine.torque_curve,
            a: b.wheelbase * b.rear_weight_fraction,
            b: b.wheelbase * (1.0 - b.rear_weight_fraction),
            wheelbase: b.wheelbase,
            mass: b.mass,
            yaw_inertia: c.yaw_inertia,
            cg_height: b.cg_height,
            wheel_radius: p.tyres.wheel_radius,
            front_wheel_inertia: c.front_wheel_inertia,
            rear_wheel_inertia: c.rear_wheel_inertia,
            engine_inertia: c.engine_inertia * square(ratio * p.drivetrain.final_drive),
            steer_rate: (wheel_angle - self.y[STEER]) / dt,
            throttle: throttle * (1.0 - p.steering.turn_drive_loss * turn_share),
            rpm_per_omega: 60.0 * ratio * p.drivetrain.final_drive / std::f64::consts::TAU,
            wheel_torque_per_torque: ratio * p.drivetrain.final_drive * gear.direction(),
            idle_rpm: p.engine.idle_rpm,
            redline_rpm: p.engine.redline_rpm,
            cut_end_rpm: p.engine.redline_rpm * 1.01,
            brake_front: brake_torque * c.brake_front_share,
            brake_rear: brake_torque * (1.0 - c.brake_front_share),
            grip,
            grounded,
            weight_normal: b.mass * G * cos_slope * cos_bank,
            gravity_along: -G * sin_slope * cos_bank,
            gravity_side: -G * sin_bank * cos_slope,
            rolling: if grounded {
                (p.tyres.rolling_friction + surface_rolling) * G * cos_slope * cos_bank
            } else {
                0.0
            },
            drag_per_v2: 0.5 * b.drag_coefficient * b.air_density * b.frontal_area / b.mass,
            transfer_acceleration: self.transfer_acceleration.clamp(-2.0 * G, 2.0 * G),
            held: false,
            moving: if self.y[SPEED] > 0.0 {
                1.0
            } else if self.y[SPEED] < 0.0 {
                -1.0
            } else {
                0.0
            },
        };
        constants.held = grounded && self.y[SPEED] == 0.0 && constants.holds_at_rest();
        constants
    }

    /// Engine speed from the rear wheels in the current gear, never below idle.
    fn engine_rpm(&self) -> f64 {
        let p = &self.params;
        let e = &p.engine;
        match self.state.gear {
            Gear::Neutral => e.idle_rpm + self.state.throttle * (e.redline_rpm - e.idle_rpm),
            gear => {
                let omega = if gear == Gear::Reverse {
                    self.y[SPEED].abs() / p.tyres.wheel_radius
                } else {
                    self.y[OMEGA_REAR]
                };
                let ratio = gear.ratio(&p.drivetrain) * p.drivetrain.final_drive;
                (omega * ratio * 60.0 / std::f64::consts::TAU).max(e.idle_rpm)
            }
        }
    }

    /// The gear change, if any, at the start of this step.
    fn choose_gear(&mut self, controls: &Controls, ground: &Ground, dt: f64) -> Option<Gear> {
        let gear = self.state.gear;
        let grade = if ground.grade.is_finite() {
            ground.grade
        } else {
            0.0
        };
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
            sin_slope: grade_sin_cos(grade).0,
        };
        self.selector
            .target(&self.params, self.transmission, &lever, dt)
    }

    /// Copies the integrator's state into the reported one; `yaw_rate` is the heading's
    /// rate when a step computed it.
    fn publish(&mut self, yaw_rate: Option<f64>) {
        let y = &self.y;
        let (sin_beta, cos_beta) = math::sin_cos(y[SIDE_SLIP]);
        let s = &mut self.state;
        s.position = Vector2::new(y[X], y[Y]);
        s.heading = y[YAW];
        s.speed = y[SPEED] * cos_beta;
        s.lateral_slip = y[SPEED] * sin_beta;
        if let Some(rate) = yaw_rate {
            s.yaw_rate = rate;
        }
        let t = &self.tyres;
        s.wheelspin = s.grounded && t.rear.slip_ratio < -PAST_PEAK;
        s.sliding = s.grounded
            && (t.front.slip_angle.abs() > PAST_PEAK || t.rear.slip_angle.abs() > PAST_PEAK);
        self.tyres.side_slip = y[SIDE_SLIP];
        self.tyres.omega_front = y[OMEGA_FRONT];
        self.tyres.omega_rear = y[OMEGA_REAR];
        self.state.rpm = self.engine_rpm();
    }
}

fn square(x: f64) -> f64 {
    x * x
}

impl StepConstants<'_> {
    /// Whether the brakes and rolling resistance hold a car at rest against its drive and
    /// the slope.
    fn holds_at_rest(&self) -> bool {
        let peak = self.tyre.p_dx1 * self.grip;
        let drive = (self.wheel_torque(0.0) / self.wheel_radius)
            .abs()
            .min(peak * self.weight_normal);
        let brakes = (self.brake_front + self.brake_rear) / self.wheel_radius;
        let push =
            (drive * self.wheel_torque_per_torque.signum() + self.mass * self.gravity_along).abs();
        push <= brakes.min(peak * self.weight_normal) + self.rolling * self.mass
    }
}
