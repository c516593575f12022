//! Tracks (loaded once, shared by every race and environment made from them) and car
//! parameters with overrides.

use std::collections::HashMap;
use std::sync::Arc;

use carsim_core::CarParams;
use carsim_world::TrackStatics;
use pyo3::prelude::*;

use crate::errors::{carsim_error, value_error};

/// A track: a bundled name (`carsim.tracks()`) or a track file. Load it once and pass it to
/// many races or environments: they share its meshes and collision trees.
#[pyclass(module = "carsim", frozen)]
pub(crate) struct Track {
    pub(crate) statics: Arc<TrackStatics>,
    /// The name or path it was loaded by (recordings name it).
    pub(crate) name: String,
    /// Its TOML text (recordings carry it).
    pub(crate) text: String,
}

#[pymethods]
impl Track {
    /// Loads a bundled track by name or a track file by path.
    #[new]
    fn new(name_or_path: &str) -> PyResult<Self> {
        let (track, text) = carsim_world::load_track(name_or_path).map_err(carsim_error)?;
        Ok(Track {
            statics: TrackStatics::new(track),
            name: name_or_path.to_owned(),
            text,
        })
    }

    /// The track's display name.
    #[getter]
    fn name(&self) -> String {
        self.statics.track().name().to_owned()
    }

    /// Length of a lap, m.
    #[getter]
    fn length(&self) -> f64 {
        self.statics.track().length()
    }

    /// Number of timing gates in a lap.
    #[getter]
    fn gates(&self) -> usize {
        self.statics.track().gates().len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Track({:?}, {:.1} m)",
            self.statics.track().name(),
            self.statics.track().length()
        )
    }
}

/// The bundled tracks' names.
#[pyfunction]
pub(crate) fn tracks() -> Vec<&'static str> {
    carsim_world::bundled_names().collect()
}

/// A track argument: a `Track`, or a name or path to load.
pub(crate) fn resolve(track: &Bound<'_, PyAny>) -> PyResult<(Arc<TrackStatics>, String, String)> {
    if let Ok(t) = track.cast::<Track>() {
        let t = t.get();
        return Ok((Arc::clone(&t.statics), t.name.clone(), t.text.clone()));
    }
    let name: String = track
        .extract()
        .map_err(|_| value_error("track must be a carsim.Track, a track name or a path"))?;
    resolve_name(&name)
}

/// A track by bundled name or path.
pub(crate) fn resolve_name(name: &str) -> PyResult<(Arc<TrackStatics>, String, String)> {
    let t = Track::new(name)?;
    Ok((t.statics, t.name, t.text))
}

/// A car argument: `None` for the Boxster S, a path to a car file (the format of
/// `assets/cars/boxster-s.toml`), or a dict of overrides of the Boxster's parameters.
pub(crate) fn car(car: Option<&Bound<'_, PyAny>>) -> PyResult<CarParams> {
    let Some(car) = car else {
        return Ok(CarParams::boxster_s());
    };
    if let Ok(overrides) = car.extract::<HashMap<String, f64>>() {
        return with_overrides(overrides);
    }
    let path: std::path::PathBuf = car.extract().map_err(|_| {
        value_error("car must be a path to a car file or a dict of parameter overrides")
    })?;
    car_file(&path)
}

/// The car of a `car` argument driven by the model `model` names (`"seed"` or `"std"`), or by
/// the car file's own model when it is `None`.
pub(crate) fn car_of_model(
    car: Option<&Bound<'_, PyAny>>,
    model: Option<&str>,
) -> PyResult<CarParams> {
    let mut params = self::car(car)?;
    if let Some(model) = model {
        params.model = model
            .parse()
            .map_err(|e: String| value_error(format!("model: {e}")))?;
        params
            .validate()
            .map_err(|e| value_error(format!("model={model:?}: {e}")))?;
    }
    Ok(params)
}

fn car_file(path: &std::path::Path) -> PyResult<CarParams> {
    let named =
        |e: &dyn std::fmt::Display| carsim_error(format!("car file {}: {e}", path.display()));
    let bytes = carsim_files::read_bounded(path, carsim_core::params::MAX_PARAMS_TEXT_BYTES as u64)
        .map_err(|e| named(&e))?;
    let text = String::from_utf8(bytes).map_err(|_| named(&"not UTF-8 text"))?;
    CarParams::from_toml_str(&text, &path.display().to_string()).map_err(carsim_error)
}

/// The Boxster S with `overrides`: `{"body.mass": 1500.0, "body.drag_coefficient": 0.35}`
/// (dotted paths into the car file's tables, `assets/cars/boxster-s.toml`), checked as a
/// car file is.
fn with_overrides(overrides: HashMap<String, f64>) -> PyResult<CarParams> {
    let base = CarParams::boxster_s();
    if overrides.is_empty() {
        return Ok(base);
    }
    let mut doc: toml::Table = toml::from_str(&base.to_toml_string()).map_err(carsim_error)?;
    let mut keys: Vec<_> = overrides.into_iter().collect();
    keys.sort_by(|a, b| a.0.cmp(&b.0));
    for (path, value) in keys {
        let mut table = &mut doc;
        let parts: Vec<&str> = path.split('.').collect();
        let (last, tables) = parts.split_last().expect("split gives one part at least");
        for part in tables {
            table = table
                .get_mut(*part)
                .and_then(toml::Value::as_table_mut)
                .ok_or_else(|| value_error(format!("car parameter {path}: no table {part:?}")))?;
        }
        match table.get(*last) {
            Some(toml::Value::Float(_)) | Some(toml::Value::Integer(_)) => {
                table.insert((*last).to_owned(), toml::Value::Float(value));
            }
            _ => {
                return Err(value_error(format!(
                    "car parameter {path}: no such number in the car file"
                )));
            }
        }
    }
    let text = toml::to_string(&doc).map_err(carsim_error)?;
    CarParams::from_toml_str(&text, "the car parameter overrides").map_err(value_error)
}
