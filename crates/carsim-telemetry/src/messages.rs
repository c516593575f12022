//! The messages of a recording and their JSON Schemas.

use std::borrow::Cow;

use carsim_core::Controls;
use carsim_race::{Race, RaceEvent, RaceResults, TimingEvent};
use carsim_world::{CarId, CarInput, WorldEventKind};
use serde::{Deserialize, Serialize};

/// A car's state after a physics step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CarStateMessage {
    /// Physics step since GO (1 after the first).
    pub step: u64,
    /// Race time, s.
    pub time: f64,
    /// Position, m.
    pub x: f64,
    /// Position, m.
    pub y: f64,
    /// Height, m.
    pub z: f64,
    /// Heading, rad.
    pub heading: f64,
    /// Pitch, rad.
    pub pitch: f64,
    /// Roll, rad.
    pub roll: f64,
    /// Forward speed, m/s.
    pub speed: f64,
    /// Forward acceleration, m/s².
    pub acceleration: f64,
    /// Engine speed, rpm.
    pub rpm: f64,
    /// Gear: −1 reverse, 0 neutral, 1–6 forward (a number, so that it can be plotted).
    #[serde(deserialize_with = "gear_number_or_label")]
    pub gear: i8,
    /// The gear's label beside its number: R, N or the number. Borrowed from a static label
    /// when recorded live, so that recording allocates nothing per message. Recordings made
    /// before the number existed have only the label (as `gear`); reading them fills this in.
    #[serde(default)]
    pub gear_label: Cow<'static, str>,
    /// Shaped throttle, 0..1.
    pub throttle: f64,
    /// Shaped brake, 0..1.
    pub brake: f64,
    /// Shaped steering, −1..1 (positive left).
    pub steer: f64,
    /// Front-wheel angle, rad.
    pub wheel_angle: f64,
    /// Whether the wheels touch the ground.
    pub grounded: bool,
    /// Sideways speed, m/s (positive left).
    pub lateral_slip: f64,
    /// Whether the driven wheels spin.
    pub wheelspin: bool,
    /// Laps completed.
    pub lap: u32,
    /// The next gate to cross.
    pub gate: usize,
    /// Distance along the lap, m.
    pub distance: f64,
    /// Position in the race's standings, 1-based.
    #[serde(default)]
    pub position: usize,
    /// The AI's rubber-band factor on its pace; null for cars not driven by the AI.
    pub rubber_band: Option<f64>,
}

impl CarStateMessage {
    /// The state of car `car` in a race after its last step.
    ///
    /// # Panics
    /// For a car the race does not have.
    pub fn of(race: &Race, car: CarId) -> Self {
        let wc = &race.world().cars()[car.0];
        let s = wc.state();
        let pose = wc.pose();
        let gates = wc.gates();
        CarStateMessage {
            step: race.steps(),
            time: race.time(),
            x: pose.position.x,
            y: pose.position.y,
            z: pose.position.z,
            heading: pose.heading,
            pitch: pose.pitch,
            roll: pose.roll,
            speed: s.speed,
            acceleration: s.acceleration,
            rpm: s.rpm,
            gear: gear_number(s.gear),
            gear_label: gear_label(s.gear),
            throttle: s.throttle,
            brake: s.brake,
            steer: s.steer,
            wheel_angle: s.wheel_angle,
            grounded: wc.grounded(),
            lateral_slip: s.lateral_slip,
            wheelspin: s.wheelspin,
            lap: gates.laps_completed(),
            gate: gates.next_gate(),
            distance: wc.track_point().distance,
            position: race.position(car).unwrap_or(0),
            rubber_band: race.ai_state(car).map(|a| a.rubber_band),
        }
    }
}

impl CarStateMessage {
    /// The largest magnitude any recorded value may have: far beyond any track (100 km) or
    /// speed, far below where plotting and rendering would overflow.
    pub const MAX_MAGNITUDE: f64 = 1e9;

