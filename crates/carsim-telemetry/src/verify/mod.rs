//! Re-simulating a recording to verify it bit for bit, from a recording in memory or (in
//! `stream`) streamed from its file.

pub(crate) mod stream;

use std::collections::BTreeSet;
use std::sync::Arc;

use carsim_core::CarParams;
use carsim_race::{PHYSICS_VERSION, Race, RaceConfig};
use carsim_world::{CarId, CarInput, Track};
use serde::Serialize;

use crate::error::{TelemetryError, read_error};
use crate::messages::{CarStateMessage, EventMessage};
use crate::meta::content_hash;
use crate::read::reader::Head;
use crate::read::replay::Recording;
use crate::write::recorder::{CAR_ATTACHMENT, TRACK_ATTACHMENT};

/// The outcome of a verification. It serialises flat, with its kind as `status` (`{"status":
/// "verified", "steps": …}`): the CLI's `--json` and Python's `carsim.verify` give exactly
/// this.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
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

/// Compares two states field by field; the first difference, if any (for the message of a
/// mismatch: the comparison itself is `==` or of the encoded bytes, and the final state
/// digest catches what `==` cannot see, such as the sign of a zero).
pub(crate) fn first_difference(recorded: &CarStateMessage, simulated: &CarStateMessage) -> String {
    let (Ok(a), Ok(b)) = (
        serde_json::to_value(recorded),
        serde_json::to_value(simulated),
    ) else {
        return "the states differ".to_owned();
    };
    if let (Some(a), Some(b)) = (a.as_object(), b.as_object()) {
        for (key, va) in a {
            let vb = &b[key];
            let same = match (va.as_f64(), vb.as_f64()) {
                (Some(x), Some(y)) => x.to_bits() == y.to_bits(),
                _ => va == vb,
            };
            if !same {
                return format!("{key}: recorded {va}, simulated {vb}");
            }
        }
    }
    "the states differ".to_owned()
}

/// A state mismatch's verdict.
pub(crate) fn state_mismatch(step: u64, car: usize, name: &str, detail: &str) -> Verdict {
    Verdict::Mismatch {
        step,
        detail: format!("car {car} ({name}): {detail}"),
    }
}

/// The verdict when car `car`'s recorded states end after `recorded` steps, before the
/// re-simulation does.
pub(crate) fn ends_early(car: usize, recorded: u64) -> Verdict {
    Verdict::Mismatch {
        step: recorded + 1,
        detail: format!("car {car}: the recording ends at step {recorded}"),
    }
}

/// The verdict when the recording holds states up to step `most`, past the `steps` the
/// re-simulated race ran.
pub(crate) fn goes_on(steps: u64, most: u64) -> Option<Verdict> {
    (most > steps).then(|| Verdict::Mismatch {
        step: steps,
        detail: format!("the recording goes on to step {most}"),
    })
}

/// What a source says before a step.
pub(crate) enum Stop {
    /// Go on.
    No,
    /// The session was stopped by its player here.
    Stopped,
    /// The recording was cut off here (a crash): verified up to here.
    Cut,
}

/// Where a verification gets the recorded messages from, in step order, and where the
/// simulated states are compared with the recorded ones.
pub(crate) trait Source {
    /// Car `car`'s recorded input of step `step` (0-based), for cars fed from outside.
    fn input(&mut self, car: usize, step: u64) -> Result<Option<CarInput>, TelemetryError>;
    /// Car `car`'s simulated state after step `step` (1-based), in order; a difference
    /// found by now.
    fn state(
        &mut self,
        car: usize,
        name: &str,
        simulated: CarStateMessage,
    ) -> Result<Option<Verdict>, TelemetryError>;
    /// The next recorded event.
    fn next_event(&mut self) -> Result<Option<EventMessage>, TelemetryError>;
    /// Before a step, after `frames` frames and `steps` steps: whether the recording ends.
    fn stop(&mut self, frames: u64, steps: u64) -> Result<Stop, TelemetryError>;
    /// After the last of `steps` steps (`cut`: at the cut of a cut-off recording): a
    /// difference in what remains.
    fn finish(&mut self, steps: u64, cut: bool) -> Result<Option<Verdict>, TelemetryError>;
}

