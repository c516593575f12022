//! Verifying a recording streamed from its file: a second thread reads and decompresses it and
//! sends its messages ahead in batches through a bounded channel, while the calling thread
//! re-simulates the race and compares. Recorded states stay the bytes recorded: the simulated
//! state is encoded the same way (protobuf or JSON, as the channel is) and the bytes compared
//! (decoding the recorded JSON instead took three quarters of a verification's time). Only the messages not yet compared are held
//! (a few batches), so the memory does not grow with the recording's length. A file whose
//! messages are far out of step order (one car's states long before another's) would make the
//! not-yet-compared messages pile up: past [`MAX_HELD_BYTES`] it is refused instead.

use std::cell::Cell;
use std::collections::VecDeque;
use std::path::Path;
use std::rc::Rc;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};

use carsim_race::RaceConfig;
use carsim_world::CarInput;

use crate::error::{TelemetryError, read_error};
use crate::messages::{CarStateMessage, EventMessage, RecordFormat};
use crate::read::reader::{Head, Item, Parser, Sink, scan};
use crate::verify::{
    Source, Stop, Verdict, check, ends_early, first_difference, goes_on, state_mismatch,
};

/// Messages are sent in batches of this many (a few steps of a race).
const BATCH_ITEMS: usize = 256;
/// Batches in flight between the threads: the memory a verification holds.
const BATCHES_IN_FLIGHT: usize = 8;
/// A batch is also sent once its states take this many bytes, so a batch stays small even
/// when its messages are large.
const BATCH_BYTES: usize = 1 << 20;
/// The most bytes of received, not yet compared states held at once. carsim writes every
/// step's messages together, so its own recordings hold a few batches (well under 1 MiB).
pub(crate) const MAX_HELD_BYTES: usize = 32 << 20;
/// The most received, not yet used inputs and events held at once (about 100 bytes each).
pub(crate) const MAX_HELD_ITEMS: usize = 1 << 18;

/// A state in a batch's bytes: its car, format and range.
type StateBytes = (usize, RecordFormat, std::ops::Range<usize>);

/// What the reading thread sends.
enum Message {
    Head(Box<Head>),
    /// Inputs and events, and states as ranges of the batch's bytes (one allocation per
    /// batch, freed when its last state is compared: a buffer per message, allocated on one
    /// thread and freed on the other, cost a fifth of the time in the allocator's locks).
    Items {
        items: Vec<Item>,
        states: Vec<StateBytes>,
        bytes: Vec<u8>,
    },
    /// The end of the file, with what was lost if it was cut off.
    End(Option<String>),
    Failed(TelemetryError),
}

/// The verification stopped listening (it found a difference): the reading stops too.
fn hung_up() -> TelemetryError {
    read_error("recording", "the verification stopped reading")
}

/// The reading thread's sink: batches of messages into a bounded channel.
struct Forward {
    out: SyncSender<Message>,
    batch: Vec<Item>,
    states: Vec<StateBytes>,
    bytes: Vec<u8>,
}

impl Forward {
    fn send(&mut self) -> Result<(), TelemetryError> {
        if self.batch.is_empty() && self.states.is_empty() {
            return Ok(());
        }
        let message = Message::Items {
            items: std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH_ITEMS)),
            states: std::mem::replace(&mut self.states, Vec::with_capacity(BATCH_ITEMS)),
            bytes: std::mem::replace(&mut self.bytes, Vec::with_capacity(BATCH_ITEMS * 512)),
        };
        self.out.send(message).map_err(|_| hung_up())
    }
}

impl Sink for Forward {
    fn item(&mut self, item: Item) -> Result<(), TelemetryError> {
        self.batch.push(item);
        if self.batch.len() >= BATCH_ITEMS {
            self.send()?;
        }
        Ok(())
    }

    fn head(&mut self, head: &Head) -> Result<(), TelemetryError> {
        self.out
            .send(Message::Head(Box::new(head.clone())))
            .map_err(|_| hung_up())
    }

    fn raw_states(&self) -> bool {
        true
    }