    /// The first value that no car could have had (not finite, or beyond
    /// [`CarStateMessage::MAX_MAGNITUDE`]): its name and value.
    pub fn implausible(&self) -> Option<(&'static str, f64)> {
        let values = [
            ("time", self.time),
            ("x", self.x),
            ("y", self.y),
            ("z", self.z),
            ("heading", self.heading),
            ("pitch", self.pitch),
            ("roll", self.roll),
            ("speed", self.speed),
            ("acceleration", self.acceleration),
            ("rpm", self.rpm),
            ("throttle", self.throttle),
            ("brake", self.brake),
            ("steer", self.steer),
            ("wheel_angle", self.wheel_angle),
            ("lateral_slip", self.lateral_slip),
            ("distance", self.distance),
            ("rubber_band", self.rubber_band.unwrap_or(0.0)),
        ];
        values
            .into_iter()
            .find(|(_, v)| !v.is_finite() || v.abs() > Self::MAX_MAGNITUDE)
    }
}

/// A gear as a number: −1 reverse, 0 neutral, 1 and up forward.
fn gear_number(gear: carsim_core::Gear) -> i8 {
    match gear {
        carsim_core::Gear::Reverse => -1,
        carsim_core::Gear::Neutral => 0,
        carsim_core::Gear::Forward(n) => i8::try_from(n).unwrap_or(i8::MAX),
    }
}

/// The label of a recorded gear number.
pub(crate) fn label_of_gear_number(gear: i8) -> Cow<'static, str> {
    const FORWARD: [&str; 9] = ["1", "2", "3", "4", "5", "6", "7", "8", "9"];
    match gear {
        -1 => Cow::Borrowed("R"),
        0 => Cow::Borrowed("N"),
        n @ 1..=9 => Cow::Borrowed(FORWARD[n as usize - 1]),
        n => Cow::Owned(n.to_string()),
    }
}

/// Reads `gear` as a number, or as the label that recordings before the number wrote.
fn gear_number_or_label<'de, D: serde::Deserializer<'de>>(d: D) -> Result<i8, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum NumberOrLabel {
        Number(i8),
        Label(String),
    }
    match NumberOrLabel::deserialize(d)? {
        NumberOrLabel::Number(n) => Ok(n),
        NumberOrLabel::Label(label) => match label.as_str() {
            "R" => Ok(-1),
            "N" => Ok(0),
            digits => digits.parse().map_err(|_| {
                serde::de::Error::custom(format!("gear {label:?} is not R, N or a number"))
            }),
        },
    }
}

impl CarStateMessage {
    /// The message in `bytes`: the fast path for what [`CarStateMessage::write_json`]
    /// writes, serde for anything else (older recordings, other writers).
    pub(crate) fn read(bytes: &[u8]) -> Result<Self, serde_json::Error> {
        if let Some(state) = crate::json_read::state(bytes) {
            return Ok(state);
        }
        let mut state: CarStateMessage = serde_json::from_slice(bytes)?;
        if state.gear_label.is_empty() {
            state.gear_label = label_of_gear_number(state.gear);
        }
        Ok(state)
    }
}

/// A gear as the recordings label it: R, N or its number (without allocating, and without the
/// formatting machinery, which showed in the profile of a recorded race).
fn gear_label(gear: carsim_core::Gear) -> Cow<'static, str> {
    const FORWARD: [&str; 9] = ["1", "2", "3", "4", "5", "6", "7", "8", "9"];
    match gear {
        carsim_core::Gear::Reverse => Cow::Borrowed("R"),
        carsim_core::Gear::Neutral => Cow::Borrowed("N"),
        carsim_core::Gear::Forward(n @ 1..=9) => Cow::Borrowed(FORWARD[usize::from(n - 1)]),
        carsim_core::Gear::Forward(n) => Cow::Owned(n.to_string()),
    }
}

impl CarStateMessage {
    /// Appends the message's JSON to `out`: the same document serde writes (the same field
    /// order, shortest round-trip floats), written directly because it is the hot path of
    /// recording: four cars at a hundred steps a second.
    pub fn write_json(&self, out: &mut Vec<u8>) {
        JsonLine::append(out, |json| self.write_fields(json));
    }

