//! What a driver feels through the seat and the wheel of a car with tyres (the tyre model):
//! a wheel about to lock, the rear tyres spinning, the front tyres running out of grip, the
//! rear stepping out. The AI eases the pedals and the steering as a good driver does; the seed's
//! model, whose grip is a limit and a predictable slide, needs none of it.

use carsim_core::Controls;
use carsim_core::drift::TyreState;
use serde::{Deserialize, Serialize};

/// Slip ratio beyond which a driver eases the pedal (the tyres' peak is near 0.15).
const SLIP_LIMIT: f64 = 0.1;
/// How fast the pedal limits fall while a wheel slips and recover after, per second.
const EASE_RATE: f64 = 6.0;
const RECOVER_RATE: f64 = 1.5;
/// The least the brake and throttle limits fall to.
const LEAST_PEDAL: f64 = 0.15;
/// The steering a driver adds at most to the path's angle, rad: a neutral car's front and
/// rear tyres slip alike, so the angle that gives a curve is nearly the path's.
const STEER_MARGIN: f64 = 0.005;
/// The lateral acceleration a driver counts on at most, in g (the tyres' peak is 1.05).
const LATERAL_GRIP: f64 = 1.0;
/// Side-slip beyond which a driver catches the slide with opposite lock, rad, and how much
/// of it.
const SLIDE_START: f64 = 0.03;
const COUNTER_STEER: f64 = 1.2;

/// The pedal limits a driver has learnt over the last moments.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Feel {
    brake_limit: f64,
    throttle_limit: f64,
}

impl Default for Feel {
    fn default() -> Self {
        Feel {
            brake_limit: 1.0,
            throttle_limit: 1.0,
        }
    }
}

impl Feel {
    /// `controls` as a driver feeling `tyres` gives them, at forward speed `speed` (m/s) and
    /// acceleration `acceleration` (m/s²) in a car whose front wheels turn `max_wheel_angle`
    /// rad at full lock on a wheelbase of `wheelbase` m, after `dt` s.
    #[allow(clippy::too_many_arguments)] // what a driver feels, each a number
    pub fn apply(
        &mut self,
        controls: Controls,
        tyres: &TyreState,
        speed: f64,
        acceleration: f64,
        max_wheel_angle: f64,
        wheelbase: f64,
        dt: f64,
    ) -> Controls {
        let locking = tyres.front.slip_ratio.max(tyres.rear.slip_ratio) > SLIP_LIMIT;
        let spinning = tyres.rear.slip_ratio < -SLIP_LIMIT;
        self.brake_limit = next_limit(self.brake_limit, locking && controls.brake > 0.0, dt);
        self.throttle_limit = next_limit(self.throttle_limit, spinning, dt);

        // The steering the tyres can follow: the angle of the tightest curve their grip holds
        // at this speed, less what braking or driving takes of it (the friction circle).
        let grip = LATERAL_GRIP * carsim_core::forces::G;
        let along = (acceleration / grip).clamp(-1.0, 1.0);
        let lateral = grip * (1.0 - along * along).sqrt().max(0.3);
        let path = if speed > 1.0 {
            carsim_core::math::atan(wheelbase * lateral / (speed * speed))
        } else {
            max_wheel_angle
        };
        let usable = ((path + STEER_MARGIN) / max_wheel_angle).min(1.0);
        let mut steer = controls.steer.clamp(-usable, usable);
        // The rear stepping out: steer into the slide, towards where the car is going.
        let beta = tyres.side_slip;
        if speed > 3.0 && beta.abs() > SLIDE_START {
            let catch = COUNTER_STEER * (beta - SLIDE_START * beta.signum()) / max_wheel_angle;
            steer = (steer + catch).clamp(-1.0, 1.0);
        }
        Controls {
            brake: controls.brake.min(self.brake_limit),
            throttle: controls.throttle.min(self.throttle_limit),
            steer,
            ..controls
        }
    }
}

/// A pedal limit after `dt`: falling while the wheel slips, recovering to 1 after.
fn next_limit(limit: f64, slipping: bool, dt: f64) -> f64 {
    if slipping {
        (limit - EASE_RATE * dt).max(LEAST_PEDAL)
    } else {
        (limit + RECOVER_RATE * dt).min(1.0)
    }
}
