//! The drift car's right-hand side: CommonRoad's single-track drift equations with the
//! seed's drivetrain, brakes, drag, rolling resistance and slopes in place of CommonRoad's
//! acceleration input.

use nalgebra::SVector;

use super::PacejkaTyre;
use crate::engine::torque_at;
use crate::math::{atan, sin_cos, tan, tanh};
use crate::ode::Ode;
use crate::params::TorqueSegment;

/// The integrator's state: CommonRoad's x1…x9 (x, y, steer, speed, yaw, yaw rate, side-slip,
/// front and rear wheel speed).
pub(super) type Vector9 = SVector<f64, 9>;

pub(super) const X: usize = 0;
pub(super) const Y: usize = 1;
pub(super) const STEER: usize = 2;
pub(super) const SPEED: usize = 3;
pub(super) const YAW: usize = 4;
pub(super) const YAW_RATE: usize = 5;
pub(super) const SIDE_SLIP: usize = 6;
pub(super) const OMEGA_FRONT: usize = 7;
pub(super) const OMEGA_REAR: usize = 8;

/// Around this speed, m/s, the car blends from the kinematic model to the tyres'. CommonRoad
/// blends at 0.2 m/s; the wheel-speed equations are stiff in proportion to 1/speed, and at
/// 2 m/s the integrator's substeps stay few (see [`stiffness`]) while a car at walking pace
/// still follows its wheels as a real one does.
pub(super) const V_BLEND: f64 = 2.0;
/// The blend's width, m/s.
const V_BLEND_WIDTH: f64 = 0.5;
/// Below this speed, m/s, slip angles are not computed and slip ratios divide by it.
const V_MIN: f64 = 0.1;
/// The time constant, s, of the wheels' kinematic speed (CommonRoad's).
const WHEEL_LAG: f64 = 0.02;
/// The time constant, s, with which a slide dies out at walking pace.
const SLIDE_LAG: f64 = 0.1;

/// The tyres' work on one axle, as telemetry reports it.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct AxleForces {
    /// Slip angle, rad (positive when the tyre points to the right of its motion).
    pub slip_angle: f64,
    /// Longitudinal slip ratio 1 − r·ω/u: negative spinning, positive braking, 1 locked.
    pub slip_ratio: f64,
    /// Vertical load, N.
    pub load: f64,
    /// Force along the wheel, N (positive forward).
    pub longitudinal_force: f64,
    /// Force across the wheel, N (positive to the left).
    pub lateral_force: f64,
}

/// Everything one step holds constant.
pub(super) struct StepConstants<'a> {
    pub(super) tyre: &'a PacejkaTyre,
    pub(super) torque_curve: &'a [TorqueSegment],
    /// Centre of gravity to the front and rear axle, and the wheelbase, m.
    pub(super) a: f64,
    pub(super) b: f64,
    pub(super) wheelbase: f64,
    pub(super) mass: f64,
    pub(super) yaw_inertia: f64,
    pub(super) cg_height: f64,
    pub(super) wheel_radius: f64,
    pub(super) front_wheel_inertia: f64,
    pub(super) rear_wheel_inertia: f64,
    /// The engine's spin inertia seen at the rear wheels in this gear, kg·m².
    pub(super) engine_inertia: f64,
    /// The steering angle's rate over this step, rad/s.
    pub(super) steer_rate: f64,
    /// Throttle, with the turning loss and the gear's direction already applied.
    pub(super) throttle: f64,
    /// Engine rpm per rad/s of the rear wheels in this gear, and wheel torque per N·m of
    /// engine torque (signed: negative in reverse).
    pub(super) rpm_per_omega: f64,
    pub(super) wheel_torque_per_torque: f64,
    pub(super) idle_rpm: f64,
    pub(super) redline_rpm: f64,
    pub(super) cut_end_rpm: f64,
    /// Braking torque on the front and rear axle, N·m.
    pub(super) brake_front: f64,
    pub(super) brake_rear: f64,
    /// Surface friction relative to dry asphalt: scales the tyres' forces.
    pub(super) grip: f64,
    pub(super) grounded: bool,
    /// Weight pressing on the road, m·g·cosθ·cosφ, N.
    pub(super) weight_normal: f64,
    /// Gravity along and across the car, m/s² (the slope pulls back uphill; across, positive
    /// to the left).
    pub(super) gravity_along: f64,
    pub(super) gravity_side: f64,
    /// Rolling resistance μ_r·g·cosθ·cosφ, m/s².
    pub(super) rolling: f64,
    /// ½·C_D·ρ·A / m, 1/m.
    pub(super) drag_per_v2: f64,
    /// The longitudinal acceleration that moves load between the axles this step (the last
    /// step's: load transfer follows the acceleration, it does not cause it).
    pub(super) transfer_acceleration: f64,
    /// The car starts this step at rest and its brakes and rolling resistance hold it.
    pub(super) held: bool,
    /// The sign of the speed at the step's start: brakes and rolling resistance oppose that
    /// motion through the whole step, so a car slowing to a stop crosses zero within one step
    /// (where the step stops it) instead of creeping, as a force that flips sign between the
    /// integrator's stages would make it.
    pub(super) moving: f64,
}

