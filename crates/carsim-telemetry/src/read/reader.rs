//! Reading a recording's MCAP stream record by record, from a file or from memory, without
//! holding more than one chunk: the same parser fills a [`crate::Recording`] or streams the
//! messages to a verification. A stream that ends early (a recording cut off by a crash or
//! `kill -9`) yields every complete chunk before the cut and says what was lost.

use std::collections::{BTreeSet, HashMap};
use std::io::Read;

use carsim_world::CarInput;
use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

use crate::error::{TelemetryError, read_error};
use crate::messages::{CarStateMessage, EventMessage, InputMessage, RecordFormat};
use crate::meta::RecordingMeta;
use crate::read::replay::MAX_CARS;
use crate::write::recorder::{CAR_ATTACHMENT, EVENTS_TOPIC, METADATA_NAME, TRACK_ATTACHMENT};

/// A chunk may claim to expand to at most this many times its compressed size (LZ4 cannot
/// exceed ~255×; zstd can, on a car standing still for minutes), and never past this many
/// bytes (carsim's chunks are about 1 MiB; 64 cars' would be 13 MiB): a hostile header must
/// not decide how much memory is allocated.
const MAX_EXPANSION: u64 = 4096;
const MAX_CHUNK_BYTES: u64 = 32 << 20;
/// The most message bytes a recording may expand to in all: 16 GiB, about 100 hours of a
/// 4-car race. A crafted file of copies of one well-compressed chunk stops here.
pub(crate) const MAX_MESSAGE_BYTES: u64 = 16 << 30;

/// One decoded message, in the order of the file.
#[derive(Debug)]
pub(crate) enum Item {
    /// A car's state after a step.
    State(usize, Box<CarStateMessage>),
    /// A car's raw input of a step.
    Input(usize, CarInput),
    /// An event and when it was logged, ns from the first countdown step.
    Event(Box<EventMessage>, u64),
}

/// Where decoded messages go.
pub(crate) trait Sink {
    /// One message; an error stops the reading.
    fn item(&mut self, item: Item) -> Result<(), TelemetryError>;
    /// The head is known (called before the first message, or at the end for a recording
    /// with none).
    fn head(&mut self, _head: &Head) -> Result<(), TelemetryError> {
        Ok(())
    }
    /// Whether states are wanted as their recorded bytes ([`Sink::raw_state`]) instead of
    /// decoded (a verification compares bytes, which is cheaper than decoding).
    fn raw_states(&self) -> bool {
        false
    }
    /// A car's state after a step, as the bytes recorded in `format` (when
    /// [`Sink::raw_states`]).
    fn raw_state(
        &mut self,
        _car: usize,
        _format: RecordFormat,
        _bytes: &[u8],
    ) -> Result<(), TelemetryError> {
        Ok(())
    }
    /// A top-level record ended (a chunk's messages are all delivered).
    fn record_done(&mut self) -> Result<(), TelemetryError> {
        Ok(())
    }
}

/// What comes before a recording's messages: how it was made and what it holds.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Head {
    pub(crate) meta: RecordingMeta,
    pub(crate) track_toml: String,
    pub(crate) car_toml: String,
    /// Cars with a declared state or input channel.
    pub(crate) cars: usize,
    /// Cars whose inputs are recorded.
    pub(crate) input_cars: BTreeSet<usize>,
}