    fn write_fields(&self, json: &mut JsonLine<'_>) {
        json.put(b"{\"step\":");
        json.int(self.step);
        json.float(b",\"time\":", self.time);
        json.float(b",\"x\":", self.x);
        json.float(b",\"y\":", self.y);
        json.float(b",\"z\":", self.z);
        json.float(b",\"heading\":", self.heading);
        json.float(b",\"pitch\":", self.pitch);
        json.float(b",\"roll\":", self.roll);
        json.float(b",\"speed\":", self.speed);
        json.float(b",\"acceleration\":", self.acceleration);
        json.float(b",\"rpm\":", self.rpm);
        json.put(b",\"gear\":");
        if self.gear < 0 {
            json.put(b"-");
        }
        json.int(u64::from(self.gear.unsigned_abs()));
        // Gear labels are R, N or digits (at most three): nothing to escape.
        json.put(b",\"gear_label\":\"");
        json.put(&self.gear_label.as_bytes()[..self.gear_label.len().min(3)]);
        json.put(b"\"");
        json.float(b",\"throttle\":", self.throttle);
        json.float(b",\"brake\":", self.brake);
        json.float(b",\"steer\":", self.steer);
        json.float(b",\"wheel_angle\":", self.wheel_angle);
        json.flag(b",\"grounded\":", self.grounded);
        json.float(b",\"lateral_slip\":", self.lateral_slip);
        json.flag(b",\"wheelspin\":", self.wheelspin);
        json.put(b",\"lap\":");
        json.int(u64::from(self.lap));
        json.put(b",\"gate\":");
        json.int(self.gate as u64);
        json.float(b",\"distance\":", self.distance);
        json.put(b",\"position\":");
        json.int(self.position as u64);
        match self.rubber_band {
            Some(v) => json.float(b",\"rubber_band\":", v),
            None => json.put(b",\"rubber_band\":null"),
        }
        json.put(b"}");
    }
}

/// Copies a number's text (at most 24 bytes) in 8-byte words: a `copy_from_slice` of a length
/// unknown at compile time calls `memmove`, and those calls were a tenth of a recording's time.
#[inline(always)]
fn copy_short(out: &mut [u8], text: &[u8]) {
    let mut words = text.chunks_exact(8);
    let mut at = 0;
    for word in &mut words {
        out[at..at + 8].copy_from_slice(word);
        at += 8;
    }
    for &byte in words.remainder() {
        out[at] = byte;
        at += 1;
    }
}

/// One state message's JSON, written into a slice: its keys are copied as constants and its
/// numbers formatted in place, with no capacity checks and no `memmove` calls per piece.
struct JsonLine<'a> {
    buf: &'a mut [u8],
    len: usize,
    floats: zmij::Buffer,
    ints: itoa::Buffer,
}

impl<'a> JsonLine<'a> {
    const ROOM: usize = 1024;

    /// Writes a message in place into `ROOM` bytes at the end of `out` (which hold the
    /// longest message, about 650 bytes, with room to spare), then cuts `out` to length.
    fn append(out: &mut Vec<u8>, write: impl FnOnce(&mut JsonLine<'_>)) {
        let start = out.len();
        out.resize(start + JsonLine::ROOM, 0);
        let mut json = JsonLine::new(&mut out[start..]);
        write(&mut json);
        let len = json.len;
        out.truncate(start + len);
    }

    fn new(buf: &'a mut [u8]) -> Self {
        JsonLine {
            buf,
            len: 0,
            floats: zmij::Buffer::new(),
            ints: itoa::Buffer::new(),
        }
    }

    #[inline(always)]
    fn put(&mut self, bytes: &[u8]) {
        self.buf[self.len..self.len + bytes.len()].copy_from_slice(bytes);
        self.len += bytes.len();
    }

    #[inline(always)]
    fn float(&mut self, key: &[u8], v: f64) {
        self.put(key);
        if v.is_finite() {
            let text = self.floats.format_finite(v).as_bytes();
            copy_short(&mut self.buf[self.len..], text);
            self.len += text.len();
        } else {
            self.put(b"null");
        }
    }

    #[inline(always)]
    fn flag(&mut self, key: &[u8], v: bool) {
        self.put(key);
        self.put(if v { b"true" } else { b"false" });
    }

    #[inline(always)]
    fn int(&mut self, v: u64) {
        let text = self.ints.format(v).as_bytes();
        copy_short(&mut self.buf[self.len..], text);
        self.len += text.len();
    }
}

/// A car's raw controls for a step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InputMessage {
    /// The step these controls drove (0 = the first after GO).
    pub step: u64,
    /// Throttle pedal, 0..1.
    pub throttle: f64,
    /// Brake pedal, 0..1.
    pub brake: f64,
    /// Steering, −1..1.
    pub steer: f64,
    /// Shift up (manual gearbox).
    pub shift_up: bool,
    /// Shift down (manual gearbox).
    pub shift_down: bool,
    /// Put the car back on the road at its last gate.
    #[serde(default)]
    pub reset: bool,
    /// The pedals are analogue (a gamepad's triggers): not ramped.
    #[serde(default)]
    pub analog: bool,
}

