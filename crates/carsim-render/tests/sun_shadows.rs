//! The cars' shadows from the sun (its shadow map): a car's shadow falls on the road where the
//! sunlight it blocks would have landed, shaped and placed by the sun's direction, not as a
//! blob under the car. The test lifts a car 3 m off the road, where no blob reaches the road,
//! and compares frames with the sun's shadows on and off (the positive control: off, the road
//! there is as bright as anywhere).
//!
//! Without a graphics adapter this test skips with a message, unless CARSIM_REQUIRE_GPU=1 (set
//! by `.ci/run`), when a missing adapter fails.

mod common;

use carsim_render::{CameraKind, CarView, Shot, View};
use common::{grid, renderer};
use image::RgbaImage;
use nalgebra::Vector3;

/// Toward the sun, as the renderer lights the scene (not normalised).
const SUN: [f64; 3] = [0.35, -0.45, 0.82];

fn brightness(img: &RgbaImage, (x, y): (u32, u32)) -> f64 {
    let p = img.get_pixel(x, y).0;
    (f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2])) / 3.0
}

/// The mean brightness of the 7×7 pixels around `at`.
fn around(img: &RgbaImage, at: (u32, u32)) -> f64 {
    let mut sum = 0.0;
    for dy in 0..7 {
        for dx in 0..7 {
            sum += brightness(img, (at.0 + dx - 3, at.1 + dy - 3));
        }
    }
    sum / 49.0
}

#[test]
fn a_car_above_the_road_casts_its_shadow_where_the_sun_puts_it() {
    let world = grid("oval");
    let Some(r) = renderer(&world) else { return };
    let car = carsim_render::car_views(&world)[0];
    let lift = 3.0;
    let mut pose = car.pose;
    pose.position.z += lift;
    let flying = CarView { pose, ..car };
    let (w, h) = (640, 480);
    // Looking down steeply at the car from behind it, so the road round it is in view.
    let shot = Shot::Around {
        yaw: 0.0,
        pitch: 1.1,
        distance: 18.0,
    };
    let frame = |sun: bool| {
        r.set_sun_shadows(sun);
        let view = View {
            cars: &[flying],
            camera: CameraKind::Chase,
            follow: (pose, pose.heading),
            orbit: None,
            shot: Some(shot),
            room_for_hud: false,
        };
        r.frame_of_view(world.track(), &view, w, h, None)
            .expect("a frame")
    };
    let (lit, shadowed) = (frame(false), frame(true));
    let camera = carsim_render::cameras::around(
        &pose,
        pose.heading,
        (0.0, 1.1, 18.0),
        f64::from(w) / f64::from(h),
    );
    // Where the sunlight through the car's middle meets the road: from the car's centre (its
    // body's middle, half a metre up) away from the sun, down to the road.
    let toward = Vector3::new(SUN[0], SUN[1], SUN[2]).normalize();
    let middle = pose.position + Vector3::new(0.0, 0.0, 0.5);
    let drop = middle.z - car.pose.position.z;
    let on_road = middle - toward * (drop / toward.z);
    // And the same distance the other way, toward the sun: no shadow falls there.
    let sunward = Vector3::new(
        2.0 * middle.x - on_road.x,
        2.0 * middle.y - on_road.y,
        on_road.z,
    );
    let at = common::pixel_of(&camera, on_road, w, h);
    let away = common::pixel_of(&camera, sunward, w, h);
    let (dark, bright) = (around(&shadowed, at), around(&lit, at));
    // In shadow only the ambient light is left: 0.4 of the 0.89 the sun and sky give the road,
    // 0.70 of its brightness in sRGB; at 0.8 most of the pixels are in it.
    assert!(
        dark < 0.8 * bright,
        "the road under the car's shadow: {dark:.0} with the sun's shadows, {bright:.0} without"
    );
    let (sunny, plain) = (around(&shadowed, away), around(&lit, away));
    assert!(
        (sunny - plain).abs() < 0.05 * plain,
        "toward the sun the road is lit alike: {sunny:.0} and {plain:.0}"
    );
    // The positive control: without the sun's shadows the road under the flying car is as
    // bright toward its shadow as toward the sun (a blob stays with the car, in the air).
    assert!(
        (bright - plain).abs() < 0.1 * plain,
        "without the sun's shadows the road is alike on both sides: {bright:.0} and {plain:.0}"
    );
    // On untextured ground (the quality's step without the texture, drawn by the shadows'
    // own shader) the shadow is there alike.
    r.set_surface_detail(false);
    let (lit, shadowed) = (frame(false), frame(true));
    let (dark, bright) = (around(&shadowed, at), around(&lit, at));
    assert!(
        dark < 0.8 * bright,
        "on untextured ground: {dark:.0} with the sun's shadows, {bright:.0} without"
    );
    r.set_surface_detail(true);
}