/// Reads MCAP records from `input` in order, parsing each into `parser`. Returns what was
/// lost when the stream ends in the middle of a record (everything before it was parsed).
///
/// # Errors
/// [`TelemetryError::Read`] for corrupt or hostile data, and whatever the sink returns.
pub(crate) fn scan<S: Sink>(
    mut input: impl Read,
    parser: &mut Parser<'_, S>,
) -> Result<Option<String>, TelemetryError> {
    let options = LinearReaderOptions::default()
        .with_emit_chunks(true)
        .with_record_length_limit(MAX_CHUNK_BYTES as usize);
    let mut reader = LinearReader::new_with_options(options);
    let mut at_end = false;
    let mut read_total: u64 = 0;
    let mut records: u64 = 0;
    while let Some(event) = reader.next_event() {
        match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let buffer = reader.insert(need.min(1 << 20));
                let n = loop {
                    match input.read(buffer) {
                        Ok(n) => break n,
                        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                        Err(e) => {
                            return Err(parser.bad(format!("cannot read the recording: {e}")));
                        }
                    }
                };
                at_end = n == 0;
                read_total += n as u64;
                reader.notify_read(n);
            }
            // Message indexes say where a chunk's messages are; reading front to back, they
            // are not needed (and parsing them cost a tenth of a verification's reading).
            Ok(LinearReadEvent::Record { opcode, .. })
                if opcode == mcap::records::op::MESSAGE_INDEX =>
            {
                records += 1;
            }
            Ok(LinearReadEvent::Record { opcode, data }) => {
                let record = mcap::parse_record(opcode, data)
                    .map_err(|e| parser.bad(format!("corrupt or truncated MCAP data: {e}")))?;
                parser.record(record)?;
                parser.sink.record_done()?;
                records += 1;
            }
            Err(mcap::McapError::UnexpectedEof) if at_end && parser.head().is_err() => {
                return Err(parser.bad(format!(
                    "not a complete MCAP file: it ends after {read_total} bytes, before its \
                     metadata and attachments; is it truncated?"
                )));
            }
            // Cut before its first complete chunk: nothing to read, so nothing to go on with.
            Err(mcap::McapError::UnexpectedEof) if at_end && parser.messages == 0 => {
                return Err(parser.bad(format!(
                    "not a complete MCAP file: it ends after {read_total} bytes, before its \
                     first complete chunk of messages; is it truncated?"
                )));
            }
            Err(mcap::McapError::UnexpectedEof) if at_end && records > 0 => {
                return Ok(Some(format!(
                    "the recording is cut off after {read_total} bytes (was it interrupted?): \
                     {} read, the rest is lost",
                    parser.read_so_far()
                )));
            }
            Err(e) if at_end => {
                return Err(parser.bad(format!("not a complete MCAP file ({e}); is it truncated?")));
            }
            Err(e) => return Err(parser.bad(format!("corrupt or truncated MCAP data: {e}"))),
        }
    }
    Ok(None)
}

/// What a channel carries, from its topic.
#[derive(Debug, Clone, Copy)]
enum Topic {
    Events,
    State(usize),
    Inputs(usize),
    TooManyCars,
    Other,
}

impl Topic {
    fn of(topic: &str) -> Topic {
        let car = |k: usize, kind: fn(usize) -> Topic| {
            if k < MAX_CARS {
                kind(k)
            } else {
                Topic::TooManyCars
            }
        };
        if topic == EVENTS_TOPIC {
            Topic::Events
        } else if let Some(k) = car_of(topic, "/state") {
            car(k, Topic::State)
        } else if let Some(k) = car_of(topic, "/inputs") {
            car(k, Topic::Inputs)
        } else {
            Topic::Other
        }
    }
}

fn car_of(topic: &str, suffix: &str) -> Option<usize> {
    topic
        .strip_prefix("/car/")?
        .strip_suffix(suffix)?
        .parse()
        .ok()
}

/// A channel of a recording as the parser reads it.
struct ChannelState {
    /// What it carries.
    topic: Topic,
    schema: u16,
    /// Its format, if carsim reads its encoding.
    format: Option<RecordFormat>,
    /// Its message encoding, as the file names it.
    encoding: String,
    /// The log time of its last message.
    last: Option<u64>,
    /// Its messages so far.
    count: u64,
    /// Whether it is in the channel list yet.
    listed: bool,
}