/// What one evaluation computes besides the derivatives.
pub(super) struct Evaluation {
    pub(super) derivative: Vector9,
    pub(super) front: AxleForces,
    pub(super) rear: AxleForces,
}

impl StepConstants<'_> {
    /// Engine torque at the rear wheels' speed, at the wheels, N·m.
    pub(super) fn wheel_torque(&self, omega_rear: f64) -> f64 {
        let rpm = (omega_rear.abs() * self.rpm_per_omega).max(self.idle_rpm);
        let cut =
            ((self.cut_end_rpm - rpm) / (self.cut_end_rpm - self.redline_rpm)).clamp(0.0, 1.0);
        self.throttle * cut * torque_at(self.torque_curve, rpm) * self.wheel_torque_per_torque
    }

    /// The axles' vertical loads, N, with the load the acceleration moves.
    fn loads(&self) -> (f64, f64) {
        if !self.grounded {
            return (0.0, 0.0);
        }
        let transfer = self.mass * self.transfer_acceleration * self.cg_height;
        (
            ((self.weight_normal * self.b - transfer) / self.wheelbase).max(0.0),
            ((self.weight_normal * self.a + transfer) / self.wheelbase).max(0.0),
        )
    }

    /// The longitudinal acceleration of the kinematic model, m/s²: drive, brakes, rolling,
    /// drag and slope straight on the body, the drive within the rear tyres' peak grip.
    fn kinematic_acceleration(&self, speed: f64, omega_rear: f64, rear_load: f64) -> f64 {
        // `speed` sets only the drag; the Coulomb forces follow `moving`.
        if self.held {
            return 0.0;
        }
        let peak = self.tyre.p_dx1 * self.grip;
        let drive = (self.wheel_torque(omega_rear) / self.wheel_radius)
            .clamp(-peak * rear_load, peak * rear_load);
        let brakes = ((self.brake_front + self.brake_rear) / self.wheel_radius)
            .min(peak * self.weight_normal);
        let opposing = brakes + self.rolling * self.mass;
        let opposing = if self.moving > 0.0 {
            opposing
        } else if self.moving < 0.0 {
            -opposing
        } else {
            // At rest the brakes and rolling resistance hold up to what would move the car.
            let push = drive + self.mass * self.gravity_along;
            push.clamp(-opposing, opposing)
        };
        (drive - opposing) / self.mass + self.gravity_along - self.drag_per_v2 * speed * speed.abs()
    }

    /// The derivative at `y`, with the tyres' forces.
    pub(super) fn evaluate(&self, y: &Vector9) -> Evaluation {
        let (delta, v, yaw_rate, beta) = (y[STEER], y[SPEED], y[YAW_RATE], y[SIDE_SLIP]);
        let (omega_f, omega_r) = (y[OMEGA_FRONT].max(0.0), y[OMEGA_REAR].max(0.0));
        let (a, b, l) = (self.a, self.b, self.wheelbase);
        let (sin_beta, cos_beta) = sin_cos(beta);
        let (sin_delta, cos_delta) = sin_cos(delta);
        let (f_zf, f_zr) = self.loads();

        // Slip angles and slip ratios. CommonRoad divides by the forward speed, which a
        // spinning car reverses: its magnitude keeps a tyre's force against the contact's
        // sideways motion, and a wheel rolling backwards over the road slips as a locked one.
        let forward = v * cos_beta;
        let along = forward.abs().max(V_MIN);
        let (alpha_f, alpha_r) = if v > V_MIN {
            (
                atan((v * sin_beta + yaw_rate * a) / along) - delta,
                atan((v * sin_beta - yaw_rate * b) / along),
            )
        } else {
            (0.0, 0.0)
        };
        let backwards = forward < 0.0;
        let u_wf = (forward * cos_delta + (v * sin_beta + a * yaw_rate) * sin_delta).abs();
        let u_wr = forward.abs();
        let slip = |omega: f64, u: f64| {
            let rolled = self.wheel_radius * omega / u.max(V_MIN);
            if backwards {
                1.0 + rolled
            } else {
                1.0 - rolled
            }
        };
        // A car held at rest has no slip: its tyres carry only its weight.
        let (s_f, s_r) = if self.held {
            (0.0, 0.0)
        } else {
            (slip(omega_f, u_wf), slip(omega_r, u_wr))
        };
        let mut front = self.axle(s_f, alpha_f, f_zf);
        let mut rear = self.axle(s_r, alpha_r, f_zr);
        if self.held {
            for axle in [&mut front, &mut rear] {
                axle.longitudinal_force = 0.0;
                axle.lateral_force = 0.0;
            }
        }
        if backwards {
            front.longitudinal_force = -front.longitudinal_force;
            rear.longitudinal_force = -rear.longitudinal_force;
        }
        let (f_xf, f_yf, f_xr, f_yr) = (
            front.longitudinal_force,
            front.lateral_force,
            rear.longitudinal_force,
            rear.lateral_force,
        );

        // The tyres' model, with drag, rolling resistance and gravity.
        let (sin_db, cos_db) = sin_cos(delta - beta);
        let resist = self.rolling + self.drag_per_v2 * v * v;
        let (g_x, g_y) = (self.gravity_along, self.gravity_side);
        let d_v = (-f_yf * sin_db + f_yr * sin_beta + f_xr * cos_beta + f_xf * cos_db) / self.mass
            + g_x * cos_beta
            + g_y * sin_beta
            - resist;
        let dd_psi = (f_yf * cos_delta * a - f_yr * b + f_xf * sin_delta * a) / self.yaw_inertia;
        let d_beta = if v > V_MIN {
            -yaw_rate
                + ((f_yf * cos_db + f_yr * cos_beta - f_xr * sin_beta + f_xf * sin_db) / self.mass
                    - g_x * sin_beta
                    + g_y * cos_beta)
                    / v
        } else {
            0.0
        };
        let drive = self.wheel_torque(omega_r);
        // In gear above idle the engine turns with the wheels; below, its clutch slips.
        let rear_inertia = if omega_r * self.rpm_per_omega > self.idle_rpm {
            self.rear_wheel_inertia + self.engine_inertia
        } else {
            self.rear_wheel_inertia
        };
        let d_omega_f = wheel_rate(
            y[OMEGA_FRONT],
            -self.wheel_radius * f_xf,
            self.brake_front,
            self.front_wheel_inertia,
        );
        let d_omega_r = wheel_rate(
            y[OMEGA_REAR],
            drive - self.wheel_radius * f_xr,
            self.brake_rear,
            rear_inertia,
        );

        // The kinematic model (CommonRoad's), which the tyres' blends into at low speed.
        let u1 = self.kinematic_acceleration(v, omega_r, f_zr);
        let tan_delta = tan(delta);
        let beta_ks = atan(tan_delta * b / l);
        let yaw_rate_ks = v * crate::math::cos(beta_ks) * tan_delta / l;
        let u0 = self.steer_rate;
        let d_beta_ks =
            (b * u0) / (l * (cos_delta * cos_delta) * (1.0 + square(square(tan_delta) * b / l)));
        let dd_psi_ks = (u1 * cos_beta * tan_delta - v * sin_beta * d_beta_ks * tan_delta
            + v * cos_beta * u0 / (cos_delta * cos_delta))
            / l;
        // At walking pace the tyres take out any slide quickly: the side-slip relaxes to the
        // steering's (CommonRoad's kinematic model keeps it).
        let d_beta_ks = d_beta_ks + (beta_ks - beta) / SLIDE_LAG;
        let rolling_f = if backwards { 0.0 } else { u_wf };
        let rolling_r = if backwards { 0.0 } else { u_wr };
        let d_omega_f_ks = (rolling_f / self.wheel_radius - omega_f) / WHEEL_LAG;
        let d_omega_r_ks = (rolling_r / self.wheel_radius - omega_r) / WHEEL_LAG;

        let w_std = dynamic_weight(v);
        let w_ks = 1.0 - w_std;
        let (sin_course, cos_course) = sin_cos(beta + y[YAW]);
        let d_v = if self.held {
            0.0
        } else {
            w_std * d_v + w_ks * u1
        };
        Evaluation {
            derivative: Vector9::from([
                v * cos_course,
                v * sin_course,
                u0,
                d_v,
                w_std * yaw_rate + w_ks * yaw_rate_ks,
                w_std * dd_psi + w_ks * dd_psi_ks,
                w_std * d_beta + w_ks * d_beta_ks,
                w_std * d_omega_f + w_ks * d_omega_f_ks,
                w_std * d_omega_r + w_ks * d_omega_r_ks,
            ]),
            front,
            rear,
        }
    }

    /// One axle's tyre forces under slip ratio `slip` and slip angle `alpha` with load `load`:
    /// CommonRoad's pure, then combined, slip, scaled by the surface's grip.
    fn axle(&self, slip: f64, alpha: f64, load: f64) -> AxleForces {
        let (longitudinal_force, lateral_force) = if load > 0.0 {
            let t = self.tyre;
            let f0_x = t.longitudinal(slip, 0.0, load);
            let (f0_y, mu_y) = t.lateral(alpha, 0.0, load);
            (
                t.longitudinal_combined(slip, alpha, f0_x) * self.grip,
                t.lateral_combined(slip, alpha, 0.0, mu_y, load, f0_y) * self.grip,
            )
        } else {
            (0.0, 0.0)
        };
        AxleForces {
            slip_angle: alpha,
            slip_ratio: slip,
            load,
            longitudinal_force,
            lateral_force,
        }
    }
}

