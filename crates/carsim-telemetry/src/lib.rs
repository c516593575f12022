//! # carsim-telemetry
//!
//! Telemetry and replays in MCAP, the log format that robotics tools such as Foxglove open
//! directly: every car's state at every physics step (JSON with a JSON Schema per channel, f64
//! values that round-trip exactly), the raw inputs of every car not driven by the AI, the
//! events, and the metadata and attachments needed to re-simulate the run. A recording can be
//! verified bit for bit by re-simulation, kept as a ghost, and plotted to PNG.

// Off the physics step path: the platform's floating-point functions are fine here.
#![allow(clippy::disallowed_methods)]

pub mod error;
pub mod ghost;
mod mcap_out;
pub mod messages;
pub mod meta;
pub mod plot;
pub mod recorder;
pub mod replay;

pub use error::TelemetryError;
pub use meta::{RecordingMeta, content_hash};
pub use recorder::Recorder;
pub use replay::{Recording, Verdict, verify};
