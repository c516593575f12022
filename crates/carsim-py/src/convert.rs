//! Rust values to Python ones through their serde form: results, events and states become
//! the dicts and lists their JSON would be.

use carsim_race::RaceEvent;
use carsim_telemetry::EventMessage;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde::Serialize;
use serde_json::{Map, Value};

use crate::errors::carsim_error;

fn value(py: Python<'_>, v: &Value) -> PyResult<Py<PyAny>> {
    Ok(match v {
        Value::Null => py.None(),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any().unbind(),
        Value::Number(n) => match (n.as_i64(), n.as_u64(), n.as_f64()) {
            (Some(i), _, _) => i.into_pyobject(py)?.into_any().unbind(),
            (_, Some(u), _) => u.into_pyobject(py)?.into_any().unbind(),
            (_, _, f) => f.unwrap_or(f64::NAN).into_pyobject(py)?.into_any().unbind(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any().unbind(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(value(py, item)?)?;
            }
            list.into_any().unbind()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, item) in map {
                dict.set_item(k, value(py, item)?)?;
            }
            dict.into_any().unbind()
        }
    })
}

/// `x` as the Python value of its JSON form.
pub(crate) fn to_py(py: Python<'_>, x: &impl Serialize) -> PyResult<Py<PyAny>> {
    let json = serde_json::to_value(x).map_err(carsim_error)?;
    value(py, &json)
}

/// A race event as a flat dict with a `kind`, in the shape a recording's `/events` channel
/// gives it (`{"kind": "lap_completed", "car": 0, "lap": 1, …}`). Events a recording does not
/// keep (car contacts, jumps) get the same flat shape from their fields.
pub(crate) fn event_to_py(py: Python<'_>, event: &RaceEvent) -> PyResult<Py<PyAny>> {
    if let Some(message) = EventMessage::of(event) {
        return to_py(py, &message);
    }
    let json = serde_json::to_value(event).map_err(crate::errors::carsim_error)?;
    let mut flat = Map::new();
    flatten(json, &mut flat);
    value(py, &Value::Object(flat))
}

/// serde's externally tagged enums (`{"World": {"car": 0, "kind": {"CarHit": {…}}}}`, or
/// `"Airborne"`) as one flat object: the innermost variant's name, snake_case, is the `kind`.
fn flatten(v: Value, out: &mut Map<String, Value>) {
    let is_variant = |name: &str| name.starts_with(|c: char| c.is_ascii_uppercase());
    match v {
        Value::String(name) if is_variant(&name) => {
            out.insert("kind".into(), Value::String(snake_case(&name)));
        }
        Value::Object(map) if map.len() == 1 && map.keys().all(|k| is_variant(k)) => {
            for (name, inner) in map {
                out.insert("kind".into(), Value::String(snake_case(&name)));
                match inner {
                    Value::Object(_) => flatten(inner, out),
                    other => {
                        out.insert("value".into(), other);
                    }
                }
            }
        }
        Value::Object(map) => {
            for (key, inner) in map {
                let nested_variant = match &inner {
                    Value::String(s) => is_variant(s) && key == "kind",
                    Value::Object(m) => m.len() == 1 && m.keys().all(|k| is_variant(k)),
                    _ => false,
                };
                if nested_variant {
                    flatten(inner, out);
                } else {
                    out.insert(key, inner);
                }
            }
        }
        other => {
            out.insert("value".into(), other);
        }
    }
}

fn snake_case(name: &str) -> String {
    let mut out = String::with_capacity(name.len() + 4);
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}
