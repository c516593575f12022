//! The messages of a recording and their schemas: a file per message (`state`, `input`,
//! `event`), the field lists they are made from (`fields`), their protobuf encoding (`wire`)
//! and schema (`proto`), and their JSON Schemas (`schema`).

mod event;
mod fields;
mod input;
mod proto;
mod schema;
mod state;
mod wire;

use std::fmt;
use std::str::FromStr;

pub use event::EventMessage;
pub use input::InputMessage;
pub use proto::file_descriptor_set as protobuf_schema;
pub use schema::{event_schema, input_schema, state_schema};
pub use state::CarStateMessage;
#[cfg(any(test, feature = "plot"))]
pub(crate) use state::label_of_gear_number;
pub use wire::WireError;

/// How a recording encodes its per-step channels (car states and inputs). Events and
/// Foxglove's channels are the same in both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RecordFormat {
    /// Protobuf, with a `FileDescriptorSet` schema (see [`protobuf_schema`]): the default,
    /// about a tenth of JSON's cost to write.
    #[default]
    Protobuf,
    /// JSON, with a JSON Schema per channel: text, for tools that want it.
    Json,
}

impl RecordFormat {
    /// Every format, for listing.
    pub const ALL: [RecordFormat; 2] = [RecordFormat::Protobuf, RecordFormat::Json];

    /// Its name, as `--record-format` takes it: `protobuf` or `json`.
    pub fn name(self) -> &'static str {
        match self {
            RecordFormat::Protobuf => "protobuf",
            RecordFormat::Json => "json",
        }
    }

    /// The MCAP message encoding of its channels.
    pub fn message_encoding(self) -> &'static str {
        self.name()
    }

    /// The format of a channel with MCAP message encoding `encoding`, if carsim reads it.
    pub fn of_encoding(encoding: &str) -> Option<RecordFormat> {
        RecordFormat::ALL
            .into_iter()
            .find(|f| f.message_encoding() == encoding)
    }
}

impl fmt::Display for RecordFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for RecordFormat {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        RecordFormat::ALL
            .into_iter()
            .find(|f| f.name() == text)
            .ok_or_else(|| format!("record format {text:?} is not protobuf or json"))
    }
}

#[cfg(test)]
mod tests {
    use std::borrow::Cow;

    use carsim_race::RaceResults;

    use super::schema::EVENT_KINDS;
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
            ..CarStateMessage::default()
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
            let read = CarStateMessage::read_json(legacy.as_bytes()).unwrap();
            assert_eq!(read.gear, number, "{legacy}");
            assert_eq!(read.gear_label, label_of_gear_number(number));
        }
        let wrong = text.replace("\"gear\":-1,\"gear_label\":\"R\"", "\"gear\":\"X\"");
        let error = CarStateMessage::read_json(wrong.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(error.contains("gear"), "{error}");
    }
}
