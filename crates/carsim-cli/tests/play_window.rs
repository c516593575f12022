//! `carsim play` end to end in a real window: Xvfb, Mesa's software Vulkan, real X key events
//! from xdotool (menu navigation, then throttle and steering), a screenshot of the window
//! checked for the track and the HUD, the session's recording verified, and Esc → Quit
//! exiting with status 0. With no display at all, a clear message naming the headless
//! commands.
//!
//! Needs `Xvfb`, `xdotool` and ImageMagick's `import`; `.ci/run` installs them and sets
//! `CARSIM_REQUIRE_WINDOW=1`, which turns their absence into a failure instead of a skip.

mod common;

use std::ffi::OsStr;
use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

use common::window::{
    Xvfb, accent, darkened_edge, log_of, play, report_of, share, skipped_without_tools, wait_for,
    window_of,
};

#[test]
fn a_person_drives_a_race_in_the_window_with_real_key_events() {
    if skipped_without_tools("the window test") {
        return;
    }
    let dir = common::dir("play-window");
    let data = dir.join("data");
    let report = dir.join("report.json");
    let x = Xvfb::start();
    let args = ["play", "--size", "1280x720", "--report"].map(OsStr::new);
    let mut game = play(&x, &dir, &[&args[..], &[report.as_os_str()]].concat());
    let log = || log_of(&dir);
    let shot = dir.join("shot.png");
    // The main menu over the orbiting track, its first item highlighted.
    let window = window_of(&x, &mut game, &dir);
    wait_for("the menu", Duration::from_secs(120), || {
        assert!(
            game.try_wait().unwrap().is_none(),
            "carsim play exited: {}",
            log()
        );
        share(&x.screenshot(&shot), (320, 150, 960, 570), accent) > 0.002
    });
    let menu = x.screenshot(&dir.join("menu.png"));
    assert!(
        share(&menu, (0, 0, 1280, 80), |[r, _, b]| u16::from(b)
            > u16::from(r) + 30)
            > 0.5,
        "sky behind the menu"
    );
    assert!(x.run("xdotool", &["windowfocus", &window]).status.success());
    // Race → its page; down to Start; Enter.
    x.keys("key", &["Return", "Down", "Down", "Down", "Down", "Return"]);
    // The 3-2-1 countdown, then throttle for four seconds with a second of steering left.
    std::thread::sleep(Duration::from_millis(3_500));
    x.keys("keydown", &["w"]);
    std::thread::sleep(Duration::from_secs(3));
    x.keys("keydown", &["a"]);
    std::thread::sleep(Duration::from_secs(1));
    x.keys("keyup", &["a"]);
    let racing = x.screenshot(&dir.join("racing.png"));
    x.keys("keyup", &["w"]);
    // The road (grey asphalt) fills the lower middle; the sky the top.
    let asphalt = |[r, g, b]: [u8; 3]| {
        let (lo, hi) = (r.min(g).min(b), r.max(g).max(b));
        hi - lo < 14 && (30..110).contains(&lo)
    };
    let road = share(&racing, (340, 450, 940, 700), asphalt);
    assert!(
        road > 0.35,
        "the road in the lower middle: {road:.2} of pixels"
    );
    assert!(
        share(&racing, (0, 0, 1280, 60), |[r, _, b]| u16::from(b)
            > u16::from(r) + 30)
            > 0.5,
        "the sky"
    );
    // The HUD: the instrument panel bottom left (dark, with white text), the race panel top right.
    let white = |[r, g, b]: [u8; 3]| r > 215 && g > 215 && b > 215;
    // The panel is a translucent dark plate from (16, 563) to (260, 704): just inside its
    // edges the scene is far darker than just outside, whatever lies there. (Counting
    // near-black pixels in its box failed when the car drove by the grass, under the plate
    // (26, 46, 27); comparing its box with the box beside failed when the plate lay over the
    // light wall and asphalt beside it.)
    let instruments = (16, 560, 250, 700);
    let edges: Vec<_> = (30..240)
        .step_by(3)
        .map(|x| ((x, 568), (x, 556)))
        .chain((575..695).step_by(3).map(|y| ((20, y), (10, y))))
        .collect();
    let darkened = darkened_edge(&racing, &edges);
    assert!(
        darkened > 0.8,
        "the instrument panel: only {darkened:.2} of its edge darkens the scene"
    );
    assert!(
        share(&racing, instruments, white) > 0.01,
        "its speed and rpm"
    );
    assert!(
        share(&racing, (1130, 16, 1264, 90), white) > 0.02,
        "lap and position top right"
    );
    // Resizing, down to a 1×1 window (X's nearest to minimised), neither crashes the game nor
    // stops it drawing: at 640×400 the sky is still at the top of the smaller window.
    for (w, h) in [("1", "1"), ("640", "400")] {
        assert!(
            x.run("xdotool", &["windowsize", &window, w, h])
                .status
                .success()
        );
        std::thread::sleep(Duration::from_millis(1_500));
        assert!(
            game.try_wait().unwrap().is_none(),
            "resized to {w}×{h}: {}",
            log()
        );
    }
    let small = x.screenshot(&dir.join("resized.png"));
    assert!(
        share(&small, (0, 0, 640, 30), |[r, _, b]| u16::from(b)
            > u16::from(r) + 30)
            > 0.5,
        "the sky in the resized window"
    );
    assert!(
        x.run("xdotool", &["windowsize", &window, "1280", "720"])
            .status
            .success()
    );
    std::thread::sleep(Duration::from_millis(1_000));
    // Esc pauses; down to Quit; Enter: the game ends with status 0.
    x.keys("key", &["Escape"]);
    std::thread::sleep(Duration::from_millis(500));
    let paused = x.screenshot(&dir.join("paused.png"));
    assert!(
        share(&paused, (320, 150, 960, 570), accent) > 0.002,
        "the pause menu"
    );
    x.keys("key", &["Down", "Down", "Down", "Return"]);
    // What the game did: one race, the car driven, recorded in the user's data directory.
    let report = report_of(&mut game, &report, &log);
    let sessions = report["sessions"].as_array().unwrap();
    assert_eq!(sessions.len(), 1, "{report}");
    // The frame times while racing, as a distribution.
    let times = &report["racing_frame_times"];
    let ms = |key: &str| times[key].as_f64().unwrap_or(f64::NAN);
    assert!(
        ms("median_ms") > 0.0
            && ms("median_ms") <= ms("p95_ms")
            && ms("p95_ms") <= ms("p99_ms")
            && ms("p99_ms") <= ms("longest_ms") + 0.1,
        "{times}"
    );
    // Quality auto (the default): where the racing frames were slower than 30 a second, it
    // lowered the quality: the motion blur off (its first step) or the scale below full.
    assert_eq!(report["quality"], "auto", "{report}");
    if ms("median_ms") > 34.0 && report["racing_frames"].as_u64().unwrap_or(0) >= 60 {
        let lowest = report["lowest_render_scale"].as_f64().unwrap();
        let blur = report["motion_blur"].as_bool().unwrap();
        assert!(
            lowest < 1.0 || !blur,
            "frames of {} ms, yet the scale stayed at {lowest} with the blur on",
            ms("median_ms")
        );
    }
    assert_eq!(sessions[0]["mode"], "race");
    let distance = sessions[0]["distance"].as_f64().unwrap();
    assert!(distance > 15.0, "the car moved: {distance} m");
    let recording = PathBuf::from(sessions[0]["recording"].as_str().unwrap());
    assert!(
        recording.starts_with(data.join("carsim").join("recordings")),
        "{recording:?}"
    );
    // The keys reached the physics: full throttle, and steering left for a while.
    let rec = carsim_telemetry::Recording::load(&recording).unwrap();
    let inputs = rec.inputs[0]
        .as_ref()
        .expect("the player's inputs are recorded");
    assert!(inputs.iter().any(|i| i.controls.throttle == 1.0));
    assert!(inputs.iter().filter(|i| i.controls.steer > 0.5).count() > 20);
    // And it re-simulates bit for bit.
    let out = common::cli("replay")
        .arg(recording.to_str().unwrap())
        .words("--verify")
        .run();
    let said = common::ok(&out);
    assert!(said.contains("verified"), "{said}");
}

#[test]
fn with_no_display_play_says_so_and_names_the_headless_commands() {
    let out = Command::new(env!("CARGO_BIN_EXE_carsim"))
        .args(["play"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("display"), "{err}");
    assert!(
        err.contains("carsim race") && err.contains("carsim trial"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}
