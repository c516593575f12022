//! The roadster in frames: its front wheels steer and its wheels spin, seen from beside the
//! car, and nothing else in the picture changes. Each check compares two frames of the same
//! car, so a model whose wheels did not steer or spin (the old box-built car) fails it.
//!
//! Without a graphics adapter this test skips with a message, unless CARSIM_REQUIRE_GPU=1 (set
//! by `.ci/run`), when a missing adapter fails.

mod common;

use carsim_render::{CameraKind, CarView, Shot, View};
use common::{grid, pixel_of, renderer};
use image::RgbaImage;

/// The pixels that differ clearly between two frames.
fn changed(a: &RgbaImage, b: &RgbaImage) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for (x, y, p) in a.enumerate_pixels() {
        let q = b.get_pixel(x, y);
        if (0..3).any(|k| p[k].abs_diff(q[k]) > 30) {
            out.push((x, y));
        }
    }
    out
}

#[test]
fn the_front_wheels_steer_and_all_four_spin_in_the_picture() {
    let world = grid("oval");
    let Some(r) = renderer(&world) else { return };
    // The sun's shadows off: a steered wheel's shadow would move on the road too.
    r.set_sun_shadows(false);
    let car = carsim_render::car_views(&world)[0];
    let (w, h) = (640, 360);
    // From the car's left, a little above it.
    let (yaw, pitch, distance) = (std::f64::consts::FRAC_PI_2, 0.15, 7.0);
    let frame = |view: CarView| {
        let shown = View {
            cars: &[view],
            camera: CameraKind::Chase,
            follow: (view.pose, view.pose.heading),
            orbit: None,
            shot: Some(Shot::Around {
                yaw,
                pitch,
                distance,
            }),
            room_for_hud: false,
        };
        r.frame_of_view(world.track(), &shown, w, h, None)
            .expect("a frame")
    };
    let camera = carsim_render::cameras::around(
        &car.pose,
        car.pose.heading,
        (yaw, pitch, distance),
        f64::from(w) / f64::from(h),
    );
    let [forward, left, up] = car.pose.axes;
    // A wheel's box on screen: round its hub (on the left, the side in view), two radii out
    // (a steered wheel's ends swing out of its arch).
    let wheel_box = |ahead: f64| {
        let hub = car.pose.position
            + forward * (0.5 * ahead * car.wheelbase)
            + left * (0.5 * car.track_width)
            + up * car.wheel_radius;
        let reach = 2.0 * car.wheel_radius;
        let corners = [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)].map(|(a, b)| {
            pixel_of(
                &camera,
                hub + forward * (a * reach) + up * (b * reach),
                w,
                h,
            )
        });
        let xs = corners.map(|c| c.0);
        let ys = corners.map(|c| c.1);
        (
            xs.iter().min().copied().unwrap_or(0),
            xs.iter().max().copied().unwrap_or(0),
            ys.iter().min().copied().unwrap_or(0),
            ys.iter().max().copied().unwrap_or(0),
        )
    };
    let inside = |(x, y): (u32, u32), (x0, x1, y0, y1): (u32, u32, u32, u32)| {
        (x0..=x1).contains(&x) && (y0..=y1).contains(&y)
    };
    let (front, rear) = (wheel_box(1.0), wheel_box(-1.0));
    let straight = frame(car);
    // Steered 0.4 rad: the front wheel turns in its arch; the rear one and the body stay.
    let steered = frame(CarView {
        wheel_angle: 0.4,
        ..car
    });
    let turned = changed(&straight, &steered);
    assert!(
        turned.len() > 40,
        "{} pixels changed when steering",
        turned.len()
    );
    let stray: Vec<_> = turned.iter().filter(|&&p| !inside(p, front)).collect();
    assert!(
        stray.len() * 20 <= turned.len(),
        "{} of {} changed pixels lie outside the front wheel {front:?}: {:?}",
        stray.len(),
        turned.len(),
        &stray[..stray.len().min(10)]
    );
    // Rolled a tenth of a turn: the rims' five spokes move, front and rear.
    let rolled = frame(CarView {
        wheel_spin: car.wheel_spin + std::f64::consts::TAU / 10.0,
        ..car
    });
    let spun = changed(&straight, &rolled);
    let at_front = spun.iter().filter(|&&p| inside(p, front)).count();
    let at_rear = spun.iter().filter(|&&p| inside(p, rear)).count();
    assert!(
        at_front > 20 && at_rear > 20,
        "spokes moved: {at_front} pixels at the front wheel, {at_rear} at the rear"
    );
    assert!(
        at_front + at_rear + spun.len() / 20 >= spun.len(),
        "{} of {} changed pixels lie outside the wheels",
        spun.len() - at_front - at_rear,
        spun.len()
    );
}
