//! Writing a race to MCAP: a state channel per car at every physics step, an events channel,
//! the raw inputs of every car not driven by the AI, and the metadata and attachments needed to
//! re-simulate it; beside them, Foxglove's well-known schemas for its 3D and Log panels (see
//! [`crate::write::foxglove_out`]). Chunks are zstd-compressed.

use std::collections::BTreeMap;
use std::io::Write;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use carsim_race::{Race, RaceResults};
use mcap::records::Metadata;

use foxglove::schemas::{FrameTransform, Log, PosesInFrame, SceneUpdate};

use crate::error::{TelemetryError, write_error};
use crate::messages::{self, CarStateMessage, EventMessage, InputMessage, RecordFormat};
use crate::meta::RecordingMeta;
use crate::write::foxglove_out;
use crate::write::mcap_out::{FileWriter, Sealed, compressor};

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

/// A message on its way to the workers, who encode it.
// Nearly every pending item is a state, so boxing the largest variant would cost an allocation
// per message for nothing.
#[allow(clippy::large_enum_variant)]
enum Pending {
    State(CarStateMessage),
    Input(InputMessage),
    Event(EventMessage),
    /// A car's Foxglove transform: the car and its pose (plain numbers, no allocation: the
    /// same pose its driven line keeps).
    Transform(usize, foxglove::schemas::Pose),
    /// A message encoded already (the rare Foxglove ones: scene, log lines, driven lines).
    Encoded(Vec<u8>),
}

/// The Foxglove channels of a recording, and what they need between steps.
struct FoxgloveChannels {
    transforms: u16,
    log: u16,
    lines: Vec<u16>,
    /// Record a transform every this many steps.
    every: u64,
    /// Each car's poses on its lap so far, every `every` steps.
    laps: Vec<Vec<foxglove::schemas::Pose>>,
    names: Vec<String>,
}

/// A batch of messages, to become one chunk: its place in the file, and for each message its
/// channel, sequence number, log time and content.
#[derive(Default)]
struct Batch {
    index: u64,
    messages: Vec<(u16, u32, u64, Pending)>,
}

/// Whether a batch holds a Foxglove message of at least 256 KiB: the track's scene (half a
/// megabyte of meshes for the oval), which compresses well. (A lap's driven line, about
/// 100 KiB, does too, but compressing the whole chunk around it cost more than it saved.)
fn holds_a_large_message(batch: &Batch) -> bool {
    batch
        .messages
        .iter()
        .any(|m| matches!(&m.3, Pending::Encoded(bytes) if bytes.len() >= 256 << 10))
}

/// Frames (countdown frames included, which hold only events) per batch, and so per chunk:
/// two seconds of racing, about 0.5 MB of JSON for four cars.
const BATCH_FRAMES: u64 = 200;

/// Batches in all. They are allocated once, at full size, and come back through the writer,
/// once their chunk is written, to be reused: a fresh batch each time cost more (page faults,
/// reallocation) than the copying itself, and the fixed number bounds the memory in flight.
const BATCHES: usize = 12;

/// A batch (emptied, for reuse) and the chunk made of it, on their way to the writer.
type SealedBatch = (Batch, std::io::Result<Sealed>);

/// Threads that encode and compress batches: as many as there are cores, within 2..=4.
fn worker_count() -> usize {
    std::thread::available_parallelism().map_or(2, |n| n.get().clamp(2, 4))
}

/// Lowers the calling thread's priority to the least (nice 19). The race thread is the
/// recording's critical path: under fair scheduling, two busy workers on two cores took a third
/// of its core away and the race ran that much slower; at nice 19 they get what it leaves.
#[allow(unsafe_code)] // one libc call, which the standard library does not wrap
fn yield_to_the_race() {
    #[cfg(target_os = "linux")]
    // SAFETY: setpriority only changes the scheduling weight of the calling thread (on Linux,
    // `who = 0` with PRIO_PROCESS is the calling thread); it touches no memory. Raising one's
    // own niceness needs no privilege, and a failure just leaves the priority as it was.
    unsafe {
        libc::setpriority(libc::PRIO_PROCESS, 0, 19);
    }
}

