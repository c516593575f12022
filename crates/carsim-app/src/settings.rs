//! The player's settings, kept between sessions in `carsim/settings.json` in the user's data
//! directory (written whole or not at all). A file that cannot be read gives the defaults and
//! a warning naming it.

use std::path::{Path, PathBuf};

use carsim_render::CameraKind;
use serde::{Deserialize, Serialize};

/// What the player set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// Music volume, 0..1.
    pub music_volume: f64,
    /// Effects volume (engines, tyres, crashes), 0..1.
    pub effects_volume: f64,
    /// All sound off.
    pub muted: bool,
    /// The camera: "chase", "bumper" or "top".
    pub camera: String,
    /// Shift gears with Q and E (or the shoulder buttons) instead of the automatic gearbox.
    pub manual_gearbox: bool,
    /// Record every session to MCAP in the data directory.
    pub record_sessions: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            music_volume: 0.6,
            effects_volume: 0.8,
            muted: false,
            camera: "chase".to_owned(),
            manual_gearbox: false,
            record_sessions: true,
        }
    }
}

impl Settings {
    /// The camera as a kind (chase when the file named another).
    pub fn camera(&self) -> CameraKind {
        CameraKind::parse(&self.camera).unwrap_or(CameraKind::Chase)
    }

    /// Where the settings live: `carsim/settings.json` in the user's data directory.
    pub fn default_path() -> Option<PathBuf> {
        dirs::data_dir().map(|d| d.join("carsim").join("settings.json"))
    }

    /// Reads the settings; a missing file gives the defaults, a bad one the defaults and a
    /// warning.
    pub fn load(path: &Path) -> (Settings, Option<String>) {
        match std::fs::read(path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => (Settings::default(), None),
            Err(e) => (
                Settings::default(),
                Some(format!(
                    "{}: cannot read the settings ({e}); using the defaults",
                    path.display()
                )),
            ),
            Ok(bytes) => match serde_json::from_slice::<Settings>(&bytes) {
                Ok(mut s) => {
                    s.music_volume = finite_fraction(s.music_volume);
                    s.effects_volume = finite_fraction(s.effects_volume);
                    (s, None)
                }
                Err(e) => (
                    Settings::default(),
                    Some(format!(
                        "{}: not carsim settings ({e}); using the defaults",
                        path.display()
                    )),
                ),
            },
        }
    }

    /// Writes the settings atomically.
    ///
    /// # Errors
    /// The system's error for the file.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let text = serde_json::to_vec_pretty(self).map_err(std::io::Error::other)?;
        carsim_race::write_atomically(path, &text)
    }
}

fn finite_fraction(x: f64) -> f64 {
    if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        0.5
    }
}
