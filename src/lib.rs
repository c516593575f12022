//! carsim: a 3D driving simulator.
//!
//! This facade re-exports the workspace crates so an application can depend on one package:
//!
//! ```
//! use carsim::core::{Car, CarParams, Controls, Ground};
//! let mut car = Car::new(CarParams::boxster_s()).expect("bundled parameters are valid");
//! car.step(0.01, &Controls { throttle: 1.0, ..Controls::default() }, &Ground::flat());
//! assert!(car.state().speed >= 0.0);
//! ```

pub use carsim_core as core;
