//! What a car shows of its driving, frame after frame: brake lights, skid marks and tyre smoke.
//! Each test compares frames with and without the effect, so it fails on a frame without it.
//!
//! Without a graphics adapter these tests skip with a message, unless CARSIM_REQUIRE_GPU=1
//! (set by `.ci/run`), when a missing adapter fails.

// Where pictures are checked, the platform's trigonometry is fine.
#![allow(clippy::disallowed_methods)]

mod common;

use carsim_render::Renderer;
use common::{chase_camera, chase_frame, count, grid, pixel_of, renderer};
use image::RgbaImage;

/// From behind, a braking car's tail lights glow a saturated red that an unlit lens, or
/// anything else on the oval, never shows; the lit pixels sit at the car's tail.
#[test]
fn the_brake_lights_light_when_the_car_brakes() {
    let world = grid("oval");
    let Some(r) = renderer(&world) else { return };
    let pose = world.car(world.car_id(0).unwrap()).unwrap().pose();
    // A blue car, so that its body's red cannot be taken for a light.
    let car = carsim_render::CarView {
        colour: [0.1, 0.2, 0.8],
        ..carsim_render::car_views(&world)[0]
    };
    let (w, h) = (640, 360);
    let shot = |brake: f64| chase_frame(&r, &world, car.braking(brake), w, h);
    let glowing = |p: [u8; 3]| p[0] >= 240 && p[1] < 100 && p[2] < 100;
    let (coasting, braking) = (shot(0.0), shot(0.6));
    assert_eq!(
        count(&coasting, 0..w, 0..h, glowing),
        0,
        "nothing glows red without the brakes"
    );
    let lit = count(&braking, 0..w, 0..h, glowing);
    assert!(
        lit >= 30,
        "{lit} glowing pixels: the brake lights are not lit"
    );
    // Every glowing pixel lies between the tail's two corners, as seen by the camera.
    let camera = chase_camera(&world, &pose, w, h);
    let [forward, left, up] = pose.axes;
    let tail = |side: f64, z: f64| {
        pose.position - forward * (0.5 * car.size[0]) + left * (side * 0.5 * car.size[1]) + up * z
    };
    let corners = [
        pixel_of(&camera, tail(1.0, 0.0), w, h),
        pixel_of(&camera, tail(-1.0, car.size[2]), w, h),
    ];
    let (x0, x1) = (
        corners[0].0.min(corners[1].0),
        corners[0].0.max(corners[1].0),
    );
    let (y0, y1) = (
        corners[0].1.min(corners[1].1),
        corners[0].1.max(corners[1].1),
    );
    assert_eq!(
        count(&braking, x0..x1 + 1, y0..y1 + 1, glowing),
        lit,
        "glowing pixels outside the tail ({x0}..{x1}, {y0}..{y1})"
    );
}

/// A car sliding down the oval's straight leaves two dark lines behind it, under its wheels
/// and not between them, which stay when it grips again; the same drive without a slide
/// leaves the road as a fresh renderer draws it.
#[test]
fn a_sliding_car_leaves_skid_marks_under_its_wheels() {
    let world = grid("oval");
    let Some(marking) = renderer(&world) else {
        return;
    };
    let Some(clean) = renderer(&world) else {
        return;
    };
    let start = world.car(world.car_id(0).unwrap()).unwrap().pose();
    let car = carsim_render::car_views(&world)[0];
    let (w, h) = (640, 360);
    // Ten frames sliding 1 m a frame, then two seconds standing with the tyres gripping (so
    // that the tyre smoke of the slide has cleared and only the marks remain).
    let drive = |r: &Renderer, marks: [f64; 2]| {
        let mut last = None;
        for k in 0..70 {
            r.set_time(f64::from(k) / 30.0);
            let mut pose = start;
            pose.position += pose.axes[0] * f64::from(k.min(9));
            let marks = if k < 10 { marks } else { [0.0; 2] };
            let view = carsim_render::CarView { pose, ..car }.marking(marks);
            let frame = chase_frame(r, &world, view, w, h);
            last = Some((frame, pose));
        }
        last.unwrap()
    };
    let (marked, pose) = drive(&marking, [1.0, 1.0]);
    let (unmarked, _) = drive(&clean, [0.0, 0.0]);
    // Without a slide nothing was laid: the last frame is what a fresh renderer draws.
    let Some(fresh) = renderer(&world) else {
        return;
    };
    let view = carsim_render::CarView { pose, ..car };
    let single = chase_frame(&fresh, &world, view, w, h);
    assert_eq!(unmarked, single, "no slide, no marks");
    let camera = chase_camera(&world, &pose, w, h);
    let [forward, left, _] = pose.axes;
    let luminance = |img: &RgbaImage, (x, y): (u32, u32)| {
        let p = img.get_pixel(x, y);
        u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2])
    };
    // 3 m behind the rear axle: under each rear wheel's line, and on the car's middle line.
    let behind = pose.position - forward * (0.5 * car.wheelbase + 3.0);
    for side in [1.0, -1.0] {
        let at = pixel_of(
            &camera,
            behind + left * (side * 0.5 * car.track_width),
            w,
            h,
        );
        let (dark, road) = (luminance(&marked, at), luminance(&unmarked, at));
        assert!(
            dark * 10 < road * 7,
            "side {side}: pixel {at:?} is {dark} with marks and {road} without"
        );
    }
    let middle = pixel_of(&camera, behind, w, h);
    let (a, b) = (luminance(&marked, middle), luminance(&unmarked, middle));
    assert!(a.abs_diff(b) <= 6, "between the wheels: {a} against {b}");
}

