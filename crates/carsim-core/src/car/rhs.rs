//! The right-hand side of the car's equations of motion: the forces on the car and its rates
//! of change (position, heading, forward and sideways speed) for one step's constants, as the
//! RK4 integrator asks for them.

use nalgebra::SVector;

use crate::engine::torque_at;
use crate::math;
use crate::ode::Ode;
use crate::params::TorqueSegment;

/// Constants of one step: everything the right-hand side needs besides the state.
pub(super) struct StepConstants<'a> {
    pub(super) torque_curve: &'a [TorqueSegment],
    pub(super) drag_per_v2: f64,
    pub(super) grounded: bool,
    pub(super) cos_slope: f64,
    pub(super) cos_bank: f64,
    /// 1 / m.
    pub(super) inverse_mass: f64,
    /// Gravity along the slope, m·g·sinθ, N.
    pub(super) gravity_along: f64,
    /// Engine push direction (+1 forward gear, −1 reverse, 0 neutral).
    pub(super) direction: f64,
    /// Engine rpm per m/s of road speed in the current gear, 60·g_k·G/(2π·r_w).
    pub(super) rpm_per_speed: f64,
    pub(super) idle_rpm: f64,
    pub(super) redline_rpm: f64,
    /// Where the fuel cut is complete, and 1 / the width of its ramp.
    pub(super) cut_end_rpm: f64,
    pub(super) inverse_cut_width: f64,
    /// The torque segment at the step's starting rpm, valid on [window_from, window_to): the
    /// stages of a step nearly always stay on it, which saves searching the curve.
    pub(super) window_from: f64,
    pub(super) window_to: f64,
    pub(super) window_b: f64,
    pub(super) window_d: f64,
    /// Wheel force per N·m of engine torque, × throttle × the turning loss: g_k·G/r_w·share.
    pub(super) force_per_torque: f64,
    /// Traction limit of the drive force, N (infinite when switched off).
    pub(super) traction_limit: f64,
    /// Rolling friction plus brakes, N: Coulomb forces that oppose motion.
    pub(super) resistance: f64,
    /// sin δ / l.
    pub(super) curvature_per_speed: f64,
    /// Front axle's share of the side force × |sin δ|: the backward part of the side force of
    /// steered front wheels (cornering drag).
    pub(super) cornering_drag: f64,
    /// Lateral grip μ_k·g·cosθ·cosφ, m/s².
    pub(super) lateral_grip: f64,
    /// (1 + slide_yaw_margin) × the lateral grip: the most v·yaw rate a slide allows, m/s².
    pub(super) slide_lateral_limit: f64,
    /// Gravity across the car on a bank, −g·sinφ·cosθ, m/s² (positive to the left).
    pub(super) gravity_side: f64,
    /// 1 / slip_relaxation_time.
    pub(super) inverse_relaxation: f64,
    /// The car starts this step at rest and static friction holds it.
    pub(super) held: bool,
    /// Heading at the start of the step, and its sine and cosine.
    pub(super) heading0: f64,
    pub(super) sin_heading0: f64,
    pub(super) cos_heading0: f64,
}

