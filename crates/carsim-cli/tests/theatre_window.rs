//! The replay theatre (`carsim play --replay`) in a real window under Xvfb, driven by real key
//! events: it plays, pauses, scrubs and steps frame by frame to the recorded step, shows each
//! camera, and plays a recording cut off by a crash up to the cut and says so.
//!
//! Needs `Xvfb`, `xdotool` and ImageMagick's `import` (see `common::window`).

mod common;

use std::ffi::OsStr;
use std::path::Path;
use std::process::Child;
use std::time::Duration;

use common::window::{
    Xvfb, accent, log_of, play, report_of, share, skipped_without_tools, wait_for, window_of,
};

/// The game watching `recording`, in a home of its own under `dir`, writing its report.
fn watch(x: &Xvfb, dir: &Path, recording: &Path, report: &Path) -> Child {
    // High quality: the picture's scale does not change between two screenshots.
    let args = [
        "play",
        "--no-settings",
        "--quality",
        "high",
        "--size",
        "1280x720",
    ];
    let mut args: Vec<&OsStr> = args.iter().map(OsStr::new).collect();
    args.extend([
        OsStr::new("--replay"),
        recording.as_os_str(),
        OsStr::new("--report"),
        report.as_os_str(),
    ]);
    play(x, dir, &args)
}

/// Waits for the game's window and its first frame, and focuses it; its id.
fn focused_window(x: &Xvfb, game: &mut Child, dir: &Path) -> String {
    let id = window_of(x, game, dir);
    // The first frames take a while on a software rasteriser: wait for the sky.
    let shot = std::env::temp_dir().join(format!("carsim-theatre-wait-{}.png", std::process::id()));
    wait_for("the first frame", Duration::from_secs(120), || {
        assert!(
            game.try_wait().unwrap().is_none(),
            "carsim play exited: {}",
            log_of(dir)
        );
        share(&x.screenshot(&shot), (0, 0, 1280, 60), sky) > 0.5
    });
    let _ = std::fs::remove_file(&shot);
    assert!(x.run("xdotool", &["windowfocus", &id]).status.success());
    id
}

fn sky([r, _, b]: [u8; 3]) -> bool {
    u16::from(b) > u16::from(r) + 30
}

/// The player's red livery, lit or in shade.
fn red([r, g, b]: [u8; 3]) -> bool {
    r > 110 && f64::from(r) > 2.2 * f64::from(g) && f64::from(r) > 2.2 * f64::from(b)
}

/// Grass, seen from above.
fn green([r, g, b]: [u8; 3]) -> bool {
    let (r, g, b) = (u16::from(r), u16::from(g), u16::from(b));
    g > r + 15 && g > b + 15
}

/// The share of pixels that differ clearly between two screenshots in a rectangle.
fn changed(
    a: &image::RgbImage,
    b: &image::RgbImage,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
) -> f64 {
    let mut n = 0;
    let mut differ = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            n += 1;
            let (p, q) = (a.get_pixel(x, y).0, b.get_pixel(x, y).0);
            if p.iter().zip(q).any(|(&u, v)| u.abs_diff(v) > 24) {
                differ += 1;
            }
        }
    }
    f64::from(differ) / f64::from(n)
}

/// How far the timeline is filled: the most pixels of the accent colour in a row of the
/// bottom of the frame, as a share of the timeline's 640 points (GO's mark, 2 points wide,
/// interrupts the fill).
fn timeline_filled(img: &image::RgbImage) -> f64 {
    let most = (560..720)
        .map(|y| {
            (320..960)
                .filter(|&x| accent(img.get_pixel(x, y).0))
                .count()
        })
        .max()
        .unwrap_or(0);
    most as f64 / 640.0
}