impl InputMessage {
    /// The message of a car's input at a step.
    pub fn new(step: u64, input: &CarInput) -> Self {
        let c = &input.controls;
        InputMessage {
            step,
            throttle: c.throttle,
            brake: c.brake,
            steer: c.steer,
            shift_up: c.shift_up,
            shift_down: c.shift_down,
            reset: input.reset,
            analog: c.analog,
        }
    }

    /// Appends the message's JSON to `out`: the document serde writes, written directly like
    /// [`CarStateMessage::write_json`] (the player's inputs are a message every step).
    pub fn write_json(&self, out: &mut Vec<u8>) {
        JsonLine::append(out, |json| {
            json.put(b"{\"step\":");
            json.int(self.step);
            json.float(b",\"throttle\":", self.throttle);
            json.float(b",\"brake\":", self.brake);
            json.float(b",\"steer\":", self.steer);
            json.flag(b",\"shift_up\":", self.shift_up);
            json.flag(b",\"shift_down\":", self.shift_down);
            json.flag(b",\"reset\":", self.reset);
            json.flag(b",\"analog\":", self.analog);
            json.put(b"}");
        });
    }

    /// The input: controls and reset request.
    pub fn input(&self) -> CarInput {
        CarInput {
            controls: Controls {
                throttle: self.throttle,
                brake: self.brake,
                steer: self.steer,
                shift_up: self.shift_up,
                shift_down: self.shift_down,
                analog: self.analog,
            },
            reset: self.reset,
        }
    }
}

/// Something that happened.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum EventMessage {
    /// 3, 2, 1.
    Countdown {
        /// The number shown.
        count: u32,
    },
    /// The start.
    Go,
    /// A car passed its next gate.
    GatePassed {
        /// Car index.
        car: usize,
        /// Gate index.
        gate: usize,
        /// Interpolated time, s.
        time: f64,
    },
    /// A car crossed its last gate backward.
    GateRevoked {
        /// Car index.
        car: usize,
        /// Gate index.
        gate: usize,
    },
    /// A car began lap 1.
    LapStarted {
        /// Car index.
        car: usize,
        /// Interpolated time, s.
        time: f64,
    },
    /// A car completed a lap.
    LapCompleted {
        /// Car index.
        car: usize,
        /// Lap number.
        lap: u32,
        /// Lap time, s.
        lap_time: f64,
        /// Sector splits, s.
        splits: Vec<f64>,
    },
    /// A gear change.
    Shift {
        /// Car index.
        car: usize,
        /// Gear before.
        from: String,
        /// Gear after.
        to: String,
        /// Engine speed before, rpm.
        rpm: f64,
    },
    /// A wall hit.
    WallHit {
        /// Car index.
        car: usize,
        /// Speed into the wall, m/s.
        impact_speed: f64,
    },
    /// A car was reset onto the track.
    Reset {
        /// Car index.
        car: usize,
        /// Why.
        reason: String,
    },
    /// A car finished.
    Finished {
        /// Car index.
        car: usize,
        /// Race time, s.
        time: f64,
        /// Position.
        position: usize,
    },
    /// The race is over, with its results.
    RaceFinished {
        /// The results.
        results: Box<RaceResults>,
    },
    /// The session was stopped before the race was over (a player quit or restarted): the
    /// recording ends here, and a verification re-simulates up to here.
    Stopped {
        /// Race steps run (countdown steps included), as [`Recorder::record`] saw them.
        ///
        /// [`Recorder::record`]: crate::Recorder::record
        frames: u64,
        /// Race time, s.
        time: f64,
    },
}

