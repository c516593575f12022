//! `carsim race`, `trial`, `tracks` and `bench`, run as a user would.

mod common;

use common::*;

#[test]
fn with_no_arguments_carsim_runs_a_race_and_prints_the_results() {
    let text = ok(&carsim(&[]));
    assert!(text.starts_with("Hill Circuit: 3 laps"), "{text}");
    for driver in ["Player", "Blue", "Green", "Yellow"] {
        assert!(text.contains(driver), "{driver} missing from\n{text}");
    }
    assert!(text.contains("real time"));
}

#[test]
fn the_same_seed_gives_identical_results_in_two_processes() {
    let args = [
        "race", "--json", "--seed", "7", "--laps", "1", "--track", "oval",
    ];
    let (a, b) = (ok(&carsim(&args)), ok(&carsim(&args)));
    assert_eq!(a, b);
    let json: serde_json::Value = serde_json::from_str(&a).unwrap();
    assert_eq!(json["rows"].as_array().unwrap().len(), 4);
    let other = ok(&cli("race --json --seed 8 --laps 1 --track oval").run());
    let other: serde_json::Value = serde_json::from_str(&other).unwrap();
    assert_ne!(json["state_digest"], other["state_digest"]);
}

#[test]
fn race_options_are_honoured_and_bad_ones_explained() {
    let json: serde_json::Value = serde_json::from_str(&ok(&cli(
        "race --json --laps 1 --opponents 0 --no-rubber-band --track figure8",
    )
    .run()))
    .unwrap();
    assert_eq!(json["rows"].as_array().unwrap().len(), 1);
    assert_eq!(json["rubber_band"], false);
    assert_eq!(json["track"], "Figure Eight");
    let bad = cli("race --track moon").run();
    assert!(!bad.status.success());
    assert!(
        String::from_utf8_lossy(&bad.stderr)
            .contains("no bundled track or track file named \"moon\"")
    );
    let bad = cli("race --opponents 9").run();
    assert!(!bad.status.success());
    let bad = cli("race --player script").run();
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--player script needs --script FILE"));
}

#[test]
fn a_time_trial_keeps_its_record_in_the_records_file() {
    let dir = dir("trial");
    let records = dir.join("records.json");
    let records = records.to_str().unwrap();
    let args = [
        "trial",
        "--json",
        "--laps",
        "2",
        "--track",
        "oval",
        "--records",
        records,
    ];
    let first: serde_json::Value = serde_json::from_str(&ok(&carsim(&args))).unwrap();
    assert_eq!(first["laps"].as_array().unwrap().len(), 2);
    assert_eq!(first["new_record"], true);
    let second: serde_json::Value = serde_json::from_str(&ok(&carsim(&args))).unwrap();
    assert_eq!(
        second["new_record"], false,
        "the same run does not beat itself"
    );
    assert_eq!(second["previous_record"], first["best_lap"]["time"]);
    // A file named with --records that is not a records file is refused and left as it is.
    std::fs::write(records, "garbage").unwrap();
    let out = carsim(&args);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a carsim records file"));
    assert_eq!(std::fs::read_to_string(records).unwrap(), "garbage");
    assert!(!dir.join("records.json.corrupt-1").exists());
    // In carsim's own data folder a corrupt records file is reported and kept aside, and the
    // trial still runs.
    let data = dir.join("data");
    std::fs::create_dir_all(data.join("carsim")).unwrap();
    std::fs::write(data.join("carsim/records.json"), "garbage").unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_carsim"))
        .args(["trial", "--laps", "1", "--track", "oval"])
        .env("XDG_DATA_HOME", &data)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("kept it as"));
    assert!(data.join("carsim/records.json.corrupt-1").exists());
}

#[test]
fn tracks_are_listed_with_length_and_elevation() {
    let json: serde_json::Value =
        serde_json::from_str(&ok(&carsim(&["tracks", "--json"]))).unwrap();
    assert_eq!(json["kind"], "tracks");
    assert_eq!(json["format_version"], 1);
    let names: Vec<&str> = json["tracks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "oval",
            "hill",
            "figure8",
            "monza",
            "hockenheim",
            "nuerburgring",
            "silverstone",
            "spielberg",
            "brandshatch",
            "zandvoort",
            "catalunya"
        ]
    );
    // The circuits beside their official lengths (the shared README's table), within 0.2 %
    // (Zandvoort's data is 0.22 % longer than its official figure to begin with).
    for track in json["tracks"].as_array().unwrap() {
        let name = track["name"].as_str().unwrap();
        let official = match name {
            "monza" => 5793.0,
            "hockenheim" => 4574.0,
            "nuerburgring" => 5148.0,
            "silverstone" => 5891.0,
            "spielberg" => 4318.0,
            "brandshatch" => 3908.0,
            "zandvoort" => 4307.0,
            "catalunya" => 4655.0,
            _ => {
                assert!(track["official_length_m"].is_null(), "{name}");
                // The invented tracks have their walls at the road's edges.
                assert_eq!(track["runoff_m"], 0.0, "{name}");
                assert!(track["runoff_surface"].is_null(), "{name}");
                continue;
            }
        };
        assert_eq!(track["official_length_m"], official, "{name}");
        // Every circuit has run-off before its walls, grass or gravel.
        assert!(track["runoff_m"].as_f64().unwrap() >= 6.0, "{name}");
        assert!(
            ["grass", "gravel"].contains(&track["runoff_surface"].as_str().unwrap()),
            "{name}"
        );
        let length = track["length_m"].as_f64().unwrap();
        let tolerance = if name == "zandvoort" { 0.0035 } else { 0.002 };
        assert!(
            (length / official - 1.0).abs() < tolerance,
            "{name}: {length} m"
        );
    }
    let table = ok(&carsim(&["tracks"]));
    assert!(table.contains("hill") && table.contains("(default)"));
    assert!(table.contains("Red Bull Ring") && table.contains("4318 m"));
}

#[test]
fn bench_reports_median_min_and_max() {
    let json: serde_json::Value =
        serde_json::from_str(&ok(&cli("bench --runs 1 --json").run())).unwrap();
    assert_eq!(json["kind"], "bench");
    let stats = json["benchmarks"].as_array().unwrap();
    assert_eq!(
        stats.len(),
        15,
        "four speeds, the recording's slowdowns (protobuf, JSON), the verification's, the two \
         sizes, start-up of the hill and of Silverstone and their ratio, snapshots, the tyre \
         model's car-steps and race"
    );
    let name = |k: usize| stats[k]["name"].as_str().unwrap();
    assert!(name(4).contains("slowdown") && name(4).contains("protobuf"));
    assert!(name(5).contains("slowdown") && name(5).contains("JSON"));
    assert!(name(6).contains("verify"));
    assert!(name(7).contains("size") && name(8).contains("size"));
    assert!(name(9).contains("start-up") && name(9).contains("hill"));
    assert!(name(10).contains("start-up") && name(10).contains("Silverstone"));
    assert!(name(11).contains("per metre"));
    assert!(name(12).contains("snapshot"));
    assert!(name(13).contains("tyre model car-steps"));
    assert!(name(14).contains("tyre model"));
    for s in stats {
        let (median, min, max) = (
            s["median"].as_f64().unwrap(),
            s["min"].as_f64().unwrap(),
            s["max"].as_f64().unwrap(),
        );
        assert!(min > 0.0 && min <= median && median <= max, "{s}");
    }
}
