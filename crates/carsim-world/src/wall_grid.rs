//! A grid over the walls' footprints: ray casts walk the cells a ray crosses and test only
//! the walls listed there, stopping at the first cell that holds a hit nearer than its exit,
//! and the sweeps of the cars ask for the walls near a box. Casting through rapier's tree cost
//! 0.65–0.8 µs a ray on the oval (the fan of seven rays was half of a learning environment's
//! step); this costs a fraction of it, and a test checks it against rapier's cast ray by ray.

use nalgebra::Vector3;

use crate::footprint_grid::{Footprint, FootprintGrid};
use crate::mesh::WallBox;

/// Side of a cell, m: a few wall segments long.
const CELL: f64 = 8.0;

#[derive(Debug, Clone)]
pub(crate) struct WallGrid {
    grid: FootprintGrid,
}

/// Where a ray enters a box, `None` if it misses (0 when it starts inside).
pub(crate) fn ray_box(
    wall: &WallBox,
    origin: &Vector3<f64>,
    direction: &Vector3<f64>,
) -> Option<f64> {
    let p = origin - wall.centre;
    let (mut near, mut far) = (0.0f64, f64::INFINITY);
    for k in 0..3 {
        let axis = &wall.axes[k];
        let h = wall.half_extents[k];
        let e = axis.dot(&p);
        let f = axis.dot(direction);
        if f.abs() < 1e-12 {
            if e.abs() > h {
                return None;
            }
            continue;
        }
        let (a, b) = ((-h - e) / f, (h - e) / f);
        near = near.max(a.min(b));
        far = far.min(a.max(b));
        if near > far {
            return None;
        }
    }
    Some(near)
}

impl WallGrid {
    pub(crate) fn new(boxes: &[WallBox]) -> Self {
        WallGrid {
            grid: FootprintGrid::new(&boxes.iter().map(footprint).collect::<Vec<_>>(), CELL),
        }
    }

    /// The nearest wall along the ray within `max_distance`.
    pub(crate) fn cast(
        &self,
        boxes: &[WallBox],
        origin: &Vector3<f64>,
        direction: &Vector3<f64>,
        max_distance: f64,
    ) -> Option<f64> {
        let mut best = f64::INFINITY;
        self.grid.walk(
            [origin.x, origin.y],
            [direction.x, direction.y],
            max_distance,
            |list, exit| {
                for &n in list {
                    if let Some(t) = ray_box(&boxes[n as usize], origin, direction)
                        && t < best
                    {
                        best = t;
                    }
                }
                best <= exit
            },
        );
        (best <= max_distance).then_some(best)
    }

    /// Calls `found` once with the index of every wall whose footprint lies near the
    /// rectangle from `lo` to `hi` (a superset of those that overlap it).
    pub(crate) fn for_each_near(&self, lo: [f64; 2], hi: [f64; 2], found: impl FnMut(u32)) {
        self.grid.for_each_near(lo, hi, found);
    }
}

/// A wall's extent seen from above.
fn footprint(w: &WallBox) -> Footprint {
    let r = [0, 1].map(|i| {
        (0..3)
            .map(|k| w.axes[k][i].abs() * w.half_extents[k])
            .sum::<f64>()
    });
    Footprint {
        lo: [w.centre.x - r[0], w.centre.y - r[1]],
        hi: [w.centre.x + r[0], w.centre.y + r[1]],
    }
}