impl EventMessage {
    /// The recorded form of a race event, if it is one that is recorded.
    pub fn from_race(event: &RaceEvent) -> Option<Self> {
        Some(match event {
            RaceEvent::Countdown(count) => EventMessage::Countdown { count: *count },
            RaceEvent::Go => EventMessage::Go,
            RaceEvent::Timing { car, event } => match event {
                TimingEvent::GatePassed { gate, time } => EventMessage::GatePassed {
                    car: car.0,
                    gate: *gate,
                    time: *time,
                },
                TimingEvent::GateRevoked { gate } => EventMessage::GateRevoked {
                    car: car.0,
                    gate: *gate,
                },
                TimingEvent::LapStarted { time } => EventMessage::LapStarted {
                    car: car.0,
                    time: *time,
                },
                TimingEvent::LapCompleted(lap) => EventMessage::LapCompleted {
                    car: car.0,
                    lap: lap.number,
                    lap_time: lap.time,
                    splits: lap.splits.clone(),
                },
                _ => return None,
            },
            RaceEvent::Finished {
                car,
                time,
                position,
            } => EventMessage::Finished {
                car: car.0,
                time: *time,
                position: *position,
            },
            RaceEvent::World(e) => match e.kind {
                WorldEventKind::Shift(s) => EventMessage::Shift {
                    car: e.car.0,
                    from: s.from.to_string(),
                    to: s.to.to_string(),
                    rpm: s.rpm_before,
                },
                WorldEventKind::WallHit { impact_speed } => EventMessage::WallHit {
                    car: e.car.0,
                    impact_speed,
                },
                WorldEventKind::Reset(reason) => EventMessage::Reset {
                    car: e.car.0,
                    reason: format!("{reason:?}"),
                },
                _ => return None,
            },
            _ => return None,
        })
    }
}

/// `(field, JSON type, description)` of the car state message.
const STATE_FIELDS: &[(&str, &str, &str)] = &[
    ("step", "integer", "physics step since GO"),
    ("time", "number", "race time, s"),
    ("x", "number", "position east, m"),
    ("y", "number", "position north, m"),
    ("z", "number", "height, m"),
    ("heading", "number", "heading, rad from +x toward +y"),
    ("pitch", "number", "pitch, rad, nose up positive"),
    ("roll", "number", "roll, rad, left side up positive"),
    ("speed", "number", "forward speed, m/s"),
    ("acceleration", "number", "forward acceleration, m/s²"),
    ("rpm", "number", "engine speed, rpm"),
    ("gear", "integer", "gear: −1 reverse, 0 neutral, 1–6"),
    (
        "gear_label",
        "string",
        "the gear as the HUD shows it: R, N, 1–6",
    ),
    ("throttle", "number", "shaped throttle, 0..1"),
    ("brake", "number", "shaped brake, 0..1"),
    ("steer", "number", "shaped steering, −1..1, positive left"),
    ("wheel_angle", "number", "front-wheel angle, rad"),
    ("grounded", "boolean", "wheels on the ground"),
    (
        "lateral_slip",
        "number",
        "sideways speed, m/s, positive left",
    ),
    ("wheelspin", "boolean", "driven wheels spinning"),
    ("lap", "integer", "laps completed"),
    ("gate", "integer", "next gate to cross"),
    ("distance", "number", "distance along the lap, m"),
    (
        "position",
        "integer",
        "position in the race's standings, 1-based",
    ),
    (
        "rubber_band",
        "number|null",
        "the AI's rubber-band factor on its pace (null: not AI-driven)",
    ),
];

const INPUT_FIELDS: &[(&str, &str, &str)] = &[
    (
        "step",
        "integer",
        "the step these controls drove (0 = first after GO)",
    ),
    ("throttle", "number", "raw throttle pedal, 0..1"),
    ("brake", "number", "raw brake pedal, 0..1"),
    ("steer", "number", "raw steering, −1..1, positive left"),
    ("shift_up", "boolean", "shift up (manual gearbox)"),
    ("shift_down", "boolean", "shift down (manual gearbox)"),
    (
        "reset",
        "boolean",
        "put the car back on the road at its last gate",
    ),
    (
        "analog",
        "boolean",
        "analogue pedals (a gamepad's triggers): not ramped",
    ),
];

fn object_schema(title: &str, fields: &[(&str, &str, &str)]) -> String {
    let properties: serde_json::Map<String, serde_json::Value> = fields
        .iter()
        .map(|(name, ty, description)| {
            let ty = if ty.contains('|') {
                serde_json::Value::from(ty.split('|').collect::<Vec<_>>())
            } else {
                serde_json::Value::from(*ty)
            };
            (
                name.to_string(),
                serde_json::json!({ "type": ty, "description": description }),
            )
        })
        .collect();
    let required: Vec<&str> = fields.iter().map(|f| f.0).collect();
    serde_json::json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
        "type": "object",
        "properties": properties,
        "required": required,
    })
    .to_string()
}

