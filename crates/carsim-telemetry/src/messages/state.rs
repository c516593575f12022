//! A car's state after each physics step, as recorded.

use std::borrow::Cow;

use carsim_race::Race;
use carsim_world::CarId;
use serde::{Deserialize, Serialize};

use crate::write::json_write::JsonLine;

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
        if let Some(state) = crate::read::json_read::state(bytes) {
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
