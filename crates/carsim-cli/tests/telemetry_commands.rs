//! `--record`, `replay --verify`, `plot` and `trial --ghost`, run as a user would.

mod common;

use common::*;

#[test]
fn a_recorded_race_verifies_plots_and_a_broken_one_is_refused() {
    let d = dir("record");
    let file = d.join("race.mcap");
    let file_s = file.to_str().unwrap();
    ok(&cli("race --laps 1 --track oval --record").arg(file_s).run());
    let summary = ok(&carsim(&["replay", file_s]));
    assert!(
        summary.contains("race on Oval") && summary.contains("4 cars"),
        "{summary}"
    );
    let verified = ok(&cli("replay").arg(file_s).words("--verify").run());
    assert!(verified.contains("verified"), "{verified}");
    let png = d.join("plot.png");
    ok(&cli("plot")
        .arg(file_s)
        .words("-o")
        .arg(png.to_str().unwrap())
        .words("--car 2")
        .run());
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    // A copy cut off as by a crash is read up to the cut, with a warning: it verifies that
    // far and plots.
    let bytes = std::fs::read(&file).unwrap();
    let cut = d.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 3]).unwrap();
    let cut_s = cut.to_str().unwrap();
    let out = cli("replay").arg(cut_s).words("--verify").run();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("warning: ") && err.contains("cut.mcap") && err.contains("cut off"),
        "{err}"
    );
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(said.contains("verified up to the cut"), "{said}");
    ok(&cli("plot")
        .arg(cut_s)
        .words("-o")
        .arg(png.to_str().unwrap())
        .words("--force")
        .run());
    // One cut before its first chunk holds nothing to read: refused, with the file named.
    std::fs::write(&cut, &bytes[..200]).unwrap();
    let out = cli("replay").arg(cut_s).words("--verify").run();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("cut.mcap") && err.contains("truncated"),
        "{err}"
    );
}

#[test]
fn a_time_trial_keeps_its_best_lap_as_a_ghost_to_race_against() {
    let d = dir("ghost");
    let records = d.join("records.json");
    let records_s = records.to_str().unwrap();
    let out = cli("trial --laps 1 --track oval --records")
        .arg(records_s)
        .words("--ghost")
        .run();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("no ghost yet"));
    let first: serde_json::Value = serde_json::from_str(&ok(&cli(
        "trial --json --laps 2 --skill 0.6 --track oval --records",
    )
    .arg(records_s)
    .run()))
    .unwrap();
    assert_eq!(first["new_record"], true);
    let ghost_file = first["ghost_file"].as_str().unwrap().to_owned();
    assert!(std::path::Path::new(&ghost_file).exists());
    // The same driver against the ghost: the ghost drives the recorded inputs, so its best lap
    // is the recorded best lap to the last bit.
    let args = [
        "trial",
        "--json",
        "--laps",
        "2",
        "--skill",
        "0.6",
        "--track",
        "oval",
        "--records",
        records_s,
        "--ghost",
    ];
    let second: serde_json::Value = serde_json::from_str(&ok(&carsim(&args))).unwrap();
    assert_eq!(second["ghost_best_lap"], first["best_lap"]["time"]);
    assert_eq!(second["new_record"], false);
    // The ghost file is described as a ghost, not as an empty or broken recording.
    let said = ok(&carsim(&["replay", &ghost_file]));
    assert!(
        said.contains("the ghost of") && !said.contains(" 0 steps"),
        "{said}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&ok(&cli("replay").arg(&ghost_file).words("--json").run())).unwrap();
    assert_eq!(summary["ghost"], true);
    assert!(summary["steps"].as_u64().unwrap() > 1000, "{summary}");
    let out = cli("replay").arg(&ghost_file).words("--verify").run();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        err.contains("this is a ghost") && !err.contains("corrupt"),
        "{err}"
    );
}

#[test]
fn two_laps_compare_in_one_png_and_a_lap_not_driven_is_named() {
    let d = dir("compare");
    let file = d.join("duel.mcap");
    let file_s = file.to_str().unwrap();
    ok(&cli("race --laps 2 --track oval --opponents 1 --record")
        .arg(file_s)
        .run());
    let png = d.join("duel.png");
    let png_s = png.to_str().unwrap();
    // The player's fastest lap against Blue's second.
    let said = ok(&cli("compare")
        .arg(file_s)
        .arg(format!("{file_s}:1:2"))
        .words("-o")
        .arg(png_s)
        .run());
    let _ = said;
    let image = image::open(&png).unwrap().to_rgb8();
    // Both laps' colours are drawn: red for the first, blue for the second.
    let count = |want: [u8; 3]| image.pixels().filter(|p| p.0 == want).count();
    assert!(count([210, 40, 30]) > 2000, "the red lap is missing");
    assert!(count([30, 80, 210]) > 2000, "the blue lap is missing");
    // A lap that was not driven, and a car that was not there, are named with what there is.
    let out = cli("compare")
        .arg(file_s)
        .arg(format!("{file_s}:1:3"))
        .words("-o")
        .arg(png_s)
        .words("--force")
        .run();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("car 1 completed laps 1 to 2") && err.contains("there is no lap 3"),
        "{err}"
    );
    let out = cli("compare")
        .arg(file_s)
        .arg(format!("{file_s}:5"))
        .words("-o")
        .arg(png_s)
        .words("--force")
        .run();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("has cars 0 to 1"), "{err}");
}

#[test]
fn a_ghost_of_another_track_is_raced_with_a_warning() {
    let d = dir("ghost-mismatch");
    let records = d.join("records.json");
    let records_s = records.to_str().unwrap();
    let ghost_of = |track: &str| -> String {
        let json: serde_json::Value =
            serde_json::from_str(&ok(&cli("trial --json --laps 1 --track")
                .arg(track)
                .words("--records")
                .arg(records_s)
                .run()))
            .unwrap();
        json["ghost_file"].as_str().unwrap().to_owned()
    };
    let oval = ghost_of("oval");
    let figure8 = ghost_of("figure8");
    // The oval's own ghost is raced without a word.
    let out = cli("trial --laps 1 --track oval --records")
        .arg(records_s)
        .words("--ghost")
        .run();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"));
    // The figure eight's ghost put in its place: raced, with a warning naming the file.
    std::fs::copy(&figure8, &oval).unwrap();
    let out = cli("trial --laps 1 --track oval --records")
        .arg(records_s)
        .words("--ghost")
        .run();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning: ") && err.contains("another version of the track or car"),
        "{err}"
    );
}
