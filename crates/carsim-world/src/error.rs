//! Errors of the world: bad track files.

use thiserror::Error;

/// Why a track was refused.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum TrackError {
    /// The TOML text could not be parsed or lacks a field.
    #[error("{origin}:{line}:{column}: {message}")]
    Syntax {
        /// Where the text came from.
        origin: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// The file could not be read.
    #[error("{origin}: cannot read the track file: {error}")]
    Io {
        /// The path.
        origin: String,
        /// What the system said (in the message, and the error's `source()`).
        #[source]
        error: std::io::Error,
    },
    /// Neither a bundled track nor a file has this name.
    #[error("no bundled track or track file named {name:?} (bundled: {})", bundled.join(", "))]
    NotFound {
        /// The name asked for.
        name: String,
        /// The bundled tracks.
        bundled: Vec<String>,
    },
    /// The track is well-formed TOML but describes an impossible track.
    #[error("{origin}: invalid track: {reason}")]
    Invalid {
        /// Where the text came from.
        origin: String,
        /// What is wrong, naming the field or control point.
        reason: String,
    },
}

pub(crate) fn invalid(origin: &str, reason: impl Into<String>) -> TrackError {
    TrackError::Invalid {
        origin: origin.to_owned(),
        reason: reason.into(),
    }
}

pub(crate) use carsim_core::util::line_column;
