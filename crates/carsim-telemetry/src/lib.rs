//! # carsim-telemetry
//!
//! Telemetry and replays in MCAP, the log format that robotics tools such as Foxglove open
//! directly: every car's state at every physics step (JSON with a JSON Schema per channel, f64
//! values that round-trip exactly), the raw inputs of every car not driven by the AI, the
//! events, and the metadata and attachments needed to re-simulate the run. A recording can be
//! verified bit for bit by re-simulation, kept as a ghost, and plotted to PNG.

// Off the physics step path: the platform's floating-point functions are fine here.
#![allow(clippy::disallowed_methods)]

#[cfg(feature = "plot")]
mod compare;
mod error;
mod foxglove_out;
mod ghost;
mod json_read;
#[cfg(feature = "live")]
mod live;
mod mcap_out;
mod messages;
mod meta;
#[cfg(feature = "plot")]
mod plot;
mod reader;
mod recorder;
mod replay;
mod trial_record;
mod verify;
mod verify_stream;

#[cfg(feature = "plot")]
pub use compare::{LapChoice, compare, completed_laps};
pub use error::TelemetryError;
pub use foxglove_out::{
    LOG_TOPIC, SCENE_TOPIC, TRANSFORM_RATE_HZ, TRANSFORMS_TOPIC, WORLD_FRAME, car_frame, line_topic,
};
pub use ghost::{ghost_path, read_ghost, read_ghost_for, record_key, write_ghost};
#[cfg(feature = "live")]
pub use live::LiveServer;
pub use messages::{
    CarStateMessage, EventMessage, InputMessage, event_schema, input_schema, state_schema,
};
pub use meta::{RecordingMeta, content_hash};
#[cfg(feature = "plot")]
pub use plot::{PLOT_SIZE, plot};
pub use recorder::{
    CAR_ATTACHMENT, EVENTS_TOPIC, METADATA_NAME, Recorder, TRACK_ATTACHMENT, inputs_topic,
    state_topic,
};
pub use replay::{MAX_CARS, MAX_STATES_IN_MEMORY, Recording, Summary};
pub use trial_record::{KeptLap, TrialSetting, keep_best_lap};
pub use verify::{Verdict, race_config, verify};
pub use verify_stream::verify_file;
