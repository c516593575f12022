//! What a recording needs to be re-simulated: versions, the track and car, and the set-up.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// The session a recording comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordingMeta {
    /// carsim's version.
    pub carsim_version: String,
    /// The physics version (`carsim_core::PHYSICS_VERSION`).
    pub physics_version: u32,
    /// "race" or "trial".
    pub mode: String,
    /// Track name.
    pub track: String,
    /// FNV-1a 64 of the track file's text, hex.
    pub track_hash: String,
    /// Car name.
    pub car: String,
    /// Seed.
    pub seed: u64,
    /// Physics step, s.
    pub dt: f64,
    /// Laps.
    pub laps: u32,
    /// AI opponents.
    pub opponents: usize,
    /// Rubber-banding on.
    pub rubber_band: bool,
    /// Countdown, s.
    pub countdown: f64,
    /// The race's time limit, s (`None`: the default).
    pub time_limit: Option<f64>,
    /// Autopilot skill when the autopilot drove the player ("script" players have inputs).
    pub autopilot_skill: Option<f64>,
    /// The command line.
    pub command_line: String,
}

/// FNV-1a 64 of bytes.
pub fn content_hash(bytes: &[u8]) -> String {
    let mut hash: u64 = 0xCBF2_9CE4_8422_2325;
    for b in bytes {
        hash ^= u64::from(*b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01B3);
    }
    format!("{hash:016x}")
}

impl RecordingMeta {
    /// The metadata of a session on a track (its file text) and car, set up by `config`.
    pub fn new(
        mode: &str,
        track_name: &str,
        track_toml: &str,
        car: &carsim_core::CarParams,
        config: &carsim_race::RaceConfig,
    ) -> Self {
        RecordingMeta {
            carsim_version: env!("CARGO_PKG_VERSION").to_owned(),
            physics_version: carsim_core::PHYSICS_VERSION,
            mode: mode.to_owned(),
            track: track_name.to_owned(),
            track_hash: content_hash(track_toml.as_bytes()),
            car: car.name.clone(),
            seed: config.seed,
            dt: config.dt,
            laps: config.laps,
            opponents: config.opponents,
            rubber_band: config.rubber_band,
            countdown: config.countdown,
            time_limit: config.time_limit,
            autopilot_skill: match config.player {
                carsim_race::PlayerDriver::Autopilot { skill } => Some(skill),
                _ => None,
            },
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
    pub fn from_map(map: &BTreeMap<String, String>) -> Result<Self, String> {
        let mut object = serde_json::Map::new();
        for (k, v) in map {
            let value: serde_json::Value =
                serde_json::from_str(v).map_err(|e| format!("metadata field {k}: {e}"))?;
            object.insert(k.clone(), value);
        }
        serde_json::from_value(serde_json::Value::Object(object))
            .map_err(|e| format!("metadata: {e}"))
    }
}
