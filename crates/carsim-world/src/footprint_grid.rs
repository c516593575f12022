//! A uniform grid over things seen from above (their footprints: rectangles in x and y),
//! built in one pass and queried two ways: the cells a ray crosses, in order (a 2D DDA), and
//! the things whose footprints overlap a rectangle. The walls keep one; the ground keeps one
//! layout of cells with a list per mesh, each built the first time a ray needs it.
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

/// A rectangle of cells: the first and last in x, then the first and last in y.
pub(crate) type CellRange = [u32; 4];

/// At most this many cells (a circuit is a few kilometres across: some tens of thousands).
const MAX_CELLS: usize = 1 << 20;

/// Where the cells lie: square, `cell` metres wide, from `min`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GridLayout {
    min: [f64; 2],
    cell: f64,
    size: [usize; 2],
}

impl GridLayout {
    /// Cells about `cell` metres wide over the rectangle from `lo` to `hi` (wider where the
    /// area would need more than a million cells); one cell over nothing (`lo` above `hi`).
    pub(crate) fn over(mut lo: [f64; 2], mut hi: [f64; 2], cell: f64) -> Self {
        if (0..2).any(|i| lo[i] > hi[i]) {
            (lo, hi) = ([0.0; 2], [1.0; 2]);
        }
        let mut cell = cell;
        let cells = |cell: f64| [0, 1].map(|i| ((hi[i] - lo[i]) / cell) as usize + 1);
        while cells(cell)[0] * cells(cell)[1] > MAX_CELLS {
            cell *= 2.0;
        }
        GridLayout {
            min: lo,
            cell,
            size: cells(cell),
        }
    }

