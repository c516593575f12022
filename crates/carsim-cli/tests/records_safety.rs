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
    let book = carsim_race::records::Records::load(&records)
        .unwrap()
        .records;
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
    // An impostor: the same name, a stronger engine.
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
    let out = cli("trial --laps 1 --track oval -q --records")
        .arg(records.to_str().unwrap())
        .run();
    ok(&out);
    for f in &stale {
        assert!(!f.exists(), "{} is still there", f.display());
    }
    for f in &mine {
        assert!(f.exists(), "{} was not carsim's to remove", f.display());
    }
}

/// `carsim trial` killed with SIGKILL at moments spread over a whole session, from start-up to
/// the save at its end: the records file always loads, every record keeps a readable ghost at
/// least as fast, the final recording path holds nothing or a whole recording, and what a
/// killed recording left is read to its last complete chunk.
#[test]
fn sessions_killed_at_any_moment_lose_nothing_that_was_saved() {
    let dir = dir("killed-sessions");
    let records = dir.join("records.json");
    let trial = |skill: f64, record: &std::path::Path| {
        Command::new(env!("CARGO_BIN_EXE_carsim"))
            .args(["trial", "--laps", "1", "--track", "oval", "-q", "--skill"])
            .arg(skill.to_string())
            .arg("--records")
            .arg(&records)
            .arg("--record")
            .arg(record)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap()
    };
    // One whole session first, timed, so the kills can be spread over a session's length.
    let started = std::time::Instant::now();
    let status = trial(0.5, &dir.join("whole.mcap")).wait().unwrap();
    assert!(status.success());
    let whole = started.elapsed();
    let mut rng = 0x2545_f491_4f6c_dd1d_u64;
    let (mut cut, mut finished) = (0, 0);
    for k in 0..20u32 {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        // Spread over 5–250 % of a session (start-up varies), jittered, with faster drivers
        // as k grows so that the later sessions set new records and some are killed while
        // saving them.
        let fraction = 0.05 + 2.45 * (f64::from(k) + (rng % 1000) as f64 / 1000.0) / 20.0;
        let recording = dir.join(format!("killed-{k}.mcap"));
        let mut child = trial(0.55 + 0.02 * f64::from(k), &recording);
        std::thread::sleep(whole.mul_f64(fraction));
        let _ = child.kill();
        child.wait().unwrap();

        let book = carsim_race::records::Records::load(&records)
            .unwrap_or_else(|e| panic!("kill {k}: the records file does not load: {e}"))
            .records;
        for record in book.records() {
            let ghost = carsim_telemetry::ghost::ghost_path(
                &records,
                &record.track,
                &record.car,
                &record.key,
            );
            let (meta, inputs) = carsim_telemetry::ghost::read_ghost(&ghost)
                .unwrap_or_else(|e| panic!("kill {k}: the record has no readable ghost: {e}"));
            assert_eq!(meta.track, record.track, "kill {k}");
            assert!(!inputs.is_empty(), "kill {k}: an empty ghost");
        }
        if recording.exists() {
            finished += 1;
            let kept = carsim_telemetry::Recording::load(&recording)
                .unwrap_or_else(|e| panic!("kill {k}: a recording under its final name: {e}"));
            assert!(
                kept.cut_off.is_none(),
                "kill {k}: a partial recording under its final name"
            );
        }
        for entry in std::fs::read_dir(&dir).unwrap().flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with(&format!("killed-{k}.mcap.tmp-")) {
                cut += 1;
                // What the killed session had written: complete chunks are read; a file cut
                // before its first chunk is refused as such.
                match carsim_telemetry::Recording::load(&entry.path()) {
                    Ok(partial) => assert!(
                        partial.cut_off.is_some() || partial.states.iter().any(|s| !s.is_empty()),
                        "kill {k}: {name} reads as empty"
                    ),
                    Err(e) => {
                        let m = e.to_string();
                        assert!(m.contains(&name), "kill {k}: {m}");
                        assert!(m.contains("first complete chunk"), "kill {k}: {m}");
                    }
                }
            }
        }
    }
    eprintln!("{cut} sessions killed while recording, {finished} finished before the kill");
    // The next session cleans up the temporaries of the records file and the ghosts.
    let status = trial(0.5, &dir.join("last.mcap")).wait().unwrap();
    assert!(status.success());
    let ghosts = dir.join("ghosts");
    for entry in std::fs::read_dir(&ghosts).unwrap().flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        assert!(!name.contains(".tmp-"), "a stray temporary {name}");
    }
    for entry in std::fs::read_dir(&dir).unwrap().flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        assert!(
            !name.starts_with("records.json.tmp-"),
            "a stray temporary {name}"
        );
    }
}