    fn raw_state(
        &mut self,
        car: usize,
        format: RecordFormat,
        bytes: &[u8],
    ) -> Result<(), TelemetryError> {
        let start = self.bytes.len();
        self.bytes.extend_from_slice(bytes);
        self.states.push((car, format, start..self.bytes.len()));
        if self.states.len() >= BATCH_ITEMS || self.bytes.len() >= BATCH_BYTES {
            self.send()?;
        }
        Ok(())
    }

    fn record_done(&mut self) -> Result<(), TelemetryError> {
        self.send()
    }
}

/// A batch's state bytes, counted in [`Streamed::held`] until its last state is compared.
struct Pinned {
    bytes: Vec<u8>,
    held: Rc<Cell<usize>>,
}

impl Drop for Pinned {
    fn drop(&mut self) {
        self.held.set(self.held.get() - self.bytes.len());
    }
}

/// A recorded state's bytes, in its batch.
struct RawState {
    batch: Rc<Pinned>,
    format: RecordFormat,
    range: std::ops::Range<usize>,
}

/// The simulating thread's side: the messages received and not yet compared.
struct Streamed {
    from: Receiver<Message>,
    origin: String,
    ended: bool,
    cut_off: Option<String>,
    states: Vec<VecDeque<RawState>>,
    /// Per car: its queued inputs, and the step of the first of them.
    inputs: Vec<(VecDeque<CarInput>, u64)>,
    events: VecDeque<EventMessage>,
    /// States received per car (for "the recording goes on to step N").
    received: Vec<u64>,
    compared: Vec<u64>,
    scratch: Vec<u8>,
    /// Bytes of the batches whose states are not all compared yet.
    held: Rc<Cell<usize>>,
}

impl Streamed {
    fn new(from: Receiver<Message>, origin: String, cars: usize) -> Self {
        Streamed {
            from,
            origin,
            ended: false,
            cut_off: None,
            states: (0..cars).map(|_| VecDeque::new()).collect(),
            inputs: (0..cars).map(|_| (VecDeque::new(), 0)).collect(),
            events: VecDeque::new(),
            received: vec![0; cars],
            compared: vec![0; cars],
            scratch: Vec::with_capacity(1024),
            held: Rc::new(Cell::new(0)),
        }
    }

    /// Refuses a file whose messages pile up waiting (see the module documentation).
    fn check_held(&self) -> Result<(), TelemetryError> {
        let items = self.events.len() + self.inputs.iter().map(|q| q.0.len()).sum::<usize>();
        if self.held.get() > MAX_HELD_BYTES || items > MAX_HELD_ITEMS {
            return Err(read_error(
                &self.origin,
                format!(
                    "more than {} MiB of its messages come before the ones the verification \
                     needs next: they are not in the order of the race's steps (carsim writes \
                     each step's messages together), so it cannot be verified in bounded memory",
                    MAX_HELD_BYTES >> 20
                ),
            ));
        }
        Ok(())
    }

    /// Takes the next batch; false at the end of the file.
    fn pull(&mut self) -> Result<bool, TelemetryError> {
        if self.ended {
            return Ok(false);
        }
        let Ok(message) = self.from.recv() else {
            return Err(read_error(
                &self.origin,
                "the reading thread stopped unexpectedly",
            ));
        };
        match message {
            Message::Items {
                items,
                states,
                bytes,
            } => {
                self.held.set(self.held.get() + bytes.len());
                let batch = Rc::new(Pinned {
                    bytes,
                    held: Rc::clone(&self.held),
                });
                for (car, format, range) in states {
                    if let Some(queue) = self.states.get_mut(car) {
                        queue.push_back(RawState {
                            batch: Rc::clone(&batch),
                            format,
                            range,
                        });
                        self.received[car] += 1;
                    }
                }
                for item in items {
                    match item {
                        Item::Input(car, input) => {
                            if let Some((queue, _)) = self.inputs.get_mut(car) {
                                queue.push_back(input);
                            }
                        }
                        Item::Event(event, _) => self.events.push_back(*event),
                        // The sink asks for raw states.
                        Item::State(..) => {}
                    }
                }
                // Only this batch's states still queued keep it.
                drop(batch);
                self.check_held()?;
            }
            Message::End(cut_off) => {
                self.ended = true;
                self.cut_off = cut_off;
            }
            Message::Failed(e) => return Err(e),
            Message::Head(_) => {}
        }
        Ok(true)
    }

