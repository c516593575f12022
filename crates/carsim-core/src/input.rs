//! Driver inputs: raw controls in, weighted ("shaped") controls out, as the seed's
//! "User Input" chapter describes.
//!
//! * The throttle/brake axis ramps toward the pressed pedal, returns gradually when released,
//!   and jumps to neutral at once when the driver switches from one pedal to the other.
//! * Steering ramps toward the pressed direction, never jumps, returns to centre by itself,
//!   and both its rates fall as speed rises: `rate(v) = rate / (1 + |v| / steer_speed_halving)`.
//!
//! Keys are all or nothing, so that weighting is what makes them drivable. Analogue controls
//! (a gamepad's triggers and stick, marked [`Controls::analog`]) are gradual already: their
//! pedals go straight to the pedal axis, and only the steering keeps its speed-dependent rate
//! (the wheel's growing resistance at speed, which a stick does not have).

use serde::{Deserialize, Serialize};

use crate::params::InputParams;

/// Raw driver controls for one step, as a keyboard, gamepad, script or AI gives them.
/// Values out of range are clamped; NaN counts as released.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Controls {
    /// Throttle pedal, 0..1.
    pub throttle: f64,
    /// Brake pedal, 0..1.
    pub brake: f64,
    /// Steering, −1..1: positive turns left (counter-clockwise seen from above, ISO 8855).
    pub steer: f64,
    /// Manual gearbox: shift up when this becomes true.
    pub shift_up: bool,
    /// Manual gearbox: shift down when this becomes true.
    pub shift_down: bool,
    /// The pedals come from an analogue source (a trigger): they are not ramped.
    #[serde(default)]
    pub analog: bool,
}

impl Controls {
    /// Full throttle, wheels straight.
    pub fn full_throttle() -> Self {
        Controls {
            throttle: 1.0,
            ..Controls::default()
        }
    }

    /// Full brake, wheels straight.
    pub fn full_brake() -> Self {
        Controls {
            brake: 1.0,
            ..Controls::default()
        }
    }
}

/// The weighted state of the driver's inputs.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct InputShaper {
    /// The throttle/brake axis, −1 (full brake pedal) .. +1 (full throttle pedal).
    pub pedal_axis: f64,
    /// The steering axis, −1 (full right) .. +1 (full left).
    pub steer_axis: f64,
}

fn sanitize(value: f64, low: f64, high: f64) -> f64 {
    if value.is_nan() {
        0.0
    } else {
        value.clamp(low, high)
    }
}

/// Moves `value` toward `target` by at most `max_change`.
fn approach(value: f64, target: f64, max_change: f64) -> f64 {
    if value < target {
        let next = value + max_change;
        if next < target { next } else { target }
    } else {
        let next = value - max_change;
        if next > target { next } else { target }
    }
}

impl InputShaper {
    /// The same axes within their ranges (a saved car's, a test's).
    pub(crate) fn clamped(self) -> Self {
        InputShaper {
            pedal_axis: self.pedal_axis.clamp(-1.0, 1.0),
            steer_axis: self.steer_axis.clamp(-1.0, 1.0),
        }
    }

    /// Advances the shaped axes by `dt` toward the raw `controls`, at forward speed `speed`.
    pub fn update(&mut self, p: &InputParams, controls: &Controls, speed: f64, dt: f64) {
        let target = sanitize(controls.throttle, 0.0, 1.0) - sanitize(controls.brake, 0.0, 1.0);
        let axis = self.pedal_axis;
        self.pedal_axis = if controls.analog {
            target
        } else if target == 0.0 {
            approach(axis, 0.0, p.pedal_return_rate * dt)
        } else if axis * target < 0.0 {
            // The seed's "flip": switching pedals drops the old one at once.
            approach(0.0, target, p.pedal_rise_rate * dt)
        } else if target.abs() < axis.abs() {
            approach(axis, target, p.pedal_return_rate * dt)
        } else {
            approach(axis, target, p.pedal_rise_rate * dt)
        };

        // 1 / (1 + |v| / v_half), with one division.
        let slow_down = p.steer_speed_halving / (p.steer_speed_halving + speed.abs());
        let steer_target = sanitize(controls.steer, -1.0, 1.0);
        let rate = if steer_target == 0.0 {
            p.steer_return_rate
        } else {
            p.steer_rate
        };
        self.steer_axis = approach(self.steer_axis, steer_target, rate * slow_down * dt);
    }
}
