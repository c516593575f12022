//! Reading a recording back into memory.

use carsim_world::CarInput;

use crate::error::{TelemetryError, read_error};
use crate::messages::{CarStateMessage, EventMessage, RecordFormat};
use crate::meta::RecordingMeta;
use crate::read::reader::{Item, Parser, Sink, scan};

/// The most cars a recording may hold.
pub const MAX_CARS: usize = 64;
/// The most states a recording read into memory may hold (about 800 MB: 4 cars for 2.7 hours
/// at 100 steps a second). Replays, verifications and summaries stream and have no such limit;
/// plots and renders hold the states, and a crafted file of copies of one well-compressed
/// chunk must not make them take gigabytes.
pub const MAX_STATES_IN_MEMORY: usize = 4_000_000;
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
    /// What was lost, when the file ends in the middle (a session killed while recording):
    /// everything before the cut is read.
    pub cut_off: Option<String>,
}

impl Recording {
    /// Reads a recording file.
    ///
    /// # Errors
    /// [`TelemetryError::Read`] naming the file, as for [`Recording::parse`], and for a file
    /// that cannot be read or is too large.
    pub fn load(path: &std::path::Path) -> Result<Self, TelemetryError> {
        let name = path.display().to_string();
        check_magic(path)?;
        let file = std::fs::File::open(path)
            .map_err(|e| read_error(&name, format!("cannot read the recording: {e}")))?;
        Recording::read(file, &name)
    }

    /// Parses recording bytes; `origin` is named in errors. Truncated, corrupt or hostile input
    /// gives an error, never a panic; a recording cut off after complete chunks is read up to
    /// the cut ([`Recording::cut_off`] says so). A chunk is decompressed into a buffer of the
    /// size its header claims, and that claim is refused beyond 4096× the chunk's compressed
    /// size or 1 GiB; its CRC is checked.
    ///
    /// # Errors
    /// [`TelemetryError::Read`] for corrupt or hostile data, or data that is not a carsim
    /// recording.
    pub fn parse(bytes: &[u8], origin: &str) -> Result<Self, TelemetryError> {
        Recording::read(bytes, origin)
    }

    fn read(input: impl std::io::Read, origin: &str) -> Result<Self, TelemetryError> {
        let collect = Collect {
            origin: origin.to_owned(),
            ..Collect::default()
        };
        let mut parser = Parser::new(origin, collect);
        let cut_off = scan(input, &mut parser)?;
        let head = parser.finish()?;
        let Collect {
            origin: _,
            held: _,
            mut states,
            mut inputs,
            events,
            event_times,
        } = parser.sink;
        let cars = head.cars.max(states.len()).max(inputs.len());
        states.resize(cars, Vec::new());
        inputs.resize(cars, None);
        for k in head.input_cars {
            inputs[k].get_or_insert_with(Vec::new);
        }
        Ok(Recording {
            meta: head.meta,
            track_toml: head.track_toml,
            car_toml: head.car_toml,
            states,
            inputs,
            events,
            event_times,
            channels: parser.channel_list,
            cut_off,
        })
    }
}

/// What a recording holds, counted as it streams by (its messages are not kept, so the
/// memory does not grow with its length).
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// How it was made.
    pub meta: RecordingMeta,
    /// Cars recorded.
    pub cars: usize,
    /// Per car: states recorded.
    pub states: Vec<u64>,
    /// Per car: inputs recorded (cars not driven by the AI).
    pub inputs: Vec<u64>,
    /// Events recorded.
    pub events: u64,
    /// How its states are encoded (`None` when it has none, as a ghost).
    pub format: Option<RecordFormat>,
    /// What was lost, for a recording cut off by a crash.
    pub cut_off: Option<String>,
}

impl Summary {
    /// Steps recorded: the most states of any car.
    pub fn steps(&self) -> u64 {
        self.states.iter().copied().max().unwrap_or(0)
    }

    /// Whether it is a ghost: a time trial's best lap kept as the player's inputs only.
    pub fn is_ghost(&self) -> bool {
        self.steps() == 0 && self.events == 0 && self.inputs.first().is_some_and(|&n| n > 0)
    }
}

/// Counts messages for a [`Summary`].
#[derive(Default)]
struct Count {
    states: Vec<u64>,
    inputs: Vec<u64>,
    events: u64,
    format: Option<RecordFormat>,
}

fn bump(counts: &mut Vec<u64>, car: usize) {
    if counts.len() <= car {
        counts.resize(car + 1, 0);
    }
    counts[car] += 1;
}

impl Sink for Count {
    fn item(&mut self, item: Item) -> Result<(), TelemetryError> {
        match item {
            Item::State(car, _) => bump(&mut self.states, car),
            Item::Input(car, _) => bump(&mut self.inputs, car),
            Item::Event(..) => self.events += 1,
        }
        Ok(())
    }

