//! Every `--json` output is headed by its `kind` and `format_version`, and prints exactly the
//! fields that `docs/json.md` documents for it.

mod common;

use std::collections::BTreeSet;

use common::*;

/// The fields documented in the tables of `docs/json.md`'s section for `kind` (the first
/// column of each table row, the sub-tables of rows included).
fn documented(kind: &str) -> BTreeSet<String> {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/json.md"))
        .expect("docs/json.md");
    let heading = format!("## `{kind}`");
    let section = doc
        .split("\n## ")
        .find(|s| format!("## {s}").starts_with(&heading))
        .unwrap_or_else(|| panic!("docs/json.md has no section {heading}"));
    section
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split_once('`'))
        .map(|(field, _)| field.to_owned())
        .collect()
}

/// The printed JSON, checked to begin with its heading: `kind`, then `format_version`.
fn json(kind: &str, args: &[&str]) -> serde_json::Value {
    let text = ok(&carsim(args));
    let heading = format!("{{\n  \"kind\": \"{kind}\",\n  \"format_version\": 1,");
    assert!(
        text.starts_with(&heading),
        "{kind}: the heading comes first: {}",
        &text[..text.len().min(80)]
    );
    serde_json::from_str(&text).expect("valid JSON")
}

fn keys(v: &serde_json::Value) -> BTreeSet<String> {
    v.as_object().expect("an object").keys().cloned().collect()
}

/// The object's heading and fields against the documentation; `extra` are fields documented
/// in prose (a verdict's per-status fields) or in a sub-table.
fn check(kind: &str, v: &serde_json::Value, nested: &[&serde_json::Value]) {
    let mut printed = keys(v);
    for n in nested {
        printed.extend(keys(n));
    }
    assert_eq!(printed, documented(kind), "{kind}: printed vs docs/json.md");
}

#[test]
fn race_trial_replay_verdict_car_and_tracks_print_their_documented_shapes() {
    let dir = dir("json-shapes");
    let rec = dir.join("race.mcap");
    let rec = rec.to_str().unwrap();
    let race = json(
        "race",
        &[
            "race",
            "--laps",
            "1",
            "--opponents",
            "1",
            "--record",
            rec,
            "--json",
            "-q",
        ],
    );
    check("race", &race, &[&race["rows"][0]]);

    let records = dir.join("records.json");
    let trial = json(
        "trial",
        &[
            "trial",
            "--laps",
            "1",
            "--track",
            "oval",
            "--records",
            records.to_str().unwrap(),
            "--json",
            "-q",
        ],
    );
    check("trial", &trial, &[]);
    assert_eq!(trial["record_saved"], true);

    let summary = json("recording", &["replay", rec, "--json"]);
    check("recording", &summary, &[]);
    assert_eq!(summary["warning"], serde_json::Value::Null);

    let verdict = json("verdict", &["replay", rec, "--verify", "--json"]);
    assert_eq!(verdict["status"], "verified");
    let mut fields = keys(&verdict);
    for per_status in ["steps", "cars", "laps", "finished"] {
        assert!(fields.remove(per_status), "verified: {per_status}");
    }
    assert_eq!(fields, documented("verdict"));

    check("car", &json("car", &["car", "--json"]), &[]);
    check("tracks", &json("tracks", &["tracks", "--json"]), &[]);
}
