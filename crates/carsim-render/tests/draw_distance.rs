//! The draw distance: with it set, the track and scenery beyond it are not drawn and the fog
//! thickens so that they fade into it before it; the car near the camera stays in view. The
//! positive control is the same frame drawn with everything.
//!
//! Without a graphics adapter this test skips with a message, unless CARSIM_REQUIRE_GPU=1 (set
//! by `.ci/run`), when a missing adapter fails.

mod common;

use common::{chase_frame, count, grid, renderer};

/// How far a pixel's colour is from the fog's (the sky's at the horizon: linear (0.42, 0.62,
/// 0.92) in sRGB), the largest of its channels' differences.
fn from_fog([r, g, b]: [u8; 3]) -> u32 {
    u32::from(r.abs_diff(173).max(g.abs_diff(207)).max(b.abs_diff(246)))
}

/// The player's red.
fn red([r, g, b]: [u8; 3]) -> bool {
    r > 110 && f64::from(r) > 2.2 * f64::from(g) && f64::from(r) > 2.2 * f64::from(b)
}

#[test]
fn beyond_the_draw_distance_the_scenery_fades_into_the_fog() {
    let world = grid("silverstone");
    let Some(r) = renderer(&world) else { return };
    let car = carsim_render::car_views(&world)[0];
    let (w, h) = (640, 360);
    let frame = |reach: Option<f64>| {
        r.set_draw_distance(reach);
        chase_frame(&r, &world, car, w, h)
    };
    let (everything, near) = (frame(None), frame(Some(300.0)));
    // The band just below the horizon, the far track and terrain: how far from the fog's
    // colour it is on average.
    let band = |img: &image::RgbaImage| {
        let mut sum = 0;
        for y in h * 35 / 100..h * 39 / 100 {
            for x in 0..w {
                let p = img.get_pixel(x, y).0;
                sum += from_fog([p[0], p[1], p[2]]);
            }
        }
        f64::from(sum) / f64::from(w * (h * 39 / 100 - h * 35 / 100))
    };
    let (faded, clear) = (band(&near), band(&everything));
    assert!(
        faded < 0.5 * clear && faded < 40.0,
        "the far band is {faded:.0} from the fog's colour with a 300 m draw distance, {clear:.0} \
         with everything drawn"
    );
    // The car in front of the camera is still there.
    let reds = count(&near, 0..w, h / 2..h, red);
    assert!(reds > 500, "the car near the camera: {reds} red pixels");
}