    // Counting needs no decoding.
    fn raw_states(&self) -> bool {
        true
    }

    fn raw_state(
        &mut self,
        car: usize,
        format: RecordFormat,
        _bytes: &[u8],
    ) -> Result<(), TelemetryError> {
        self.format.get_or_insert(format);
        bump(&mut self.states, car);
        Ok(())
    }
}

impl Summary {
    /// Reads a recording file's summary, streaming it.
    ///
    /// # Errors
    /// As [`Recording::load`].
    pub fn load(path: &std::path::Path) -> Result<Self, TelemetryError> {
        let name = path.display().to_string();
        check_magic(path)?;
        let file = std::fs::File::open(path)
            .map_err(|e| read_error(&name, format!("cannot read the recording: {e}")))?;
        let mut parser = Parser::new(&name, Count::default());
        let cut_off = scan(
            std::io::BufReader::with_capacity(1 << 20, file),
            &mut parser,
        )?;
        let head = parser.finish()?;
        let Count {
            mut states,
            mut inputs,
            events,
            format,
        } = parser.sink;
        let cars = head.cars.max(states.len()).max(inputs.len());
        states.resize(cars, 0);
        inputs.resize(cars, 0);
        Ok(Summary {
            meta: head.meta,
            cars,
            states,
            inputs,
            events,
            format,
            cut_off,
        })
    }
}

/// Refuses what is not a regular file starting with MCAP's magic bytes, before reading it
/// (a device or a large file of something else is never read whole).
pub(crate) fn check_magic(path: &std::path::Path) -> Result<(), TelemetryError> {
    use std::io::Read;
    let name = path.display().to_string();
    let is_file = std::fs::metadata(path)
        .map_err(|e| read_error(&name, format!("cannot read the recording: {e}")))?
        .is_file();
    if !is_file {
        return Err(read_error(&name, "not a regular file".to_owned()));
    }
    let mut head = Vec::with_capacity(8);
    std::fs::File::open(path)
        .and_then(|f| f.take(8).read_to_end(&mut head))
        .map_err(|e| read_error(&name, format!("cannot read the recording: {e}")))?;
    let magic = b"\x89MCAP0\r\n";
    let got = head.len();
    // A session killed as it started leaves an empty or cut file: say so, not "not MCAP".
    if got < magic.len() && head[..] == magic[..got] {
        let what = if got == 0 {
            "the file is empty".to_owned()
        } else {
            format!("the file ends after {got} bytes")
        };
        return Err(read_error(
            &name,
            format!("{what}, before a recording's first complete chunk; is it truncated?"),
        ));
    }
    if head != magic {
        return Err(read_error(
            &name,
            "not an MCAP recording (it does not start with MCAP's magic bytes)".to_owned(),
        ));
    }
    Ok(())
}

/// Keeps every message, for a [`Recording`] in memory.
#[derive(Default)]
struct Collect {
    origin: String,
    held: usize,
    states: Vec<Vec<CarStateMessage>>,
    inputs: Vec<Option<Vec<CarInput>>>,
    events: Vec<EventMessage>,
    event_times: Vec<u64>,
}

impl Sink for Collect {
    fn item(&mut self, item: Item) -> Result<(), TelemetryError> {
        match item {
            Item::State(k, state) => {
                self.held += 1;
                if self.held > MAX_STATES_IN_MEMORY {
                    return Err(read_error(
                        &self.origin,
                        format!(
                            "it holds more than {MAX_STATES_IN_MEMORY} states, the most carsim \
                             reads into memory to plot or render (about 2.7 hours of a 4-car \
                             race); `carsim replay --verify` streams it"
                        ),
                    ));
                }
                // What plots and renders use must be values a car could have: a speed of
                // 1e308 would make the plot's axes endless.
                if let Some((field, value)) = state.implausible() {
                    return Err(read_error(
                        &self.origin,
                        format!(
                            "car {k}'s state at step {} holds {field} = {}, which no car could \
                             have (the file is corrupt or crafted)",
                            state.step,
                            carsim_core::util::Short(value)
                        ),
                    ));
                }
                if self.states.len() <= k {
                    self.states.resize(k + 1, Vec::new());
                }
                self.states[k].push(*state);
            }
            Item::Input(k, input) => {
                if self.inputs.len() <= k {
                    self.inputs.resize(k + 1, None);
                }
                self.inputs[k].get_or_insert_with(Vec::new).push(input);
            }
            Item::Event(event, time) => {
                self.events.push(*event);
                self.event_times.push(time);
            }
        }
        Ok(())
    }
}
