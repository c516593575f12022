//! The command line behaves as cargo's does: a closed pipe ends quietly, user errors are one
//! line without a backtrace, exit codes say what went wrong, status lines go to stderr and
//! `--quiet` silences them, `-V` names the program.

mod common;

use std::process::{Command, Stdio};

use common::*;

/// Records a one-lap race with `opponents` AI cars to `dir/race.mcap`; returns its path.
fn recorded_race(dir: &std::path::Path, opponents: u8) -> String {
    let rec = dir.join("race.mcap").to_str().unwrap().to_owned();
    let opponents = opponents.to_string();
    ok(&cli("race --laps 1 --opponents")
        .arg(&opponents)
        .words("--record")
        .arg(&rec)
        .words("-q")
        .run());
    rec
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_closed_pipe_ends_the_program_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_carsim"))
        .args(["race", "--laps", "1", "--opponents", "1", "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The reader goes away before carsim writes its results (as `| head -0` would).
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let said = stderr(&out);
    assert!(!said.contains("panicked"), "{said}");
    assert!(!said.contains("Broken pipe"), "{said}");
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        assert!(
            out.status.success() || out.status.signal() == Some(libc::SIGPIPE),
            "{:?}",
            out.status
        );
    }
}

#[test]
fn user_errors_are_one_line_without_a_backtrace_even_with_rust_backtrace() {
    let out = Command::new(env!("CARGO_BIN_EXE_carsim"))
        .args(["race", "--track", "moon"])
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap();
    let said = stderr(&out);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(said.lines().count(), 1, "{said}");
    assert!(
        said.starts_with("error: ") && said.contains("moon"),
        "{said}"
    );
    assert!(!said.to_lowercase().contains("backtrace"), "{said}");
}

#[test]
fn usage_mistakes_exit_with_2_as_clap_errors_do() {
    for args in [
        &["race", "--skill", "2"][..],
        &["race", "--opponents", "9"],
        &["race", "--dt", "0"],
        &["race", "--player", "script"],
        &["race", "--player", "autopilot", "--script", "drive.csv"],
        &["snapshot", "--size", "0x0"],
        &["render", "nowhere.mcap", "--out", "frames", "--fps", "0"],
        &["no-such-command"],
    ] {
        let out = carsim(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains("error"), "{args:?}");
    }
}

#[test]
fn a_script_alone_means_the_script_drives() {
    let dir = dir("script-alone");
    let script = dir.join("drive.csv");
    std::fs::write(&script, "time,throttle,brake,steer\n0,1,0,0\n").unwrap();
    let out = cli("race --laps 1 --opponents 0 --script")
        .arg(script.to_str().unwrap())
        .words("--json")
        .run();
    let json: serde_json::Value = serde_json::from_str(&ok(&out)).unwrap();
    assert_eq!(json["rows"].as_array().unwrap().len(), 1);
}

#[test]
fn the_version_names_the_program() {
    let out = carsim(&["-V"]);
    assert_eq!(ok(&out), format!("carsim {}\n", env!("CARGO_PKG_VERSION")));
}

#[test]
fn status_lines_go_to_stderr_and_quiet_silences_them() {
    let dir = dir("quiet");
    let rec = dir.join("race.mcap");
    let rec = rec.to_str().unwrap();
    let loud = cli("race --laps 1 --opponents 1 --record").arg(rec).run();
    let table = ok(&loud);
    assert!(table.contains("Player"), "results on stdout: {table}");
    assert!(!table.contains("recorded to"), "{table}");
    assert!(stderr(&loud).contains("recorded to"), "{}", stderr(&loud));
    let quiet = cli("race --laps 1 --opponents 1 --record")
        .arg(rec)
        .words("--force --quiet")
        .run();
    assert!(ok(&quiet).contains("Player"));
    assert_eq!(stderr(&quiet), "");
    // `plot` says what it wrote on stderr; its stdout stays empty for pipes.
    let png = dir.join("p.png");
    let plotted = cli("plot")
        .arg(rec)
        .words("-o")
        .arg(png.to_str().unwrap())
        .run();
    assert_eq!(ok(&plotted), "");
    assert!(stderr(&plotted).contains("plotted"), "{}", stderr(&plotted));
}

/// A recording whose metadata say physics version 3: `replay --verify` exits with 3, not 1.
#[test]
fn a_recording_of_another_physics_version_exits_with_3() {
    use carsim_core::CarParams;
    use carsim_race::{Race, RaceConfig};
    use carsim_telemetry::{Recorder, RecordingMeta};

    let dir = dir("other-physics");
    let path = dir.join("old.mcap");
    let (track, text) = carsim_world::load_track("oval").unwrap();
    let params = CarParams::boxster_s();
    let config = RaceConfig::default().with_laps(1).with_opponents(0);
    let mut race = Race::new(track, params.clone(), config.clone()).unwrap();
    let car_text = params.to_toml_string();
    let mut meta = RecordingMeta::new("race", "oval", &text, &params, &car_text, &config);
    meta.physics_version = carsim_race::PHYSICS_VERSION - 1;
    let file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    let mut recorder = Recorder::new(
        file,
        "old.mcap",
        &meta,
        &text,
        &car_text,
        &race,
        carsim_telemetry::RecordFormat::Protobuf,
    )
    .unwrap();
    for _ in 0..400 {
        race.step();
        recorder.record(&race).unwrap();
    }
    let mut file = recorder.stop(&race).unwrap();
    std::io::Write::flush(&mut file).unwrap();
    drop(file);
    let out = cli("replay")
        .arg(path.to_str().unwrap())
        .words("--verify")
        .run();
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    assert!(stderr(&out).contains("physics version"), "{}", stderr(&out));
}

#[test]
fn headless_rendering_prints_no_stray_lines_without_a_runtime_dir() {
    let dir = dir("no-runtime-dir");
    let shot = dir.join("shot.png");
    let out = Command::new(env!("CARGO_BIN_EXE_carsim"))
        .args(["snapshot", "--size", "64x48", "-o", shot.to_str().unwrap()])
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    if !out.status.success() && stderr(&out).contains("adapter") {
        assert!(
            std::env::var("CARSIM_REQUIRE_GPU").as_deref() != Ok("1"),
            "CARSIM_REQUIRE_GPU=1 but no adapter: {}",
            stderr(&out)
        );
        eprintln!("SKIPPED: no graphics adapter");
        return;
    }
    assert!(out.status.success(), "{}", stderr(&out));
    let said = stderr(&out);
    assert!(!said.contains("XDG_RUNTIME_DIR"), "{said}");
    assert_eq!(said.lines().count(), 1, "only the status line: {said}");
}

#[test]
fn plot_names_the_recording_and_its_cars_when_the_car_is_not_there() {
    let dir = dir("plot-car");
    let rec = recorded_race(&dir, 1);
    let rec = rec.as_str();
    let png = dir.join("p.png");
    let out = cli("plot")
        .arg(rec)
        .words("--car 9 -o")
        .arg(png.to_str().unwrap())
        .run();
    assert_eq!(out.status.code(), Some(2));
    let said = stderr(&out);
    assert!(said.contains("race.mcap has cars 0 to 1"), "{said}");
    assert!(
        !said.contains("p.png"),
        "the message is about the recording: {said}"
    );
    let out = cli("plot")
        .arg(rec)
        .words("-o")
        .arg(dir.join("plot").to_str().unwrap())
        .run();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("must end in .png"),
        "{}",
        stderr(&out)
    );
    assert!(!png.exists());
}