/// The JSON Schema of the car state channel.
pub fn state_schema() -> String {
    object_schema("carsim.CarState", STATE_FIELDS)
}

/// The JSON Schema of the inputs channel.
pub fn input_schema() -> String {
    object_schema("carsim.Inputs", INPUT_FIELDS)
}

/// Each field that some event carries: `(name, JSON Schema)`.
fn event_field(name: &str) -> serde_json::Value {
    use serde_json::json;
    match name {
        "kind" => json!({ "type": "string", "description": "what happened" }),
        "count" => json!({ "type": "integer", "description": "the countdown's number" }),
        "car" => json!({ "type": "integer", "minimum": 0, "description": "car index" }),
        "gate" => json!({ "type": "integer", "minimum": 0, "description": "gate index" }),
        "time" => {
            json!({ "type": "number", "description": "race time, s (interpolated between steps for gates and laps)" })
        }
        "lap" => json!({ "type": "integer", "minimum": 1, "description": "lap number" }),
        "lap_time" => json!({ "type": "number", "description": "lap time, s" }),
        "splits" => {
            json!({ "type": "array", "items": { "type": "number" }, "description": "sector splits, s" })
        }
        "from" => json!({ "type": "string", "description": "gear before: R, N, 1–6" }),
        "to" => json!({ "type": "string", "description": "gear after: R, N, 1–6" }),
        "rpm" => json!({ "type": "number", "description": "engine speed before the shift, rpm" }),
        "impact_speed" => json!({ "type": "number", "description": "speed into the wall, m/s" }),
        "reason" => json!({ "type": "string", "description": "why the car was reset" }),
        "position" => {
            json!({ "type": "integer", "minimum": 1, "description": "finishing position" })
        }
        "results" => {
            json!({ "type": "object", "description": "the race's results, as `carsim race --json` prints them under `results`" })
        }
        "frames" => {
            json!({ "type": "integer", "minimum": 0, "description": "race steps run, countdown included" })
        }
        _ => json!({}),
    }
}

/// Each kind of event and the fields it carries besides `kind`.
pub(crate) const EVENT_KINDS: &[(&str, &[&str])] = &[
    ("countdown", &["count"]),
    ("go", &[]),
    ("gate_passed", &["car", "gate", "time"]),
    ("gate_revoked", &["car", "gate"]),
    ("lap_started", &["car", "time"]),
    ("lap_completed", &["car", "lap", "lap_time", "splits"]),
    ("shift", &["car", "from", "to", "rpm"]),
    ("wall_hit", &["car", "impact_speed"]),
    ("reset", &["car", "reason"]),
    ("finished", &["car", "time", "position"]),
    ("race_finished", &["results"]),
    ("stopped", &["frames", "time"]),
];

