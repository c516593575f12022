//! The seed's longitudinal force terms, one function each, named as the seed names them.
//!
//! With the engine on a straight torque segment `T_e = b·Ω_e + d`, full throttle, forward motion
//! and a slope θ (positive uphill), the seed's acceleration is
//! `a = dv/dt = c1·v² + c2·v + c3 + c4`. The car model evaluates the same forces one by one so it
//! can also handle part throttle, brakes, reverse and standstill; these functions are the
//! equations as written, for tests and for readers.

use std::f64::consts::PI;

use crate::math;

/// Standard gravity, m/s².
pub const G: f64 = 9.81;

/// `c1 = −½ · C_D · ρ · A / m`: aerodynamic drag per v², 1/m.
pub fn c1(drag_coefficient: f64, air_density: f64, frontal_area: f64, mass: f64) -> f64 {
    -0.5 * drag_coefficient * air_density * frontal_area / mass
}

/// `c2 = 60 · g_k² · G² · b / (2π · m · r_w²)`: the torque curve's slope seen at the wheels, 1/s.
pub fn c2(gear_ratio: f64, final_drive: f64, b: f64, mass: f64, wheel_radius: f64) -> f64 {
    60.0 * (gear_ratio * gear_ratio) * (final_drive * final_drive) * b
        / (2.0 * PI * mass * (wheel_radius * wheel_radius))
}

/// `c3 = g_k · G · d / (m · r_w)`: the torque curve's intercept seen at the wheels, m/s².
pub fn c3(gear_ratio: f64, final_drive: f64, d: f64, mass: f64, wheel_radius: f64) -> f64 {
    gear_ratio * final_drive * d / (mass * wheel_radius)
}

/// `c4 = −μ_r · g · cosθ − g · sinθ`: rolling friction and gravity along a slope θ, m/s².
pub fn c4(rolling_friction: f64, slope: f64) -> f64 {
    -rolling_friction * G * math::cos(slope) - G * math::sin(slope)
}

/// Aerodynamic drag force `F_D = ½ · C_D · ρ · v² · A`, N (magnitude).
pub fn drag_force(drag_coefficient: f64, air_density: f64, frontal_area: f64, speed: f64) -> f64 {
    0.5 * drag_coefficient * air_density * speed * speed * frontal_area
}

/// Rolling friction force `F_r = μ_r · m · g · cosθ`, N (magnitude; it opposes motion).
pub fn rolling_friction_force(rolling_friction: f64, mass: f64, slope: f64) -> f64 {
    rolling_friction * mass * G * math::cos(slope)
}

/// Gravity parallel to the slope, `F_gp = m · g · sinθ`, N: positive uphill, where it pulls
/// toward the back of the car (the seed's sign for the shift reference value).
pub fn gravity_parallel(mass: f64, slope: f64) -> f64 {
    mass * G * math::sin(slope)
}

/// Turn radius `r_c = l / sin δ`, m (infinite when the wheels are straight).
pub fn turn_radius(wheelbase: f64, wheel_angle: f64) -> f64 {
    wheelbase / math::sin(wheel_angle)
}

/// Lateral force around a curve, `F_lateral = m · v² / r_c − μ_k · m · g · cosθ`, N: when it is
/// positive the tyres cannot hold the curve and the car slides outward.
pub fn lateral_force(
    mass: f64,
    speed: f64,
    turn_radius: f64,
    kinetic_friction: f64,
    slope: f64,
) -> f64 {
    mass * speed * speed / turn_radius.abs() - kinetic_friction * mass * G * math::cos(slope)
}