/// A recording in memory.
struct InMemory<'r> {
    rec: &'r Recording,
    event: usize,
    stop_at: Option<u64>,
    compared: Vec<usize>,
}

impl Source for InMemory<'_> {
    fn input(&mut self, car: usize, step: u64) -> Result<Option<CarInput>, TelemetryError> {
        Ok(self
            .rec
            .inputs
            .get(car)
            .and_then(Option::as_ref)
            .and_then(|inputs| inputs.get(step as usize))
            .copied())
    }

    fn state(
        &mut self,
        car: usize,
        name: &str,
        simulated: CarStateMessage,
    ) -> Result<Option<Verdict>, TelemetryError> {
        let k = self.compared[car];
        self.compared[car] += 1;
        let step = k as u64 + 1;
        Ok(match self.rec.states[car].get(k) {
            None => Some(ends_early(car, k as u64)),
            Some(recorded) if *recorded != simulated => Some(state_mismatch(
                step,
                car,
                name,
                &first_difference(recorded, &simulated),
            )),
            Some(_) => None,
        })
    }

    fn next_event(&mut self) -> Result<Option<EventMessage>, TelemetryError> {
        self.event += 1;
        Ok(self.rec.events.get(self.event - 1).cloned())
    }

    fn stop(&mut self, frames: u64, steps: u64) -> Result<Stop, TelemetryError> {
        let recorded = self.rec.states.iter().map(Vec::len).min().unwrap_or(0) as u64;
        Ok(if self.rec.cut_off.is_some() && steps >= recorded {
            Stop::Cut
        } else if self.stop_at.is_some_and(|f| frames >= f) {
            Stop::Stopped
        } else {
            Stop::No
        })
    }

    fn finish(&mut self, steps: u64, cut: bool) -> Result<Option<Verdict>, TelemetryError> {
        let most = self.rec.states.iter().map(Vec::len).max().unwrap_or(0) as u64;
        Ok(goes_on(steps, most).filter(|_| !cut))
    }
}

/// Re-simulates a recording from its metadata and recorded inputs and compares every car's
/// state at every step and every event (lap times included) with what was recorded. A
/// recording cut off by a crash verifies up to the cut (`finished: false`).
///
/// # Errors
/// A recording whose attached track or car file is refused, or that lacks its set-up;
/// a difference is no error but a [`Verdict::Mismatch`].
pub fn verify(rec: &Recording) -> Result<Verdict, TelemetryError> {
    let head = Head {
        meta: rec.meta.clone(),
        track_toml: rec.track_toml.clone(),
        car_toml: rec.car_toml.clone(),
        cars: rec.states.len(),
        input_cars: BTreeSet::new(),
    };
    let stop_at = rec.events.iter().find_map(|e| match e {
        EventMessage::Stopped { frames, .. } => Some(*frames),
        _ => None,
    });
    let mut source = InMemory {
        rec,
        event: 0,
        stop_at,
        compared: vec![0; rec.states.len()],
    };
    check(&head, race_config(rec), &mut source, "recording")
}

