//! A uniform grid over the walls' footprints, for ray casts: a ray walks the cells it
//! crosses (a 2D DDA) and tests only the walls listed there, stopping at the first cell
//! that holds a hit nearer than its exit. Casting through rapier's tree cost 0.65–0.8 µs a
//! ray on the oval (the fan of seven rays was half of a learning environment's step); this
//! costs a fraction of it, and a test checks it against rapier's cast ray by ray.

use nalgebra::Vector3;

use crate::mesh::WallBox;

/// Side of a cell, m: a few wall segments long.
const CELL: f64 = 8.0;

/// At most this many cells (a track is a few hundred metres across: some thousands).
const MAX_CELLS: usize = 1 << 20;

#[derive(Debug, Clone)]
pub(crate) struct WallGrid {
    min: [f64; 2],
    cell: f64,
    size: [usize; 2],
    /// Cell k's walls are `items[starts[k]..starts[k + 1]]`.
    starts: Vec<u32>,
    items: Vec<u32>,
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
        let footprint = |w: &WallBox| {
            let r = [0, 1].map(|i| {
                (0..3)
                    .map(|k| w.axes[k][i].abs() * w.half_extents[k])
                    .sum::<f64>()
            });
            (
                [w.centre.x - r[0], w.centre.y - r[1]],
                [w.centre.x + r[0], w.centre.y + r[1]],
            )
        };
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for w in boxes {
            let (a, b) = footprint(w);
            for i in 0..2 {
                lo[i] = lo[i].min(a[i]);
                hi[i] = hi[i].max(b[i]);
            }
        }
        if boxes.is_empty() {
            (lo, hi) = ([0.0; 2], [1.0; 2]);
        }
        let mut cell = CELL;
        let cells = |cell: f64| [0, 1].map(|i| (((hi[i] - lo[i]) / cell).floor() as usize) + 1);
        while cells(cell)[0] * cells(cell)[1] > MAX_CELLS {
            cell *= 2.0;
        }
        let size = cells(cell);
        let index =
            |x: f64, i: usize| (((x - lo[i]) / cell).floor().max(0.0) as usize).min(size[i] - 1);
        let mut counts = vec![0u32; size[0] * size[1] + 1];
        let ranges: Vec<_> = boxes
            .iter()
            .map(|w| {
                let (a, b) = footprint(w);
                (
                    index(a[0], 0),
                    index(b[0], 0),
                    index(a[1], 1),
                    index(b[1], 1),
                )
            })
            .collect();
        for &(x0, x1, y0, y1) in &ranges {
            for y in y0..=y1 {
                for x in x0..=x1 {
                    counts[y * size[0] + x + 1] += 1;
                }
            }
        }
        for k in 1..counts.len() {
            counts[k] += counts[k - 1];
        }
        let starts = counts.clone();
        let mut fill = counts;
        let mut items = vec![0u32; *starts.last().unwrap_or(&0) as usize];
        for (n, &(x0, x1, y0, y1)) in ranges.iter().enumerate() {
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let k = y * size[0] + x;
                    items[fill[k] as usize] = n as u32;
                    fill[k] += 1;
                }
            }
        }
        WallGrid {
            min: lo,
            cell,
            size,
            starts,
            items,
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
        let (o, d) = ([origin.x, origin.y], [direction.x, direction.y]);
        // Clip the ray to the grid's rectangle.
        let (mut enter, mut leave) = (0.0f64, max_distance);
        for i in 0..2 {
            let (lo, hi) = (self.min[i], self.min[i] + self.cell * self.size[i] as f64);
            if d[i].abs() < 1e-12 {
                if o[i] < lo || o[i] > hi {
                    return None;
                }
                continue;
            }
            let (a, b) = ((lo - o[i]) / d[i], (hi - o[i]) / d[i]);
            enter = enter.max(a.min(b));
            leave = leave.min(a.max(b));
        }
        if enter > leave {
            return None;
        }
        let mut cell = [0usize; 2];
        let mut step = [0isize; 2];
        let mut next = [f64::INFINITY; 2];
        let mut delta = [f64::INFINITY; 2];
        for i in 0..2 {
            let at = (o[i] + d[i] * enter - self.min[i]) / self.cell;
            cell[i] = (at.floor().max(0.0) as usize).min(self.size[i] - 1);
            if d[i] > 1e-12 {
                step[i] = 1;
                delta[i] = self.cell / d[i];
                next[i] = (self.min[i] + self.cell * (cell[i] + 1) as f64 - o[i]) / d[i];
            } else if d[i] < -1e-12 {
                step[i] = -1;
                delta[i] = -self.cell / d[i];
                next[i] = (self.min[i] + self.cell * cell[i] as f64 - o[i]) / d[i];
            }
        }
        let mut best = f64::INFINITY;
        loop {
            let k = cell[1] * self.size[0] + cell[0];
            let list = &self.items[self.starts[k] as usize..self.starts[k + 1] as usize];
            for &n in list {
                if let Some(t) = ray_box(&boxes[n as usize], origin, direction)
                    && t < best
                {
                    best = t;
                }
            }
            let exit = next[0].min(next[1]);
            if best <= exit || exit > leave {
                break;
            }
            let axis = usize::from(next[1] < next[0]);
            let moved = cell[axis] as isize + step[axis];
            if moved < 0 || moved as usize >= self.size[axis] {
                break;
            }
            cell[axis] = moved as usize;
            next[axis] += delta[axis];
        }
        (best <= max_distance).then_some(best)
    }
}
