//! `carsim car`, run as a user would.

mod common;

use common::{carsim, cli};

#[test]
fn the_car_report_is_printed_as_json_with_every_figure() {
    let out = carsim(&["car", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("valid JSON");
    let dyno = json["dyno"].as_array().expect("dyno reports");
    assert_eq!(dyno.len(), 4, "automatic/manual × traction on/off");
    for report in dyno {
        for key in [
            "zero_to_100_s",
            "zero_to_200_s",
            "quarter_mile_s",
            "quarter_mile_trap_kmh",
            "top_speed_kmh",
            "coast_100_50_s",
            "coast_100_50_m",
            "braking_100_0_m",
        ] {
            assert!(
                report[key].as_f64().is_some_and(f64::is_finite),
                "{key} missing in {report}"
            );
        }
        assert_eq!(report["shift_points"].as_array().map(Vec::len), Some(5));
        assert_eq!(report["gear_top_speeds"].as_array().map(Vec::len), Some(6));
    }
    assert_eq!(json["params"]["name"], "Porsche Boxster S");
}

#[test]
fn a_broken_car_file_is_reported_with_file_line_and_column() {
    let dir = common::dir("car");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("broken.toml");
    std::fs::write(&path, "name = \"x\"\n[body]\nmass = = 3\n").unwrap();
    let out = cli("car --params").arg(path.to_str().unwrap()).run();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(&format!("{}:3:8", path.display())), "{err}");
    let missing = cli("car --params /nonexistent/car.toml").run();
    assert!(
        String::from_utf8_lossy(&missing.stderr)
            .contains("cannot read car file /nonexistent/car.toml")
    );
}

#[test]
fn the_tyre_models_road_test_is_printed_and_a_car_without_a_chassis_is_refused_it() {
    let out = carsim(&["car", "--model", "std", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("valid JSON");
    let test = &json["road_test"];
    let zero_to_100 = test["zero_to_100"].as_f64().unwrap();
    assert!((5.5..=6.0).contains(&zero_to_100), "{test}");
    assert!(test["full_pedal_locks"].as_bool().unwrap());
    let text = String::from_utf8_lossy(&carsim(&["car", "--model", "std"]).stdout).into_owned();
    assert!(
        text.contains("Road test: the tyre model") && text.contains("skidpad"),
        "{text}"
    );

    // The car file's own `model` chooses it too; one without a chassis cannot take it.
    let dir = common::dir("car-std");
    std::fs::create_dir_all(&dir).unwrap();
    let boxster = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/cars/boxster-s.toml"
    ))
    .unwrap();
    let no_chassis = dir.join("no-chassis.toml");
    std::fs::write(&no_chassis, boxster.split("\n[chassis]\n").next().unwrap()).unwrap();
    for args in [
        vec!["car", "--model", "std", "--params"],
        vec!["race", "--laps", "1", "--model", "std", "--car"],
    ] {
        let out = cli(&args.join(" ")).arg(no_chassis.to_str().unwrap()).run();
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("needs a [chassis] section"), "{args:?}: {err}");
    }
    let chosen = dir.join("std.toml");
    std::fs::write(
        &chosen,
        boxster.replace("model = \"seed\"", "model = \"std\""),
    )
    .unwrap();
    let out = cli("car --params").arg(chosen.to_str().unwrap()).run();
    assert!(String::from_utf8_lossy(&out.stdout).contains("Road test"));
}

#[test]
fn a_race_of_the_tyre_model_records_and_verifies() {
    let dir = common::dir("race-std");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("std.mcap");
    let out = cli("race --track oval --laps 1 --opponents 1 --model std --record")
        .arg(path.to_str().unwrap())
        .run();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = cli("replay --verify").arg(path.to_str().unwrap()).run();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("verified"));
}
