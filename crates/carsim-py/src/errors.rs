//! carsim's errors as Python exceptions: settings out of range are `ValueError`s, everything
//! else (files, recordings) a `carsim.CarsimError` naming the file and the problem.

use pyo3::exceptions::{PyException, PyValueError};
use pyo3::{PyErr, create_exception};

create_exception!(
    carsim,
    CarsimError,
    PyException,
    "A file, recording or track carsim could not use; the message names it and the problem."
);

/// A setting out of range.
pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Anything else.
pub(crate) fn carsim_error(e: impl std::fmt::Display) -> PyErr {
    CarsimError::new_err(e.to_string())
}

/// A race's error: settings are `ValueError`s.
pub(crate) fn race_error(e: carsim_race::RaceError) -> PyErr {
    match e {
        carsim_race::RaceError::Setting { .. } => value_error(e),
        other => carsim_error(other),
    }
}

/// An environment's error: settings and shapes are `ValueError`s.
pub(crate) fn env_error(e: carsim_env::EnvError) -> PyErr {
    match e {
        carsim_env::EnvError::Race(r) => race_error(r),
        other => value_error(other),
    }
}
