//! A car's state after each physics step, as recorded.

use std::borrow::Cow;

use carsim_race::Race;
use carsim_world::CarId;
use serde::{Deserialize, Serialize};

use super::fields::recorded_message;

recorded_message! {
    /// A car's state after a physics step.
    #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
    pub struct CarStateMessage as "carsim.CarState" {
        /// Physics step since GO (1 after the first).
        step: u64 = 1,
        /// Race time, s.
        time: f64 = 2,
        /// Position east, m.
        x: f64 = 3,
        /// Position north, m.
        y: f64 = 4,
        /// Height, m.
        z: f64 = 5,
        /// Heading, rad from +x toward +y.
        heading: f64 = 6,
        /// Pitch, rad, nose up positive.
        pitch: f64 = 7,
        /// Roll, rad, left side up positive.
        roll: f64 = 8,
        /// Forward speed, m/s.
        speed: f64 = 9,
        /// Forward acceleration, m/s².
        acceleration: f64 = 10,
        /// Engine speed, rpm.
        rpm: f64 = 11,
        /// Gear: −1 reverse, 0 neutral, 1–6 forward (a number, so that it can be plotted).
        [serde(deserialize_with = "gear_number_or_label")]
        gear: i8 = 12,
        /// The gear as the HUD shows it: R, N or its number. Recordings made before the
        /// number existed have only the label (as `gear`); reading them fills this in.
        // A `Cow` borrowed from a static label when recorded live, so that recording
        // allocates nothing per message.
        [serde(default)]
        gear_label: Cow<'static, str> = 13,
        /// Shaped throttle, 0..1.
        throttle: f64 = 14,
        /// Shaped brake, 0..1.
        brake: f64 = 15,
        /// Shaped steering, −1..1, positive left.
        steer: f64 = 16,
        /// Front-wheel angle, rad.
        wheel_angle: f64 = 17,
        /// Whether the wheels touch the ground.
        grounded: bool = 18,
        /// Sideways speed, m/s, positive left.
        lateral_slip: f64 = 19,
        /// Whether the driven wheels spin.
        wheelspin: bool = 20,
        /// Laps completed.
        lap: u32 = 21,
        /// The next gate to cross.
        gate: usize = 22,
        /// Distance along the lap, m.
        distance: f64 = 23,
        /// Position in the race's standings, 1-based.
        [serde(default)]
        position: usize = 24,
        /// The AI's rubber-band factor on its pace; absent (JSON: null) for cars not driven by
        /// the AI.
        rubber_band: Option<f64> = 25,
        /// Yaw rate, rad/s, positive turning left; absent (JSON: null) for cars of the seed's
        /// model, as are all the tyre model's values below.
        yaw_rate: Option<f64> = 26,
        /// Side-slip angle at the centre of gravity, rad, positive when the car moves to the
        /// left of its heading (a left-hand drift's rear steps out to the right: negative).
        side_slip: Option<f64> = 27,
        /// Front tyres' slip angle, rad.
        front_slip_angle: Option<f64> = 28,
        /// Rear tyres' slip angle, rad.
        rear_slip_angle: Option<f64> = 29,
        /// Front tyres' slip ratio 1 − r·ω/u: negative spinning, positive braking, 1 locked.
        front_slip_ratio: Option<f64> = 30,
        /// Rear tyres' slip ratio.
        rear_slip_ratio: Option<f64> = 31,
        /// Vertical load on the front axle, N.
        front_load: Option<f64> = 32,
        /// Vertical load on the rear axle, N.
        rear_load: Option<f64> = 33,
        /// Front tyres' force along the wheels, N, positive forward.
        front_longitudinal_force: Option<f64> = 34,
        /// Rear tyres' force along the wheels, N.
        rear_longitudinal_force: Option<f64> = 35,
        /// Front tyres' force across the wheels, N, positive to the left.
        front_lateral_force: Option<f64> = 36,
        /// Rear tyres' force across the wheels, N.
        rear_lateral_force: Option<f64> = 37,
    }
}

impl CarStateMessage {
    /// The state of car `car` in a race after its last step.
    ///
    /// # Panics
    /// For a car the race does not have.
    pub fn of(race: &Race, car: CarId) -> Self {
        let wc = &race.world().cars()[car.index()];
        let s = wc.state();
        let pose = wc.pose();
        let gates = wc.gates();
        let tyres = wc.car().tyres();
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
            yaw_rate: tyres.map(|_| s.yaw_rate),
            side_slip: tyres.map(|t| t.side_slip),
            front_slip_angle: tyres.map(|t| t.front.slip_angle),
            rear_slip_angle: tyres.map(|t| t.rear.slip_angle),
            front_slip_ratio: tyres.map(|t| t.front.slip_ratio),
            rear_slip_ratio: tyres.map(|t| t.rear.slip_ratio),
            front_load: tyres.map(|t| t.front.load),
            rear_load: tyres.map(|t| t.rear.load),
            front_longitudinal_force: tyres.map(|t| t.front.longitudinal_force),
            rear_longitudinal_force: tyres.map(|t| t.rear.longitudinal_force),
            front_lateral_force: tyres.map(|t| t.front.lateral_force),
            rear_lateral_force: tyres.map(|t| t.rear.lateral_force),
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
        self.first_beyond(Self::MAX_MAGNITUDE)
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
    /// The message in JSON `bytes`: the fast path for what [`CarStateMessage::write_json`]
    /// writes, serde for anything else (older recordings, other writers).
    pub(crate) fn read_json(bytes: &[u8]) -> Result<Self, serde_json::Error> {
        if let Some(state) = Self::read_json_layout(bytes) {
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
    /// The message in `bytes`, encoded in `format`; the error says what is wrong.
    pub(crate) fn decode(bytes: &[u8], format: super::RecordFormat) -> Result<Self, String> {
        match format {
            super::RecordFormat::Protobuf => {
                let mut state = Self::read_protobuf(bytes).map_err(|e| e.to_string())?;
                // Another writer may leave the label out (it is text; the number says it all).
                if state.gear_label.is_empty() {
                    state.gear_label = label_of_gear_number(state.gear);
                }
                Ok(state)
            }
            super::RecordFormat::Json => Self::read_json(bytes).map_err(|e| e.to_string()),
        }
    }
}
