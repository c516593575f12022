//! Errors of the sound crate.

use thiserror::Error;

/// Why a sound could not be made or written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum AudioError {
    /// A score file was refused.
    #[error("{origin}: invalid score: {message}")]
    Score {
        /// The file.
        origin: String,
        /// What is wrong.
        message: String,
    },
    /// A WAV file could not be written.
    #[error("{path}: cannot write the sound: {error}")]
    Wav {
        /// The file.
        path: String,
        /// What went wrong (in the message, and the error's `source()`).
        #[source]
        error: hound::Error,
    },
    /// Impossible car parameters (the demo drives a car).
    #[error(transparent)]
    Car(#[from] carsim_core::ParamsError),
    /// No sound device could be opened (the program goes on silently).
    #[error("no sound device: {0}")]
    NoDevice(String),
}
