//! The tracks that ship with carsim, compiled in so every build can race without a data path.

use crate::error::TrackError;
use crate::track::Track;

/// The default track of `cargo run`.
pub const DEFAULT_TRACK: &str = "hill";

/// (name, file text) of every bundled track.
pub const BUNDLED_TRACKS: [(&str, &str); 3] = carsim_assets::TRACKS;

/// Loads a bundled track by name.
///
/// # Errors
/// [`TrackError::NotFound`] (listing the bundled names) for a name that is not one.
pub fn bundled_track(name: &str) -> Result<Track, TrackError> {
    let (name, text) = BUNDLED_TRACKS
        .iter()
        .find(|(n, _)| *n == name)
        .ok_or_else(|| TrackError::NotFound {
            name: name.to_owned(),
            bundled: bundled_names().map(str::to_owned).collect(),
        })?;
    Track::from_toml_str(text, &format!("assets/tracks/{name}.toml"))
}

/// A bundled track by name, or a track file by path, with the text it was built from.
///
/// # Errors
/// [`TrackError::NotFound`] when the name is neither; otherwise as [`Track::load`].
pub fn load_track(name_or_path: &str) -> Result<(Track, String), TrackError> {
    if let Some((name, text)) = BUNDLED_TRACKS.iter().find(|(n, _)| *n == name_or_path) {
        let track = Track::from_toml_str(text, &format!("assets/tracks/{name}.toml"))?;
        return Ok((track, (*text).to_owned()));
    }
    let path = std::path::Path::new(name_or_path);
    if !path.exists() {
        return Err(TrackError::NotFound {
            name: name_or_path.to_owned(),
            bundled: bundled_names().map(str::to_owned).collect(),
        });
    }
    Track::load_with_text(path)
}

/// Names of the bundled tracks.
pub fn bundled_names() -> impl Iterator<Item = &'static str> {
    BUNDLED_TRACKS.iter().map(|(n, _)| *n)
}
