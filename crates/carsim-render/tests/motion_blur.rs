//! The motion blur: a still scene is drawn exactly as without it, the smear grows with the
//! camera's speed and lies along the motion (the followed car stays sharp), a car's own motion
//! is blurred too, a jump is not, and the HUD never is.
//!
//! Without a graphics adapter these tests skip with a message, unless CARSIM_REQUIRE_GPU=1
//! (set by `.ci/run`), when a missing adapter fails.

use carsim_core::CarParams;
use carsim_render::{CameraKind, CarView, Hud, HudMode, RenderError, Renderer};
use carsim_world::{Pose3, TrackStatics};
use image::RgbaImage;
use nalgebra::Vector3;

const SIZE: (u32, u32) = (320, 180);

fn oval() -> std::sync::Arc<TrackStatics> {
    TrackStatics::new(carsim_world::bundled_track("oval").unwrap())
}

fn renderer(statics: &std::sync::Arc<TrackStatics>) -> Option<Renderer> {
    match Renderer::new(statics) {
        Ok(r) => Some(r),
        Err(RenderError::NoAdapter(why))
            if std::env::var("CARSIM_REQUIRE_GPU").as_deref() != Ok("1") =>
        {
            eprintln!("SKIPPED: no graphics adapter ({why})");
            None
        }
        Err(e) => panic!("rendering is required here: {e}"),
    }
}

/// The pose `ahead` metres along the oval's first straight from its start, on the ground.
fn along(statics: &TrackStatics, ahead: f64) -> Pose3 {
    let track = statics.track();
    let (point, direction, _) = track.at_distance(ahead);
    let heading = carsim_core::math::atan2(direction.y, direction.x);
    Pose3::from_angles(Vector3::new(point.x, point.y, point.z), heading, 0.0, 0.0)
}

fn car(pose: Pose3) -> CarView {
    CarView::new(
        &CarParams::boxster_s(),
        pose,
        carsim_render::livery(0),
        0.0,
        0.0,
    )
}

/// A chase frame of one car at `pose`.
fn frame(r: &Renderer, statics: &TrackStatics, pose: Pose3, hud: Option<&Hud>) -> RgbaImage {
    r.frame_of(
        statics.track(),
        &[car(pose)],
        CameraKind::Chase,
        (pose, pose.heading),
        SIZE.0,
        SIZE.1,
        hud,
    )
    .unwrap()
}

/// The mean absolute difference per channel, 0 to 255.
fn difference(a: &RgbaImage, b: &RgbaImage) -> f64 {
    let sum: u64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| u64::from(x.abs_diff(*y)))
        .sum();
    sum as f64 / a.as_raw().len() as f64
}

/// The frame at `to` after one at `from`, blurred along the motion between them.
fn moved(r: &Renderer, statics: &TrackStatics, from: f64, to: f64) -> RgbaImage {
    r.forget_motion();
    frame(r, statics, along(statics, from), None);
    frame(r, statics, along(statics, to), None)
}

#[test]
fn a_still_scene_is_drawn_exactly_as_without_the_blur() {
    let statics = oval();
    let Some(r) = renderer(&statics) else { return };
    let pose = along(&statics, 120.0);
    let sharp = frame(&r, &statics, pose, None);
    r.set_motion_blur(true);
    let first = frame(&r, &statics, pose, None);
    let still = frame(&r, &statics, pose, None);
    assert_eq!(first, sharp, "the first frame has nothing to blur");
    assert_eq!(still, sharp, "nothing moved, so nothing is blurred");
}

#[test]
fn the_smear_grows_with_the_cameras_speed() {
    let statics = oval();
    let Some(r) = renderer(&statics) else { return };
    r.set_motion_blur(true);
    // The same end pose, reached from 0.5, 1.5 and 3 m behind: 15, 45 and 90 m/s at 30 fps.
    let end = 150.0;
    let sharp = {
        r.forget_motion();
        frame(&r, &statics, along(&statics, end), None)
    };
    let smear: Vec<f64> = [0.5, 1.5, 3.0]
        .iter()
        .map(|back| difference(&moved(&r, &statics, end - back, end), &sharp))
        .collect();
    assert!(smear[0] > 0.05, "a moving camera blurs: {smear:?}");
    assert!(
        smear[0] < smear[1] && smear[1] < smear[2],
        "the smear grows with speed: {smear:?}"
    );
    // Along the motion: the followed car moves with the camera and stays sharp, while the
    // road beside it smears. The car is the red block in the lower middle.
    let blurred = moved(&r, &statics, end - 3.0, end);
    if let Ok(dir) = std::env::var("CARSIM_SAVE_FRAMES") {
        blurred.save(format!("{dir}/camera-blurred.png")).unwrap();
        sharp.save(format!("{dir}/camera-sharp.png")).unwrap();
    }
    let region = |img: &RgbaImage, x0: u32, y0: u32, x1: u32, y1: u32| {
        let mut out = Vec::new();
        for y in y0..y1 {
            for x in x0..x1 {
                out.extend_from_slice(&img.get_pixel(x, y).0);
            }
        }
        out
    };
    let car_now = region(&blurred, 140, 110, 180, 140);
    let car_sharp = region(&sharp, 140, 110, 180, 140);
    let car_change = car_now
        .iter()
        .zip(&car_sharp)
        .map(|(a, b)| f64::from(a.abs_diff(*b)))
        .sum::<f64>()
        / car_now.len() as f64;
    let edge_now = region(&blurred, 0, 120, 60, 180);
    let edge_sharp = region(&sharp, 0, 120, 60, 180);
    let edge_change = edge_now
        .iter()
        .zip(&edge_sharp)
        .map(|(a, b)| f64::from(a.abs_diff(*b)))
        .sum::<f64>()
        / edge_now.len() as f64;
    assert!(
        car_change < 0.5 * edge_change,
        "the car {car_change:.2} against the roadside {edge_change:.2}"
    );
    // A jump (a reset, a cut) is drawn sharp.
    let jumped = moved(&r, &statics, end - 60.0, end);
    assert_eq!(jumped, sharp);
}

