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
#![forbid(unsafe_code)]

mod car;
pub mod drift;
mod dyno;
mod engine;
mod error;
mod fnv;
pub mod forces;
mod gearbox;
mod grade;
mod input;
pub mod math;
mod ode;
mod params;
mod params_check;

pub use car::{Car, CarState, Ground, StepOutcome};
pub use dyno::{
    DYNO_STEP, DynoReport, DynoSetup, GearTopSpeed, QUARTER_MILE, ShiftPoint, dyno_report,
};
pub use engine::{rpm_after_shift, rpm_from_speed, speed_from_rpm, torque_at};
pub use error::{ParamsError, Short, line_column};
pub use fnv::Fnv1a64;
pub use gearbox::{
    Gear, Shift, ShiftInputs, Transmission, automatic_choice, manual_down, manual_up, shift_bounds,
    shift_reference_value,
};
pub use grade::GradeLimits;
pub use input::{Controls, InputShaper};
pub use params::{
    BodyParams, BrakeParams, CarParams, DrivetrainParams, EngineParams, GearboxParams, InputParams,
    MAX_PARAMS_TEXT_BYTES, SteeringParams, TorqueSegment, TyreParams,
};