/// The JSON Schema of the events channel: every field that events carry, none other
/// (`additionalProperties: false`), and for each kind exactly its own fields.
pub fn event_schema() -> String {
    let mut properties = serde_json::Map::new();
    properties.insert("kind".to_owned(), {
        let mut kind = event_field("kind");
        kind["enum"] = EVENT_KINDS.iter().map(|(k, _)| *k).collect();
        kind
    });
    for (_, fields) in EVENT_KINDS {
        for field in *fields {
            properties.insert((*field).to_owned(), event_field(field));
        }
    }
    let one_of: Vec<serde_json::Value> = EVENT_KINDS
        .iter()
        .map(|(kind, fields)| {
            let mut names = vec!["kind"];
            names.extend_from_slice(fields);
            serde_json::json!({
                "properties": { "kind": { "const": kind } },
                "required": names,
                "propertyNames": { "enum": names },
            })
        })
        .collect();
    serde_json::json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "carsim.Event",
        "type": "object",
        "properties": properties,
        "required": ["kind"],
        "additionalProperties": false,
        "oneOf": one_of,
    })
    .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One event of every kind, as the recorder writes them.
    fn one_of_each() -> Vec<EventMessage> {
        let results = RaceResults {
            track: "oval".into(),
            laps: 3,
            seed: 1,
            rubber_band: true,
            rows: Vec::new(),
            race_time: 190.0,
            steps: 19_000,
            state_digest: "0".into(),
        };
        vec![
            EventMessage::Countdown { count: 3 },
            EventMessage::Go,
            EventMessage::GatePassed {
                car: 1,
                gate: 2,
                time: 3.5,
            },
            EventMessage::GateRevoked { car: 1, gate: 2 },
            EventMessage::LapStarted { car: 0, time: 1.2 },
            EventMessage::LapCompleted {
                car: 0,
                lap: 1,
                lap_time: 63.9,
                splits: vec![20.0, 41.0],
            },
            EventMessage::Shift {
                car: 2,
                from: "2".into(),
                to: "3".into(),
                rpm: 6800.0,
            },
            EventMessage::WallHit {
                car: 3,
                impact_speed: 4.0,
            },
            EventMessage::Reset {
                car: 3,
                reason: "Stuck".into(),
            },
            EventMessage::Finished {
                car: 0,
                time: 190.0,
                position: 1,
            },
            EventMessage::RaceFinished {
                results: Box::new(results),
            },
            EventMessage::Stopped {
                frames: 400,
                time: 1.0,
            },
        ]
    }

    #[test]
    fn the_event_schema_names_exactly_the_fields_of_each_kind() {
        let schema: serde_json::Value = serde_json::from_str(&event_schema()).unwrap();
        assert_eq!(schema["additionalProperties"], false);
        let events = one_of_each();
        assert_eq!(events.len(), EVENT_KINDS.len(), "a kind without a sample");
        for event in events {
            let value = serde_json::to_value(&event).unwrap();
            let object = value.as_object().unwrap();
            let kind = object["kind"].as_str().unwrap();
            let rule = schema["oneOf"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["properties"]["kind"]["const"] == kind)
                .unwrap_or_else(|| panic!("the schema has no kind {kind}"));
            let mut written: Vec<&str> = object.keys().map(String::as_str).collect();
            let mut declared: Vec<&str> = rule["required"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_str().unwrap())
                .collect();
            written.sort_unstable();
            declared.sort_unstable();
            assert_eq!(written, declared, "{kind}");
            for (name, field) in object {
                let ty = schema["properties"][name]["type"].as_str().unwrap();
                let matches = match ty {
                    "integer" => field.is_u64(),
                    "number" => field.is_number(),
                    "string" => field.is_string(),
                    "array" => field.is_array(),
                    "object" => field.is_object(),
                    other => panic!("{other}"),
                };
                assert!(matches, "{kind}.{name} = {field} is not {ty}");
            }
        }
    }

    #[test]
    fn gears_are_numbers_with_their_label_and_old_labels_still_read() {
        let labels = [(-1, "R"), (0, "N"), (1, "1"), (6, "6"), (12, "12")];
        for (number, label) in labels {
            assert_eq!(label_of_gear_number(number), label);
        }
        let mut bytes = Vec::new();
        let state = CarStateMessage {
            step: 1,
            time: 0.01,
            x: 0.0,
            y: 0.0,
            z: 0.0,
            heading: 0.0,
            pitch: 0.0,
            roll: 0.0,
            speed: 0.0,
            acceleration: 0.0,
            rpm: 900.0,
            gear: -1,
            gear_label: Cow::Borrowed("R"),
            throttle: 0.0,
            brake: 0.0,
            steer: 0.0,
            wheel_angle: 0.0,
            grounded: true,
            lateral_slip: 0.0,
            wheelspin: false,
            lap: 0,
            gate: 0,
            distance: 0.0,
            position: 1,
            rubber_band: None,
        };
        state.write_json(&mut bytes);
        let text = String::from_utf8(bytes).unwrap();
        assert!(text.contains("\"gear\":-1,\"gear_label\":\"R\""), "{text}");
        let value: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(value["gear"], -1);
        // A recording from before the number: `gear` is the label, and no `gear_label`.
        for (old, number) in [("\"R\"", -1), ("\"N\"", 0), ("\"4\"", 4)] {
            let legacy = text.replace(
                "\"gear\":-1,\"gear_label\":\"R\"",
                &format!("\"gear\":{old}"),
            );
            let read = CarStateMessage::read(legacy.as_bytes()).unwrap();
            assert_eq!(read.gear, number, "{legacy}");
            assert_eq!(read.gear_label, label_of_gear_number(number));
        }
        let wrong = text.replace("\"gear\":-1,\"gear_label\":\"R\"", "\"gear\":\"X\"");
        let error = CarStateMessage::read(wrong.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(error.contains("gear"), "{error}");
    }
}
