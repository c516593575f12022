//! The standard workload of a car alone, measured both by the crate's benchmark
//! (`benches/car_step.rs`) and by `carsim bench`, so that their figures describe the same work.

use crate::{Car, CarParams, Controls, Ground, StepOutcome};

/// A Boxster S climbing a 3 % slope at 80 % throttle with a little steering, 5 s on from a
/// standing start so that every force term (drag, rolling, slope, lateral) is at work.
#[derive(Debug, Clone)]
pub struct RollingCar {
    /// The car.
    pub car: Car,
    /// The driver's controls, the same every step.
    pub controls: Controls,
    /// The ground under it, the same every step.
    pub ground: Ground,
}

impl RollingCar {
    /// The step the workload takes, s.
    pub const DT: f64 = 0.01;

    /// The car, already rolling.
    ///
    /// # Panics
    /// Never: the bundled car's parameters are valid (the crate's tests check them).
    pub fn new() -> Self {
        let car = Car::new(CarParams::boxster_s())
            .unwrap_or_else(|e| unreachable!("the bundled car's parameters are valid: {e}"));
        let mut rolling = RollingCar {
            car,
            controls: Controls {
                throttle: 0.8,
                steer: 0.1,
                ..Controls::default()
            },
            ground: Ground::sloped(0.03),
        };
        for _ in 0..500 {
            rolling.step();
        }
        rolling
    }

    /// One step of [`RollingCar::DT`].
    pub fn step(&mut self) -> StepOutcome {
        self.car.step(Self::DT, &self.controls, &self.ground)
    }
}

impl Default for RollingCar {
    fn default() -> Self {
        RollingCar::new()
    }
}