/// Records a race as it runs. The race thread copies each step's messages into a batch;
/// worker threads turn whole batches into compressed MCAP chunks (JSON straight into the
/// chunk, then zstd), and a writer thread writes the chunks in order. A chunk's bytes depend
/// only on its batch, so the file is the same byte for byte however many workers there are and
/// however they are scheduled. Call [`Recorder::finish`]: a recorder dropped without it leaves
/// a file without its last batch and the results.
pub struct Recorder<W: Write + Send + 'static> {
    jobs: Option<SyncSender<Batch>>,
    spare: Receiver<Batch>,
    workers: Vec<JoinHandle<()>>,
    writer: Option<JoinHandle<Result<(W, u64), TelemetryError>>>,
    path: String,
    states: Vec<u16>,
    inputs: Vec<Option<u16>>,
    events: u16,
    foxglove: FoxgloveChannels,
    frame: u64,
    /// The log time of this frame's messages, ns.
    log_time: u64,
    last_steps: u64,
    dt: f64,
    batch: Batch,
    batches: u64,
    sequence: u32,
}

pub(crate) fn werr(path: &str) -> impl Fn(std::io::Error) -> TelemetryError + '_ {
    move |error| TelemetryError::Write {
        path: path.to_owned(),
        error,
    }
}

/// An MCAP writer with the carsim metadata record and the track and car files attached: what
/// every carsim recording, ghosts included, begins with.
pub(crate) fn start_writer<W: Write>(
    out: W,
    path: &str,
    meta: &RecordingMeta,
    track_toml: &str,
    car_toml: &str,
) -> Result<FileWriter<W>, TelemetryError> {
    let library = format!("carsim {}", meta.carsim_version);
    let mut writer = FileWriter::new(out, "carsim", &library).map_err(werr(path))?;
    writer
        .metadata(&Metadata {
            name: METADATA_NAME.to_owned(),
            metadata: meta.to_map(),
        })
        .map_err(werr(path))?;
    for (name, text) in [(TRACK_ATTACHMENT, track_toml), (CAR_ATTACHMENT, car_toml)] {
        writer
            .attachment(name, "application/toml", text.as_bytes())
            .map_err(werr(path))?;
    }
    Ok(writer)
}

/// Encodes a message (logged at `log_time`, ns) onto the end of `out`, its states and inputs
/// in `format`.
fn write_message(message: &Pending, format: RecordFormat, log_time: u64, out: &mut Vec<u8>) {
    // Plain structs of numbers and strings: writing JSON into a Vec cannot fail.
    let _ = match message {
        Pending::State(m) => {
            m.encode(format, out);
            Ok(())
        }
        Pending::Input(m) => {
            m.encode(format, out);
            Ok(())
        }
        Pending::Event(m) => serde_json::to_writer(out, m),
        Pending::Transform(car, pose) => {
            foxglove_out::encode(&foxglove_out::transform_to(*car, pose, log_time), out);
            Ok(())
        }
        Pending::Encoded(bytes) => {
            out.extend_from_slice(bytes);
            Ok(())
        }
    };
}

/// The ids of the run's data channels: each car's states, the inputs of each car not driven
/// by the AI, and the events.
type RunChannels = (Vec<u16>, Vec<Option<u16>>, u16);

/// The schemas of the per-step channels in `format`: states' and inputs', as MCAP schema
/// records take them (name, encoding, data).
pub(crate) fn step_schemas(format: RecordFormat) -> [(&'static str, &'static str, Vec<u8>); 2] {
    let names = [CarStateMessage::SCHEMA_NAME, InputMessage::SCHEMA_NAME];
    match format {
        RecordFormat::Protobuf => names.map(|name| (name, "protobuf", messages::protobuf_schema())),
        RecordFormat::Json => [
            (
                names[0],
                "jsonschema",
                messages::state_schema().into_bytes(),
            ),
            (
                names[1],
                "jsonschema",
                messages::input_schema().into_bytes(),
            ),
        ],
    }
}