/// The first MCAP record of `bytes`: its opcode, its body and the bytes after it; `None` when
/// it runs past them.
fn split_record(bytes: &[u8]) -> Option<(u8, &[u8], &[u8])> {
    let (&opcode, rest) = bytes.split_first()?;
    let (length, rest) = rest.split_first_chunk::<8>()?;
    let length = usize::try_from(u64::from_le_bytes(*length)).ok()?;
    (length <= rest.len()).then(|| {
        let (body, rest) = rest.split_at(length);
        (opcode, body, rest)
    })
}

/// A message record's channel, log time and data (after its sequence number, log time and
/// publish time).
fn message_fields(body: &[u8]) -> Option<(u16, u64, &[u8])> {
    let (channel, rest) = body.split_first_chunk::<2>()?;
    let (_sequence, rest) = rest.split_first_chunk::<4>()?;
    let (log_time, rest) = rest.split_first_chunk::<8>()?;
    let (_publish_time, data) = rest.split_first_chunk::<8>()?;
    Some((
        u16::from_le_bytes(*channel),
        u64::from_le_bytes(*log_time),
        data,
    ))
}

/// Collects a recording record by record. Chunks are decompressed here, into a buffer no larger
/// than their checked header says, checked against their CRC, and their records parsed by a
/// reader limited to that buffer, so no length inside a chunk decides an allocation.
pub(crate) struct Parser<'o, S> {
    origin: &'o str,
    pub(crate) sink: S,
    meta: Option<RecordingMeta>,
    track_toml: Option<String>,
    car_toml: Option<String>,
    schemas: HashMap<u16, (String, String, String)>,
    channels: HashMap<u16, (String, u16)>,
    /// What each channel carries and how, read so far, by channel id (ids are small: a
    /// lookup per message in a map showed in the profile of a verification).
    kinds: Vec<Option<ChannelState>>,
    pub(crate) channel_list: Vec<(String, String, String, String)>,
    head_sent: bool,
    expanded: u64,
    steps_read: u64,
    /// Messages read.
    messages: u64,
}

impl<'o, S: Sink> Parser<'o, S> {
    pub(crate) fn new(origin: &'o str, sink: S) -> Self {
        Parser {
            origin,
            sink,
            meta: None,
            track_toml: None,
            car_toml: None,
            schemas: HashMap::new(),
            channels: HashMap::new(),
            kinds: Vec::new(),
            channel_list: Vec::new(),
            head_sent: false,
            expanded: 0,
            steps_read: 0,
            messages: 0,
        }
    }

    pub(crate) fn bad(&self, message: String) -> TelemetryError {
        read_error(self.origin, message)
    }

