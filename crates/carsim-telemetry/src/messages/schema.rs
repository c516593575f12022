//! The JSON Schemas of the messages, as a recording carries them for Foxglove and other readers.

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
