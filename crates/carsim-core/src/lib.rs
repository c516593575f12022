//! # carsim-core
//!
//! The analytic car model of carsim, after the design "Car Simulator 3D" (called "the seed" in
//! these comments; `docs/design.md` summarises what it asks for) and Palmer's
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
//!
//! ## Where to start
//!
//! | you want | look at |
//! |---|---|
//! | to drive a car | [`Car`] ([`Car::step`] with [`Controls`] and the [`Ground`] under it), [`CarState`] |
//! | a car of either model (the seed's or the tyres') | [`Vehicle`], chosen by [`CarParams::model`] |
//! | the car's numbers | [`CarParams`] (TOML, validated) and its parts in [`params`] |
//! | the gearbox | [`Gear`], [`Transmission`], the shift logic in [`gearbox`] |
//! | the engine's torque and rpm | [`engine`] |
//! | what a car can do on a dyno | [`dyno`] (acceleration, top speed, shift points), [`grade`] (the steepest hill it can climb) |
//! | the forces, alone | [`forces`] (drag, rolling, slopes, lateral) |
//! | the single-track drift model: its right-hand side, the car it drives, the road test | [`drift`] ([`drift::DriftCar`], [`drift::drift_report`]) |
//! | deterministic maths | [`math`] (libm, the same bits on every platform) |
//! | the workload carsim's benchmarks time | [`workload`] |
//!
//! The [`prelude`] has the types nearly every user of the crate names. Everything else that is
//! public is in the modules above; the physics inside [`Car::step`] (the right-hand side, the
//! RK4 integrator) is private, so it can change without breaking a caller.
#![forbid(unsafe_code)]

mod car;
pub mod drift;
pub mod dyno;
pub mod engine;
mod error;
mod fnv;
pub mod forces;
pub mod gearbox;
pub mod grade;
pub mod input;
pub mod math;
mod ode;
pub mod params;
mod params_check;
mod vehicle;
pub mod workload;

pub use car::{Car, CarState, Ground, StepOutcome};
pub use error::ParamsError;
pub use gearbox::{Gear, Transmission};
pub use input::Controls;
pub use params::{CarModel, CarParams};
pub use vehicle::Vehicle;

/// Small helpers the other carsim crates share: a stable hash, short quotes of text, and line
/// and column numbers for error messages.
pub mod util {
    pub use crate::error::{Short, line_column};
    pub use crate::fnv::Fnv1a64;
}

/// The types nearly every user of the crate names: `use carsim_core::prelude::*;`.
pub mod prelude {
    pub use crate::{Car, CarParams, CarState, Controls, Gear, Ground, Transmission};
}
