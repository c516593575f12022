//! The ground's procedural texture: the asphalt near the camera is grained, and the grass seen
//! from above mottled, where without the texture each is one flat colour (the positive
//! control: the same frames drawn with the texture off).
//!
//! Without a graphics adapter this test skips with a message, unless CARSIM_REQUIRE_GPU=1 (set
//! by `.ci/run`), when a missing adapter fails.

mod common;

use common::{chase_frame, grid, renderer};
use image::RgbaImage;

/// The spread (standard deviation) of the brightness of the pixels in a rectangle that pass
/// `keep`, and how many passed.
fn spread(
    img: &RgbaImage,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
    keep: impl Fn([u8; 3]) -> bool,
) -> (f64, usize) {
    let mut values = Vec::new();
    for y in y0..y1 {
        for x in x0..x1 {
            let p = img.get_pixel(x, y).0;
            let rgb = [p[0], p[1], p[2]];
            if keep(rgb) {
                values.push(rgb.iter().map(|&c| f64::from(c)).sum::<f64>() / 3.0);
            }
        }
    }
    let n = values.len().max(1) as f64;
    let mean = values.iter().sum::<f64>() / n;
    let variance = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    (variance.sqrt(), values.len())
}

/// Asphalt: grey (no paint, no kerb red, no grass) and dark.
fn asphalt([r, g, b]: [u8; 3]) -> bool {
    let (lo, hi) = (r.min(g).min(b), r.max(g).max(b));
    hi - lo < 16 && hi < 120
}

/// Grass: green over red and blue.
fn grass([r, g, b]: [u8; 3]) -> bool {
    u16::from(g) > u16::from(r) + 20 && u16::from(g) > u16::from(b) + 20
}

#[test]
fn the_asphalt_is_grained_and_the_grass_mottled() {
    let world = grid("oval");
    let Some(r) = renderer(&world) else { return };
    let car = carsim_render::car_views(&world)[0];
    let (w, h) = (640, 360);
    let frames = |on: bool| {
        r.set_surface_detail(on);
        let chase = chase_frame(&r, &world, car, w, h);
        let top = r.top_view(&world, w, h).expect("a frame");
        (chase, top)
    };
    let ((chase, top), (plain_chase, plain_top)) = (frames(true), frames(false));
    // The road to the right of the car and its shadow, in the chase view (the car stands in
    // the middle of the lower half; the wall, on the left, is left out).
    let road = (370, 250, 600, 345);
    let (grain, n) = spread(&chase, road, asphalt);
    let (flat, m) = spread(&plain_chase, road, asphalt);
    assert!(
        n > 10_000 && m > 10_000,
        "asphalt in view: {n} and {m} pixels"
    );
    assert!(
        grain > 1.2,
        "the asphalt's grain: a spread of {grain:.2} ({flat:.2} plain)"
    );
    assert!(
        flat < 0.4 * grain,
        "plain asphalt: a spread of {flat:.2} against {grain:.2}"
    );
    // From above the fine grain averages away; the grass's blotches of metres remain. The
    // oval's infield, between its rows of trees.
    let infield = (150, 150, 500, 205);
    let (mottled, n) = spread(&top, infield, grass);
    let (even, m) = spread(&plain_top, infield, grass);
    assert!(
        n > 15_000 && m > 15_000,
        "grass in view: {n} and {m} pixels"
    );
    assert!(
        mottled > 2.0,
        "the grass's mottling: a spread of {mottled:.2} ({even:.2} plain)"
    );
    assert!(
        even < 0.4 * mottled,
        "plain grass: a spread of {even:.2} against {mottled:.2}"
    );
}
