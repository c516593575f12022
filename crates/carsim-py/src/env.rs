//! The learning environments: one (`Env`) and many stepped at once with the GIL released
//! (`VecEnv`). `carsim.gym` wraps them as Gymnasium environments.

use std::collections::HashMap;
use std::sync::Arc;

use carsim_env::{EnvConfig, EnvMode, OBS_LEN, Reward, Shaping, StepInfo, obs_bounds};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{env_error, value_error};
use crate::track::{resolve, resolve_name};

/// The keyword arguments `Env` and `VecEnv` share, at their defaults until given.
struct EnvOptions<'py> {
    mode: String,
    laps: u32,
    opponents: usize,
    rubber_band: bool,
    frame_skip: i64,
    max_time: Option<f64>,
    shaping: String,
    ray_range: f64,
    reward: Option<HashMap<String, f64>>,
    car: Option<Bound<'py, PyAny>>,
    model: Option<String>,
}

impl<'py> EnvOptions<'py> {
    /// The options from the keyword arguments of `caller` (named in errors, as Python does).
    fn from_kwargs(caller: &str, kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<Self> {
        let mut options = EnvOptions {
            mode: "race".to_owned(),
            laps: 1,
            opponents: 0,
            rubber_band: true,
            frame_skip: 2,
            max_time: None,
            shaping: "analog".to_owned(),
            ray_range: 100.0,
            reward: None,
            car: None,
            model: None,
        };
        for (key, value) in kwargs.into_iter().flat_map(|kwargs| kwargs.iter()) {
            let key: String = key.extract()?;
            // A value of the wrong kind keeps its exception type (TypeError, OverflowError) and
            // names the keyword, as Python's own argument errors do.
            let typed = |e: PyErr| {
                let py = value.py();
                PyErr::from_type(
                    e.get_type(py),
                    format!("{caller}() argument '{key}': {}", e.value(py)),
                )
            };
            match key.as_str() {
                "mode" => options.mode = value.extract().map_err(typed)?,
                "laps" => options.laps = value.extract().map_err(typed)?,
                "opponents" => options.opponents = value.extract().map_err(typed)?,
                "rubber_band" => options.rubber_band = value.extract().map_err(typed)?,
                "frame_skip" => options.frame_skip = value.extract().map_err(typed)?,
                "max_time" => options.max_time = value.extract().map_err(typed)?,
                "shaping" => options.shaping = value.extract().map_err(typed)?,
                "ray_range" => options.ray_range = value.extract().map_err(typed)?,
                "reward" => options.reward = value.extract().map_err(typed)?,
                "car" => options.car = (!value.is_none()).then_some(value),
                "model" => options.model = value.extract().map_err(typed)?,
                _ => {
                    return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                        "{caller}() got an unexpected keyword argument '{key}'"
                    )));
                }
            }
        }
        Ok(options)
    }
}

/// The set-up from Python's arguments.
fn env_config(track: Option<&Bound<'_, PyAny>>, options: EnvOptions<'_>) -> PyResult<EnvConfig> {
    let (statics, _, _) = match track {
        Some(t) => resolve(t)?,
        None => resolve_name("oval")?,
    };
    let mut config = EnvConfig::new(statics);
    config.mode = match options.mode.as_str() {
        "race" => EnvMode::Race,
        "trial" => EnvMode::Trial,
        other => {
            return Err(value_error(format!(
                "mode must be \"race\" or \"trial\", not {other:?}"
            )));
        }
    };
    config.shaping = match options.shaping.as_str() {
        "analog" => Shaping::Analog,
        "keys" => Shaping::Keys,
        other => {
            return Err(value_error(format!(
                "shaping must be \"analog\" or \"keys\", not {other:?}"
            )));
        }
    };
    config.laps = options.laps;
    config.opponents = options.opponents;
    config.rubber_band = options.rubber_band;
    // Checked here so the message names the keyword a Python user passed.
    config.frame_skip = u32::try_from(options.frame_skip)
        .ok()
        .filter(|k| (1..=1000).contains(k))
        .ok_or_else(|| {
            value_error(format!(
                "frame_skip must be a whole number of physics steps from 1 to 1000, not {}",
                options.frame_skip
            ))
        })?;
    if let Some(limit) = options.max_time
        && !(limit.is_finite() && limit > 0.0 && limit <= 1e6)
    {
        return Err(value_error(format!(
            "max_time must be a number of seconds above 0 and at most 1000000, not {}",
            carsim_core::util::Short(limit)
        )));
    }
    config.max_time = options.max_time;
    config.ray_range = options.ray_range;
    config.params = Arc::new(crate::track::car_of_model(
        options.car.as_ref(),
        options.model.as_deref(),
    )?);
    let mut weights = Reward::default();
    for (key, value) in options.reward.unwrap_or_default() {
        match key.as_str() {
            "progress" => weights.progress = value,
            "time" => weights.time = value,
            "wall_hit" => weights.wall_hit = value,
            "reset" => weights.reset = value,
            "finish" => weights.finish = value,
            other => {
                return Err(value_error(format!(
                    "reward has no term {other:?} (progress, time, wall_hit, reset, finish)"
                )));
            }
        }
    }
    config.reward = weights;
    Ok(config)
}

