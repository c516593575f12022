//! The JSON Schemas of the messages, as a recording carries them for Foxglove and other readers.

use super::fields::Field;
use super::{CarStateMessage, InputMessage};

/// The JSON Schema of a per-step message, from its field list.
fn object_schema(title: &str, fields: &[Field]) -> String {
    let properties: serde_json::Map<String, serde_json::Value> = fields
        .iter()
        .map(|field| {
            let ty = if field.json.contains('|') {
                serde_json::Value::from(field.json.split('|').collect::<Vec<_>>())
            } else {
                serde_json::Value::from(field.json)
            };
            (
                field.name.to_owned(),
                serde_json::json!({ "type": ty, "description": field.description() }),
            )
        })
        .collect();
    let required: Vec<&str> = fields.iter().map(|f| f.name).collect();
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
    object_schema(CarStateMessage::SCHEMA_NAME, CarStateMessage::FIELDS)
}

/// The JSON Schema of the inputs channel.
pub fn input_schema() -> String {
    object_schema(InputMessage::SCHEMA_NAME, InputMessage::FIELDS)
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