    /// Whether the recorded bytes are the simulated state, encoded the same way (protobuf's
    /// f64 bits, or JSON's shortest round-trip floats, make equal bytes mean equal bits);
    /// bytes that differ are decoded and compared as values, as a recording written in
    /// another layout would need.
    fn difference(
        &mut self,
        bytes: &[u8],
        format: RecordFormat,
        simulated: &CarStateMessage,
    ) -> Option<String> {
        self.scratch.clear();
        simulated.encode(format, &mut self.scratch);
        if self.scratch == bytes {
            return None;
        }
        let recorded = match CarStateMessage::decode(bytes, format) {
            Ok(state) => state,
            Err(e) => return Some(format!("its recorded state is not readable: {e}")),
        };
        (recorded != *simulated).then(|| first_difference(&recorded, simulated))
    }
}

impl Source for Streamed {
    fn input(&mut self, car: usize, step: u64) -> Result<Option<CarInput>, TelemetryError> {
        loop {
            let Some((queue, first)) = self.inputs.get_mut(car) else {
                return Ok(None);
            };
            // Inputs of steps already taken are no longer needed.
            while *first < step && queue.pop_front().is_some() {
                *first += 1;
            }
            if *first == step
                && let Some(input) = queue.front()
            {
                return Ok(Some(*input));
            }
            if !self.pull()? {
                return Ok(None);
            }
        }
    }

    fn state(
        &mut self,
        car: usize,
        name: &str,
        simulated: CarStateMessage,
    ) -> Result<Option<Verdict>, TelemetryError> {
        let recorded = loop {
            if let Some(bytes) = self.states.get_mut(car).and_then(VecDeque::pop_front) {
                break Some(bytes);
            }
            if !self.pull()? {
                break None;
            }
        };
        let k = self.compared.get(car).copied().unwrap_or(0);
        if let Some(count) = self.compared.get_mut(car) {
            *count += 1;
        }
        let Some(raw) = recorded else {
            return Ok(Some(ends_early(car, k)));
        };
        let bytes = raw.batch.bytes.get(raw.range).unwrap_or_default();
        Ok(self
            .difference(bytes, raw.format, &simulated)
            .map(|detail| state_mismatch(k + 1, car, name, &detail)))
    }

    fn next_event(&mut self) -> Result<Option<EventMessage>, TelemetryError> {
        loop {
            if let Some(event) = self.events.pop_front() {
                return Ok(Some(event));
            }
            if !self.pull()? {
                return Ok(None);
            }
        }
    }

    fn stop(&mut self, frames: u64, _steps: u64) -> Result<Stop, TelemetryError> {
        // While every car's next state is still to come, the recording goes on (a stopped
        // session records no state after its last frame).
        while self.states.iter().any(VecDeque::is_empty) {
            if !self.pull()? {
                break;
            }
        }
        if !self.states.iter().any(VecDeque::is_empty) {
            return Ok(Stop::No);
        }
        if self.cut_off.is_some() {
            return Ok(Stop::Cut);
        }
        let stopped = self.events.iter().any(|e| match e {
            EventMessage::Stopped { frames: f, .. } => frames >= *f,
            _ => false,
        });
        Ok(if stopped { Stop::Stopped } else { Stop::No })
    }

    fn finish(&mut self, steps: u64, cut: bool) -> Result<Option<Verdict>, TelemetryError> {
        if cut {
            return Ok(None);
        }
        // Only how far the recording goes matters now: nothing more is kept.
        while self.pull()? {
            for queue in &mut self.states {
                queue.clear();
            }
            for (queue, _) in &mut self.inputs {
                queue.clear();
            }
            self.events.clear();
        }
        let most = self.received.iter().copied().max().unwrap_or(0);
        Ok(goes_on(steps, most))
    }
}

