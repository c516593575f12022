//! Errors of the world: bad track files.

use thiserror::Error;

/// Why a track was refused.
#[derive(Debug, Clone, PartialEq, Error)]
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
    #[error("{origin}: cannot read the track file: {message}")]
    Io {
        /// The path.
        origin: String,
        /// What the system said.
        message: String,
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

pub(crate) use carsim_core::error::line_column;
