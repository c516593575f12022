//! Reading a recording back, and re-simulating it to verify it bit for bit.

use std::sync::Arc;

use carsim_core::CarParams;
use carsim_race::{PHYSICS_VERSION, Race, RaceConfig};
use carsim_world::{CarId, CarInput, Track};
use mcap::records::Record;
use serde::Serialize;

use crate::error::{TelemetryError, read_error};
use crate::messages::{CarStateMessage, EventMessage, InputMessage};
use crate::meta::{RecordingMeta, content_hash};
use crate::recorder::{CAR_ATTACHMENT, EVENTS_TOPIC, METADATA_NAME, TRACK_ATTACHMENT};

/// The largest recording read, bytes.
pub const MAX_RECORDING_BYTES: u64 = 2 << 30;
/// The most cars a recording may hold.
pub const MAX_CARS: usize = 64;
/// A chunk may claim to expand to at most this many times its compressed size (LZ4 cannot
/// exceed ~255×; zstd can, on a car standing still for minutes), and never past this many
/// bytes: a hostile header must not decide how much memory is allocated.
const MAX_EXPANSION: u64 = 4096;
const MAX_CHUNK_BYTES: u64 = 1 << 30;

/// A recording read into memory.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// How it was made.
    pub meta: RecordingMeta,
    /// The track file's text.
    pub track_toml: String,
    /// The car parameters' text.
    pub car_toml: String,
    /// Per car, its state at every step.
    pub states: Vec<Vec<CarStateMessage>>,
    /// Per car, its raw inputs at every step (cars not driven by the AI).
    pub inputs: Vec<Option<Vec<CarInput>>>,
    /// The events, in order.
    pub events: Vec<EventMessage>,
    /// When each event was logged, ns from the recording's start (the first countdown step).
    pub event_times: Vec<u64>,
    /// (topic, schema name, schema encoding, schema text) of every channel.
    pub channels: Vec<(String, String, String, String)>,
}

fn car_of(topic: &str, suffix: &str) -> Option<usize> {
    topic
        .strip_prefix("/car/")?
        .strip_suffix(suffix)?
        .parse()
        .ok()
}

impl Recording {
    /// Reads a recording file.
    ///
    /// # Errors
    /// [`TelemetryError::Read`] naming the file, as for [`Recording::parse`], and for a file
    /// that cannot be read or is too large.
    pub fn load(path: &std::path::Path) -> Result<Self, TelemetryError> {
        let name = path.display().to_string();
        // The magic first: a large file that is no recording is not read whole.
        {
            use std::io::Read;
            let mut head = [0u8; 8];
            let is_file = std::fs::metadata(path)
                .map_err(|e| read_error(&name, format!("cannot read the recording: {e}")))?
                .is_file();
            if !is_file {
                return Err(read_error(&name, "not a regular file".to_owned()));
            }
            let read = std::fs::File::open(path).and_then(|mut f| f.read_exact(&mut head));
            if read.is_err() || &head != b"\x89MCAP0\r\n" {
                return Err(read_error(
                    &name,
                    "not an MCAP recording (it does not start with MCAP's magic bytes)".to_owned(),
                ));
            }
        }
        let bytes = carsim_race::read_bounded(path, MAX_RECORDING_BYTES)
            .map_err(|e| read_error(&name, format!("cannot read the recording: {e}")))?;
        Recording::parse(&bytes, &name)
    }

    /// Parses recording bytes; `origin` is named in errors. Truncated, corrupt or hostile input
    /// gives an error, never a panic. A chunk is decompressed into a buffer of the size its
    /// header claims, and that claim is refused beyond 4096× the chunk's compressed size or
    /// 1 GiB; its CRC is checked.
    ///
    /// # Errors
    /// [`TelemetryError::Read`] for truncated, corrupt or hostile data, or data that is not a
    /// carsim recording.
    pub fn parse(bytes: &[u8], origin: &str) -> Result<Self, TelemetryError> {
        let records = mcap::read::LinearReader::new(bytes).map_err(|e| {
            read_error(
                origin,
                format!("not a complete MCAP file ({e}); is it truncated?"),
            )
        })?;
        let mut parser = Parser {
            origin,
            ..Parser::default()
        };
        for record in records {
            let record = record
                .map_err(|e| read_error(origin, format!("corrupt or truncated MCAP data: {e}")))?;
            parser.record(record)?;
        }
        parser.finish()
    }
}