/// Whether a missing tmpfs must fail the test instead of skipping it (CI runs as root, where
/// the mount always works).
fn mount_required() -> bool {
    std::env::var("CARSIM_REQUIRE_MOUNT").as_deref() == Ok("1")
}

/// Runs `carsim trial` with its records file (and a recording if `record`) on a fresh tmpfs
/// of `size` bytes, mounted in a private mount namespace (so no root is needed where user
/// namespaces are allowed); afterwards the tmpfs's files are copied to `out`. Returns (exit
/// code, stdout, stderr), or `None` where no tmpfs can be mounted here.
fn trial_on_a_small_disk(
    dir: &std::path::Path,
    size: u64,
    record: bool,
    out: &std::path::Path,
) -> Option<(i32, String, String)> {
    let mount = dir.join("mnt");
    std::fs::create_dir_all(&mount).unwrap();
    std::fs::create_dir_all(out).unwrap();
    // Exit 97: no tmpfs could be mounted (a reason to skip); 98: the harness itself failed
    // after the mount (never a reason to skip).
    let script = r#"mount -t tmpfs -o size="$SIZE" tmpfs "$MNT" || exit 97
"$BIN" trial --laps 1 --track oval --records "$MNT/records.json" $RECORD >"$LOG.out" 2>"$LOG.err"
echo $? >"$LOG.code" || exit 98
cp -a "$MNT/." "$OUT/" || exit 98
exit 0
"#;
    let log = dir.join(format!("log-{size}-{record}"));
    let recording = if record {
        format!("--record {}/trial.mcap", mount.display())
    } else {
        String::new()
    };
    let env = [
        ("SIZE", size.to_string()),
        ("MNT", mount.display().to_string()),
        ("BIN", env!("CARGO_BIN_EXE_carsim").to_owned()),
        ("LOG", log.display().to_string()),
        ("OUT", out.display().to_string()),
        ("RECORD", recording),
    ];
    // Root mounts directly; anyone else in a user namespace of their own.
    let root = Command::new("id").arg("-u").output().ok()?.stdout == b"0\n";
    let mut command = if root {
        let mut c = Command::new("unshare");
        c.args(["-m", "sh", "-c", script]);
        c
    } else {
        let mut c = Command::new("unshare");
        c.args(["-rm", "sh", "-c", script]);
        c
    };
    let status = match command.envs(env).status() {
        Ok(status) => status,
        Err(e) => {
            assert!(!mount_required(), "CARSIM_REQUIRE_MOUNT=1 but unshare: {e}");
            return None;
        }
    };
    match status.code() {
        Some(0) => {}
        Some(98) => panic!("{size} B: the harness failed after mounting the tmpfs"),
        _ => {
            // unshare refused (no user namespaces) or the mount was refused.
            assert!(
                !mount_required(),
                "CARSIM_REQUIRE_MOUNT=1 but no tmpfs could be mounted ({status})"
            );
            return None;
        }
    }
    let read = |ext: &str| std::fs::read_to_string(format!("{}.{ext}", log.display())).unwrap();
    Some((
        read("code").trim().parse().unwrap(),
        read("out"),
        read("err"),
    ))
}

