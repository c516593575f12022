//! `carsim track import` and `--track FILE.csv`: a real circuit from the TUM racetrack
//! database, imported, described, raced; a bad CSV refused with the file and line named.

mod common;

use common::{carsim, dir, ok};

fn monza() -> String {
    concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/tracks/tum/tracks/Monza.csv"
    )
    .to_owned()
}

/// The state digest a race prints on its last line.
fn digest(stdout: &str) -> String {
    stdout
        .rsplit("state digest ")
        .next()
        .unwrap()
        .trim()
        .to_owned()
}

#[test]
fn a_tum_circuit_imports_describes_and_races() {
    let d = dir("track-import");
    let out = d.join("monza.toml");
    let out_s = out.to_str().unwrap();
    let run = carsim(&["track", "import", &monza(), "--name", "Monza", "-o", out_s]);
    ok(&run);
    let said = String::from_utf8_lossy(&run.stderr);
    assert!(
        said.contains("moved the centre line to the middle of the road"),
        "{said}"
    );
    assert!(said.contains("imported Monza (5792 m"), "{said}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("OpenStreetMap") && text.contains("LGPL-3.0"),
        "the credit"
    );
    assert!(text.contains("name = \"Monza\""));
    // Described like the bundled tracks, the TOML and the CSV alike: 5.793 km officially.
    let json: serde_json::Value =
        serde_json::from_str(&ok(&carsim(&["tracks", out_s, &monza(), "--json"]))).unwrap();
    let tracks = json["tracks"].as_array().unwrap();
    assert_eq!(tracks.len(), 2);
    for t in tracks {
        let length = t["length_m"].as_f64().unwrap();
        assert!((length - 5793.0).abs() / 5793.0 < 0.002, "{t}");
        assert_eq!(t["title"], "Monza");
    }
    // Not replaced without --force (exit 2, a usage error), replaced with it.
    let again = carsim(&["track", "import", &monza(), "-o", out_s]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    ok(&carsim(&[
        "track",
        "import",
        &monza(),
        "-o",
        out_s,
        "--force",
    ]));
    // Raced directly from the CSV, and from the file made of it, to the same last bit.
    let from_csv = ok(&carsim(&[
        "race",
        "--track",
        &monza(),
        "--laps",
        "1",
        "--opponents",
        "1",
    ]));
    let from_toml = ok(&carsim(&[
        "race",
        "--track",
        out_s,
        "--laps",
        "1",
        "--opponents",
        "1",
    ]));
    assert!(from_csv.contains("Monza"), "{from_csv}");
    assert_eq!(digest(&from_csv), digest(&from_toml));
}

#[test]
fn an_import_with_its_racing_line_is_the_bundled_circuit() {
    let d = dir("track-import-raceline");
    let out = d.join("monza.toml");
    let out_s = out.to_str().unwrap();
    let raceline = monza().replace("/tracks/Monza.csv", "/racelines/Monza.csv");
    let run = carsim(&[
        "track",
        "import",
        &monza(),
        "--raceline",
        &raceline,
        "--name",
        "Monza",
        "-o",
        out_s,
    ]);
    ok(&run);
    let said = String::from_utf8_lossy(&run.stderr);
    assert!(said.contains("laid the racing line of"), "{said}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.matches("racing_line = ").count() > 1000,
        "one per point"
    );
    // The AI drives the line; the bundled `monza` is the same import, so the same race.
    let race = |track: &str| {
        ok(&carsim(&[
            "race",
            "--track",
            track,
            "--laps",
            "1",
            "--opponents",
            "1",
        ]))
    };
    assert_eq!(digest(&race(out_s)), digest(&race("monza")));
}

#[test]
fn a_bad_tum_csv_is_refused_naming_the_file_and_line() {
    let d = dir("track-import-bad");
    let bad = d.join("bad.csv");
    let good = std::fs::read_to_string(monza()).unwrap();
    std::fs::write(&bad, good.replacen(",", ";", 8)).unwrap();
    let out = d.join("bad.toml");
    let run = carsim(&[
        "track",
        "import",
        bad.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(1));
    let said = String::from_utf8_lossy(&run.stderr);
    assert!(
        said.contains("bad.csv") && said.contains("line 2") && said.contains("`;`"),
        "{said}"
    );
    assert!(!out.exists(), "nothing is written");
    let race = carsim(&["race", "--track", bad.to_str().unwrap()]);
    assert!(!race.status.success());
    assert!(String::from_utf8_lossy(&race.stderr).contains("bad.csv"));
}

#[test]
fn laptime_reports_the_estimate_beside_the_autopilots_best_lap() {
    let json: serde_json::Value =
        serde_json::from_str(&ok(&carsim(&["laptime", "--track", "oval", "--json"]))).unwrap();
    assert_eq!(json["kind"], "laptime");
    let estimate = json["estimate_s"].as_f64().unwrap();
    let best = json["autopilot_best_lap_s"].as_f64().unwrap();
    // The estimate is optimistic (no shifts, the best gear everywhere): the autopilot is
    // slower, but not by much on the oval.
    assert!(
        estimate > 30.0 && best > estimate && best < 1.1 * estimate,
        "{json}"
    );
    let gap = json["gap_percent"].as_f64().unwrap();
    assert!((gap - 100.0 * (best / estimate - 1.0)).abs() < 1e-9);
    // Along a racing line instead of the centre line.
    let line = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/tracks/tum/racelines/Monza.csv"
    );
    let json: serde_json::Value = serde_json::from_str(&ok(&carsim(&[
        "laptime",
        "--track",
        &monza(),
        "--raceline",
        line,
        "--json",
    ])))
    .unwrap();
    assert!(json["line"].as_str().unwrap().ends_with("Monza.csv"));
    let monza_estimate = json["estimate_s"].as_f64().unwrap();
    assert!((120.0..200.0).contains(&monza_estimate), "{json}");
}

#[test]
fn every_bundled_circuit_races_records_and_verifies() {
    let d = dir("circuits-verify");
    for name in [
        "monza",
        "hockenheim",
        "nuerburgring",
        "silverstone",
        "spielberg",
        "brandshatch",
        "zandvoort",
        "catalunya",
    ] {
        let file = d.join(format!("{name}.mcap"));
        let file = file.to_str().unwrap();
        ok(&carsim(&[
            "race",
            "--track",
            name,
            "--laps",
            "1",
            "--opponents",
            "1",
            "--record",
            file,
        ]));
        let verdict: serde_json::Value =
            serde_json::from_str(&ok(&carsim(&["replay", file, "--verify", "--json"]))).unwrap();
        assert_eq!(verdict["status"], "verified", "{name}: {verdict}");
        assert_eq!(verdict["finished"], true, "{name}");
    }
}