/// Collects a recording record by record. Chunks are decompressed here, into a buffer no larger
/// than their checked header says, checked against their CRC, and their records parsed by a
/// reader limited to that buffer, so no length inside a chunk decides an allocation.
#[derive(Default)]
struct Parser<'o> {
    origin: &'o str,
    meta: Option<RecordingMeta>,
    track_toml: Option<String>,
    car_toml: Option<String>,
    schemas: std::collections::HashMap<u16, (String, String, String)>,
    channels: std::collections::HashMap<u16, (String, u16)>,
    listed: std::collections::BTreeSet<u16>,
    channel_list: Vec<(String, String, String, String)>,
    states: Vec<Vec<CarStateMessage>>,
    inputs: Vec<Option<Vec<CarInput>>>,
    events: Vec<EventMessage>,
    event_times: Vec<u64>,
}

impl Parser<'_> {
    fn bad(&self, message: String) -> TelemetryError {
        read_error(self.origin, message)
    }

    fn record(&mut self, record: Record<'_>) -> Result<(), TelemetryError> {
        match record {
            Record::Metadata(m) if m.name == METADATA_NAME => {
                let meta = RecordingMeta::from_map(&m.metadata)
                    .map_err(|e| self.bad(format!("bad carsim metadata: {e}")))?;
                self.meta = Some(meta);
            }
            Record::Attachment { header, data, .. } => {
                let text = String::from_utf8(data.into_owned())
                    .map_err(|_| self.bad(format!("attachment {} is not text", header.name)))?;
                match header.name.as_str() {
                    TRACK_ATTACHMENT => self.track_toml = Some(text),
                    CAR_ATTACHMENT => self.car_toml = Some(text),
                    _ => {}
                }
            }
            Record::Schema { header, data } => {
                let text = String::from_utf8_lossy(&data).into_owned();
                self.schemas
                    .insert(header.id, (header.name, header.encoding, text));
            }
            Record::Channel(c) => {
                self.channels.insert(c.id, (c.topic, c.schema_id));
            }
            Record::Message { header, data } => {
                self.message(header.channel_id, header.log_time, &data)?
            }
            Record::Chunk { header, data } => {
                let limit = (data.len() as u64)
                    .saturating_mul(MAX_EXPANSION)
                    .min(MAX_CHUNK_BYTES);
                if header.uncompressed_size > limit.max(data.len() as u64) {
                    return Err(self.bad(format!(
                        "corrupt chunk: {} compressed bytes claim to expand to {} bytes",
                        data.len(),
                        header.uncompressed_size
                    )));
                }
                let content = match header.compression.as_str() {
                    "" => data.into_owned(),
                    "lz4" => {
                        use std::io::Read;
                        let decoder = lz4::Decoder::new(&data[..])
                            .map_err(|e| self.bad(format!("corrupt LZ4 chunk: {e}")))?;
                        let mut out = Vec::with_capacity(header.uncompressed_size as usize);
                        decoder
                            .take(header.uncompressed_size)
                            .read_to_end(&mut out)
                            .map_err(|e| self.bad(format!("corrupt LZ4 chunk: {e}")))?;
                        out
                    }
                    "zstd" => zstd::bulk::decompress(&data, header.uncompressed_size as usize)
                        .map_err(|e| self.bad(format!("corrupt zstd chunk: {e}")))?,
                    other => {
                        return Err(self.bad(format!(
                            "chunk compression {other:?} is not supported (carsim reads zstd and lz4)"
                        )));
                    }
                };
                if content.len() as u64 != header.uncompressed_size {
                    return Err(self.bad(format!(
                        "corrupt chunk: {} bytes instead of {}",
                        content.len(),
                        header.uncompressed_size
                    )));
                }
                // 0 means the writer computed none.
                if header.uncompressed_crc != 0
                    && crc32fast::hash(&content) != header.uncompressed_crc
                {
                    return Err(self.bad(format!(
                        "corrupt chunk: its content does not match its CRC ({} bytes)",
                        content.len()
                    )));
                }
                for inner in mcap::read::LinearReader::sans_magic(&content) {
                    let inner =
                        inner.map_err(|e| self.bad(format!("corrupt record in a chunk: {e}")))?;
                    if matches!(inner, Record::Chunk { .. }) {
                        return Err(self.bad("a chunk inside a chunk".to_owned()));
                    }
                    self.record(inner)?;
                }
            }
            _ => {}
        }
        Ok(())
    }

    fn message(&mut self, channel: u16, log_time: u64, data: &[u8]) -> Result<(), TelemetryError> {
        let Some((topic, schema)) = self.channels.get(&channel).cloned() else {
            return Err(self.bad(format!(
                "a message on channel {channel}, which was never declared"
            )));
        };
        if self.listed.insert(channel) {
            let (name, encoding, text) = self.schemas.get(&schema).cloned().unwrap_or_default();
            self.channel_list
                .push((topic.clone(), name, encoding, text));
        }
        let car = |suffix: &str| -> Result<Option<usize>, TelemetryError> {
            match car_of(&topic, suffix) {
                Some(n) if n >= MAX_CARS => Err(read_error(
                    self.origin,
                    format!("topic {topic}: more than {MAX_CARS} cars"),
                )),
                other => Ok(other),
            }
        };
        if topic == EVENTS_TOPIC {
            let event: EventMessage = serde_json::from_slice(data)
                .map_err(|e| self.bad(format!("bad event message: {e}")))?;
            self.events.push(event);
            self.event_times.push(log_time);
        } else if let Some(k) = car("/state")? {
            let state: CarStateMessage = serde_json::from_slice(data)
                .map_err(|e| self.bad(format!("bad state message on {topic}: {e}")))?;
            if self.states.len() <= k {
                self.states.resize(k + 1, Vec::new());
            }
            self.states[k].push(state);
        } else if let Some(k) = car("/inputs")? {
            let input: InputMessage = serde_json::from_slice(data)
                .map_err(|e| self.bad(format!("bad input message on {topic}: {e}")))?;
            if self.inputs.len() <= k {
                self.inputs.resize(k + 1, None);
            }
            self.inputs[k]
                .get_or_insert_with(Vec::new)
                .push(input.input());
        }
        Ok(())
    }

    fn finish(mut self) -> Result<Recording, TelemetryError> {
        let meta = self
            .meta
            .take()
            .ok_or_else(|| self.bad("no carsim metadata: not a carsim recording".to_owned()))?;
        // Channels declared but empty count too: a session stopped in its countdown has
        // cars, and their input channels, but no messages on them yet.
        let mut cars = self.states.len().max(self.inputs.len());
        let mut declared_inputs = Vec::new();
        for (topic, _) in self.channels.values() {
            if let Some(k) = car_of(topic, "/state").filter(|&k| k < MAX_CARS) {
                cars = cars.max(k + 1);
            }
            if let Some(k) = car_of(topic, "/inputs").filter(|&k| k < MAX_CARS) {
                cars = cars.max(k + 1);
                declared_inputs.push(k);
            }
        }
        self.states.resize(cars, Vec::new());
        self.inputs.resize(cars, None);
        for k in declared_inputs {
            self.inputs[k].get_or_insert_with(Vec::new);
        }
        Ok(Recording {
            meta,
            track_toml: self
                .track_toml
                .take()
                .ok_or_else(|| self.bad("no track attachment".to_owned()))?,
            car_toml: self
                .car_toml
                .take()
                .ok_or_else(|| self.bad("no car attachment".to_owned()))?,
            states: self.states,
            inputs: self.inputs,
            events: self.events,
            event_times: self.event_times,
            channels: self.channel_list,
        })
    }
}

