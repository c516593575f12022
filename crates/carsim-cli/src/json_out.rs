//! The JSON that commands print with `--json`: one object per run, whose first two fields say
//! what it is — `kind` ("race", "trial", "recording", "verdict", "car", "tracks", "bench") and
//! `format_version`. The shapes are documented in `docs/json.md`; a field removed or changed in
//! meaning bumps [`FORMAT_VERSION`], a field added does not.

use anyhow::Result;
use serde::Serialize;

/// The version of every shape in `docs/json.md`.
pub const FORMAT_VERSION: u32 = 1;

/// Prints `value` (which serialises to an object) as a pretty JSON object headed by its kind
/// and the format version.
pub fn print_object(kind: &str, value: &impl Serialize) -> Result<()> {
    let headed = Headed {
        kind,
        format_version: FORMAT_VERSION,
        body: value,
    };
    println!("{}", serde_json::to_string_pretty(&headed)?);
    Ok(())
}

/// Prints a list as a pretty JSON object headed by its kind and the format version, the list
/// under `field`.
pub fn print_list(kind: &str, field: &str, items: &impl Serialize) -> Result<()> {
    print_object(kind, &std::collections::BTreeMap::from([(field, items)]))
}

/// The heading fields first, then the value's own.
#[derive(Serialize)]
struct Headed<'a, T: Serialize> {
    kind: &'a str,
    format_version: u32,
    #[serde(flatten)]
    body: &'a T,
}
