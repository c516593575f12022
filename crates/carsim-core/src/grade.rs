//! The steepest grades a car can climb from rest and stand on: a road steeper than these
//! leaves a car that stops (or is reset) there stuck for good.

use crate::engine::torque_at;
use crate::forces::G;
use crate::math;
use crate::params::CarParams;

/// A car's steepest drivable grades on a surface, as angles (rad) of the road to the level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GradeLimits {
    /// The steepest uphill it can start on from rest at full throttle in 1st gear.
    pub climb: f64,
    /// The steepest downhill on which its brakes hold it still.
    pub descent: f64,
}

impl CarParams {
    /// The car's steepest grades on a surface of friction `surface_friction` (relative to dry
    /// asphalt), from the same forces the model applies.
    ///
    /// Climbing from rest needs the drive force to beat gravity and rolling friction,
    /// `F ≥ m·g·(sin θ + μ_r·cos θ)`. The drive force is the lesser of the engine's at idle in
    /// 1st, `T(idle)·g₁·G/r`, and the rear tyres' grip with the load the drive transfers onto
    /// them, `μ_s·m·g·cos θ·w_r / (1 − μ_s·h/l)`. Standing still downhill needs
    /// `m·g·sin θ ≤ min(brakes, μ_s·m·g·cos θ) + μ_r·m·g·cos θ`.
    pub fn grade_limits(&self, surface_friction: f64) -> GradeLimits {
        let mu_s = self.tyres.static_friction * surface_friction.max(0.0);
        let mu_r = self.tyres.rolling_friction;
        let rolling_angle = math::atan(mu_r);
        // sin θ ± μ_r·cos θ = √(1 + μ_r²)·sin(θ ± atan μ_r).
        let hypotenuse = (1.0 + mu_r * mu_r).sqrt();
        let angle_for = |share_of_weight: f64| math::asin((share_of_weight / hypotenuse).min(1.0));

        let mass_g = self.body.mass * G;
        let first = self.drivetrain.gear_ratios.first().copied().unwrap_or(0.0);
        let engine = torque_at(&self.engine.torque_curve, self.engine.idle_rpm)
            * first
            * self.drivetrain.final_drive
            / self.tyres.wheel_radius;
        let by_engine = angle_for(engine / mass_g) - rolling_angle;
        let climb = if self.drivetrain.traction_limit {
            let transfer = (mu_s * self.body.cg_height / self.body.wheelbase).min(0.9);
            let grip = mu_s * self.body.rear_weight_fraction / (1.0 - transfer);
            by_engine.min(math::atan(grip - mu_r))
        } else {
            by_engine
        };
        let by_brakes = angle_for(self.brakes.deceleration / G) + rolling_angle;
        let by_grip = math::atan(mu_s + mu_r);
        GradeLimits {
            climb: climb.max(0.0),
            descent: by_brakes.min(by_grip),
        }
    }
}