/// The outcome of a verification.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Verdict {
    /// Every state and event re-simulated bit for bit.
    Verified {
        /// Steps compared.
        steps: u64,
        /// Cars compared.
        cars: usize,
        /// Laps whose times were compared.
        laps: usize,
        /// Whether the race ran to its finish (`false`: the session was stopped, as when a
        /// player quits, and was verified up to there).
        finished: bool,
    },
    /// The re-simulation differs.
    Mismatch {
        /// The first step that differs.
        step: u64,
        /// What differs.
        detail: String,
    },
    /// Recorded by another physics version: it cannot be re-simulated here, which is no mismatch.
    OtherPhysicsVersion {
        /// The recording's physics version.
        recorded: u32,
        /// This build's.
        current: u32,
    },
}

/// The race set-up a recording was made with (`None` for recordings of physics version 2 and
/// older, which did not keep all of it).
pub fn race_config(rec: &Recording) -> Option<RaceConfig> {
    let config = rec.meta.config.as_ref()?;
    let inputs = |car: usize| -> Option<Arc<[CarInput]>> {
        rec.inputs.get(car).cloned().flatten().map(Arc::from)
    };
    // The player is car 0 and the ghost, when there is one, car 1.
    Some(RaceConfig::from_recorded(config, inputs(0), inputs(1)))
}

/// Compares two states field by field; the first difference, if any.
fn first_difference(recorded: &CarStateMessage, simulated: &CarStateMessage) -> Option<String> {
    let (a, b) = (
        serde_json::to_value(recorded).ok()?,
        serde_json::to_value(simulated).ok()?,
    );
    let (a, b) = (a.as_object()?, b.as_object()?);
    for (key, va) in a {
        let vb = &b[key];
        let same = match (va.as_f64(), vb.as_f64()) {
            (Some(x), Some(y)) => x.to_bits() == y.to_bits(),
            _ => va == vb,
        };
        if !same {
            return Some(format!("{key}: recorded {va}, simulated {vb}"));
        }
    }
    None
}

