//! The single-track drift model's right-hand side from Python, for checking it against
//! CommonRoad's reference implementation.

use carsim_core::drift::{DriftInputs, DriftParams, DriftState, drift_rhs as rhs};
use pyo3::prelude::*;

use crate::convert::to_py;

/// The drift model's derivative at state `x` (CommonRoad's x1…x9: x, y, steering angle,
/// speed, yaw, yaw rate, side-slip, front and rear wheel speeds) under `u` (steering velocity,
/// longitudinal acceleration), with CommonRoad's parameter set 2 (a BMW 320i).
#[pyfunction]
pub(crate) fn drift_rhs(x: [f64; 9], u: [f64; 2]) -> [f64; 9] {
    let inputs = DriftInputs {
        steer_rate: u[0],
        acceleration: u[1],
    };
    rhs(
        &DriftState::from_array(x),
        &inputs,
        &DriftParams::commonroad_bmw_320i(),
    )
    .to_array()
}

/// The parameters [`drift_rhs`] uses, as a dict (CommonRoad's set 2 under carsim's names).
#[pyfunction]
pub(crate) fn drift_params(py: Python<'_>) -> PyResult<Py<PyAny>> {
    to_py(py, &DriftParams::commonroad_bmw_320i())
}