/// A car spinning its rear tyres leaves grey smoke over them, which clears within seconds of
/// the tyres gripping again; nothing else in the frame changes.
#[test]
fn spinning_tyres_smoke_and_the_smoke_clears() {
    let world = grid("oval");
    let (Some(smoking), Some(cleared)) = (renderer(&world), renderer(&world)) else {
        return;
    };
    let start = world.car(world.car_id(0).unwrap()).unwrap().pose();
    let car = carsim_render::car_views(&world)[0];
    let (w, h) = (640, 360);
    let wheelspin = carsim_render::tyre_marks(0.0, true, true);
    let at = |k: usize| {
        let mut pose = start;
        pose.position += pose.axes[0] * (0.5 * k.min(9) as f64);
        pose
    };
    let frame = |r: &Renderer, k: usize, marks: [f64; 2]| {
        r.set_time(k as f64 / 30.0);
        let pose = at(k);
        let view = carsim_render::CarView { pose, ..car }.marking(marks);
        chase_frame(r, &world, view, w, h)
    };
    let mut smoky = None;
    for k in 0..10 {
        smoky = Some(frame(&smoking, k, wheelspin));
        frame(&cleared, k, wheelspin);
    }
    let smoky = smoky.unwrap();
    // Two seconds standing, the tyres gripping: the smoke has gone, the marks stay.
    let mut clear = None;
    for k in 10..70 {
        clear = Some(frame(&cleared, k, [0.0; 2]));
    }
    let clear = clear.unwrap();
    let pose = at(9);
    let camera = chase_camera(&world, &pose, w, h);
    let [forward, left, up] = pose.axes;
    let rear = pose.position - forward * (0.5 * car.wheelbase);
    let (mut lo, mut hi) = ((w, h), (0, 0));
    for (x, y, z) in [
        (-6.0, -3.0, 0.0),
        (1.0, 3.0, 3.0),
        (-6.0, 3.0, 3.0),
        (1.0, -3.0, 0.0),
    ] {
        for zz in [0.0, z] {
            let (px, py) = pixel_of(&camera, rear + forward * x + left * y + up * zz, w, h);
            lo = (lo.0.min(px), lo.1.min(py));
            hi = (hi.0.max(px), hi.1.max(py));
        }
    }
    let sum = |p: &image::Rgba<u8>| i32::from(p[0]) + i32::from(p[1]) + i32::from(p[2]);
    let (mut lighter, mut outside) = (0, 0);
    for (x, y, p) in smoky.enumerate_pixels() {
        let q = clear.get_pixel(x, y);
        if p != q && !(lo.0..=hi.0).contains(&x) | !(lo.1..=hi.1).contains(&y) {
            outside += 1;
        }
        if sum(p) > sum(q) + 30 {
            lighter += 1;
        }
    }
    assert!(lighter >= 100, "{lighter} pixels lighter with smoke");
    assert_eq!(outside, 0, "changes beyond the car's rear ({lo:?}..{hi:?})");
}
