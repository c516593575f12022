//! Errors of recordings.

use thiserror::Error;

/// Why a recording could not be written or read.
#[derive(Debug, Error)]
pub enum TelemetryError {
    /// Writing failed.
    #[error("{path}: cannot write the recording: {error}")]
    Write {
        /// The file.
        path: String,
        /// What went wrong (in the message, and the error's `source()`).
        #[source]
        error: std::io::Error,
    },
    /// Writing a trial's ghost lap failed.
    #[error("{path}: cannot write the ghost lap: {error}")]
    WriteGhost {
        /// The file.
        path: String,
        /// What went wrong (in the message, and the error's `source()`).
        #[source]
        error: std::io::Error,
    },
    /// Drawing or writing a plot (`plot`, `compare`) failed.
    #[error("{path}: cannot write the plot: {error}")]
    WritePlot {
        /// The file.
        path: String,
        /// What went wrong (in the message, and the error's `source()`).
        #[source]
        error: std::io::Error,
    },
    /// The records file could not be read or saved.
    #[error(transparent)]
    Records(#[from] carsim_race::records::RecordsError),
    /// A file attached to a recording (its track or car) is refused; the message names the
    /// recording and the attachment.
    #[error("{0}")]
    Attachment(String),
    /// A race could not be served live (the port is in use or not permitted).
    #[error("{0}")]
    Live(String),
    /// The file is not a readable carsim recording.
    #[error("{path}: {message}")]
    Read {
        /// The file.
        path: String,
        /// What is wrong with it.
        message: String,
    },
}

/// A write error of our own (not from the system), for the file `path`.
pub(crate) fn write_error(path: &str, message: impl Into<String>) -> TelemetryError {
    TelemetryError::Write {
        path: path.to_owned(),
        error: std::io::Error::other(message.into()),
    }
}

/// A plot that could not be drawn or written, for the file `path`.
#[cfg(feature = "plot")]
pub(crate) fn plot_error(
    path: &std::path::Path,
    error: impl Into<Box<dyn std::error::Error + Send + Sync>>,
) -> TelemetryError {
    TelemetryError::WritePlot {
        path: path.display().to_string(),
        error: std::io::Error::other(error),
    }
}

pub(crate) fn read_error(path: &str, message: impl Into<String>) -> TelemetryError {
    TelemetryError::Read {
        path: path.to_owned(),
        message: message.into(),
    }
}
