//! Errors of recordings.

use thiserror::Error;

/// Why a recording could not be written or read.
#[derive(Debug, Error)]
pub enum TelemetryError {
    /// Writing failed.
    #[error("{path}: cannot write the recording: {message}")]
    Write {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// The file is not a readable carsim recording.
    #[error("{path}: {message}")]
    Read {
        /// The file.
        path: String,
        /// What is wrong with it.
        message: String,
    },
}

pub(crate) fn read_error(path: &str, message: impl Into<String>) -> TelemetryError {
    TelemetryError::Read {
        path: path.to_owned(),
        message: message.into(),
    }
}
