//! What a recording needs to be re-simulated: versions, the track and car, and the set-up.

use std::collections::BTreeMap;

use carsim_core::util::Fnv1a64;
use carsim_race::{RaceConfig, config::RecordedConfig};
use serde::{Deserialize, Serialize};

/// The session a recording comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordingMeta {
    /// carsim's version.
    pub carsim_version: String,
    /// The physics version (`carsim_race::PHYSICS_VERSION`).
    pub physics_version: u32,
    /// "race", "trial" or "ghost".
    pub mode: String,
    /// Track name.
    pub track: String,
    /// FNV-1a 64 of the track file's text, hex.
    pub track_hash: String,
    /// Car name.
    pub car: String,
    /// FNV-1a 64 of the car file's text (as attached), hex.
    #[serde(default)]
    pub car_hash: String,
    /// Seed (also in `config`; here for tools that list metadata).
    pub seed: u64,
    /// Physics step, s (also in `config`).
    pub dt: f64,
    /// Laps (also in `config`).
    pub laps: u32,
    /// The whole race set-up, from which `replay` rebuilds the race exactly (absent in
    /// recordings of physics version 2 and older).
    #[serde(default)]
    pub config: Option<RecordedConfig>,
    /// The command line.
    pub command_line: String,
}

/// FNV-1a 64 of bytes, as 16 hex digits: how recordings identify the track and car files.
pub fn content_hash(bytes: &[u8]) -> String {
    Fnv1a64::hex_of(bytes)
}

impl RecordingMeta {
    /// The metadata of a session on a track (its file text) and car (its file text), set up
    /// by `config`.
    pub fn new(
        mode: &str,
        track_name: &str,
        track_toml: &str,
        car: &carsim_core::CarParams,
        car_toml: &str,
        config: &RaceConfig,
    ) -> Self {
        RecordingMeta {
            carsim_version: env!("CARGO_PKG_VERSION").to_owned(),
            physics_version: carsim_race::PHYSICS_VERSION,
            mode: mode.to_owned(),
            track: track_name.to_owned(),
            track_hash: content_hash(track_toml.as_bytes()),
            car: car.name.clone(),
            car_hash: content_hash(car_toml.as_bytes()),
            seed: config.seed,
            dt: config.dt,
            laps: config.laps,
            config: Some(config.recorded()),
            command_line: std::env::args().collect::<Vec<_>>().join(" "),
        }
    }

    /// As the string map of an MCAP metadata record.
    pub fn to_map(&self) -> BTreeMap<String, String> {
        // Serialising plain fields cannot fail; each value becomes its JSON text.
        let value = serde_json::to_value(self).unwrap_or_default();
        value
            .as_object()
            .map(|o| o.iter().map(|(k, v)| (k.clone(), v.to_string())).collect())
            .unwrap_or_default()
    }

    /// From the string map of an MCAP metadata record.
    ///
    /// # Errors
    /// A field that is not JSON, or metadata that lacks a field.
    pub fn from_map(map: &BTreeMap<String, String>) -> Result<Self, String> {
        let mut object = serde_json::Map::new();
        for (k, v) in map {
            let value: serde_json::Value =
                serde_json::from_str(v).map_err(|e| format!("metadata field {k}: {e}"))?;
            object.insert(k.clone(), value);
        }
        let meta: RecordingMeta = serde_json::from_value(serde_json::Value::Object(object))
            .map_err(|e| format!("metadata: {e}"))?;
        meta.check()?;
        Ok(meta)
    }

    /// The metadata must be what carsim could have recorded: the step and the set-up within
    /// the ranges the command line and the race accept (a step of 1e-300 s or a countdown of
    /// 1e300 s would make a replay or a render run for ever).
    fn check(&self) -> Result<(), String> {
        let (low, high) = carsim_race::config::DT_RANGE;
        if !(low..=high).contains(&self.dt) {
            return Err(format!(
                "metadata: dt is {} s; recordings have steps of {low} to {high} s",
                carsim_core::util::Short(self.dt)
            ));
        }
        if let Some(config) = &self.config {
            if config.dt.to_bits() != self.dt.to_bits() {
                return Err(format!(
                    "metadata: dt is {} s but the race set-up's is {} s",
                    carsim_core::util::Short(self.dt),
                    carsim_core::util::Short(config.dt)
                ));
            }
            let none = Some(std::sync::Arc::from([]));
            carsim_race::RaceConfig::from_recorded(config, none.clone(), none)
                .validate()
                .map_err(|e| format!("metadata: the race set-up is impossible: {e}"))?;
        }
        Ok(())
    }
}
