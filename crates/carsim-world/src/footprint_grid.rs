//! A uniform grid over things seen from above (their footprints: rectangles in x and y),
//! built in one pass and queried two ways: the cells a ray crosses, in order (a 2D DDA), and
//! the things whose footprints overlap a rectangle. The walls and the ground's triangles each
//! keep one.
//!
//! It replaced rapier's trees for both: inserting thousands of wall boxes into rapier's
//! broad phase one by one, and building a tree per ground mesh, were two thirds of building a
//! circuit's world, where this grid is a counting sort. Queries visit things in an order that
//! depends only on the geometry, never on how a tree happened to be built.

/// A thing's extent seen from above: its lowest and highest x and y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Footprint {
    pub(crate) lo: [f64; 2],
    pub(crate) hi: [f64; 2],
}

/// At most this many cells (a circuit is a few kilometres across: some tens of thousands).
const MAX_CELLS: usize = 1 << 20;

/// Footprints bucketed by square cells.
#[derive(Debug, Clone)]
pub(crate) struct FootprintGrid {
    min: [f64; 2],
    cell: f64,
    size: [usize; 2],
    /// Cell k's things are `items[starts[k]..starts[k + 1]]`, in the order they were given.
    starts: Vec<u32>,
    items: Vec<u32>,
    /// Each thing's first and last cell in x, then in y.
    ranges: Vec<[u32; 4]>,
}

