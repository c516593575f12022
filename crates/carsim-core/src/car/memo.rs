//! What a car works out once and keeps: constants derived from its parameters, and the last
//! steering angle's sine and cosine.

use crate::engine::rpm_from_speed;
use crate::math;
use crate::params::CarParams;

/// The last angle whose sine and cosine were computed: a pure memo (the same angle always gives
/// the same values), so it saves the library call on constant slopes and held steering without
/// making results depend on history.
#[derive(Debug, Clone, Copy)]
pub(super) struct SinCosMemo {
    pub(super) angle: f64,
    pub(super) sin: f64,
    pub(super) cos: f64,
}

impl Default for SinCosMemo {
    fn default() -> Self {
        SinCosMemo {
            angle: 0.0,
            sin: 0.0,
            cos: 1.0,
        }
    }
}

impl SinCosMemo {
    pub(super) fn get(&mut self, angle: f64) -> (f64, f64) {
        if angle.to_bits() != self.angle.to_bits() {
            let (sin, cos) = math::sin_cos(angle);
            *self = SinCosMemo { angle, sin, cos };
        }
        (self.sin, self.cos)
    }
}

/// Constants derived once from the parameters, kept out of the per-step work.
#[derive(Debug, Clone, Copy)]
pub(super) struct Derived {
    pub(super) max_wheel_angle: f64,
    pub(super) drag_per_v2: f64,
    /// h / l, for the load transfer of the traction limit.
    pub(super) cg_over_wheelbase: f64,
    pub(super) inverse_mass: f64,
    pub(super) inverse_wheelbase: f64,
    pub(super) inverse_sin_max_wheel_angle: f64,
    pub(super) inverse_cut_width: f64,
    pub(super) inverse_relaxation: f64,
    /// Engine rpm per m/s and wheel force per N·m, per unit gear ratio: 60·G/(2π·r_w), G/r_w.
    pub(super) rpm_per_speed_per_ratio: f64,
    pub(super) force_per_torque_per_ratio: f64,
}

impl Derived {
    pub(super) fn new(p: &CarParams) -> Self {
        let max_wheel_angle = p.steering.max_wheel_angle_deg.to_radians();
        Derived {
            max_wheel_angle,
            drag_per_v2: 0.5 * p.body.drag_coefficient * p.body.air_density * p.body.frontal_area
                / p.body.mass,
            cg_over_wheelbase: p.body.cg_height / p.body.wheelbase,
            inverse_mass: 1.0 / p.body.mass,
            inverse_wheelbase: 1.0 / p.body.wheelbase,
            inverse_sin_max_wheel_angle: 1.0 / math::sin(max_wheel_angle),
            inverse_cut_width: 1.0 / (p.engine.redline_rpm * 0.01),
            inverse_relaxation: 1.0 / p.steering.slip_relaxation_time,
            rpm_per_speed_per_ratio: rpm_from_speed(
                1.0,
                1.0,
                p.drivetrain.final_drive,
                p.tyres.wheel_radius,
            ),
            force_per_torque_per_ratio: p.drivetrain.final_drive / p.tyres.wheel_radius,
        }
    }
}