/// `a.max(b)` without NaN handling (inputs here are never NaN): a single `maxsd`.
#[inline(always)]
pub(super) fn max(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// `a.min(b)` without NaN handling: a single `minsd`.
#[inline(always)]
pub(super) fn min(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// State vector of the integrator: x, y, heading, forward speed, sideways speed.
pub(super) type Vector5 = SVector<f64, 5>;

pub(super) const X: usize = 0;
pub(super) const Y: usize = 1;
pub(super) const HEADING: usize = 2;
pub(super) const SPEED: usize = 3;
pub(super) const SLIP: usize = 4;

/// Sideways speed below which a car at rest is considered still, m/s.
pub(super) const STILL_SLIP: f64 = 1e-3;

impl StepConstants<'_> {
    /// Engine force at the wheels at forward speed `v`, N, before the traction limit.
    #[inline(always)]
    pub(super) fn engine_force(&self, v: f64) -> f64 {
        if self.force_per_torque == 0.0 {
            return 0.0;
        }
        let rpm = max(self.rpm_per_speed * v.abs(), self.idle_rpm);
        let torque = if rpm >= self.window_from && rpm < self.window_to {
            self.window_b * rpm + self.window_d
        } else {
            torque_at(self.torque_curve, rpm)
        };
        if rpm <= self.redline_rpm {
            self.force_per_torque * torque
        } else {
            // Fuel cut above the redline, ramped over 1 % so the integrator sees no step.
            let cut = max(
                min((self.cut_end_rpm - rpm) * self.inverse_cut_width, 1.0),
                0.0,
            );
            self.force_per_torque * cut * torque
        }
    }

    /// The engine's push after the traction limit, N, signed along the heading.
    #[inline(always)]
    pub(super) fn drive_force(&self, v: f64) -> f64 {
        self.direction * min(self.engine_force(v), self.traction_limit)
    }

    /// Engine plus gravity along the heading, N: what static friction must hold at rest.
    pub(super) fn drive_at_rest(&self) -> f64 {
        self.drive_force(0.0) - self.gravity_along
    }

    /// sin and cos of a stage's heading, by angle addition from the step's start: the heading
    /// changes by a few hundredths of a radian per step, where a short series is exact to
    /// double precision and much cheaper than a full `sin_cos` at every RK4 stage.
    #[inline(always)]
    pub(super) fn heading_sin_cos(&self, heading: f64) -> (f64, f64) {
        let d = heading - self.heading0;
        if d == 0.0 {
            return (self.sin_heading0, self.cos_heading0);
        }
        if d.abs() > 0.05 {
            return math::sin_cos(heading);
        }
        let d2 = d * d;
        // Taylor terms to d⁷ / d⁸: the remainders d⁹/9! and d¹⁰/10! are below 1e-17 for |d| ≤ 0.05.
        let sin_d =
            d * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) * (1.0 - d2 * (1.0 / 42.0))));
        let cos_d = 1.0
            - d2 * 0.5
                * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0) * (1.0 - d2 * (1.0 / 56.0))));
        (
            self.sin_heading0 * cos_d + self.cos_heading0 * sin_d,
            self.cos_heading0 * cos_d - self.sin_heading0 * sin_d,
        )
    }

    /// The seed's yaw rate v / r_c = v·sin δ / l, limited while sliding to
    /// (1 + slide_yaw_margin) × the grip-limited path's rate, grip / |v|.
    #[inline(always)]
    pub(super) fn yaw_rate(&self, v: f64) -> f64 {
        let geometric = v * self.curvature_per_speed;
        if (geometric * v).abs() <= self.slide_lateral_limit {
            geometric
        } else {
            geometric.signum() * self.slide_lateral_limit / v.abs()
        }
    }

    #[inline(always)]
    /// The right-hand side of the car's ODE: d/dt of (x, y, heading, speed, sideways speed).
    pub(super) fn rates(&self, y: &Vector5) -> Vector5 {
        let (sin_h, cos_h) = self.heading_sin_cos(y[HEADING]);
        let v = y[SPEED];
        let slip = y[SLIP];
        let ground_speed = (v * v + slip * slip).sqrt();
        // Drag opposes the motion over the ground, whichever way the car moves.
        let mut dv = -self.drag_per_v2 * ground_speed * v;
        let mut dslip = -self.drag_per_v2 * ground_speed * slip;
        let mut yaw_rate = 0.0;
        if self.grounded {
            // The direction of motion: 0 at rest, where Coulomb forces act as static friction.
            let moving = if v > 0.0 {
                1.0
            } else if v < 0.0 {
                -1.0
            } else {
                0.0
            };
            if !self.held {
                let drive = self.drive_force(v) - self.gravity_along;
                let coulomb = if moving != 0.0 {
                    -moving * self.resistance
                } else {
                    // Static friction: holds up to its limit, never pushes.
                    min(max(-drive, -self.resistance), self.resistance)
                };
                dv += (drive + coulomb) * self.inverse_mass;
            }
            yaw_rate = self.yaw_rate(v);
            let wanted = yaw_rate * v - self.gravity_side - slip * self.inverse_relaxation;
            let tyre = min(max(wanted, -self.lateral_grip), self.lateral_grip);
            // Body-frame kinematics: turning rotates the velocity between the two axes.
            dv += yaw_rate * slip - moving * tyre.abs() * self.cornering_drag;
            dslip += tyre + self.gravity_side - yaw_rate * v;
        }
        let along = v * self.cos_slope;
        let across = slip * self.cos_bank;
        Vector5::new(
            along * cos_h - across * sin_h,
            along * sin_h + across * cos_h,
            yaw_rate,
            dv,
            dslip,
        )
    }
}

impl Ode<5> for StepConstants<'_> {
    #[inline(always)]
    fn derivatives(&self, _t: f64, y: &Vector5) -> Vector5 {
        self.rates(y)
    }
}