fn info_dict<'py>(py: Python<'py>, info: &StepInfo) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    dict.set_item("time", info.time)?;
    dict.set_item("laps", info.laps)?;
    dict.set_item("position", info.position)?;
    dict.set_item("metres_gained", info.progress)?;
    dict.set_item("wall_hits", info.wall_hits)?;
    dict.set_item("impact_speed", info.impact_speed)?;
    dict.set_item("resets", info.resets)?;
    dict.set_item("finish_time", info.finish_time)?;
    Ok(dict)
}

/// One learning environment (see `carsim.gym.RaceEnv` for the documented interface).
#[pyclass(module = "carsim")]
pub(crate) struct Env {
    env: carsim_env::Env,
    /// Opened by the first `pixels` call (a device of its own); in a mutex because the
    /// renderer is not `Sync`, though only ever used through `&mut self`.
    #[cfg(feature = "pixels")]
    renderer: std::sync::Mutex<Option<carsim_render::Renderer>>,
}

#[pymethods]
impl Env {
    /// An environment on `track` (default the oval).
    #[new]
    #[pyo3(signature = (track = None, **options))]
    fn new(
        track: Option<&Bound<'_, PyAny>>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let config = env_config(track, EnvOptions::from_kwargs("Env", options)?)?;
        Ok(Env {
            env: carsim_env::Env::new(config).map_err(env_error)?,
            #[cfg(feature = "pixels")]
            renderer: std::sync::Mutex::new(None),
        })
    }

    /// Starts an episode; returns the first observation.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let obs = self.env.reset(seed).map_err(env_error)?;
        Ok(PyArray1::from_slice(py, &obs))
    }

    /// One step: `(obs, reward, terminated, truncated, info)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: [f32; 3],
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        check_action(&action, "action")?;
        let step = self.env.step(action);
        Ok((
            PyArray1::from_slice(py, &step.obs),
            step.reward,
            step.terminated,
            step.truncated,
            info_dict(py, &step.info)?,
        ))
    }

    /// The lower bounds of the observation's values.
    #[getter]
    fn obs_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &obs_bounds(self.env.config().ray_range).0)
    }

    /// The upper bounds of the observation's values.
    #[getter]
    fn obs_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &obs_bounds(self.env.config().ray_range).1)
    }

    /// The player's car: position (x, y, z), heading (rad) and speed, for drawing.
    fn pose(&self) -> PyResult<(f64, f64, f64, f64, f64)> {
        let race = self.env.race();
        let car = race.world().car(race.player()).map_err(value_error)?;
        let p = car.position();
        Ok((p.x, p.y, p.z, car.state().heading, car.state().speed))
    }

    /// The simulated time after which an episode is truncated, s.
    #[getter]
    fn time_limit(&self) -> f64 {
        self.env.config().time_limit()
    }

    /// What a camera sees now (`"chase"`, `"bumper"` or `"top"`, the whole track from
    /// above filling the frame), `(height, width, 3)` uint8 RGB, rendered by carsim-render (the first call opens
    /// a graphics device: any GPU, or Mesa's lavapipe).
    #[cfg(feature = "pixels")]
    #[pyo3(signature = (width, height, camera = "chase"))]
    fn pixels<'py>(
        &mut self,
        py: Python<'py>,
        width: u32,
        height: u32,
        camera: &str,
    ) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
        let camera = match camera {
            "chase" => carsim_render::CameraKind::Chase,
            "bumper" => carsim_render::CameraKind::Bumper,
            "top" => carsim_render::CameraKind::Top,
            other => {
                return Err(value_error(format!(
                    "camera must be \"chase\", \"bumper\" or \"top\", not {other:?}"
                )));
            }
        };
        if !(8..=4096).contains(&width) || !(8..=4096).contains(&height) {
            return Err(value_error(format!(
                "a frame of {width}×{height} pixels: each side must be 8 to 4096"
            )));
        }
        let slot = self
            .renderer
            .get_mut()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if slot.is_none() {
            let statics = std::sync::Arc::clone(&self.env.config().track);
            *slot =
                Some(carsim_render::Renderer::new(&statics).map_err(crate::errors::carsim_error)?);
        }
        let renderer = slot.as_ref().expect("opened above");
        let race = self.env.race();
        let image = match camera {
            // The whole track filling the frame (no HUD is drawn, so none is made room for).
            carsim_render::CameraKind::Top => renderer.top_view(race.world(), width, height),
            _ => renderer.frame(race.world(), camera, race.player(), width, height, None),
        }
        .map_err(crate::errors::carsim_error)?;
        let rgb: Vec<u8> = image
            .into_raw()
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        rgb.into_pyarray(py)
            .reshape([height as usize, width as usize, 3])
    }

    /// A top view of the track and the cars: `(size, size, 3)` uint8 RGB.
    fn top_view<'py>(&self, py: Python<'py>, size: usize) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let size = size.clamp(16, 4096);
        self.env
            .top_view(size)
            .into_pyarray(py)
            .reshape([size, size, 3])
    }
}

