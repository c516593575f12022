//! The Python module `carsim._carsim`: carsim's races, trials, recordings and learning
//! environments for Python. The package `carsim` (in `python/`) wraps it: `carsim.gym` holds
//! the Gymnasium environments, `carsim.distributed` the Ray sweeps. All logic is the Rust
//! crates'; this crate only converts.
//!
//! Where things are: `race.rs` (`Race`, `run_race`, `run_trial`, `verify`, `summary`), `env.rs`
//! (`Env`, `VecEnv` and the keywords they share), `track.rs` (`Track`, `tracks`, car
//! overrides), `drift.rs` (the drift model's right-hand side, for the reference check),
//! `convert.rs` (Rust values to Python's plain shapes), `errors.rs` (which Python exception
//! each error becomes). The Python side is `python/carsim/` with its type stubs.

mod convert;
mod drift;
mod env;
mod errors;
mod race;
mod track;

use pyo3::prelude::*;

/// carsim's core in Python (see the package `carsim`).
#[pymodule]
fn _carsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("CarsimError", m.py().get_type::<errors::CarsimError>())?;
    m.add("PHYSICS_VERSION", carsim_race::PHYSICS_VERSION)?;
    m.add("OBS_FIELDS", carsim_env::OBS_FIELDS.to_vec())?;
    m.add_class::<track::Track>()?;
    m.add_class::<race::Race>()?;
    m.add_class::<race::Snapshot>()?;
    m.add_class::<env::Env>()?;
    m.add_class::<env::VecEnv>()?;
    m.add_function(wrap_pyfunction!(track::tracks, m)?)?;
    m.add_function(wrap_pyfunction!(race::run_race, m)?)?;
    m.add_function(wrap_pyfunction!(race::run_trial, m)?)?;
    m.add_function(wrap_pyfunction!(race::verify, m)?)?;
    m.add_function(wrap_pyfunction!(race::summary, m)?)?;
    m.add_function(wrap_pyfunction!(drift::drift_rhs, m)?)?;
    m.add_function(wrap_pyfunction!(drift::drift_params, m)?)?;
    Ok(())
}
