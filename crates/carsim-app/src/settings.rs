//! The player's settings, kept between sessions in `carsim/settings.json` in the user's data
//! directory (written whole or not at all). A file that cannot be read gives the defaults and
//! a warning naming it.

use std::path::{Path, PathBuf};

use carsim_render::CameraKind;

use crate::quality::Quality;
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
    /// The car model: "seed" (arcade: the seed's traction limit and predictable slide) or
    /// "std" (simulation: Pacejka tyres, wheel speeds, weight transfer).
    pub model: String,
    /// Record every session to MCAP in the data directory.
    pub record_sessions: bool,
    /// The picture's quality: "auto" (the frame times choose the render scale), "high" or
    /// "low".
    pub quality: String,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            music_volume: 0.6,
            effects_volume: 0.8,
            muted: false,
            camera: "chase".to_owned(),
            manual_gearbox: false,
            model: "seed".to_owned(),
            record_sessions: true,
            quality: "auto".to_owned(),
        }
    }
}

impl Settings {
    /// The quality as a choice (auto when the file named another).
    pub fn quality(&self) -> Quality {
        Quality::parse(&self.quality).unwrap_or(Quality::Auto)
    }

    /// The car model as a choice (the seed's when the file named another).
    pub fn model(&self) -> carsim_core::CarModel {
        self.model.parse().unwrap_or_default()
    }

    /// The camera as a kind (chase when the file named another).
    pub fn camera(&self) -> CameraKind {
        CameraKind::parse(&self.camera).unwrap_or(CameraKind::Chase)
    }

    /// Where the settings live: `carsim/settings.json` in the user's data directory.
    pub fn default_path() -> Option<PathBuf> {
        dirs::data_dir().map(|d| d.join("carsim").join("settings.json"))
    }

    /// Reads the settings; a missing file gives the defaults, a bad one the defaults and a
    /// warning. Only a regular file of at most 64 KiB (`MAX_SETTINGS_BYTES`) is read: a FIFO or a
    /// device is refused without being opened.
    pub fn load(path: &Path) -> (Settings, Option<String>) {
        let warn = |why: String| {
            (
                Settings::default(),
                Some(format!("{}: {why}; using the defaults", path.display())),
            )
        };
        let bytes = match carsim_files::read_bounded(path, MAX_SETTINGS_BYTES) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return (Settings::default(), None);
            }
            Err(e) => return warn(format!("cannot read the settings ({e})")),
            Ok(bytes) => bytes,
        };
        match parse(&bytes) {
            Ok(mut s) => {
                s.music_volume = finite_fraction(s.music_volume);
                s.effects_volume = finite_fraction(s.effects_volume);
                (s, None)
            }
            Err(why) => warn(why),
        }
    }

    /// Writes the settings atomically, never over a file that is not carsim's settings (one
    /// the player pointed `--settings` at by mistake is left as it is).
    ///
    /// # Errors
    /// The system's error for the file, or `InvalidInput` when the path holds something else.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        if std::fs::symlink_metadata(path).is_ok() {
            let bytes = carsim_files::read_bounded(path, MAX_SETTINGS_BYTES)?;
            if parse(&bytes).is_err() {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    "the file is not carsim settings, and is left as it is",
                ));
            }
        }
        let text = serde_json::to_vec_pretty(self).map_err(std::io::Error::other)?;
        carsim_files::write_atomically(path, &text)
    }
}

/// The largest settings file read, bytes (a real one is about 200).
pub const MAX_SETTINGS_BYTES: u64 = 64 << 10;

/// The fields a settings file may hold.
const FIELDS: [&str; 8] = [
    "music_volume",
    "effects_volume",
    "muted",
    "camera",
    "manual_gearbox",
    "model",
    "record_sessions",
    "quality",
];

/// Settings from a file's bytes: a JSON object of known fields, at least one of them (an empty
/// object, an array or a stray field is not taken silently as the defaults).
fn parse(bytes: &[u8]) -> Result<Settings, String> {
    let value: serde_json::Value =
        serde_json::from_slice(bytes).map_err(|e| format!("not carsim settings ({e})"))?;
    let Some(object) = value.as_object() else {
        return Err("not carsim settings (not a JSON object)".to_owned());
    };
    if object.is_empty() {
        return Err("holds no settings".to_owned());
    }
    let unknown: Vec<&str> = object
        .keys()
        .map(String::as_str)
        .filter(|k| !FIELDS.contains(k))
        .collect();
    if !unknown.is_empty() {
        return Err(format!(
            "not carsim settings (unknown fields: {}; known: {})",
            unknown.join(", "),
            FIELDS.join(", ")
        ));
    }
    serde_json::from_value(value).map_err(|e| format!("not carsim settings ({e})"))
}

fn finite_fraction(x: f64) -> f64 {
    if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        0.5
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("carsim-settings-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).expect("a temporary folder");
        d
    }

    #[test]
    fn empty_arrays_stray_fields_and_padding_are_reported_not_taken_as_defaults() {
        let d = dir("odd");
        let path = d.join("settings.json");
        let padded = format!("{{\"muted\": true{}}}", " ".repeat(20 << 20));
        for (text, says) in [
            ("[]", "not a JSON object"),
            ("{}", "holds no settings"),
            ("{\"volume\": 1}", "unknown fields: volume"),
            (padded.as_str(), "at most"),
        ] {
            std::fs::write(&path, text).expect("written");
            let (settings, warning) = Settings::load(&path);
            assert_eq!(settings, Settings::default());
            let warning = warning.unwrap_or_default();
            assert!(warning.contains(says), "{warning}");
        }
        // A real file is taken as it is.
        std::fs::write(&path, "{\"muted\": true}").expect("written");
        let (settings, warning) = Settings::load(&path);
        assert!(settings.muted && warning.is_none());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_fifo_is_refused_at_once_and_a_foreign_file_is_never_saved_over() {
        let d = dir("fifo");
        let fifo = d.join("settings.json");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        assert!(made.is_ok_and(|s| s.success()), "mkfifo works here");
        let (settings, warning) = Settings::load(&fifo);
        assert_eq!(settings, Settings::default());
        assert!(warning.unwrap_or_default().contains("FIFO"));
        assert!(Settings::default().save(&fifo).is_err());
        let notes = d.join("notes.txt");
        std::fs::write(&notes, "my notes").expect("written");
        assert!(Settings::default().save(&notes).is_err());
        assert_eq!(std::fs::read_to_string(&notes).expect("kept"), "my notes");
        let fresh = d.join("new.json");
        Settings::default()
            .save(&fresh)
            .expect("a new file is written");
        Settings::default()
            .save(&fresh)
            .expect("and its own file replaced");
        let _ = std::fs::remove_dir_all(&d);
    }
}
