//! `carsim snapshot`, run as a user would.

mod common;

use std::process::Command;

#[test]
fn a_snapshot_of_the_start_grid_is_written_or_the_missing_driver_explained() {
    let out = std::env::temp_dir().join(format!("carsim-shot-{}.png", std::process::id()));
    let run = Command::new(env!("CARGO_BIN_EXE_carsim"))
        .args([
            "snapshot",
            "--track",
            "oval",
            "--size",
            "320x180",
            "-o",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    if !run.status.success()
        && err.contains("no graphics adapter")
        && std::env::var("CARSIM_REQUIRE_GPU").as_deref() != Ok("1")
    {
        assert!(
            err.contains("mesa-vulkan-drivers"),
            "the error suggests a driver: {err}"
        );
        eprintln!("SKIPPED: no graphics adapter");
        return;
    }
    assert!(run.status.success(), "{err}");
    let image = image::open(&out).unwrap();
    assert_eq!((image.width(), image.height()), (320, 180));
    std::fs::remove_file(&out).ok();
    let bad = Command::new(env!("CARGO_BIN_EXE_carsim"))
        .args(["snapshot", "--size", "wide"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&bad.stderr).contains("is not WIDTHxHEIGHT"));
}

/// Renders `file`'s frames into `frames` with the options `words`: false where no graphics
/// adapter exists (a skip, or a failure with `CARSIM_REQUIRE_GPU=1`).
fn render_frames(file: &std::path::Path, frames: &std::path::Path, words: &str) -> bool {
    let run = common::cli("render")
        .arg(file)
        .words("--out")
        .arg(frames)
        .words(words)
        .run();
    let err = String::from_utf8_lossy(&run.stderr);
    if !run.status.success()
        && err.contains("no graphics adapter")
        && std::env::var("CARSIM_REQUIRE_GPU").as_deref() != Ok("1")
    {
        eprintln!("SKIPPED: no graphics adapter");
        return false;
    }
    assert!(run.status.success(), "{err}");
    true
}

#[test]
fn the_frames_of_a_recording_are_rendered() {
    let dir = common::dir("render");
    std::fs::create_dir_all(&dir).unwrap();
    let file = std::path::PathBuf::from(common::recorded_oval_race(&dir));
    let frames = dir.join("frames");
    if !render_frames(&file, &frames, "--fps 2 --size 160x90") {
        return;
    }
    let count = std::fs::read_dir(&frames).unwrap().count();
    // Two frames per second of the recorded race (a lap of the oval takes about 48 s).
    assert!((80..140).contains(&count), "{count} frames");
    let first = image::open(frames.join("frame-00000.png")).unwrap();
    assert_eq!((first.width(), first.height()), (160, 90));
    // Rendered again into the used folder at a lower rate: only this render's frames remain,
    // and files that are not frames stay.
    std::fs::write(frames.join("notes.txt"), "mine").unwrap();
    let again = common::cli("render")
        .arg(file.to_str().unwrap())
        .words("--out")
        .arg(frames.to_str().unwrap())
        .words("--fps 1 --size 160x90")
        .run();
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    assert!(String::from_utf8_lossy(&again.stderr).contains(&format!("removed {count} frames")));
    let names: Vec<String> = std::fs::read_dir(&frames)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    let frames_now = names.iter().filter(|n| n.starts_with("frame-")).count();
    assert!(
        frames_now * 2 <= count + 2,
        "{frames_now} frames now, {count} before"
    );
    assert!(names.contains(&"notes.txt".to_owned()));
}

#[test]
fn a_render_may_begin_in_the_countdown_and_shows_its_numbers_then_go() {
    let dir = common::dir("render-countdown");
    let file = std::path::PathBuf::from(common::recorded_oval_race(&dir));
    let frames = dir.join("frames");
    if !render_frames(&file, &frames, "--from -3 --to 2 --fps 1 --size 320x180") {
        return;
    }
    // The banner's yellow, in the middle of the frame (the HUD's corners are white on grey).
    let banner = |k: usize| {
        let img = image::open(frames.join(format!("frame-{k:05}.png")))
            .unwrap()
            .to_rgb8();
        let mut mask = Vec::new();
        for y in 20..100 {
            for x in 80..240 {
                let p = img.get_pixel(x, y).0;
                mask.push(p[0] > 200 && p[1] > 160 && p[1] < 235 && p[2] < 120);
            }
        }
        mask
    };
    // Frames at -3, -2, -1, 0 and 1 s: "3", "2", "1", "GO!", then nothing.
    let shown: Vec<Vec<bool>> = (0..5).map(banner).collect();
    let lit = |m: &Vec<bool>| m.iter().filter(|&&b| b).count();
    for (k, m) in shown.iter().enumerate().take(4) {
        assert!(lit(m) > 100, "frame {k}: {} banner pixels", lit(m));
    }
    assert_eq!(lit(&shown[4]), 0, "a second after GO the banner is gone");
    assert_ne!(shown[0], shown[1], "3 and 2 look alike");
    assert_ne!(shown[2], shown[3], "1 and GO! look alike");
    // Before the countdown there is nothing to draw.
    let early = common::cli("render")
        .arg(file.to_str().unwrap())
        .words("--out")
        .arg(frames.to_str().unwrap())
        .words("--from -3.5")
        .run();
    assert_eq!(early.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&early.stderr).contains("before the countdown"));
}

fn snapshot_with(env: &[(&str, &str)]) -> std::process::Output {
    let out = std::env::temp_dir().join(format!(
        "carsim-shot-env-{}-{}.png",
        std::process::id(),
        env.len()
    ));
    let mut command = Command::new(env!("CARGO_BIN_EXE_carsim"));
    command.args(["snapshot", "--size", "160x90", "-o", out.to_str().unwrap()]);
    for (k, v) in env {
        command.env(k, v);
    }
    let run = command.output().unwrap();
    std::fs::remove_file(&out).ok();
    run
}

#[test]
fn without_any_adapter_the_snapshot_says_what_to_install() {
    // Vulkan only, and no Vulkan driver: no adapter at all.
    let run = snapshot_with(&[
        ("WGPU_BACKEND", "vulkan"),
        ("VK_ICD_FILENAMES", "/nonexistent/icd.json"),
        ("VK_DRIVER_FILES", "/nonexistent/icd.json"),
    ]);
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success(), "rendered without a driver: {err}");
    assert!(err.contains("no graphics adapter"), "{err}");
    assert!(err.contains("mesa-vulkan-drivers"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn without_vulkan_the_snapshot_falls_back_to_gl() {
    let run = snapshot_with(&[
        ("VK_ICD_FILENAMES", "/nonexistent/icd.json"),
        ("VK_DRIVER_FILES", "/nonexistent/icd.json"),
    ]);
    let err = String::from_utf8_lossy(&run.stderr);
    if !run.status.success()
        && err.contains("no graphics adapter")
        && std::env::var("CARSIM_REQUIRE_GPU").as_deref() != Ok("1")
    {
        eprintln!("SKIPPED: no GL driver either (install libegl-mesa0)");
        return;
    }
    assert!(run.status.success(), "{err}");
    // The status line (on stderr) names the adapter.
    assert!(err.contains("(Gl)"), "the GL backend drew it: {err}");
}

#[test]
fn a_render_follows_the_car_asked_for_and_refuses_one_the_recording_lacks() {
    let dir = common::dir("render-car");
    let file = std::path::PathBuf::from(common::recorded_oval_race(&dir));
    let words = "--from 20 --to 21 --fps 2 --size 320x180";
    let (player, other) = (dir.join("car-0"), dir.join("car-1"));
    if !render_frames(&file, &player, words) {
        return;
    }
    assert!(render_frames(&file, &other, &format!("{words} --car 1")));
    // The chase camera sits behind the car it follows: the player's red livery fills the
    // middle of the lower half of its frames, and not of the other car's.
    let red_share = |frames: &std::path::Path, k: usize| {
        let img = image::open(frames.join(format!("frame-{k:05}.png")))
            .unwrap()
            .to_rgb8();
        let (mut red, mut all) = (0, 0);
        for y in 95..165 {
            for x in 110..210 {
                let [r, g, b] = img.get_pixel(x, y).0.map(f64::from);
                red += usize::from(r > 110.0 && r > 2.2 * g && r > 2.2 * b);
                all += 1;
            }
        }
        red as f64 / f64::from(all)
    };
    for k in 0..2 {
        let (mine, theirs) = (red_share(&player, k), red_share(&other, k));
        assert!(
            mine > 0.05 && theirs < mine / 4.0,
            "frame {k}: red {mine:.3} behind the player, {theirs:.3} behind car 1"
        );
    }
    // The sound is heard from behind the car followed: the same length, other samples.
    let wav = |car: usize| {
        let path = dir.join(format!("car-{car}.wav"));
        let out = common::cli("render")
            .arg(&file)
            .words("--audio")
            .arg(&path)
            .words(&format!("--from 20 --to 21 --car {car}"))
            .run();
        common::ok(&out);
        std::fs::read(&path).unwrap()
    };
    let (heard_by_player, heard_by_other) = (wav(0), wav(1));
    assert_eq!(heard_by_player.len(), heard_by_other.len());
    assert!(
        heard_by_player != heard_by_other,
        "the same sound behind either car"
    );
    // A car the recording does not hold: refused before any frame is made.
    let none = dir.join("car-2");
    let out = common::cli("render")
        .arg(&file)
        .words("--out")
        .arg(&none)
        .words("--car 2")
        .run();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--car 2") && err.contains("2 cars, 0 to 1"),
        "{err}"
    );
    assert!(!none.exists());
}