#[test]
fn a_full_disk_loses_neither_the_results_nor_what_was_saved() {
    let dir = dir("full-disk");
    // The trial's recording is about 1.5 MB and its ghost 0.4 MB: the disk fills while
    // recording, while writing the ghost beside a recording, while writing the ghost alone
    // (without --record), around the ghost's size (the records file's save fails once the
    // ghost fits), and never on 8 MiB.
    let mut runs: Vec<(u64, bool)> = vec![(24 << 10, true), (1600 << 10, true), (200 << 10, false)];
    runs.extend((396..=424).step_by(4).map(|k| (k << 10, false)));
    runs.push((8 << 20, true));
    let mut failed = 0;
    for &(size, record) in &runs {
        let out = dir.join(format!("disk-{size}-{record}"));
        let Some((code, stdout, stderr)) = trial_on_a_small_disk(&dir, size, record, &out) else {
            // Written to the stream itself, past the test harness's capture, so it is seen.
            use std::io::Write;
            let _ = writeln!(
                std::io::stderr(),
                "SKIPPED a_full_disk_loses_neither_the_results_nor_what_was_saved: no tmpfs can \
                 be mounted here (neither as root nor in a user namespace)"
            );
            return;
        };
        // The lap is always reported.
        assert!(
            stdout.contains("  best "),
            "{size} B: no results printed: {stdout} / {stderr}"
        );
        if code == 0 {
            // It all fitted: then it is all there.
            assert!(!stderr.contains("error"), "{size} B: {stderr}");
            assert!(
                out.join("records.json").exists(),
                "{size} B: no records file"
            );
            assert!(
                !record || out.join("trial.mcap").exists(),
                "{size} B: no recording"
            );
        } else {
            failed += 1;
            assert_eq!(code, 1, "{size} B: {stderr}");
            assert!(
                stderr.contains("No space left on device (os error 28)\n")
                    && !stderr.contains("(os error 28): No space")
                    && stderr.contains("/mnt/"),
                "{size} B: the error names neither the file nor the problem: {stderr}"
            );
            // What it says was saved was saved.
            if stdout.contains("saved to") {
                assert!(out.join("records.json").exists(), "{size} B: {stdout}");
            }
            if stderr.contains("recorded to") {
                assert!(out.join("trial.mcap").exists(), "{size} B: {stderr}");
            }
        }
        // Nothing half-written is left, and what was saved is whole.
        let mut names = Vec::new();
        for sub in ["", "ghosts"] {
            if let Ok(entries) = std::fs::read_dir(out.join(sub)) {
                names.extend(
                    entries
                        .flatten()
                        .map(|e| e.file_name().to_string_lossy().into_owned()),
                );
            }
        }
        assert!(
            names.iter().all(|n| !n.contains(".tmp-")),
            "{size} B: temporaries left: {names:?}"
        );
        if out.join("trial.mcap").exists() {
            let r = carsim_telemetry::Recording::load(&out.join("trial.mcap")).unwrap();
            assert!(
                r.cut_off.is_none(),
                "{size} B: a partial recording under its name"
            );
        }
        if out.join("records.json").exists() {
            let book = carsim_race::records::Records::load(&out.join("records.json"))
                .unwrap()
                .records;
            for r in book.records() {
                let ghost = carsim_telemetry::ghost::ghost_path(
                    &out.join("records.json"),
                    &r.track,
                    &r.car,
                    &r.key,
                );
                carsim_telemetry::ghost::read_ghost(&ghost)
                    .unwrap_or_else(|e| panic!("{size} B: a record without its ghost: {e}"));
            }
        }
    }
    assert!(failed >= 3, "only {failed} runs found the disk full");
    assert!(
        dir.join(format!("disk-{}-true/trial.mcap", 8 << 20))
            .exists(),
        "8 MiB is room for everything"
    );
}
