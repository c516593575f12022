//! A car driven by either model, as a world, a race or an embedder holds it: the car file's
//! `model` (or a caller's choice) picks the seed's [`Car`] or the tyre model's [`DriftCar`],
//! and both answer to the same controls, ground and [`CarState`].

use std::sync::Arc;

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::drift::{DriftCar, TyreState};
use crate::input::{Controls, InputShaper};
use crate::params::{CarModel, CarParams};
use crate::{Car, CarState, Gear, Ground, ParamsError, StepOutcome, Transmission};

/// A car of either model.
///
/// ```
/// use carsim_core::{CarModel, CarParams, Controls, Ground, Vehicle};
///
/// let mut params = CarParams::boxster_s();
/// params.model = CarModel::Std;
/// let mut car = Vehicle::new(params).expect("the Boxster has a chassis");
/// car.step(0.01, &Controls::full_throttle(), &Ground::flat());
/// assert_eq!(car.model(), CarModel::Std);
/// assert!(car.tyres().is_some());
/// ```
#[derive(Debug, Clone, Serialize, Deserialize)]
// A seed car's snapshot is what it was before there were two models; a drift car's has
// fields (its `drift_state`) that a seed car's lacks, so it is tried first.
#[serde(untagged)]
// The seed's car inline: boxing it would cost every step of the default model an indirection.
#[allow(clippy::large_enum_variant)]
pub enum Vehicle {
    /// The tyre model (boxed: it is larger, and a world of seed cars should not pay for it).
    Std(Box<DriftCar>),
    /// The seed's model.
    Seed(Car),
}

/// Calls the same method on whichever car it is.
macro_rules! either {
    ($self:expr, $car:ident => $call:expr) => {
        match $self {
            Vehicle::Seed($car) => $call,
            Vehicle::Std($car) => $call,
        }
    };
}

impl Vehicle {
    /// A car at rest at the origin, of the model its parameters choose.
    ///
    /// # Errors
    /// As [`Car::new`] and [`DriftCar::new`].
    pub fn new(params: CarParams) -> Result<Self, ParamsError> {
        Vehicle::shared(Arc::new(params))
    }

    /// The same with shared parameters.
    ///
    /// # Errors
    /// As [`Vehicle::new`].
    pub fn shared(params: Arc<CarParams>) -> Result<Self, ParamsError> {
        Ok(match params.model {
            CarModel::Seed => Vehicle::Seed(Car::shared(params)?),
            CarModel::Std => Vehicle::Std(Box::new(DriftCar::shared(params)?)),
        })
    }

    /// The same car with a different transmission mode.
    pub fn with_transmission(self, transmission: Transmission) -> Self {
        match self {
            Vehicle::Seed(car) => Vehicle::Seed(car.with_transmission(transmission)),
            Vehicle::Std(car) => Vehicle::Std(Box::new(car.with_transmission(transmission))),
        }
    }

    /// Which model drives it.
    pub fn model(&self) -> CarModel {
        match self {
            Vehicle::Seed(_) => CarModel::Seed,
            Vehicle::Std(_) => CarModel::Std,
        }
    }

    /// The tyres' state, for the tyre model.
    pub fn tyres(&self) -> Option<&TyreState> {
        match self {
            Vehicle::Seed(_) => None,
            Vehicle::Std(car) => Some(car.tyres()),
        }
    }

    /// The car's parameters.
    pub fn params(&self) -> &CarParams {
        either!(self, car => car.params())
    }

    /// The car's parameters, shared.
    pub fn shared_params(&self) -> &Arc<CarParams> {
        either!(self, car => car.shared_params())
    }

    /// The transmission mode.
    pub fn transmission(&self) -> Transmission {
        either!(self, car => car.transmission())
    }

    /// The state after the last step.
    pub fn state(&self) -> &CarState {
        either!(self, car => car.state())
    }

    /// The weighted inputs.
    pub fn inputs(&self) -> &InputShaper {
        either!(self, car => car.inputs())
    }

    /// Replaces the weighted inputs.
    pub fn set_inputs(&mut self, inputs: InputShaper) {
        either!(self, car => car.set_inputs(inputs))
    }

    /// Advances the car by `dt` seconds with the driver's raw `controls` on `ground`.
    #[inline]
    pub fn step(&mut self, dt: f64, controls: &Controls, ground: &Ground) -> StepOutcome {
        either!(self, car => car.step(dt, controls, ground))
    }

    /// Places the car; speeds are kept.
    pub fn set_pose(&mut self, position: Vector2<f64>, heading: f64) {
        either!(self, car => car.set_pose(position, heading))
    }

    /// Sets the forward and sideways speeds, m/s.
    pub fn set_velocity(&mut self, speed: f64, lateral_slip: f64) {
        either!(self, car => car.set_velocity(speed, lateral_slip))
    }

    /// Sets the velocity on the ground plane, m/s.
    pub fn set_world_velocity(&mut self, velocity: Vector2<f64>) {
        either!(self, car => car.set_world_velocity(velocity))
    }

    /// Stops the car dead and centres its controls.
    pub fn reset_motion(&mut self) {
        either!(self, car => car.reset_motion())
    }

    /// Puts the gearbox in a gear.
    ///
    /// # Panics
    /// For a forward gear the gearbox does not have.
    pub fn set_gear(&mut self, gear: Gear) {
        either!(self, car => car.set_gear(gear))
    }
}