#[test]
fn replay_prints_flat_json_with_and_without_verify() {
    let dir = dir("replay-json");
    let rec = recorded_race(&dir, 1);
    let rec = rec.as_str();
    let summary: serde_json::Value =
        serde_json::from_str(&ok(&cli("replay").arg(rec).words("--json").run())).unwrap();
    assert_eq!(summary["cars"], 2);
    assert_eq!(summary["mode"], "race");
    assert_eq!(summary["physics_version"], carsim_race::PHYSICS_VERSION);
    let verdict: serde_json::Value =
        serde_json::from_str(&ok(&cli("replay").arg(rec).words("--verify --json").run())).unwrap();
    assert_eq!(verdict["status"], "verified");
    assert_eq!(verdict["cars"], 2);
    assert_eq!(verdict["finished"], true);
    assert_eq!(
        verdict["steps"], summary["steps"],
        "every recorded step (they start at GO)"
    );
}

#[test]
fn a_track_named_with_escape_sequences_is_printed_escaped() {
    let dir = dir("ansi-name");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/tracks/oval.toml"
    ))
    .unwrap();
    let evil = text.replace("name = \"Oval\"", "name = \"Oval\\u001b[2J\\rGotcha\"");
    assert_ne!(evil, text);
    let track = dir.join("evil.toml");
    std::fs::write(&track, evil).unwrap();
    let out = cli("race --laps 1 --opponents 0 --track")
        .arg(track.to_str().unwrap())
        .run();
    let table = ok(&out);
    assert!(
        !table.contains('\u{1b}') && !table.contains('\r'),
        "{table:?}"
    );
    assert!(table.contains("Oval\\u{1b}[2J\\rGotcha"), "{table}");
}

