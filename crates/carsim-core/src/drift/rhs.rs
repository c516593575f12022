//! The drift model's right-hand side, following `vehicle_dynamics_std` (and the constraint and
//! kinematic helpers it calls) of `commonroad-vehicle-models` 3.0.2 operation for operation, so
//! that the two agree to rounding.

use super::{DriftInputs, DriftParams, DriftState, LongitudinalLimits, SteeringLimits};
use crate::math::{atan, cos, sin, tan, tanh};

/// Gravity, m/s², as CommonRoad sets it.
const G: f64 = 9.81;
/// Around this speed, m/s, the model blends from kinematic to dynamic ...
const V_BLEND: f64 = 0.2;
/// ... over about this width, m/s.
const V_BLEND_WIDTH: f64 = 0.05;
/// Below this speed, m/s, slip angles and side-slip are not computed (they divide by it).
const V_MIN: f64 = V_BLEND / 2.0;
/// The time constant, s, of the wheels' kinematic speed.
const WHEEL_LAG: f64 = 0.02;

/// The steering velocity allowed at steering angle `angle` (CommonRoad's
/// `steering_constraints`).
fn steering_rate(angle: f64, rate: f64, p: &SteeringLimits) -> f64 {
    if (angle <= p.min && rate <= 0.0) || (angle >= p.max && rate >= 0.0) {
        0.0
    } else if rate <= p.v_min {
        p.v_min
    } else if rate >= p.v_max {
        p.v_max
    } else {
        rate
    }
}

/// The acceleration allowed at speed `speed` (CommonRoad's `acceleration_constraints`).
fn acceleration(speed: f64, acceleration: f64, p: &LongitudinalLimits) -> f64 {
    let positive_limit = if speed > p.v_switch {
        p.a_max * p.v_switch / speed
    } else {
        p.a_max
    };
    if (speed <= p.v_min && acceleration <= 0.0) || (speed >= p.v_max && acceleration >= 0.0) {
        0.0
    } else if acceleration <= -p.a_max {
        -p.a_max
    } else if acceleration >= positive_limit {
        positive_limit
    } else {
        acceleration
    }
}

/// The state's derivative under `input` (CommonRoad's `vehicle_dynamics_std`).
pub fn drift_rhs(state: &DriftState, input: &DriftInputs, p: &DriftParams) -> DriftState {
    let x = state.to_array();
    let (lf, lr) = (p.a, p.b);
    let lwb = p.a + p.b;
    let m = p.m;
    let i = p.i_z;
    let u0 = steering_rate(x[2], input.steer_rate, &p.steering);
    let u1 = acceleration(x[3], input.acceleration, &p.longitudinal);

    // Slip angles of the tyres.
    let (alpha_f, alpha_r) = if x[3] > V_MIN {
        (
            atan((x[3] * sin(x[6]) + x[5] * lf) / (x[3] * cos(x[6]))) - x[2],
            atan((x[3] * sin(x[6]) - x[5] * lr) / (x[3] * cos(x[6]))),
        )
    } else {
        (0.0, 0.0)
    };
    // Vertical loads, with the load the acceleration moves.
    let f_zf = m * (-u1 * p.h_s + G * lr) / (lr + lf);
    let f_zr = m * (u1 * p.h_s + G * lf) / (lr + lf);
    // The wheels' speeds over the ground, and their longitudinal slips.
    let u_wf =
        (x[3] * cos(x[6]) * cos(x[2]) + (x[3] * sin(x[6]) + p.a * x[5]) * sin(x[2])).max(0.0);
    let u_wr = (x[3] * cos(x[6])).max(0.0);
    let s_f = 1.0 - p.r_w * x[7] / u_wf.max(V_MIN);
    let s_r = 1.0 - p.r_w * x[8] / u_wr.max(V_MIN);
    // Tyre forces: pure slip, then combined.
    let t = &p.tyre;
    let f0_xf = t.longitudinal(s_f, 0.0, f_zf);
    let f0_xr = t.longitudinal(s_r, 0.0, f_zr);
    let (f0_yf, mu_yf) = t.lateral(alpha_f, 0.0, f_zf);
    let (f0_yr, mu_yr) = t.lateral(alpha_r, 0.0, f_zr);
    let f_xf = t.longitudinal_combined(s_f, alpha_f, f0_xf);
    let f_xr = t.longitudinal_combined(s_r, alpha_r, f0_xr);
    let f_yf = t.lateral_combined(s_f, alpha_f, 0.0, mu_yf, f_zf, f0_yf);
    let f_yr = t.lateral_combined(s_r, alpha_r, 0.0, mu_yr, f_zr, f0_yr);
    // The acceleration as brake and engine torque.
    let (t_b, t_e) = if u1 > 0.0 {
        (0.0, m * p.r_w * u1)
    } else {
        (m * p.r_w * u1, 0.0)
    };

    let d_v = 1.0 / m
        * (-f_yf * sin(x[2] - x[6])
            + f_yr * sin(x[6])
            + f_xr * cos(x[6])
            + f_xf * cos(x[2] - x[6]));
    let dd_psi = 1.0 / i * (f_yf * cos(x[2]) * lf - f_yr * lr + f_xf * sin(x[2]) * lf);
    let d_beta = if x[3] > V_MIN {
        -x[5]
            + 1.0 / (m * x[3])
                * (f_yf * cos(x[2] - x[6]) + f_yr * cos(x[6]) - f_xr * sin(x[6])
                    + f_xf * sin(x[2] - x[6]))
    } else {
        0.0
    };
    // Wheel dynamics: a wheel never spins backwards.
    let d_omega_f = if x[7] >= 0.0 {
        1.0 / p.i_y_w * (-p.r_w * f_xf + p.t_sb * t_b + p.t_se * t_e)
    } else {
        0.0
    };
    let omega_f = x[7].max(0.0);
    let d_omega_r = if x[8] >= 0.0 {
        1.0 / p.i_y_w * (-p.r_w * f_xr + (1.0 - p.t_sb) * t_b + (1.0 - p.t_se) * t_e)
    } else {
        0.0
    };
    let omega_r = x[8].max(0.0);

    // The kinematic model, which the dynamic one blends into at low speed.
    let beta_ks = atan(tan(x[2]) * p.b / lwb);
    let yaw_rate_ks = x[3] * cos(beta_ks) * tan(x[2]) / lwb;
    let cos_steer = cos(x[2]);
    let d_beta_ks = (p.b * u0)
        / (lwb * (cos_steer * cos_steer) * (1.0 + square(square(tan(x[2])) * p.b / lwb)));
    let dd_psi_ks = 1.0 / lwb
        * (u1 * cos(x[6]) * tan(x[2]) - x[3] * sin(x[6]) * d_beta_ks * tan(x[2])
            + x[3] * cos(x[6]) * u0 / (cos_steer * cos_steer));
    let d_omega_f_ks = (1.0 / WHEEL_LAG) * (u_wf / p.r_w - omega_f);
    let d_omega_r_ks = (1.0 / WHEEL_LAG) * (u_wr / p.r_w - omega_r);

    let w_std = 0.5 * (tanh((x[3] - V_BLEND) / V_BLEND_WIDTH) + 1.0);
    let w_ks = 1.0 - w_std;
    DriftState {
        x: x[3] * cos(x[6] + x[4]),
        y: x[3] * sin(x[6] + x[4]),
        steer: u0,
        speed: w_std * d_v + w_ks * u1,
        yaw: w_std * x[5] + w_ks * yaw_rate_ks,
        yaw_rate: w_std * dd_psi + w_ks * dd_psi_ks,
        slip_angle: w_std * d_beta + w_ks * d_beta_ks,
        omega_front: w_std * d_omega_f + w_ks * d_omega_f_ks,
        omega_rear: w_std * d_omega_r + w_ks * d_omega_r_ks,
    }
}