#[test]
fn a_person_watches_a_replay_in_the_theatre_with_real_key_events() {
    if skipped_without_tools("the theatre test") {
        return;
    }
    let dir = common::dir("theatre-window");
    let recording = dir.join("race.mcap");
    let out = common::cli("race --laps 1 --opponents 3 --record")
        .arg(recording.to_str().unwrap())
        .run();
    common::ok(&out);
    let rec = carsim_telemetry::Recording::load(&recording).unwrap();
    let dt = rec.meta.dt;
    let steps = rec.states[0].len();
    let duration = steps as f64 * dt;
    let report = dir.join("report.json");
    let x = Xvfb::start();
    let log = || log_of(&dir);
    let mut game = watch(&x, &dir, &recording, &report);
    focused_window(&x, &mut game, &dir);
    // Playing: past the countdown the cars move, and the picture with them.
    std::thread::sleep(Duration::from_secs(4));
    let a = x.screenshot(&dir.join("playing-1.png"));
    std::thread::sleep(Duration::from_millis(700));
    let b = x.screenshot(&dir.join("playing-2.png"));
    let moved = changed(&a, &b, (0, 80, 1280, 540));
    assert!(
        moved > 0.05,
        "playing: only {moved:.3} of the picture changed"
    );
    assert!(
        share(&b, (1130, 16, 1264, 90), |[r, g, bl]| r > 215
            && g > 215
            && bl > 215)
            > 0.01,
        "the followed car's lap panel"
    );
    // Paused: the picture stands still.
    x.keys("key", &["space"]);
    std::thread::sleep(Duration::from_millis(500));
    let c = x.screenshot(&dir.join("paused-1.png"));
    std::thread::sleep(Duration::from_millis(700));
    let d = x.screenshot(&dir.join("paused-2.png"));
    let still = changed(&c, &d, (0, 80, 1280, 540));
    assert!(still < 0.005, "paused: {still:.3} of the picture changed");
    // To the start (the countdown, 3 s before GO), 10 s on, and one step: 7 s after GO and a
    // step. The timeline is filled that far.
    x.keys("key", &["Home", "Right", "Right", "period"]);
    std::thread::sleep(Duration::from_millis(700));
    let scrubbed = x.screenshot(&dir.join("scrubbed.png"));
    let countdown = 3.0;
    let expected = (7.0 + dt + countdown) / (duration + countdown);
    let filled = timeline_filled(&scrubbed);
    assert!(
        (filled - expected).abs() < 0.03,
        "the timeline is filled {filled:.3}, the playhead is at {expected:.3}"
    );
    // Each camera, in the order C steps through them.
    let chase = scrubbed;
    let centre = (440, 200, 840, 520);
    assert!(share(&chase, (0, 0, 1280, 60), sky) > 0.5, "chase: the sky");
    assert!(
        share(&chase, centre, red) > 0.01,
        "chase: the red car ahead of the camera"
    );
    x.keys("key", &["c"]);
    std::thread::sleep(Duration::from_millis(700));
    let bumper = x.screenshot(&dir.join("bumper.png"));
    assert!(
        share(&bumper, (0, 0, 1280, 60), sky) > 0.5,
        "bumper: the sky"
    );
    assert!(
        share(&bumper, centre, red) < 0.5 * share(&chase, centre, red),
        "bumper: the car itself is not in front of the camera"
    );
    x.keys("key", &["c"]);
    std::thread::sleep(Duration::from_millis(700));
    let top = x.screenshot(&dir.join("top.png"));
    assert!(
        share(&top, (0, 0, 1280, 60), sky) < 0.05,
        "top: no sky, the ground from above"
    );
    assert!(
        share(&top, (0, 0, 1280, 720), green) > 0.3,
        "top: the grass"
    );
    x.keys("key", &["c"]);
    std::thread::sleep(Duration::from_millis(700));
    let free = x.screenshot(&dir.join("free.png"));
    assert!(
        share(&free, (540, 260, 740, 460), red) > 0.02,
        "free: the car in the middle"
    );
    assert!(
        changed(&free, &chase, (0, 80, 1280, 540)) > 0.2,
        "free: another view than the chase camera's"
    );
    x.keys("key", &["c"]);
    std::thread::sleep(Duration::from_millis(700));
    let trackside = x.screenshot(&dir.join("trackside.png"));
    assert!(
        share(&trackside, (490, 210, 790, 510), red) > 0.02,
        "trackside: the car in the middle"
    );
    assert!(
        changed(&trackside, &free, (0, 80, 1280, 540)) > 0.2,
        "trackside: another view than the free camera's"
    );
    // Esc to the Replays menu, Esc to the main menu; Up to Quit, Enter.
    x.keys("key", &["Escape"]);
    // The menu's track is built and drawn behind it: a while in a debug build.
    let menu = dir.join("replays-menu.png");
    wait_for("the Replays menu", Duration::from_secs(60), || {
        share(&x.screenshot(&menu), (320, 150, 960, 570), accent) > 0.002
    });
    x.keys("key", &["Escape", "Up", "Return"]);
    let said = report_of(&mut game, &report, &log);
    let left = &said["replay"];
    // The step shown is the one recorded 7 s after GO and one step on.
    let step = left["step"].as_u64().unwrap();
    assert_eq!(step, (7.0 / dt).round() as u64 + 1, "{left}");
    let state = &rec.states[0][step as usize - 1];
    assert_eq!(state.step, step);
    assert!(
        (state.time - left["time"].as_f64().unwrap()).abs() < 1e-9,
        "{left}"
    );
    assert_eq!(left["paused"], true);
    assert_eq!(left["camera"], "trackside");

    // A recording cut off (as by a crash): it plays to the cut, pauses there, and says so.
    let bytes = std::fs::read(&recording).unwrap();
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 3 / 5]).unwrap();
    let cut_rec = carsim_telemetry::Recording::load(&cut).unwrap();
    assert!(cut_rec.cut_off.is_some());
    let cut_steps = cut_rec.states.iter().map(Vec::len).min().unwrap();
    let mut game = watch(&x, &dir, &cut, &report);
    focused_window(&x, &mut game, &dir);
    // To the end (where it stops), 5 s back, at 4×, play: it reaches the cut in 1.25 s.
    x.keys("key", &["End", "Left", "Up", "Up", "space"]);
    std::thread::sleep(Duration::from_secs(3));
    let end = x.screenshot(&dir.join("cut-end.png"));
    // egui's light red (255, 128, 128), blended at the letters' edges with the dark panel: no
    // car's red, whose green and blue are far lower.
    let light_red = |[r, g, b]: [u8; 3]| {
        let (r, g, b) = (u16::from(r), u16::from(g), u16::from(b));
        r > 150 && g > 60 && b > 60 && r > g + 50 && r > b + 50
    };
    let warned = share(&end, (315, 560, 965, 630), light_red);
    assert!(
        warned > 0.002,
        "the end says the recording was cut off: {warned:.4}"
    );
    let filled = timeline_filled(&end);
    assert!(
        filled > 0.99,
        "the timeline is filled to the end: {filled:.3}"
    );
    x.keys("key", &["Escape"]);
    wait_for("the Replays menu", Duration::from_secs(60), || {
        share(&x.screenshot(&menu), (320, 150, 960, 570), accent) > 0.002
    });
    x.keys("key", &["Escape", "Up", "Return"]);
    let said = report_of(&mut game, &report, &log);
    let left = &said["replay"];
    assert_eq!(left["at_end"], true, "{left}");
    assert_eq!(left["paused"], true, "{left}");
    assert!(left["cut_off"].is_string(), "{left}");
    assert_eq!(
        left["step"].as_u64().unwrap(),
        cut_rec.states[0][cut_steps - 1].step
    );
    assert!(log().contains("plays up to the cut"), "{}", log());
}
