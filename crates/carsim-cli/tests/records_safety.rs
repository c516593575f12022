//! Sessions that end at once share one records file without losing each other's records.

mod common;

use std::process::{Command, Stdio};

use common::*;

#[test]
fn concurrent_trials_on_one_records_file_keep_every_record() {
    let dir = dir("concurrent-records");
    let records = dir.join("records.json");
    let boxster = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/cars/boxster-s.toml"
    ))
    .unwrap();
    let second = dir.join("second.toml");
    std::fs::write(
        &second,
        boxster.replace("name = \"Porsche Boxster S\"", "name = \"Second Car\""),
    )
    .unwrap();
    let cars = [None, Some(second.to_str().unwrap().to_owned())];
    let tracks = ["oval", "figure8", "hill"];
    let mut children = Vec::new();
    for track in tracks {
        for car in &cars {
            let mut command = Command::new(env!("CARGO_BIN_EXE_carsim"));
            command
                .args([
                    "trial",
                    "--laps",
                    "1",
                    "--track",
                    track,
                    "--json",
                    "--records",
                ])
                .arg(&records)
                .stdout(Stdio::piped())
                .stderr(Stdio::piped());
            if let Some(car) = car {
                command.args(["--car", car]);
            }
            children.push(command.spawn().unwrap());
        }
    }
    let mut saved = 0;
    for child in children {
        let out = child.wait_with_output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(json["record_saved"], true);
        assert_eq!(json["new_record"], true, "each pair is new: {json}");
        saved += 1;
    }
    assert_eq!(saved, 6);
    let book = carsim_race::Records::load(&records).unwrap().records;
    for track in ["Oval", "Figure Eight", "Hill Circuit"] {
        for car in ["Porsche Boxster S", "Second Car"] {
            assert!(
                book.records()
                    .iter()
                    .any(|r| r.track == track && r.car == car && !r.key.is_empty()),
                "the record of {track} / {car} was lost"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_car_file_under_the_real_cars_name_keeps_records_of_its_own() {
    let dir = dir("content-keyed");
    let records = dir.join("records.json");
    let records_s = records.to_str().unwrap();
    let boxster = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/cars/boxster-s.toml"
    ))
    .unwrap();
    // The audit's impostor: the same name, a stronger engine.
    let impostor = dir.join("impostor.toml");
    std::fs::write(
        &impostor,
        boxster
            .replace("d = 220.0", "d = 260.0")
            .replace("d = 195.0", "d = 235.0")
            .replace("d = 457.2", "d = 497.2"),
    )
    .unwrap();
    let trial = |car: Option<&str>| {
        let mut args = vec![
            "trial",
            "--laps",
            "1",
            "--track",
            "oval",
            "--json",
            "--records",
            records_s,
        ];
        if let Some(car) = car {
            args.extend(["--car", car]);
        }
        let out = carsim(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        (json, String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let (real, _) = trial(None);
    assert_eq!(real["new_record"], true);
    let (fake, said) = trial(Some(impostor.to_str().unwrap()));
    assert_eq!(fake["new_record"], true, "a record of its own: {fake}");
    assert_eq!(fake["previous_record"], serde_json::Value::Null);
    assert!(
        said.contains("another version of the track or car file"),
        "{said}"
    );
    assert_ne!(
        real["ghost_file"], fake["ghost_file"],
        "and a ghost of its own"
    );
    // The real car's record and ghost are untouched.
    let (again, _) = trial(None);
    assert_eq!(again["previous_record"], real["best_lap"]["time"]);
    assert!(std::path::Path::new(real["ghost_file"].as_str().unwrap()).exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn temporary_files_of_killed_sessions_are_cleaned_up() {
    let dir = dir("stale-temporaries");
    let records = dir.join("records.json");
    std::fs::create_dir_all(dir.join("ghosts")).unwrap();
    let stale = [
        dir.join("records.json.tmp-4242"),
        dir.join("ghosts/oval--porsche-boxster-s.mcap.tmp-4243"),
    ];
    let mine = [
        dir.join("records.json.tmp-notes"),
        dir.join("ghosts/keep.txt"),
    ];
    for f in stale.iter().chain(&mine) {
        std::fs::write(f, "left over").unwrap();
    }
    let out = carsim(&[
        "trial",
        "--laps",
        "1",
        "--track",
        "oval",
        "-q",
        "--records",
        records.to_str().unwrap(),
    ]);
    ok(&out);
    for f in &stale {
        assert!(!f.exists(), "{} is still there", f.display());
    }
    for f in &mine {
        assert!(f.exists(), "{} was not carsim's to remove", f.display());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