#[test]
fn a_car_passing_a_still_camera_is_blurred_along_its_way() {
    let statics = oval();
    let Some(r) = renderer(&statics) else { return };
    r.set_motion_blur(true);
    // The camera stays behind the first pose; a second car drives past it, 2 m a frame.
    let camera = along(&statics, 100.0);
    let draw = |other: f64| {
        let mut passing = along(&statics, other);
        passing.position += passing.axes[1] * 3.0;
        r.frame_of(
            statics.track(),
            &[car(camera), car(passing)],
            CameraKind::Chase,
            (camera, camera.heading),
            SIZE.0,
            SIZE.1,
            None,
        )
        .unwrap()
    };
    r.forget_motion();
    let sharp = draw(110.0);
    r.forget_motion();
    draw(108.0);
    let blurred = draw(110.0);
    let changed = blurred
        .pixels()
        .zip(sharp.pixels())
        .filter(|(a, b)| a != b)
        .count();
    // The passing car is about 30×15 pixels here; its colours are averaged along its way
    // within its outline (the still road around it is not smeared over).
    assert!(
        changed > 10,
        "the passing car is blurred: {changed} pixels change"
    );
    if let Ok(dir) = std::env::var("CARSIM_SAVE_FRAMES") {
        blurred.save(format!("{dir}/passing-blurred.png")).unwrap();
        sharp.save(format!("{dir}/passing-sharp.png")).unwrap();
    }
    // Nothing else moved: the still car and the road on the other side (the passing car is
    // to the left) are untouched.
    let right_side_same = (0..SIZE.1)
        .flat_map(|y| (SIZE.0 - 80..SIZE.0).map(move |x| (x, y)))
        .all(|(x, y)| blurred.get_pixel(x, y) == sharp.get_pixel(x, y));
    assert!(right_side_same, "only the passing car's pixels change");
}

#[test]
fn the_hud_is_never_blurred() {
    let statics = oval();
    let Some(r) = renderer(&statics) else { return };
    let hud = Hud {
        banner: None,
        speed_kmh: 250.0,
        rpm: 7000.0,
        gear: "6".into(),
        throttle: 1.0,
        mode: HudMode::Race {
            lap: 2,
            laps: 3,
            position: 1,
            cars: 4,
        },
    };
    let end = along(&statics, 150.0);
    let sharp = frame(&r, &statics, end, Some(&hud));
    r.set_motion_blur(true);
    let blurred_frame = |hud: Option<&Hud>| {
        r.forget_motion();
        frame(&r, &statics, along(&statics, 147.0), hud);
        frame(&r, &statics, end, hud)
    };
    let blurred = blurred_frame(Some(&hud));
    assert_ne!(blurred, sharp, "the scene is blurred");
    // The HUD is drawn over the blurred scene, exactly as over a still one.
    let mut scene_then_hud = blurred_frame(None);
    carsim_render::draw_hud(&mut scene_then_hud, &hud);
    assert_eq!(blurred, scene_then_hud);
    if let Ok(dir) = std::env::var("CARSIM_SAVE_FRAMES") {
        blurred.save(format!("{dir}/hud-blurred.png")).unwrap();
        sharp.save(format!("{dir}/hud-sharp.png")).unwrap();
    }
    // And its text is as crisp: every pixel a glyph covers in the sharp frame (the text is
    // opaque there) is the same in the blurred one.
    let text: Vec<(u32, u32)> = sharp
        .enumerate_pixels()
        .filter(|(_, _, p)| p.0 == [240, 240, 240, 255] || p.0 == [255, 210, 60, 255])
        .map(|(x, y, _)| (x, y))
        .collect();
    for (x, y) in text {
        assert_eq!(blurred.get_pixel(x, y), sharp.get_pixel(x, y), "({x}, {y})");
    }
}