/// Re-simulates a recording from its metadata and recorded inputs and compares every car's
/// state at every step and every event (lap times included) with what was recorded.
///
/// # Errors
/// A recording whose attached track or car file is refused, or that lacks its set-up;
/// a difference is no error but a [`Verdict::Mismatch`].
pub fn verify(rec: &Recording) -> Result<Verdict, TelemetryError> {
    if rec.meta.physics_version != PHYSICS_VERSION {
        return Ok(Verdict::OtherPhysicsVersion {
            recorded: rec.meta.physics_version,
            current: PHYSICS_VERSION,
        });
    }
    let origin = "recording";
    if content_hash(rec.track_toml.as_bytes()) != rec.meta.track_hash {
        return Ok(Verdict::Mismatch {
            step: 0,
            detail: "the attached track is not the one the metadata names (hash differs)"
                .to_owned(),
        });
    }
    let track = Track::from_toml_str(&rec.track_toml, &format!("{origin}:{TRACK_ATTACHMENT}"))
        .map_err(|e| read_error(origin, e.to_string()))?;
    let params = CarParams::from_toml_str(&rec.car_toml, &format!("{origin}:{CAR_ATTACHMENT}"))
        .map_err(|e| read_error(origin, e.to_string()))?;
    let Some(config) = race_config(rec) else {
        return Err(read_error(
            origin,
            "the recording does not keep its race set-up".to_owned(),
        ));
    };
    let mut race =
        Race::new(track, params, config).map_err(|e| read_error(origin, e.to_string()))?;
    let cars = race.world().cars().len();
    if cars != rec.states.len() {
        return Ok(Verdict::Mismatch {
            step: 0,
            detail: format!(
                "{} cars recorded, the set-up gives {cars}",
                rec.states.len()
            ),
        });
    }
    let mut event_index = 0;
    let mut laps = 0;
    let compare_event =
        |simulated: &EventMessage, index: &mut usize, step: u64| -> Option<Verdict> {
            let recorded = rec.events.get(*index);
            *index += 1;
            if recorded != Some(simulated) {
                let shown = |e: Option<&EventMessage>| {
                    e.map_or("nothing".to_owned(), |e| {
                        serde_json::to_string(e).unwrap_or_default()
                    })
                };
                return Some(Verdict::Mismatch {
                    step,
                    detail: format!(
                        "event #{}: recorded {}, simulated {}",
                        *index - 1,
                        shown(recorded),
                        shown(Some(simulated))
                    ),
                });
            }
            None
        };
    // A stopped session is re-simulated as far as it went.
    let stop_at = rec.events.iter().find_map(|e| match e {
        EventMessage::Stopped { frames, .. } => Some(*frames),
        _ => None,
    });
    let mut frames = 0u64;
    while race.phase() != carsim_race::Phase::Finished && stop_at.is_none_or(|f| frames < f) {
        let before = race.steps();
        race.step();
        frames += 1;
        let events = race.events();
        let step = race.steps();
        if step > before {
            let k = (step - 1) as usize;
            for car in 0..cars {
                let simulated = CarStateMessage::of(&race, CarId(car));
                let Some(recorded) = rec.states[car].get(k) else {
                    return Ok(Verdict::Mismatch {
                        step,
                        detail: format!(
                            "car {car}: the recording ends at step {}",
                            rec.states[car].len()
                        ),
                    });
                };
                if let Some(diff) = first_difference(recorded, &simulated) {
                    return Ok(Verdict::Mismatch {
                        step,
                        detail: format!("car {car} ({}): {diff}", race.entrants()[car].name),
                    });
                }
            }
        }
        for event in events.iter().filter_map(EventMessage::from_race) {
            if matches!(event, EventMessage::LapCompleted { .. }) {
                laps += 1;
            }
            if let Some(v) = compare_event(&event, &mut event_index, step) {
                return Ok(v);
            }
        }
    }
    let finished = race.phase() == carsim_race::Phase::Finished;
    let last = if finished {
        EventMessage::RaceFinished {
            results: Box::new(race.results()),
        }
    } else {
        EventMessage::Stopped {
            frames,
            time: race.time(),
        }
    };
    if let Some(v) = compare_event(&last, &mut event_index, race.steps()) {
        return Ok(v);
    }
    if let Some(extra) = rec
        .states
        .iter()
        .map(Vec::len)
        .max()
        .filter(|&n| n as u64 > race.steps())
    {
        return Ok(Verdict::Mismatch {
            step: race.steps(),
            detail: format!("the recording goes on to step {extra}"),
        });
    }
    Ok(Verdict::Verified {
        steps: race.steps(),
        cars,
        laps,
        finished,
    })
}