/// The comparison itself, whatever the source.
pub(crate) fn check(
    head: &Head,
    config: Option<RaceConfig>,
    source: &mut impl Source,
    origin: &str,
) -> Result<Verdict, TelemetryError> {
    if head.meta.physics_version != PHYSICS_VERSION {
        return Ok(Verdict::OtherPhysicsVersion {
            recorded: head.meta.physics_version,
            current: PHYSICS_VERSION,
        });
    }
    if content_hash(head.track_toml.as_bytes()) != head.meta.track_hash {
        return Ok(Verdict::Mismatch {
            step: 0,
            detail: "the attached track is not the one the metadata names (hash differs)"
                .to_owned(),
        });
    }
    let attachment = |name: &str| format!("{origin} (its attachment {name})");
    let track = Track::from_toml_str(&head.track_toml, &attachment(TRACK_ATTACHMENT))
        .map_err(|e| TelemetryError::Attachment(e.to_string()))?;
    let params = CarParams::from_toml_str(&head.car_toml, &attachment(CAR_ATTACHMENT))
        .map_err(|e| TelemetryError::Attachment(e.to_string()))?;
    let Some(config) = config else {
        return Err(read_error(
            origin,
            "the recording does not keep its race set-up".to_owned(),
        ));
    };
    let mut race =
        Race::new(track, params, config).map_err(|e| read_error(origin, e.to_string()))?;
    let cars = race.world().cars().len();
    if cars != head.cars {
        return Ok(Verdict::Mismatch {
            step: 0,
            detail: format!("{} cars recorded, the set-up gives {cars}", head.cars),
        });
    }
    let names: Vec<String> = race.entrants().iter().map(|e| e.name.clone()).collect();
    // Cars replayed from inputs that come with the stream are fed one step at a time.
    let mut fed: Vec<(usize, CarId)> = Vec::with_capacity(head.input_cars.len());
    for &car in &head.input_cars {
        if let Ok(id) = race.world().car_id(car)
            && race.take_over(id).is_ok()
        {
            fed.push((car, id));
        }
    }
    let mut event_index = 0;
    let mut laps = 0;
    let mismatch_event = |recorded: Option<&EventMessage>,
                          simulated: &EventMessage,
                          index: usize,
                          step: u64|
     -> Option<Verdict> {
        if recorded == Some(simulated) {
            return None;
        }
        let shown = |e: Option<&EventMessage>| {
            e.map_or("nothing".to_owned(), |e| {
                serde_json::to_string(e).unwrap_or_default()
            })
        };
        Some(Verdict::Mismatch {
            step,
            detail: format!(
                "event #{index}: recorded {}, simulated {}",
                shown(recorded),
                shown(Some(simulated))
            ),
        })
    };
    let mut frames = 0u64;
    let mut cut = false;
    while race.phase() != carsim_race::Phase::Finished {
        match source.stop(frames, race.steps())? {
            Stop::No => {}
            Stop::Stopped => break,
            Stop::Cut => {
                cut = true;
                break;
            }
        }
        let before = race.steps();
        for &(car, id) in &fed {
            let input = source.input(car, before)?.unwrap_or_default();
            // A car in `fed` was taken over, so it is driven from outside.
            let _ = race.set_input(id, input);
        }
        race.step();
        frames += 1;
        let step = race.steps();
        if step > before {
            for ((car, name), id) in names.iter().enumerate().zip(race.world().car_ids()) {
                let simulated = CarStateMessage::of(&race, id);
                if let Some(verdict) = source.state(car, name, simulated)? {
                    return Ok(verdict);
                }
            }
        }
        for event in race.events().iter().filter_map(EventMessage::of) {
            if matches!(event, EventMessage::LapCompleted { .. }) {
                laps += 1;
            }
            let recorded = source.next_event()?;
            if let Some(v) = mismatch_event(recorded.as_ref(), &event, event_index, step) {
                return Ok(v);
            }
            event_index += 1;
        }
    }
    let finished = race.phase() == carsim_race::Phase::Finished;
    if !cut {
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
        let recorded = source.next_event()?;
        if let Some(v) = mismatch_event(recorded.as_ref(), &last, event_index, race.steps()) {
            return Ok(v);
        }
    }
    if let Some(verdict) = source.finish(race.steps(), cut)? {
        return Ok(verdict);
    }
    Ok(Verdict::Verified {
        steps: race.steps(),
        cars,
        laps,
        finished: finished && !cut,
    })
}
