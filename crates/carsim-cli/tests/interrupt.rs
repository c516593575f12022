//! Ctrl-C during a session served live (which runs in real time): the session stops there,
//! prints its results so far, keeps its recording up to there and exits with 130.
#![allow(unsafe_code)] // sending a signal to the child needs libc
#![cfg(unix)]

mod common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::*;

#[test]
fn ctrl_c_stops_a_live_race_and_keeps_its_recording_up_to_there() {
    let d = dir("interrupt");
    let file = d.join("cut.mcap");
    let child = Command::new(env!("CARGO_BIN_EXE_carsim"))
        .args([
            "race", "--laps", "1", "--track", "oval", "--live", "0", "--record",
        ])
        .arg(&file)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The countdown (3 s) and a second of racing, in real time.
    std::thread::sleep(Duration::from_secs(4));
    // SAFETY: kill with a live child's pid and a valid signal.
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGINT) }, 0);
    let waited = Instant::now();
    let out = child.wait_with_output().unwrap();
    assert!(
        waited.elapsed() < Duration::from_secs(5),
        "it stopped at once"
    );
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted by Ctrl-C at"), "{stderr}");
    assert!(stderr.contains("recorded up to"), "{stderr}");
    assert!(!stderr.contains("error:"), "{stderr}");
    // The standings so far: nobody has finished the lap.
    assert!(stdout.contains("DNF (0 laps)"), "{stdout}");
    // The recording is in place (no temporary file left) and verifies up to the stop.
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, ["cut.mcap"]);
    let verified = cli("replay")
        .arg(file.to_str().unwrap())
        .words("--verify --json")
        .run();
    let verdict: serde_json::Value = serde_json::from_slice(&verified.stdout).unwrap();
    assert_eq!(verdict["status"], "verified", "{verdict}");
    assert_eq!(verdict["finished"], false, "{verdict}");
    let steps = verdict["steps"].as_u64().unwrap();
    // About the second after GO (100 steps a second), not the whole race.
    assert!((50..=500).contains(&steps), "{steps} steps");
}
