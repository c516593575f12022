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