fn data_home_run(data: &std::path::Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_carsim"))
        .args(args)
        .env("XDG_DATA_HOME", data)
        .output()
        .unwrap()
}

#[test]
fn a_recording_never_replaces_an_input_or_a_foreign_file() {
    let dir = dir("record-safety");
    let track = dir.join("mine.toml");
    let oval = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/tracks/oval.toml"
    ))
    .unwrap();
    std::fs::write(&track, &oval).unwrap();
    let t = track.to_str().unwrap();
    // The track of the same command.
    let out = cli("race --laps 1 --opponents 0 --track")
        .arg(t)
        .words("--record")
        .arg(t)
        .run();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("input of this command"),
        "{}",
        stderr(&out)
    );
    assert_eq!(std::fs::read_to_string(&track).unwrap(), oval);
    // The records file of the same trial, also spelled another way.
    let records = dir.join("records.json");
    let r = records.to_str().unwrap();
    ok(&cli("trial --laps 1 --track oval --records")
        .arg(r)
        .words("-q")
        .run());
    let kept = std::fs::read(&records).unwrap();
    let other_spelling = format!("{}/./records.json", dir.display());
    let out = cli("trial --laps 1 --track oval --records")
        .arg(r)
        .words("--record")
        .arg(&other_spelling)
        .run();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(std::fs::read(&records).unwrap(), kept);
    // A file that is not a recording: refused, and not replaced even with --force.
    let notes = dir.join("notes.mcap");
    std::fs::write(&notes, "my notes").unwrap();
    let n = notes.to_str().unwrap();
    for force in [&[][..], &["--force"]] {
        let mut args = vec!["race", "--laps", "1", "--opponents", "0", "--record", n];
        args.extend_from_slice(force);
        let out = carsim(&args);
        assert_eq!(out.status.code(), Some(2), "{force:?}");
        assert!(
            stderr(&out).contains("is not a carsim recording"),
            "{}",
            stderr(&out)
        );
        assert_eq!(std::fs::read_to_string(&notes).unwrap(), "my notes");
    }
    // A recording replaces a recording only with --force; without, the message names a free
    // name beside it.
    let recording = dir.join("kept.mcap");
    let k = recording.to_str().unwrap();
    ok(&cli("race --laps 1 --opponents 0 --record")
        .arg(k)
        .words("-q")
        .run());
    let first = std::fs::read(&recording).unwrap();
    let out = cli("race --laps 1 --opponents 0 --seed 2 --record")
        .arg(k)
        .run();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("add --force") && stderr(&out).contains("kept-2.mcap"),
        "{}",
        stderr(&out)
    );
    assert_eq!(std::fs::read(&recording).unwrap(), first);
    ok(&cli("race --laps 1 --opponents 0 --seed 2 --record")
        .arg(k)
        .words("--force -q")
        .run());
    assert_ne!(std::fs::read(&recording).unwrap(), first);
    // Not a regular file.
    let out = cli("race --laps 1 --opponents 0 --record /dev/null").run();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    // Default names never replace an earlier recording.
    let data = dir.join("data");
    for _ in 0..2 {
        let out = data_home_run(
            &data,
            &["race", "--laps", "1", "--opponents", "0", "--record"],
        );
        assert!(out.status.success(), "{}", stderr(&out));
    }
    let mut names: Vec<String> = std::fs::read_dir(data.join("carsim/recordings"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "race-hill-circuit-seed1-2.mcap",
            "race-hill-circuit-seed1.mcap"
        ]
    );
    // No temporary files left anywhere.
    let stray: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(stray.is_empty(), "{stray:?}");
}