impl FootprintGrid {
    /// Buckets the footprints into cells about `cell` metres wide (wider where the area would
    /// need more than a million cells). A thing's number is its place in `footprints`.
    pub(crate) fn new(footprints: &[Footprint], cell: f64) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for f in footprints {
            for i in 0..2 {
                lo[i] = lo[i].min(f.lo[i]);
                hi[i] = hi[i].max(f.hi[i]);
            }
        }
        if footprints.is_empty() {
            (lo, hi) = ([0.0; 2], [1.0; 2]);
        }
        let mut cell = cell;
        let cells = |cell: f64| [0, 1].map(|i| ((hi[i] - lo[i]) / cell) as usize + 1);
        while cells(cell)[0] * cells(cell)[1] > MAX_CELLS {
            cell *= 2.0;
        }
        let mut grid = FootprintGrid {
            min: lo,
            cell,
            size: cells(cell),
            starts: Vec::new(),
            items: Vec::new(),
            ranges: Vec::new(),
        };
        grid.ranges = footprints
            .iter()
            .map(|f| grid.cell_range(f.lo, f.hi))
            .collect();
        // A counting sort. Count each cell's things two places on (counts[k + 2]), so that
        // after the running sum counts[k + 1] is where cell k starts; filling moves it on to
        // where the cell ends, which is where cell k + 1 starts. A thing's cells in one row
        // are neighbours in `counts`, so each row is one slice.
        let cells = grid.size[0] * grid.size[1];
        let mut counts = vec![0u32; cells + 2];
        for &[x0, x1, y0, y1] in &grid.ranges {
            for y in y0..=y1 {
                let row = grid.cell_index(0, y) + 2;
                for count in &mut counts[row + x0 as usize..=row + x1 as usize] {
                    *count += 1;
                }
            }
        }
        for k in 1..counts.len() {
            counts[k] += counts[k - 1];
        }
        let mut items = vec![0u32; counts[cells + 1] as usize];
        for (n, &[x0, x1, y0, y1]) in grid.ranges.iter().enumerate() {
            for y in y0..=y1 {
                let row = grid.cell_index(0, y) + 1;
                for slot in &mut counts[row + x0 as usize..=row + x1 as usize] {
                    items[*slot as usize] = n as u32;
                    *slot += 1;
                }
            }
        }
        counts.truncate(cells + 1);
        grid.starts = counts;
        grid.items = items;
        grid
    }

    fn cell_index(&self, x: u32, y: u32) -> usize {
        y as usize * self.size[0] + x as usize
    }

    /// The first and last cells in x, then in y, of a rectangle (clamped to the grid).
    fn cell_range(&self, lo: [f64; 2], hi: [f64; 2]) -> [u32; 4] {
        // Truncation is the floor for the non-negative (and cheaper: without SSE4.1, `floor`
        // is a call into libm, a twentieth of building a world).
        let index = |v: f64, i: usize| {
            ((((v - self.min[i]) / self.cell).max(0.0) as usize).min(self.size[i] - 1)) as u32
        };
        [
            index(lo[0], 0),
            index(hi[0], 0),
            index(lo[1], 1),
            index(hi[1], 1),
        ]
    }

    fn cell_items(&self, k: usize) -> &[u32] {
        &self.items[self.starts[k] as usize..self.starts[k + 1] as usize]
    }

    /// Calls `found` once with each thing whose footprint shares a cell with the rectangle
    /// (a superset of those that overlap it), cell by cell. A thing spanning several cells is
    /// reported in the first of them the rectangle also covers.
    pub(crate) fn for_each_near(&self, lo: [f64; 2], hi: [f64; 2], mut found: impl FnMut(u32)) {
        let outside = (0..2)
            .any(|i| hi[i] < self.min[i] || lo[i] > self.min[i] + self.cell * self.size[i] as f64);
        if outside {
            return;
        }
        let [qx0, qx1, qy0, qy1] = self.cell_range(lo, hi);
        for y in qy0..=qy1 {
            for x in qx0..=qx1 {
                for &n in self.cell_items(self.cell_index(x, y)) {
                    let [x0, _, y0, _] = self.ranges[n as usize];
                    if x == x0.max(qx0) && y == y0.max(qy0) {
                        found(n);
                    }
                }
            }
        }
    }

    /// Walks the cells a ray crosses (from `origin` along `direction`, seen from above; the
    /// distances are along the ray itself, whose horizontal part `direction` is), nearest
    /// first, up to `max_distance`. `visit` gets each cell's things and the distance at which
    /// the ray leaves the cell, and returns `true` to stop.
    pub(crate) fn walk(
        &self,
        origin: [f64; 2],
        direction: [f64; 2],
        max_distance: f64,
        mut visit: impl FnMut(&[u32], f64) -> bool,
    ) {
        let (o, d) = (origin, direction);
        // A ray from nowhere (a car thrown to infinity or NaN) meets nothing, and its walk
        // would never end.
        let finite = o.iter().chain(&d).all(|v| v.is_finite());
        if !finite || max_distance.is_nan() {
            return;
        }
        // Clip the ray to the grid's rectangle.
        let (mut enter, mut leave) = (0.0f64, max_distance);
        for i in 0..2 {
            let (lo, hi) = (self.min[i], self.min[i] + self.cell * self.size[i] as f64);
            if d[i].abs() < 1e-12 {
                if o[i] < lo || o[i] > hi {
                    return;
                }
                continue;
            }
            let (a, b) = ((lo - o[i]) / d[i], (hi - o[i]) / d[i]);
            enter = enter.max(a.min(b));
            leave = leave.min(a.max(b));
        }
        if enter > leave {
            return;
        }
        let mut cell = [0usize; 2];
        let mut step = [0isize; 2];
        let mut next = [f64::INFINITY; 2];
        let mut delta = [f64::INFINITY; 2];
        for i in 0..2 {
            let at = (o[i] + d[i] * enter - self.min[i]) / self.cell;
            cell[i] = (at.max(0.0) as usize).min(self.size[i] - 1);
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
        loop {
            let exit = next[0].min(next[1]);
            let k = cell[1] * self.size[0] + cell[0];
            // An exit at infinity: the ray leaves no more cells (it does not move across).
            if visit(self.cell_items(k), exit) || exit > leave || exit == f64::INFINITY {
                return;
            }
            let axis = usize::from(next[1] < next[0]);
            let moved = cell[axis] as isize + step[axis];
            if moved < 0 || moved as usize >= self.size[axis] {
                return;
            }
            cell[axis] = moved as usize;
            next[axis] += delta[axis];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x: f64, y: f64, side: f64) -> Footprint {
        Footprint {
            lo: [x, y],
            hi: [x + side, y + side],
        }
    }

    #[test]
    fn a_rectangle_finds_each_thing_it_shares_a_cell_with_once() {
        // Ten squares along x, 3 m wide, 5 m apart, in 8 m cells: some span two cells.
        let things: Vec<_> = (0..10).map(|k| square(5.0 * k as f64, 0.0, 3.0)).collect();
        let grid = FootprintGrid::new(&things, 8.0);
        let mut found = Vec::new();
        grid.for_each_near([0.0, 0.0], [49.0, 1.0], |n| found.push(n));
        found.sort_unstable();
        assert_eq!(found, (0..10).collect::<Vec<_>>(), "each once");
        // A rectangle inside the cell from 16 to 24 m sees the squares at 15 and 20 m only.
        let mut near = Vec::new();
        grid.for_each_near([17.0, 0.5], [18.0, 0.6], |n| near.push(n));
        near.sort_unstable();
        assert_eq!(near, vec![3, 4]);
        // One outside the grid sees nothing.
        let mut far = Vec::new();
        grid.for_each_near([100.0, 0.0], [110.0, 1.0], |n| far.push(n));
        assert!(far.is_empty());
    }

    #[test]
    fn a_ray_visits_the_cells_it_crosses_in_order() {
        let things: Vec<_> = (0..10)
            .map(|k| square(8.0 * k as f64 + 1.0, 1.0, 2.0))
            .collect();
        let grid = FootprintGrid::new(&things, 8.0);
        let mut seen = Vec::new();
        // Along x at y = 2, from x = 0.5: the grid starts at x = 1, so the cells' exits are at
        // 8.5, 16.5, … m.
        grid.walk([0.5, 2.0], [1.0, 0.0], 30.0, |items, exit| {
            seen.push((items.to_vec(), exit));
            false
        });
        let expected: Vec<_> = (0..4).map(|k| (vec![k], 8.0 * k as f64 + 8.5)).collect();
        assert_eq!(seen, expected);
        // A vertical ray (no horizontal part) sees its own cell only.
        let mut cells = 0;
        grid.walk([17.0, 2.0], [0.0, 0.0], 5.0, |items, _| {
            assert_eq!(items, [2]);
            cells += 1;
            false
        });
        assert_eq!(cells, 1);
    }

    #[test]
    fn a_ray_from_nowhere_or_without_end_stops() {
        let things: Vec<_> = (0..10)
            .map(|k| square(8.0 * k as f64 + 1.0, 1.0, 2.0))
            .collect();
        let grid = FootprintGrid::new(&things, 8.0);
        let mut visits = 0;
        let mut count = |_: &[u32], _: f64| {
            visits += 1;
            false
        };
        // Straight down with no end; from NaN or infinity; along NaN; up to NaN.
        grid.walk([17.0, 2.0], [0.0, 0.0], f64::INFINITY, &mut count);
        grid.walk([f64::NAN, 2.0], [0.0, 0.0], f64::INFINITY, &mut count);
        grid.walk([17.0, f64::INFINITY], [1.0, 0.0], 5.0, &mut count);
        grid.walk([17.0, 2.0], [f64::NAN, f64::NAN], f64::INFINITY, &mut count);
        grid.walk([17.0, 2.0], [0.0, 1.0], f64::NAN, &mut count);
        assert_eq!(visits, 1, "only the first walk visits a cell");
        // Along x with no end: the cells to the grid's edge, then it stops.
        let mut cells = 0;
        grid.walk([0.5, 2.0], [1.0, 0.0], f64::INFINITY, |_, _| {
            cells += 1;
            false
        });
        assert_eq!(cells, 10);
    }
}