    /// The rectangle around all the footprints (the layout of [`FootprintGrid::new`]).
    pub(crate) fn around(footprints: &[Footprint], cell: f64) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for f in footprints {
            for i in 0..2 {
                lo[i] = lo[i].min(f.lo[i]);
                hi[i] = hi[i].max(f.hi[i]);
            }
        }
        GridLayout::over(lo, hi, cell)
    }

    /// All the cells.
    pub(crate) fn all(&self) -> CellRange {
        [0, self.size[0] as u32 - 1, 0, self.size[1] as u32 - 1]
    }

    /// The cells of a rectangle (clamped to the grid).
    pub(crate) fn cell_range(&self, lo: [f64; 2], hi: [f64; 2]) -> CellRange {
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

    /// Whether the rectangle lies wholly outside the grid.
    fn misses(&self, lo: [f64; 2], hi: [f64; 2]) -> bool {
        (0..2).any(|i| hi[i] < self.min[i] || lo[i] > self.min[i] + self.cell * self.size[i] as f64)
    }

    /// Walks the cells a ray crosses (from `origin` along `direction`, seen from above; the
    /// distances are along the ray itself, whose horizontal part `direction` is), nearest
    /// first, up to `max_distance`. `visit` gets each cell (x, y) and the distance at which
    /// the ray leaves it, and returns `true` to stop.
    pub(crate) fn walk(
        &self,
        origin: [f64; 2],
        direction: [f64; 2],
        max_distance: f64,
        mut visit: impl FnMut([usize; 2], f64) -> bool,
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
            // An exit at infinity: the ray leaves no more cells (it does not move across).
            if visit(cell, exit) || exit > leave || exit == f64::INFINITY {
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

/// Lists of things per cell for a rectangle of cells: cell k's things are
/// `items[starts[k]..starts[k + 1]]`, in the order they were given.
#[derive(Debug, Clone)]
pub(crate) struct CellLists {
    area: CellRange,
    width: usize,
    starts: Vec<u32>,
    items: Vec<u32>,
}

impl CellLists {
    /// Each thing's cells (`ranges`, a thing's number its place there), bucketed over the
    /// cells of `area`, which holds them all.
    pub(crate) fn new(ranges: &[CellRange], area: CellRange) -> Self {
        let [ax0, ax1, ay0, ay1] = area;
        let width = (ax1 - ax0 + 1) as usize;
        let cells = width * (ay1 - ay0 + 1) as usize;
        let row = |y: u32| (y - ay0) as usize * width;
        // A counting sort. Count each cell's things two places on (counts[k + 2]), so that
        // after the running sum counts[k + 1] is where cell k starts; filling moves it on to
        // where the cell ends, which is where cell k + 1 starts. A thing's cells in one row
        // are neighbours in `counts`, so each row is one slice.
        let mut counts = vec![0u32; cells + 2];
        for &[x0, x1, y0, y1] in ranges {
            let (x0, x1) = ((x0 - ax0) as usize, (x1 - ax0) as usize);
            for y in y0..=y1 {
                let at = row(y) + 2;
                for count in &mut counts[at + x0..=at + x1] {
                    *count += 1;
                }
            }
        }
        for k in 1..counts.len() {
            counts[k] += counts[k - 1];
        }
        let mut items = vec![0u32; counts[cells + 1] as usize];
        for (n, &[x0, x1, y0, y1]) in ranges.iter().enumerate() {
            let (x0, x1) = ((x0 - ax0) as usize, (x1 - ax0) as usize);
            for y in y0..=y1 {
                let at = row(y) + 1;
                for slot in &mut counts[at + x0..=at + x1] {
                    items[*slot as usize] = n as u32;
                    *slot += 1;
                }
            }
        }
        counts.truncate(cells + 1);
        CellLists {
            area,
            width,
            starts: counts,
            items,
        }
    }

    /// The things of cell (x, y); none outside the area.
    #[inline]
    pub(crate) fn at(&self, [x, y]: [usize; 2]) -> &[u32] {
        let [x0, x1, y0, y1] = self.area.map(|v| v as usize);
        if x < x0 || x > x1 || y < y0 || y > y1 {
            return &[];
        }
        let k = (y - y0) * self.width + (x - x0);
        &self.items[self.starts[k] as usize..self.starts[k + 1] as usize]
    }
}

/// Footprints bucketed by square cells.
#[derive(Debug, Clone)]
pub(crate) struct FootprintGrid {
    layout: GridLayout,
    lists: CellLists,
    /// Each thing's cells.
    ranges: Vec<CellRange>,
}

impl FootprintGrid {
    /// Buckets the footprints into cells about `cell` metres wide (wider where the area would
    /// need more than a million cells). A thing's number is its place in `footprints`.
    pub(crate) fn new(footprints: &[Footprint], cell: f64) -> Self {
        let layout = GridLayout::around(footprints, cell);
        let ranges: Vec<CellRange> = footprints
            .iter()
            .map(|f| layout.cell_range(f.lo, f.hi))
            .collect();
        FootprintGrid {
            lists: CellLists::new(&ranges, layout.all()),
            layout,
            ranges,
        }
    }

    /// Calls `found` once with each thing whose footprint shares a cell with the rectangle
    /// (a superset of those that overlap it), cell by cell. A thing spanning several cells is
    /// reported in the first of them the rectangle also covers.
    pub(crate) fn for_each_near(&self, lo: [f64; 2], hi: [f64; 2], mut found: impl FnMut(u32)) {
        if self.layout.misses(lo, hi) {
            return;
        }
        let [qx0, qx1, qy0, qy1] = self.layout.cell_range(lo, hi);
        for y in qy0..=qy1 {
            for x in qx0..=qx1 {
                for &n in self.lists.at([x as usize, y as usize]) {
                    let [x0, _, y0, _] = self.ranges[n as usize];
                    if x == x0.max(qx0) && y == y0.max(qy0) {
                        found(n);
                    }
                }
            }
        }
    }

    /// Walks the cells a ray crosses, as [`GridLayout::walk`] does, giving `visit` each
    /// cell's things.
    pub(crate) fn walk(
        &self,
        origin: [f64; 2],
        direction: [f64; 2],
        max_distance: f64,
        mut visit: impl FnMut(&[u32], f64) -> bool,
    ) {
        self.layout
            .walk(origin, direction, max_distance, |cell, exit| {
                visit(self.lists.at(cell), exit)
            });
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