impl Ode<9> for StepConstants<'_> {
    fn derivatives(&self, _t: f64, y: &Vector9) -> Vector9 {
        self.evaluate(y).derivative
    }
}

/// The spin acceleration of a wheel at `omega` (rad/s) under `torque` (drive and the road's,
/// N·m) and a brake of `brake` N·m, with spin inertia `inertia`: a brake opposes the spin, and
/// holds a stopped wheel until the rest of the torque exceeds it.
fn wheel_rate(omega: f64, torque: f64, brake: f64, inertia: f64) -> f64 {
    if omega > 0.0 {
        (torque - brake) / inertia
    } else {
        (torque - brake).max(0.0) / inertia
    }
}

/// The tyres' model's share at speed `v`, m/s: 0 at rest, 1 above the blend.
pub(super) fn dynamic_weight(v: f64) -> f64 {
    0.5 * (tanh((v - V_BLEND) / V_BLEND_WIDTH) + 1.0)
}

/// The fastest decay rate, 1/s, of the equations at speed `v` with the largest axle load
/// `load`: the wheels' spin (r²·K_x/(I·u)) and the body's side-slip and yaw ((C_f + C_r)/(m·v),
/// C·a²/(I_z·v)), each weighted by the tyres' share, plus the kinematic wheels' lag. RK4 is
/// stable for decay rates up to 2.78 per step; the car takes as many substeps as keep it
/// below 2.
pub(super) fn stiffness(c: &StepConstants<'_>, v: f64, load: f64) -> f64 {
    let u = v.abs().max(V_MIN);
    let t = c.tyre;
    let k_x = t.p_kx1 * load * c.grip;
    let k_y = t.p_ky1.abs() * load * c.grip;
    let r2 = c.wheel_radius * c.wheel_radius;
    let wheels = r2 * k_x / (c.front_wheel_inertia.min(c.rear_wheel_inertia) * u);
    let arm = c.a.max(c.b);
    let body = 2.0 * k_y / (c.mass * u) + k_y * arm * arm / (c.yaw_inertia * u);
    dynamic_weight(v) * (wheels + body) + 1.0 / WHEEL_LAG
}

/// x², as CommonRoad's `x ** 2` computes it (one rounding).
fn square(x: f64) -> f64 {
    x * x
}