#[test]
fn a_records_file_that_cannot_be_saved_loses_no_lap_times() {
    let dir = dir("records-unsaved");
    let blocker = dir.join("not-a-folder");
    std::fs::write(&blocker, "a file").unwrap();
    let records = blocker.join("records.json");
    let out = cli("trial --laps 1 --track oval --records")
        .arg(records.to_str().unwrap())
        .run();
    assert_eq!(out.status.code(), Some(1));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        table.contains("lap  1") && table.contains("best"),
        "the laps are printed: {table}"
    );
    assert!(!table.contains("saved"), "{table}");
    let said = stderr(&out);
    assert!(
        said.contains("the lap times above stand, but the record could not be saved"),
        "{said}"
    );
}

/// Devices, FIFOs and junk as inputs: refused at once with the file named, never read until
/// memory runs out, never waited on.
#[test]
fn devices_fifos_and_junk_are_refused_without_reading_them() {
    let dir = dir("hostile-inputs");
    let fifo = dir.join("fifo");
    let made = Command::new("mkfifo").arg(&fifo).status();
    let junk = dir.join("junk.mcap");
    std::fs::write(&junk, vec![7u8; 3 << 20]).unwrap();
    let mut cases: Vec<Vec<String>> = vec![
        vec!["race".into(), "--car".into(), "/dev/zero".into()],
        vec!["race".into(), "--script".into(), "/dev/zero".into()],
        vec!["race".into(), "--track".into(), "/dev/zero".into()],
        vec!["replay".into(), "/dev/zero".into()],
        vec!["replay".into(), junk.display().to_string()],
    ];
    if made.is_ok_and(|s| s.success()) {
        let f = fifo.display().to_string();
        cases.push(vec!["race".into(), "--track".into(), f.clone()]);
        cases.push(vec!["race".into(), "--car".into(), f.clone()]);
        cases.push(vec!["replay".into(), f]);
    }
    for args in cases {
        let mut child = Command::new(env!("CARGO_BIN_EXE_carsim"))
            .args(&args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let started = std::time::Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if started.elapsed() > std::time::Duration::from_secs(20) {
                let _ = child.kill();
                panic!("{args:?} hangs");
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        let mut said = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut said).unwrap();
        assert_eq!(status.code(), Some(1), "{args:?}: {said}");
        let named = args.last().unwrap();
        assert!(said.contains(named.as_str()), "{args:?}: {said}");
        assert!(
            said.contains("not a regular file") || said.contains("not an MCAP recording"),
            "{args:?}: {said}"
        );
    }
}

#[test]
fn results_export_as_csv() {
    let out = cli("race --laps 2 --opponents 2 --csv").run();
    let text = ok(&out);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "position,driver,finished,total_s,best_lap_s,gap_s,laps,resets,lap1_s,lap2_s"
    );
    assert_eq!(lines.len(), 4, "a header and three cars: {text}");
    for (k, line) in lines[1..].iter().enumerate() {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields.len(), 10, "{line}");
        assert_eq!(fields[0], (k + 1).to_string());
        let total: f64 = fields[3].parse().unwrap();
        let laps: f64 = fields[8].parse::<f64>().unwrap() + fields[9].parse::<f64>().unwrap();
        // The total includes the run from the grid to the line, before the first lap.
        assert!(total >= laps && total < laps + 5.0, "{line}");
    }
    assert_eq!(cli("race --csv --json").run().status.code(), Some(2));
}

#[test]
fn a_plot_is_written_whole_or_not_at_all() {
    let dir = dir("plot-atomic");
    let rec = recorded_race(&dir, 0);
    let rec = rec.as_str();
    let png = dir.join("p.png");
    ok(&cli("plot")
        .arg(rec)
        .words("-o")
        .arg(png.to_str().unwrap())
        .words("-q")
        .run());
    assert!(image::open(&png).is_ok());
    // Into a folder that does not exist: an error, and nothing left behind.
    let nowhere = dir.join("missing").join("p.png");
    let out = cli("plot")
        .arg(rec)
        .words("-o")
        .arg(nowhere.to_str().unwrap())
        .run();
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert!(names.iter().all(|n| !n.contains(".tmp-")), "{names:?}");
}
