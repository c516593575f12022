//! # carsim-telemetry
//!
//! Telemetry and replays in MCAP, the log format that robotics tools such as Foxglove open
//! directly: every car's state at every physics step (protobuf with its descriptor as the
//! schema, or JSON with a JSON Schema, in both f64 values that round-trip exactly; the
//! `.proto` file is `proto/carsim.proto`), the raw inputs of every car not driven by the AI, the
//! events, and the metadata and attachments needed to re-simulate the run. A recording can be
//! verified bit for bit by re-simulation, kept as a ghost, and plotted to PNG.
//!
//! ## Where to start
//!
//! | you want | look at |
//! |---|---|
//! | to record a race | [`Recorder::start`] with a [`RecordingSession`], then [`Recorder::record`] after each step |
//! | to read one | [`Recording::load`] (states, inputs, events in memory), [`Summary`] |
//! | to check one re-simulates bit for bit | [`verify_file`] (streamed, bounded memory), [`verify`], [`Verdict`] |
//! | ghosts and best laps of time trials | [`ghost`] |
//! | PNG plots of speed, rpm, gear and inputs | [`plot`] (feature `plot`) |
//! | the race live in Foxglove | [`LiveServer`] (feature `live`) |
//! | the messages, topics and schemas inside a file | [`CarStateMessage`], [`InputMessage`], [`EventMessage`], [`file_format`] |
//!
//! The folders follow the data: `write/` (recorder, MCAP, JSON, Foxglove), `read/` (reader,
//! replay, ghosts), `verify/`, `plot/`, `live/`, and `messages/` (one file per message, the
//! schemas, the protobuf encoding).

// Off the physics step path: the platform's floating-point functions are fine here.
#![cfg_attr(docsrs, feature(doc_cfg))]
#![allow(clippy::disallowed_methods)]

mod error;
#[cfg(feature = "live")]
mod live;
mod messages;
mod meta;
#[cfg(feature = "plot")]
#[cfg_attr(docsrs, doc(cfg(feature = "plot")))]
pub mod plot;
mod read;
mod verify;
mod write;

pub use error::TelemetryError;
#[cfg(feature = "live")]
#[cfg_attr(docsrs, doc(cfg(feature = "live")))]
pub use live::LiveServer;
pub use messages::{CarStateMessage, EventMessage, InputMessage, RecordFormat};
pub use meta::RecordingMeta;
pub use read::replay::{Recording, Summary};
pub use verify::stream::verify_file;
pub use verify::{Verdict, race_config, verify};
pub use write::recorder::{Recorder, RecordingSession};

/// What is inside a carsim recording, for tools that read one: the topics, frames and
/// attachments by name, the messages' schemas, the protobuf decoding error, and the limits a
/// reader keeps to.
pub mod file_format {
    pub use crate::messages::{
        WireError, event_schema, input_schema, protobuf_schema, state_schema,
    };
    pub use crate::meta::content_hash;
    pub use crate::read::replay::{MAX_CARS, MAX_STATES_IN_MEMORY};
    pub use crate::write::foxglove_out::{
        LOG_TOPIC, SCENE_TOPIC, TRANSFORM_RATE_HZ, TRANSFORMS_TOPIC, WORLD_FRAME, car_frame,
        line_topic,
    };
    pub use crate::write::recorder::{
        CAR_ATTACHMENT, EVENTS_TOPIC, METADATA_NAME, TRACK_ATTACHMENT, inputs_topic, state_topic,
    };
}

/// Ghosts of time trials: the best lap's inputs kept beside the records, found again by the
/// track and the car they were driven with.
pub mod ghost {
    pub use crate::read::ghost::{ghost_path, read_ghost, read_ghost_for, record_key, write_ghost};
    pub use crate::write::trial_record::{KeptLap, TrialSetting, keep_best_lap};
}

/// The types nearly every user of the crate names: `use carsim_telemetry::prelude::*;`.
pub mod prelude {
    pub use crate::{
        RecordFormat, Recorder, Recording, RecordingSession, TelemetryError, Verdict, verify_file,
    };
}