    fn read_so_far(&self) -> String {
        match self.steps_read {
            1 => "1 step".to_owned(),
            n => format!("{n} steps"),
        }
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
                let channel = ChannelState {
                    topic: Topic::of(&c.topic),
                    schema: c.schema_id,
                    format: RecordFormat::of_encoding(&c.message_encoding),
                    encoding: c.message_encoding.clone(),
                    last: None,
                    count: 0,
                    listed: false,
                };
                let id = usize::from(c.id);
                if self.kinds.len() <= id {
                    self.kinds.resize_with(id + 1, || None);
                }
                self.kinds[id] = Some(channel);
                self.channels.insert(c.id, (c.topic, c.schema_id));
            }
            Record::Message { header, data } => {
                self.message(header.channel_id, header.log_time, &data)?
            }
            Record::Chunk { header, data } => self.chunk(&header, &data)?,
            _ => {}
        }
        Ok(())
    }

    fn chunk(
        &mut self,
        header: &mcap::records::ChunkHeader,
        data: &[u8],
    ) -> Result<(), TelemetryError> {
        let limit = (data.len() as u64).saturating_mul(MAX_EXPANSION);
        if header.uncompressed_size > limit.max(data.len() as u64) {
            return Err(self.bad(format!(
                "corrupt chunk: {} compressed bytes claim to expand to {} bytes",
                data.len(),
                header.uncompressed_size
            )));
        }
        if header.uncompressed_size > MAX_CHUNK_BYTES {
            return Err(self.bad(format!(
                "a chunk expands to {} MiB; carsim reads chunks of up to {} MiB (it writes about \
                 1 MiB each)",
                header.uncompressed_size >> 20,
                MAX_CHUNK_BYTES >> 20
            )));
        }
        self.expanded = self.expanded.saturating_add(header.uncompressed_size);
        if self.expanded > MAX_MESSAGE_BYTES {
            return Err(self.bad(format!(
                "its chunks expand to more than {} GiB in all; carsim reads recordings of up to \
                 that (is it a crafted file?)",
                MAX_MESSAGE_BYTES >> 30
            )));
        }
        let content: std::borrow::Cow<'_, [u8]> = match header.compression.as_str() {
            "" => std::borrow::Cow::Borrowed(data),
            "lz4" => {
                let decoder = lz4::Decoder::new(data)
                    .map_err(|e| self.bad(format!("corrupt LZ4 chunk: {e}")))?;
                let mut out = Vec::with_capacity(header.uncompressed_size as usize);
                decoder
                    .take(header.uncompressed_size)
                    .read_to_end(&mut out)
                    .map_err(|e| self.bad(format!("corrupt LZ4 chunk: {e}")))?;
                out.into()
            }
            "zstd" => zstd::bulk::decompress(data, header.uncompressed_size as usize)
                .map_err(|e| self.bad(format!("corrupt zstd chunk: {e}")))?
                .into(),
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
        if header.uncompressed_crc != 0 && crc32fast::hash(&content) != header.uncompressed_crc {
            return Err(self.bad(format!(
                "corrupt chunk: its content does not match its CRC ({} bytes)",
                content.len()
            )));
        }
        let mut records = &content[..];
        while !records.is_empty() {
            let (opcode, body, rest) = split_record(records).ok_or_else(|| {
                self.bad("corrupt record in a chunk: it runs past the chunk".into())
            })?;
            records = rest;
            // Messages, nearly every record of a chunk, are read here directly (through the
            // mcap crate's record parser they took a third of a verification's reading).
            if opcode == mcap::records::op::MESSAGE {
                let (channel, log_time, data) = message_fields(body).ok_or_else(|| {
                    self.bad("corrupt record in a chunk: a message shorter than its header".into())
                })?;
                self.message(channel, log_time, data)?;
                continue;
            }
            let inner = mcap::parse_record(opcode, body)
                .map_err(|e| self.bad(format!("corrupt record in a chunk: {e}")))?;
            if matches!(inner, Record::Chunk { .. }) {
                return Err(self.bad("a chunk inside a chunk".to_owned()));
            }
            self.record(inner)?;
        }
        Ok(())
    }

    fn message(&mut self, channel: u16, log_time: u64, data: &[u8]) -> Result<(), TelemetryError> {
        let Some(Some(state)) = self.kinds.get_mut(usize::from(channel)) else {
            return Err(self.bad(format!(
                "a message on channel {channel}, which was never declared"
            )));
        };
        state.count += 1;
        let (kind, schema, count) = (state.topic, state.schema, state.count);
        let format = state.format;
        let first_message = !std::mem::replace(&mut state.listed, true);
        let last = &mut state.last;
        // One state and one input per car and step, in step order: a message that does not
        // come after the last one on its channel is a repeated or reordered chunk (the
        // crafted bomb of one chunk repeated 300 times claimed 5.6 M steps).
        if matches!(kind, Topic::State(_) | Topic::Inputs(_)) {
            let previous = last.replace(log_time);
            if previous.is_some_and(|p| log_time <= p) {
                return Err(self.bad(format!(
                    "the messages on {} go back in time at {:.3} s after {:.3} s (a repeated \
                     or reordered chunk; is it a crafted file?)",
                    self.channels[&channel].0,
                    log_time as f64 * 1e-9,
                    previous.unwrap_or(0) as f64 * 1e-9
                )));
            }
        }
        if !self.head_sent {
            let head = self.head()?;
            self.sink.head(&head)?;
            self.head_sent = true;
        }
        self.messages += 1;
        if first_message {
            let topic = self.channels[&channel].0.clone();
            let (name, encoding, text) = self.schemas.get(&schema).cloned().unwrap_or_default();
            self.channel_list.push((topic, name, encoding, text));
        }
        let topic = || &self.channels[&channel].0;
        // States are recorded from step 1, inputs from step 0.
        let step = |first: u64| count - 1 + first;
        let format = || {
            format.ok_or_else(|| {
                let encoding = self.kinds[usize::from(channel)]
                    .as_ref()
                    .map_or("", |c| c.encoding.as_str());
                self.bad(format!(
                    "channel {} is encoded as {encoding:?}; carsim reads protobuf and json",
                    topic()
                ))
            })
        };
        let item = match kind {
            Topic::Events => {
                let event: EventMessage = serde_json::from_slice(data)
                    .map_err(|e| self.bad(format!("bad event message: {e}")))?;
                Item::Event(Box::new(event), log_time)
            }
            Topic::State(k) if self.sink.raw_states() => {
                let format = format()?;
                if k == 0 {
                    self.steps_read += 1;
                }
                return self.sink.raw_state(k, format, data);
            }
            Topic::State(k) => {
                let state = CarStateMessage::decode(data, format()?).map_err(|e| {
                    self.bad(format!(
                        "bad state message on {} at step {}: {e}",
                        topic(),
                        step(1)
                    ))
                })?;
                if k == 0 {
                    self.steps_read += 1;
                }
                Item::State(k, Box::new(state))
            }
            Topic::Inputs(k) => {
                let input = InputMessage::decode(data, format()?).map_err(|e| {
                    self.bad(format!(
                        "bad input message on {} at step {}: {e}",
                        topic(),
                        step(0)
                    ))
                })?;
                Item::Input(k, input.input())
            }
            Topic::TooManyCars => {
                return Err(self.bad(format!("topic {}: more than {MAX_CARS} cars", topic())));
            }
            Topic::Other => return Ok(()),
        };
        self.sink.item(item)
    }

    /// What the records so far say about the recording.
    ///
    /// # Errors
    /// [`TelemetryError::Read`] when the metadata or an attachment is missing.
    pub(crate) fn head(&self) -> Result<Head, TelemetryError> {
        let meta = self
            .meta
            .clone()
            .ok_or_else(|| self.bad("no carsim metadata: not a carsim recording".to_owned()))?;
        // Channels declared but empty count too: a session stopped in its countdown has
        // cars, and their input channels, but no messages on them yet.
        let mut cars = 0;
        let mut input_cars = BTreeSet::new();
        for (topic, _) in self.channels.values() {
            if let Some(k) = car_of(topic, "/state").filter(|&k| k < MAX_CARS) {
                cars = cars.max(k + 1);
            }
            if let Some(k) = car_of(topic, "/inputs").filter(|&k| k < MAX_CARS) {
                cars = cars.max(k + 1);
                input_cars.insert(k);
            }
        }
        Ok(Head {
            meta,
            track_toml: self
                .track_toml
                .clone()
                .ok_or_else(|| self.bad("no track attachment".to_owned()))?,
            car_toml: self
                .car_toml
                .clone()
                .ok_or_else(|| self.bad("no car attachment".to_owned()))?,
            cars,
            input_cars,
        })
    }

    /// Ends the reading: the head, sent to the sink if no message did.
    ///
    /// # Errors
    /// As [`Parser::head`], and whatever the sink returns.
    pub(crate) fn finish(&mut self) -> Result<Head, TelemetryError> {
        let head = self.head()?;
        if !self.head_sent {
            self.sink.head(&head)?;
            self.head_sent = true;
        }
        Ok(head)
    }
}
