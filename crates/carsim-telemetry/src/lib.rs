//! # carsim-telemetry
//!
//! Telemetry and replays in MCAP, the log format that robotics tools such as Foxglove open
//! directly: every car's state at every physics step (protobuf with its descriptor as the
//! schema, or JSON with a JSON Schema, in both f64 values that round-trip exactly; the
//! `.proto` file is `proto/carsim.proto`), the raw inputs of every car not driven by the AI, the
//! events, and the metadata and attachments needed to re-simulate the run. A recording can be
//! verified bit for bit by re-simulation, kept as a ghost, and plotted to PNG.

// Off the physics step path: the platform's floating-point functions are fine here.
#![cfg_attr(docsrs, feature(doc_cfg))]
#![allow(clippy::disallowed_methods)]

mod error;
#[cfg(feature = "live")]
mod live;
mod messages;
mod meta;
#[cfg(feature = "plot")]
mod plot;
mod read;
mod verify;
mod write;

pub use error::TelemetryError;
#[cfg(feature = "live")]
#[cfg_attr(docsrs, doc(cfg(feature = "live")))]
pub use live::LiveServer;
pub use messages::{
    CarStateMessage, EventMessage, InputMessage, RecordFormat, WireError, event_schema,
    input_schema, protobuf_schema, state_schema,
};
pub use meta::{RecordingMeta, content_hash};
#[cfg(feature = "plot")]
#[cfg_attr(docsrs, doc(cfg(feature = "plot")))]
pub use plot::compare::{LapChoice, compare, completed_laps};
#[cfg(feature = "plot")]
#[cfg_attr(docsrs, doc(cfg(feature = "plot")))]
pub use plot::{PLOT_SIZE, plot};
pub use read::ghost::{ghost_path, read_ghost, read_ghost_for, record_key, write_ghost};
pub use read::replay::{MAX_CARS, MAX_STATES_IN_MEMORY, Recording, Summary};
pub use verify::stream::verify_file;
pub use verify::{Verdict, race_config, verify};
pub use write::foxglove_out::{
    LOG_TOPIC, SCENE_TOPIC, TRANSFORM_RATE_HZ, TRANSFORMS_TOPIC, WORLD_FRAME, car_frame, line_topic,
};
pub use write::recorder::{
    CAR_ATTACHMENT, EVENTS_TOPIC, METADATA_NAME, Recorder, RecordingSession, TRACK_ATTACHMENT,
    inputs_topic, state_topic,
};
pub use write::trial_record::{KeptLap, TrialSetting, keep_best_lap};
