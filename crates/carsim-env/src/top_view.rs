//! A small top view of the track and the cars as RGB pixels, for `render()`: the whole
//! track fitted into a square, grass, the road, the player's car red and the others blue.

use crate::env::Env;

const GRASS: [u8; 3] = [64, 120, 52];
const ROAD: [u8; 3] = [92, 92, 96];
const PLAYER: [u8; 3] = [230, 40, 30];
const OTHER: [u8; 3] = [40, 90, 230];

fn disc(pixels: &mut [u8], size: usize, cx: f64, cy: f64, radius: f64, colour: [u8; 3]) {
    let r = radius.max(0.5);
    let (x0, x1) = (
        (cx - r).floor().max(0.0) as usize,
        (cx + r).ceil().max(0.0) as usize,
    );
    let (y0, y1) = (
        (cy - r).floor().max(0.0) as usize,
        (cy + r).ceil().max(0.0) as usize,
    );
    for y in y0..y1.min(size) {
        for x in x0..x1.min(size) {
            let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
            if dx * dx + dy * dy <= r * r {
                let at = 3 * (y * size + x);
                pixels[at..at + 3].copy_from_slice(&colour);
            }
        }
    }
}

impl Env {
    /// The top view, `size × size` RGB pixels row by row from the top (north up).
    pub fn top_view(&self, size: usize) -> Vec<u8> {
        let size = size.clamp(16, 4096);
        let mut pixels: Vec<u8> = GRASS
            .iter()
            .copied()
            .cycle()
            .take(3 * size * size)
            .collect();
        let world = self.race().world();
        let track = world.track();
        let (lo, hi) = track.bounds();
        let span = (hi.x - lo.x).max(hi.y - lo.y).max(1.0) * 1.05;
        let scale = size as f64 / span;
        let (mx, my) = ((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0);
        let to_px = |x: f64, y: f64| {
            (
                (x - mx) * scale + size as f64 / 2.0,
                size as f64 / 2.0 - (y - my) * scale,
            )
        };
        for s in track.samples() {
            let (x, y) = to_px(s.position.x, s.position.y);
            disc(&mut pixels, size, x, y, s.width / 2.0 * scale, ROAD);
        }
        let player = self.race().player();
        for (k, car) in world.cars().iter().enumerate().rev() {
            let p = car.position();
            let (x, y) = to_px(p.x, p.y);
            let colour = if k == player.index() { PLAYER } else { OTHER };
            disc(
                &mut pixels,
                size,
                x,
                y,
                (2.5 * scale).max(size as f64 / 80.0),
                colour,
            );
        }
        pixels
    }
}