/// Many environments of one set-up, stepped at once in Rust with the GIL released (see
/// `carsim.gym.VectorRaceEnv`).
#[pyclass(module = "carsim")]
pub(crate) struct VecEnv {
    envs: carsim_env::VecEnv,
}

#[pymethods]
impl VecEnv {
    /// `num_envs` environments on `track`, sharing its static data; same arguments as `Env`.
    #[new]
    #[pyo3(signature = (num_envs, track = None, **options))]
    fn new(
        num_envs: i64,
        track: Option<&Bound<'_, PyAny>>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let config = env_config(track, EnvOptions::from_kwargs("VecEnv", options)?)?;
        let num_envs = usize::try_from(num_envs)
            .ok()
            .filter(|n| (1..=carsim_env::MAX_ENVS).contains(n))
            .ok_or_else(|| {
                value_error(format!(
                    "num_envs must be from 1 to {} (each environment is a whole race), not \
                     {num_envs}",
                    carsim_env::MAX_ENVS
                ))
            })?;
        Ok(VecEnv {
            envs: carsim_env::VecEnv::new(&config, num_envs).map_err(env_error)?,
        })
    }

    /// The number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// The seed of each environment's current episode (an environment reset by a step draws
    /// its next seed from its last).
    #[getter]
    fn seeds(&self) -> Vec<u64> {
        self.envs.seeds().collect()
    }

    /// Resets all, the i-th with `seed + i`; returns the observations, `(num_envs, OBS_LEN)`.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let mut obs = vec![0.0f32; self.envs.len() * OBS_LEN];
        let envs = &mut self.envs;
        py.detach(|| envs.reset(seed, &mut obs))
            .map_err(env_error)?;
        obs.into_pyarray(py).reshape([self.envs.len(), OBS_LEN])
    }

    /// One step of all: `actions` is `(num_envs, 3)` float32; returns `(obs, rewards,
    /// terminated, truncated, infos)` with `infos` a dict of arrays. An environment whose
    /// episode ended is reset by the next step (which ignores its action and rewards 0).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyDict>,
    )> {
        let n = self.envs.len();
        let shape = actions.as_array().shape().to_vec();
        if shape != [n, 3] {
            return Err(value_error(format!(
                "actions must have the shape ({n}, 3), one [steer, throttle, brake] per \
                 environment, not {shape:?}"
            )));
        }
        let actions: Vec<f32> = actions.as_array().iter().copied().collect();
        for (k, action) in actions.chunks_exact(3).enumerate() {
            check_action(action, &format!("actions[{k}]"))?;
        }
        let mut obs = vec![0.0f32; n * OBS_LEN];
        let (mut rewards, mut terminated, mut truncated) =
            (vec![0.0f64; n], vec![false; n], vec![false; n]);
        let envs = &mut self.envs;
        py.detach(|| {
            envs.step(
                &actions,
                &mut obs,
                &mut rewards,
                &mut terminated,
                &mut truncated,
            )
        })
        .map_err(env_error)?;
        let infos = PyDict::new(py);
        let column = |f: fn(&StepInfo) -> f64| -> Vec<f64> { self.envs.infos().map(f).collect() };
        infos.set_item("time", column(|i| i.time).into_pyarray(py))?;
        infos.set_item("laps", column(|i| f64::from(i.laps)).into_pyarray(py))?;
        infos.set_item("position", column(|i| i.position as f64).into_pyarray(py))?;
        infos.set_item("metres_gained", column(|i| i.progress).into_pyarray(py))?;
        infos.set_item(
            "wall_hits",
            column(|i| f64::from(i.wall_hits)).into_pyarray(py),
        )?;
        infos.set_item("resets", column(|i| f64::from(i.resets)).into_pyarray(py))?;
        infos.set_item(
            "finish_time",
            column(|i| i.finish_time.unwrap_or(f64::NAN)).into_pyarray(py),
        )?;
        Ok((
            obs.into_pyarray(py).reshape([n, OBS_LEN])?,
            rewards.into_pyarray(py),
            terminated.into_pyarray(py),
            truncated.into_pyarray(py),
            infos,
        ))
    }
}

/// An action `[steer, throttle, brake]` within its ranges (steer −1..1, pedals 0..1), as the
/// CSV script parser requires too; a `ValueError` names the field otherwise.
fn check_action(action: &[f32], name: &str) -> PyResult<()> {
    for (k, (field, low)) in [("steer", -1.0f32), ("throttle", 0.0), ("brake", 0.0)]
        .into_iter()
        .enumerate()
    {
        let value = action.get(k).copied().unwrap_or(f32::NAN);
        if !(value.is_finite() && (low..=1.0).contains(&value)) {
            return Err(value_error(format!(
                "{name}[{k}] ({field}) must be a number from {low} to 1, not {value}"
            )));
        }
    }
    Ok(())
}