/// x², as Python's `x ** 2` computes it (one rounding).
fn square(x: f64) -> f64 {
    x * x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rolling(speed: f64) -> DriftState {
        let p = DriftParams::commonroad_bmw_320i();
        DriftState {
            speed,
            omega_front: speed / p.r_w,
            omega_rear: speed / p.r_w,
            ..DriftState::default()
        }
    }

    #[test]
    fn a_car_rolling_straight_with_no_input_coasts_on() {
        let p = DriftParams::commonroad_bmw_320i();
        let d = drift_rhs(&rolling(20.0), &DriftInputs::default(), &p);
        // No slip and no slip angle: only the fitted curves' small offsets act (their shift
        // p_hx1 makes a force at zero slip, 0.28 m/s² here).
        assert!(d.speed.abs() < 0.5 && d.yaw_rate.abs() < 0.1, "{d:?}");
        assert_eq!((d.x, d.y, d.steer, d.yaw), (20.0, 0.0, 0.0, 0.0));
    }

    #[test]
    fn braking_slows_the_wheels_and_steering_turns_the_car() {
        let p = DriftParams::commonroad_bmw_320i();
        let brake = DriftInputs {
            acceleration: -5.0,
            ..DriftInputs::default()
        };
        let d = drift_rhs(&rolling(20.0), &brake, &p);
        assert!(d.omega_front < -10.0 && d.omega_rear < -5.0, "{d:?}");
        // Two thirds of the braking torque is on the front wheel (T_sb = 0.66).
        assert!(d.omega_front < d.omega_rear);
        let turning = DriftState {
            steer: 0.05,
            ..rolling(20.0)
        };
        let d = drift_rhs(&turning, &DriftInputs::default(), &p);
        assert!(d.yaw_rate > 1.0, "a left steer yaws left: {d:?}");
        // Steering is limited to its rate and stops at full lock.
        let fast = DriftInputs {
            steer_rate: 3.0,
            ..DriftInputs::default()
        };
        assert_eq!(drift_rhs(&turning, &fast, &p).steer, 0.4);
        let locked = DriftState {
            steer: 1.066,
            ..rolling(20.0)
        };
        assert_eq!(drift_rhs(&locked, &fast, &p).steer, 0.0);
    }
}
