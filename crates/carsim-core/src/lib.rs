//! # carsim-core
//!
//! The analytic car model of carsim, after the seed document "Car Simulator 3D" and Palmer's
//! *Physics for Game Programmers*: an engine with a three-segment torque curve, a six-speed
//! gearbox (automatic by the seed's shift reference value, or manual), aerodynamic drag, rolling
//! friction, slopes, lateral force in curves with a predictable slide, traction limits and
//! weighted driver inputs, integrated with a classic 4th-order Runge-Kutta step.
//!
//! The core knows nothing of meshes, clocks, files or randomness: the caller supplies the
//! ground under the car each step, and identical inputs give bit-identical states.
//!
//! ```
//! use carsim_core::{Car, CarParams, Controls, Ground};
//!
//! let mut car = Car::new(CarParams::boxster_s()).expect("bundled parameters are valid");
//! for _ in 0..500 {
//!     car.step(0.01, &Controls::full_throttle(), &Ground::flat());
//! }
//! let state = car.state();
//! assert!(state.speed * 3.6 > 80.0, "5 s of full throttle reach {:.0} km/h", state.speed * 3.6);
//! println!("{:.1} km/h in gear {} at {:.0} rpm", state.speed * 3.6, state.gear, state.rpm);
//! ```

pub mod car;
pub mod dyno;
pub mod engine;
pub mod error;
mod fnv;
pub mod forces;
pub mod gearbox;
pub mod input;
pub mod math;
pub mod ode;
pub mod params;

pub use car::{Car, CarState, Ground, StepOutcome};
pub use error::ParamsError;
pub use fnv::Fnv1a64;
pub use gearbox::{Gear, Shift, Transmission};
pub use input::{Controls, InputShaper};
pub use params::CarParams;