/// The channels of the run's data, with their schemas: states and inputs in `format`,
/// events in JSON.
fn carsim_channels<W: Write>(
    writer: &mut FileWriter<W>,
    path: &str,
    race: &Race,
    format: RecordFormat,
) -> Result<RunChannels, TelemetryError> {
    let [state_schema, input_schema] = step_schemas(format)
        .map(|(name, encoding, data)| writer.schema(name, encoding, &data).map_err(werr(path)));
    let (state_schema, input_schema) = (state_schema?, input_schema?);
    let encoding = format.message_encoding();
    let event_schema = writer
        .schema(
            "carsim.Event",
            "jsonschema",
            messages::event_schema().as_bytes(),
        )
        .map_err(werr(path))?;
    let cars = race.world().cars().len();
    let mut states = Vec::with_capacity(cars);
    let mut inputs = Vec::with_capacity(cars);
    for (car, id) in race.world().car_ids().enumerate() {
        let mut meta = BTreeMap::new();
        let entrant = &race.entrants()[car];
        meta.insert("driver".to_owned(), entrant.name.clone());
        meta.insert(
            "role".to_owned(),
            format!("{:?}", entrant.role).to_lowercase(),
        );
        states.push(
            writer
                .channel(state_schema, &state_topic(car), encoding, &meta)
                .map_err(werr(path))?,
        );
        inputs.push(if race.is_ai(id) {
            None
        } else {
            Some(
                writer
                    .channel(input_schema, &inputs_topic(car), encoding, &meta)
                    .map_err(werr(path))?,
            )
        });
    }
    let events = writer
        .channel(event_schema, EVENTS_TOPIC, "json", &BTreeMap::new())
        .map_err(werr(path))?;
    Ok((states, inputs, events))
}

/// Foxglove's channels: the scene, the transforms, the log and each car's driven line, with
/// their protobuf schemas; and the scene's channel.
fn foxglove_channels<W: Write>(
    writer: &mut FileWriter<W>,
    path: &str,
    race: &Race,
    dt: f64,
) -> Result<(u16, FoxgloveChannels), TelemetryError> {
    let cars = race.world().cars().len();
    let mut protobuf = |(name, encoding, data): (String, String, Vec<u8>)| {
        let schema = writer.schema(&name, &encoding, &data).map_err(werr(path))?;
        Ok::<_, TelemetryError>((schema, encoding))
    };
    let scene_schema = protobuf(foxglove_out::schema_of::<SceneUpdate>())?;
    let transform_schema = protobuf(foxglove_out::schema_of::<FrameTransform>())?;
    let log_schema = protobuf(foxglove_out::schema_of::<Log>())?;
    let line_schema = protobuf(foxglove_out::schema_of::<PosesInFrame>())?;
    let none = BTreeMap::new();
    let mut channel = |(schema, encoding): &(u16, String), topic: &str| {
        writer
            .channel(*schema, topic, encoding, &none)
            .map_err(werr(path))
    };
    let scene = channel(&scene_schema, foxglove_out::SCENE_TOPIC)?;
    let mut foxglove = FoxgloveChannels {
        transforms: channel(&transform_schema, foxglove_out::TRANSFORMS_TOPIC)?,
        log: channel(&log_schema, foxglove_out::LOG_TOPIC)?,
        lines: (0..cars)
            .map(|car| channel(&line_schema, &foxglove_out::line_topic(car)))
            .collect::<Result<_, _>>()?,
        every: ((1.0 / (foxglove_out::TRANSFORM_RATE_HZ * dt)).round() as u64).max(1),
        laps: vec![Vec::new(); cars],
        names: race.entrants().iter().map(|e| e.name.clone()).collect(),
    };
    foxglove.laps.iter_mut().for_each(|lap| lap.reserve(4096));
    Ok((scene, foxglove))
}

/// What a recording's threads are reached through: the queue of batches to encode, the
/// spare batches coming back, the encoders, and the writer that puts chunks in order.
type Threads<W> = (
    SyncSender<Batch>,
    Receiver<Batch>,
    Vec<JoinHandle<()>>,
    JoinHandle<Result<(W, u64), TelemetryError>>,
);

