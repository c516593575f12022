//! Writing a race to MCAP: a state channel per car at every physics step, an events channel,
//! the raw inputs of every car not driven by the AI, and the metadata and attachments needed to
//! re-simulate it. Chunks are LZ4-compressed.

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use carsim_race::{Race, RaceEvent, RaceResults};
use carsim_world::CarId;
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Compression, WriteOptions};

use crate::error::TelemetryError;
use crate::messages::{self, CarStateMessage, EventMessage, InputMessage};
use crate::meta::RecordingMeta;

/// liblz4's "fast acceleration" mode: a negative `compressionLevel` (here −8, passed through
/// the crates' unsigned level as its two's-complement bit pattern) trades some ratio for speed.
/// Float-heavy JSON compresses only about 2:1 anyway, and the default level cost more time than
/// the simulation itself.
const LZ4_FAST_LEVEL: u32 = (-8i32) as u32;

/// Name of the metadata record.
pub const METADATA_NAME: &str = "carsim";
/// Attachment holding the track file.
pub const TRACK_ATTACHMENT: &str = "track.toml";
/// Attachment holding the car parameters.
pub const CAR_ATTACHMENT: &str = "car.toml";
/// The events channel.
pub const EVENTS_TOPIC: &str = "/events";

/// The state topic of a car.
pub fn state_topic(car: usize) -> String {
    format!("/car/{car}/state")
}

/// The inputs topic of a car.
pub fn inputs_topic(car: usize) -> String {
    format!("/car/{car}/inputs")
}

/// Messages for the writer thread: their JSON back to back in one buffer, and for each the
/// channel, log time and byte range. Buffers travel back to be reused, so the race thread
/// neither allocates per message nor wakes the writer per step.
#[derive(Default)]
struct Batch {
    bytes: Vec<u8>,
    entries: Vec<(u16, u64, std::ops::Range<usize>)>,
}

/// A message on its way to the encoder.
enum Pending {
    State(CarStateMessage),
    Input(InputMessage),
    Event(EventMessage),
}

/// Steps of messages handed on at a time (about a second of racing).
const BATCH_STEPS: u64 = 100;

/// Records a race as it runs. Messages are encoded here and handed, a step at a time, to a
/// writer thread that compresses and writes them in the order they were made, so the file is
/// the same byte for byte however the threads are scheduled.
pub struct Recorder<W: Write + Seek + Send + 'static> {
    jobs: Option<std::sync::mpsc::SyncSender<Vec<(u16, u64, Pending)>>>,
    spare: std::sync::mpsc::Receiver<Vec<(u16, u64, Pending)>>,
    encoder: Option<std::thread::JoinHandle<()>>,
    worker: Option<std::thread::JoinHandle<Result<W, TelemetryError>>>,
    path: String,
    states: Vec<u16>,
    inputs: Vec<Option<u16>>,
    events: u16,
    frame: u64,
    last_steps: u64,
    dt: f64,
    batch: Vec<(u16, u64, Pending)>,
}

pub(crate) fn werr(path: &str) -> impl Fn(mcap::McapError) -> TelemetryError + '_ {
    move |e| TelemetryError::Write {
        path: path.to_owned(),
        message: e.to_string(),
    }
}

/// An MCAP writer (LZ4 fast mode) with the carsim metadata record and the track and car files
/// attached: what every carsim recording, ghosts included, begins with.
pub(crate) fn start_writer<W: Write + Seek>(
    out: W,
    path: &str,
    meta: &RecordingMeta,
    track_toml: &str,
    car_toml: &str,
) -> Result<mcap::Writer<W>, TelemetryError> {
    let options = WriteOptions::new()
        .compression(Some(Compression::Lz4))
        .compression_level(LZ4_FAST_LEVEL)
        .profile("carsim")
        .library(format!("carsim {}", meta.carsim_version));
    let mut writer = options.create(out).map_err(werr(path))?;
    writer
        .write_metadata(&Metadata {
            name: METADATA_NAME.to_owned(),
            metadata: meta.to_map(),
        })
        .map_err(werr(path))?;
    for (name, text) in [(TRACK_ATTACHMENT, track_toml), (CAR_ATTACHMENT, car_toml)] {
        let attachment = Attachment {
            log_time: 0,
            create_time: 0,
            name: name.to_owned(),
            media_type: "application/toml".to_owned(),
            data: std::borrow::Cow::Borrowed(text.as_bytes()),
        };
        writer.attach(&attachment).map_err(werr(path))?;
    }
    Ok(writer)
}