/// [`crate::verify`] streamed from the file (see the module documentation). Returns the
/// verdict and, for a recording cut off by a crash, what was lost.
///
/// # Errors
/// As [`crate::verify`], and [`TelemetryError::Read`] naming the file for one that cannot be
/// read or is corrupt.
pub fn verify_file(path: &Path) -> Result<(Verdict, Option<String>), TelemetryError> {
    let origin = path.display().to_string();
    crate::read::replay::check_magic(path)?;
    let file = std::fs::File::open(path)
        .map_err(|e| read_error(&origin, format!("cannot read the recording: {e}")))?;
    let (out, from) = sync_channel(BATCHES_IN_FLIGHT);
    let reader_origin = origin.clone();
    let reading = std::thread::Builder::new()
        .name("carsim-verify-reader".to_owned())
        .spawn(move || {
            let sink = Forward {
                out: out.clone(),
                batch: Vec::with_capacity(BATCH_ITEMS),
                states: Vec::with_capacity(BATCH_ITEMS),
                bytes: Vec::with_capacity(BATCH_ITEMS * 512),
            };
            let mut parser = Parser::new(&reader_origin, sink);
            let read = scan(
                std::io::BufReader::with_capacity(1 << 20, file),
                &mut parser,
            )
            .and_then(|cut_off| {
                parser.finish()?;
                parser.sink.send()?;
                Ok(cut_off)
            });
            // A failed send means the verification stopped listening: nothing to report.
            let _ = out.send(match read {
                Ok(cut_off) => Message::End(cut_off),
                Err(e) => Message::Failed(e),
            });
        })
        .map_err(|e| read_error(&origin, format!("cannot start a reading thread: {e}")))?;
    let head = match from.recv() {
        Ok(Message::Head(head)) => *head,
        Ok(Message::Failed(e)) => return Err(e),
        _ => {
            return Err(read_error(
                &origin,
                "the reading thread stopped unexpectedly",
            ));
        }
    };
    let config = head.meta.config.as_ref().map(|c| {
        let none = Some(Arc::from([]));
        RaceConfig::from_recorded(c, none.clone(), none)
    });
    let mut source = Streamed::new(from, origin.clone(), head.cars);
    let verdict = check(&head, config, &mut source, &origin);
    let cut_off = source.cut_off.take();
    // Dropping the receiver ends the reading thread at its next batch.
    drop(source);
    let _ = reading.join();
    Ok((verdict?, cut_off))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reading side that sends `batches` batches of 1 MiB of car 1's states, then the end.
    fn car_1_states_only(batches: usize) -> Streamed {
        let (out, from) = sync_channel(BATCHES_IN_FLIGHT);
        std::thread::spawn(move || {
            for _ in 0..batches {
                let states = (0..BATCH_ITEMS)
                    .map(|k| (1, RecordFormat::Protobuf, k * 4096..(k + 1) * 4096))
                    .collect();
                let items = Message::Items {
                    items: Vec::new(),
                    states,
                    bytes: vec![b' '; BATCH_ITEMS * 4096],
                };
                if out.send(items).is_err() {
                    return;
                }
            }
            let _ = out.send(Message::End(None));
        });
        Streamed::new(from, "crafted.mcap".into(), 2)
    }

    #[test]
    fn messages_piling_up_out_of_step_order_are_refused_past_the_bound() {
        // Waiting for an event that never comes, every state is held: 20 MiB are within the
        // bound and the file simply ends; 40 MiB are not.
        let mut within = car_1_states_only(20);
        assert!(matches!(within.next_event(), Ok(None)));
        assert_eq!(within.held.get(), 20 << 20, "all of them held");
        let mut beyond = car_1_states_only(40);
        let error = beyond.next_event().unwrap_err().to_string();
        assert!(
            error.starts_with("crafted.mcap")
                && error.contains("not in the order")
                && !error.contains("  "),
            "{error}"
        );
        assert!(beyond.held.get() <= MAX_HELD_BYTES + BATCH_ITEMS * 4096);
        // Compared states free their batch.
        within.states[1].clear();
        assert_eq!(within.held.get(), 0);
    }
}