/// Starts the encoder threads (lowest priority) and the writer thread, with `BATCHES`
/// batches of `capacity` messages in flight.
fn start_threads<W: Write + Send + 'static>(
    mut writer: FileWriter<W>,
    path: &str,
    capacity: usize,
    format: RecordFormat,
) -> Result<Threads<W>, TelemetryError> {
    let (jobs, queue) = sync_channel::<Batch>(BATCHES);
    let queue = Arc::new(Mutex::new(queue));
    let (give_back, spare) = sync_channel::<Batch>(BATCHES);
    for _ in 1..BATCHES {
        let _ = give_back.send(Batch {
            index: 0,
            messages: Vec::with_capacity(capacity),
        });
    }
    // A sealed chunk travels with its (emptied) batch: the writer gives the batch back only
    // once the chunk is written, so at most `BATCHES` chunks ever wait to be written.
    let (sealed_out, sealed_in) = sync_channel::<SealedBatch>(BATCHES);
    let pool = Arc::new(Mutex::new(Vec::<Sealed>::new()));
    let spawn = |name: &str| std::thread::Builder::new().name(format!("carsim-{name}"));
    let spawn_error =
        |e: std::io::Error| write_error(path, format!("cannot start a recording thread: {e}"));
    let mut workers = Vec::new();
    for _ in 0..worker_count() {
        let mut compressor = compressor().map_err(werr(path))?;
        let queue = Arc::clone(&queue);
        let sealed_out = sealed_out.clone();
        let pool = Arc::clone(&pool);
        let worker = spawn("encoder").spawn(move || {
            yield_to_the_race();
            loop {
                let job = match queue.lock() {
                    Ok(queue) => queue.recv(),
                    Err(_) => return,
                };
                let Ok(mut batch) = job else {
                    return; // the race is over
                };
                let mut sealed = pool
                    .lock()
                    .ok()
                    .and_then(|mut pool| pool.pop())
                    .unwrap_or_default();
                sealed.chunk.clear();
                // Read in place (a drain would move every 200-byte message once more).
                for (channel, sequence, log_time, message) in &batch.messages {
                    sealed.chunk.message(*channel, *sequence, *log_time, |out| {
                        write_message(message, format, *log_time, out)
                    });
                }
                // Protobuf's f64 bits compress little (1.14:1 at zstd's fastest level, for a
                // tenth of a recording's time), JSON's text well (3:1), and so does the scene:
                // a chunk is compressed when it holds JSON states or the scene.
                let compress = format == RecordFormat::Json || holds_a_large_message(&batch);
                batch.messages.clear();
                let result = sealed
                    .seal(compress.then_some(&mut compressor))
                    .map(|()| sealed);
                if sealed_out.send((batch, result)).is_err() {
                    return; // the writer failed; it reports why
                }
            }
        });
        workers.push(worker.map_err(spawn_error)?);
    }
    drop(sealed_out);
    let owned_path = path.to_owned();
    let writer = spawn("writer").spawn(move || -> Result<(W, u64), TelemetryError> {
        // Light work (copies and a CRC) at normal priority: the race thread waits on it
        // for spare batches.
        let fail = werr(&owned_path);
        // Chunks arrive in any order and are written in the order of their batches.
        let mut waiting = BTreeMap::new();
        let mut next = 0u64;
        for (batch, sealed) in sealed_in {
            waiting.insert(batch.index, (batch, sealed));
            while let Some((batch, sealed)) = waiting.remove(&next) {
                let sealed = sealed.map_err(&fail)?;
                writer.sealed(&sealed).map_err(&fail)?;
                next += 1;
                if let Ok(mut pool) = pool.lock() {
                    pool.push(sealed);
                }
                // The race may have finished already; then the batch is just dropped.
                let _ = give_back.try_send(batch);
            }
        }
        if !waiting.is_empty() {
            return Err(fail(std::io::Error::other("a chunk was lost")));
        }
        Ok((writer.finish().map_err(&fail)?, next))
    });
    let writer = writer.map_err(spawn_error)?;
    Ok((jobs, spare, workers, writer))
}

/// What a recording says about its session besides what the race itself knows.
#[derive(Debug, Clone, Copy)]
pub struct RecordingSession<'a> {
    /// `"race"` or `"trial"`.
    pub mode: &'a str,
    /// The track's name, as the user gave it (a bundled name or a path).
    pub track_name: &'a str,
    /// The track file's text, attached so the recording re-simulates anywhere.
    pub track_text: &'a str,
    /// How the per-step channels are encoded.
    pub format: RecordFormat,
}