impl<W: Write + Seek + Send + 'static> Recorder<W> {
    /// Starts a recording of `race` (before its first step); `path` is named in errors.
    pub fn new(
        out: W,
        path: &str,
        meta: &RecordingMeta,
        track_toml: &str,
        car_toml: &str,
        race: &Race,
    ) -> Result<Self, TelemetryError> {
        let mut writer = start_writer(out, path, meta, track_toml, car_toml)?;
        let state_schema = writer
            .add_schema(
                "carsim.CarState",
                "jsonschema",
                messages::state_schema().as_bytes(),
            )
            .map_err(werr(path))?;
        let input_schema = writer
            .add_schema(
                "carsim.Inputs",
                "jsonschema",
                messages::input_schema().as_bytes(),
            )
            .map_err(werr(path))?;
        let event_schema = writer
            .add_schema(
                "carsim.Event",
                "jsonschema",
                messages::event_schema().as_bytes(),
            )
            .map_err(werr(path))?;
        let cars = race.world().cars().len();
        let mut states = Vec::with_capacity(cars);
        let mut inputs = Vec::with_capacity(cars);
        for car in 0..cars {
            let mut meta = BTreeMap::new();
            meta.insert("driver".to_owned(), race.names()[car].clone());
            states.push(
                writer
                    .add_channel(state_schema, &state_topic(car), "json", &meta)
                    .map_err(werr(path))?,
            );
            inputs.push(if race.is_ai(CarId(car)) {
                None
            } else {
                Some(
                    writer
                        .add_channel(input_schema, &inputs_topic(car), "json", &meta)
                        .map_err(werr(path))?,
                )
            });
        }
        let events = writer
            .add_channel(event_schema, EVENTS_TOPIC, "json", &BTreeMap::new())
            .map_err(werr(path))?;
        // Three stages in order: this thread copies the messages, an encoder writes their JSON,
        // a writer compresses and writes the MCAP records. Channels keep the order.
        let (jobs, pending) = std::sync::mpsc::sync_channel::<Vec<(u16, u64, Pending)>>(8);
        let (give_back_pending, spare) = std::sync::mpsc::channel::<Vec<(u16, u64, Pending)>>();
        let (encoded, queue) = std::sync::mpsc::sync_channel::<Batch>(8);
        let (give_back_batch, spare_batches) = std::sync::mpsc::channel::<Batch>();
        let encoder = std::thread::spawn(move || {
            for mut messages in pending {
                let mut batch = spare_batches.try_recv().unwrap_or_default();
                for (channel, log_time, message) in messages.drain(..) {
                    let start = batch.bytes.len();
                    // Plain structs of numbers and strings: writing JSON into a Vec cannot fail.
                    let _ = match &message {
                        Pending::State(m) => {
                            m.write_json(&mut batch.bytes);
                            Ok(())
                        }
                        Pending::Input(m) => serde_json::to_writer(&mut batch.bytes, m),
                        Pending::Event(m) => serde_json::to_writer(&mut batch.bytes, m),
                    };
                    batch
                        .entries
                        .push((channel, log_time, start..batch.bytes.len()));
                }
                let _ = give_back_pending.send(messages);
                if encoded.send(batch).is_err() {
                    return;
                }
            }
        });
        let owned_path = path.to_owned();
        let worker = std::thread::spawn(move || -> Result<W, TelemetryError> {
            let mut sequence = 0u32;
            for mut batch in queue {
                for (channel, log_time, range) in batch.entries.drain(..) {
                    sequence = sequence.wrapping_add(1);
                    let header = MessageHeader {
                        channel_id: channel,
                        sequence,
                        log_time,
                        publish_time: log_time,
                    };
                    writer
                        .write_to_known_channel(&header, &batch.bytes[range])
                        .map_err(werr(&owned_path))?;
                }
                batch.bytes.clear();
                // The encoder may have finished already; then the buffer is just dropped.
                let _ = give_back_batch.send(batch);
            }
            writer.finish().map_err(werr(&owned_path))?;
            Ok(writer.into_inner())
        });
        Ok(Recorder {
            jobs: Some(jobs),
            spare,
            encoder: Some(encoder),
            worker: Some(worker),
            path: path.to_owned(),
            states,
            inputs,
            events,
            frame: 0,
            last_steps: 0,
            dt: meta.dt,
            batch: Vec::new(),
        })
    }

    fn push(&mut self, channel: u16, message: Pending) {
        let log_time = (self.frame as f64 * self.dt * 1e9).round() as u64;
        self.batch.push((channel, log_time, message));
    }

    /// Hands the buffered messages on; an error in the writer surfaces here or at `finish`.
    fn flush(&mut self) -> Result<(), TelemetryError> {
        let reuse = self.spare.try_recv().unwrap_or_default();
        let batch = std::mem::replace(&mut self.batch, reuse);
        let sent = self
            .jobs
            .as_ref()
            .is_some_and(|jobs| jobs.send(batch).is_ok());
        if !sent {
            // The pipeline stopped: collect the writer's error.
            return Err(self.join().err().unwrap_or_else(|| TelemetryError::Write {
                path: self.path.clone(),
                message: "the writer stopped".to_owned(),
            }));
        }
        Ok(())
    }

    fn join(&mut self) -> Result<W, TelemetryError> {
        self.jobs = None;
        if let Some(encoder) = self.encoder.take() {
            let _ = encoder.join();
        }
        let worker = self.worker.take().ok_or_else(|| TelemetryError::Write {
            path: self.path.clone(),
            message: "the recording is already closed".to_owned(),
        })?;
        worker.join().unwrap_or_else(|_| {
            Err(TelemetryError::Write {
                path: self.path.clone(),
                message: "the writer thread failed".to_owned(),
            })
        })
    }

    /// Records a step of `race` that produced `events` (call after every `race.step()`).
    pub fn record(&mut self, race: &Race, events: &[RaceEvent]) -> Result<(), TelemetryError> {
        self.frame += 1;
        // The world moves only after GO: states are recorded for the steps that moved it.
        if race.steps() > self.last_steps {
            self.last_steps = race.steps();
            for car in 0..self.states.len() {
                if let Some(channel) = self.inputs[car] {
                    let c = race.last_inputs()[car].controls;
                    let message = InputMessage {
                        step: race.steps() - 1,
                        throttle: c.throttle,
                        brake: c.brake,
                        steer: c.steer,
                        shift_up: c.shift_up,
                        shift_down: c.shift_down,
                    };
                    self.push(channel, Pending::Input(message));
                }
                let state = CarStateMessage::of(race, CarId(car));
                self.push(self.states[car], Pending::State(state));
            }
        }
        for event in events.iter().filter_map(EventMessage::from_race) {
            self.push(self.events, Pending::Event(event));
        }
        if self.frame.is_multiple_of(BATCH_STEPS) {
            self.flush()
        } else {
            Ok(())
        }
    }

    /// Writes the results, closes the file and gives back the writer.
    pub fn finish(mut self, results: &RaceResults) -> Result<W, TelemetryError> {
        let event = EventMessage::RaceFinished {
            results: Box::new(results.clone()),
        };
        self.push(self.events, Pending::Event(event));
        self.flush()?;
        self.join()
    }
}