impl<W: Write + Send + 'static> Recorder<W> {
    /// Starts a recording of `race` (before its first step) into `out`; `path` is named in
    /// errors. The metadata (versions, set-up, command line) and the car's attachment come
    /// from the race and its player's car; the session says the rest.
    ///
    /// # Errors
    /// [`TelemetryError::Write`] when the header cannot be written or a thread cannot start.
    pub fn start(
        out: W,
        path: &str,
        race: &Race,
        session: RecordingSession<'_>,
    ) -> Result<Self, TelemetryError> {
        let params = race
            .world()
            .cars()
            .first()
            .map(|c| c.car().params().clone())
            .ok_or_else(|| write_error(path, "the race has no car to record"))?;
        let car_text = params.to_toml_string();
        let meta = RecordingMeta::new(
            session.mode,
            session.track_name,
            session.track_text,
            &params,
            &car_text,
            race.config(),
        );
        Recorder::new(
            out,
            path,
            &meta,
            session.track_text,
            &car_text,
            race,
            session.format,
        )
    }

    /// Starts a recording of `race`, its per-step channels in `format`, with metadata made by
    /// the caller (tools and tests that write a recording's claims themselves;
    /// [`Recorder::start`] is the usual way).
    ///
    /// # Errors
    /// [`TelemetryError::Write`] when the header cannot be written or a thread cannot start.
    pub fn new(
        out: W,
        path: &str,
        meta: &RecordingMeta,
        track_toml: &str,
        car_toml: &str,
        race: &Race,
        format: RecordFormat,
    ) -> Result<Self, TelemetryError> {
        let mut writer = start_writer(out, path, meta, track_toml, car_toml)?;
        // Schemas and channels in the file's order: carsim's, then Foxglove's.
        let (states, inputs, events) = carsim_channels(&mut writer, path, race, format)?;
        let (scene, foxglove) = foxglove_channels(&mut writer, path, race, meta.dt)?;
        let cars = race.world().cars().len();
        // The batches in flight: `BATCHES` of them, each with room for its messages.
        let capacity = (BATCH_FRAMES as usize + 1) * (2 * cars + 4);
        let (jobs, spare, workers, writer) = start_threads(writer, path, capacity, format)?;
        let mut recorder = Recorder {
            jobs: Some(jobs),
            spare,
            workers,
            writer: Some(writer),
            path: path.to_owned(),
            states,
            inputs,
            events,
            frame: 0,
            log_time: 0,
            last_steps: 0,
            dt: meta.dt,
            batch: Batch {
                index: 0,
                messages: Vec::with_capacity(capacity),
            },
            batches: 0,
            sequence: 0,
            foxglove,
        };
        let mut bytes = Vec::new();
        foxglove_out::encode(&foxglove_out::scene(race), &mut bytes);
        recorder.push(scene, Pending::Encoded(bytes));
        Ok(recorder)
    }

    /// Records the cars' Foxglove transforms (every `every` steps, which also sample the
    /// driven lines).
    fn record_transforms(&mut self, race: &Race, moved: bool) {
        if moved && (race.steps() - 1).is_multiple_of(self.foxglove.every) {
            for (car, world_car) in race.world().cars().iter().enumerate() {
                let pose = foxglove_out::pose(&world_car.pose());
                self.foxglove.laps[car].push(pose);
                let channel = self.foxglove.transforms;
                self.push(channel, Pending::Transform(car, pose));
            }
        }
    }

    /// Records what an event shows on the Foxglove channels: its log line, and at a lap's
    /// start or end the driven line.
    fn event_on_foxglove(&mut self, event: &EventMessage) {
        self.push_log(event);
        match *event {
            EventMessage::LapStarted { car, .. } => {
                // The run from the grid to the line is not a lap.
                if let Some(lap) = self.foxglove.laps.get_mut(car) {
                    let last = lap.pop();
                    lap.clear();
                    lap.extend(last);
                }
            }
            EventMessage::LapCompleted { car, .. } => self.push_line(car),
            _ => {}
        }
    }

    /// Records an event as a log line.
    fn push_log(&mut self, event: &EventMessage) {
        let mut bytes = Vec::new();
        foxglove_out::encode(
            &foxglove_out::log(event, &self.foxglove.names, self.log_time),
            &mut bytes,
        );
        let channel = self.foxglove.log;
        self.push(channel, Pending::Encoded(bytes));
    }

    /// Records car `car`'s driven line since its last lap began, and starts the next one
    /// where this one ended.
    fn push_line(&mut self, car: usize) {
        let Some(lap) = self.foxglove.laps.get_mut(car) else {
            return;
        };
        if lap.len() < 2 {
            return;
        }
        let mut bytes = Vec::new();
        foxglove_out::encode(&foxglove_out::line(lap, self.log_time), &mut bytes);
        let last = lap.pop();
        lap.clear();
        lap.extend(last);
        let channel = self.foxglove.lines[car];
        self.push(channel, Pending::Encoded(bytes));
    }

    /// Records every car's line of its lap in progress (the race is over or stopped).
    fn push_unfinished_lines(&mut self) {
        for car in 0..self.foxglove.laps.len() {
            self.push_line(car);
        }
    }

    fn push(&mut self, channel: u16, message: Pending) {
        self.sequence = self.sequence.wrapping_add(1);
        self.batch
            .messages
            .push((channel, self.sequence, self.log_time, message));
    }

    /// Hands the buffered messages on; an error in the writer surfaces here or at `finish`.
    fn flush(&mut self) -> Result<(), TelemetryError> {
        // Waiting for a spare batch is the back-pressure that keeps memory bounded.
        let reuse = self.spare.recv().unwrap_or_default();
        let mut batch = std::mem::replace(&mut self.batch, reuse);
        batch.index = self.batches;
        self.batches += 1;
        let sent = self
            .jobs
            .as_ref()
            .is_some_and(|jobs| jobs.send(batch).is_ok());
        if !sent {
            // The pipeline stopped: collect the writer's error.
            return Err(self
                .join()
                .err()
                .unwrap_or_else(|| write_error(&self.path, "the writer stopped")));
        }
        Ok(())
    }

    fn join(&mut self) -> Result<W, TelemetryError> {
        let failed = |message: &str| write_error(&self.path, message);
        self.jobs = None;
        let mut worker_failed = false;
        for worker in self.workers.drain(..) {
            worker_failed |= worker.join().is_err();
        }
        let writer = self
            .writer
            .take()
            .ok_or_else(|| failed("the recording is already closed"))?;
        let (out, chunks) = writer
            .join()
            .unwrap_or_else(|_| Err(failed("the writer thread failed")))?;
        // A worker that died takes its batch with it; the file would look whole without it.
        if worker_failed || chunks != self.batches {
            return Err(failed(&format!(
                "an encoder thread failed: {chunks} of {} chunks written",
                self.batches
            )));
        }
        Ok(out)
    }

    /// Records the last step of `race` (call after every `race.step()`).
    ///
    /// # Errors
    /// A write error of an earlier batch (the pipeline writes behind the race).
    pub fn record(&mut self, race: &Race) -> Result<(), TelemetryError> {
        self.frame += 1;
        self.log_time = (self.frame as f64 * self.dt * 1e9).round() as u64;
        // The world moves only after GO: states are recorded for the steps that moved it.
        let moved = race.steps() > self.last_steps;
        if moved {
            self.last_steps = race.steps();
            for (car, id) in race.world().car_ids().enumerate() {
                if let Some(channel) = self.inputs[car] {
                    let message = InputMessage::of(race.steps() - 1, &race.last_inputs()[car]);
                    self.push(channel, Pending::Input(message));
                }
                let state = CarStateMessage::of(race, id);
                // Only what can be read back is written: never a non-finite value (it would
                // be JSON `null` where the schema says number).
                if let Some((field, value)) = state.implausible() {
                    return Err(crate::error::write_error(
                        &self.path,
                        format!(
                            "car {car}'s state at step {} has {field} = {}, which cannot be \
                             recorded; the recording stops here",
                            state.step,
                            carsim_core::util::Short(value)
                        ),
                    ));
                }
                self.push(self.states[car], Pending::State(state));
            }
        }
        self.record_transforms(race, moved);
        for event in race.events().iter().filter_map(EventMessage::of) {
            self.event_on_foxglove(&event);
            self.push(self.events, Pending::Event(event));
        }
        if self.frame.is_multiple_of(BATCH_FRAMES) {
            self.flush()
        } else {
            Ok(())
        }
    }

    /// Writes the results, closes the file and gives back the writer.
    ///
    /// # Errors
    /// [`TelemetryError::Write`] for any write that failed, now or behind the race.
    pub fn finish(mut self, results: &RaceResults) -> Result<W, TelemetryError> {
        let event = EventMessage::RaceFinished {
            results: Box::new(results.clone()),
        };
        self.push_unfinished_lines();
        self.push_log(&event);
        self.push(self.events, Pending::Event(event));
        self.flush()?;
        self.join()
    }

    /// Closes the recording of a race stopped before its finish (the player quit or restarted):
    /// it ends with [`EventMessage::Stopped`], so that a verification knows where to stop.
    ///
    /// # Errors
    /// [`TelemetryError::Write`] for any write that failed, now or behind the race.
    pub fn stop(mut self, race: &Race) -> Result<W, TelemetryError> {
        let event = EventMessage::Stopped {
            frames: self.frame,
            time: race.time(),
        };
        self.push_unfinished_lines();
        self.push_log(&event);
        self.push(self.events, Pending::Event(event));
        self.flush()?;
        self.join()
    }
}
