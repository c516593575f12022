//! A uniform grid of points in the horizontal plane, for "which samples lie near here?" while
//! building and checking a track.

use std::collections::HashMap;

use nalgebra::Vector3;

/// Indices of points bucketed by square cells.
pub(crate) struct SpatialGrid {
    cell: f64,
    buckets: HashMap<(i64, i64), Vec<usize>>,
}

impl SpatialGrid {
    /// Buckets the points (by their x and y) into cells `cell` metres wide.
    pub(crate) fn new<'a>(points: impl IntoIterator<Item = &'a Vector3<f64>>, cell: f64) -> Self {
        let mut grid = SpatialGrid {
            cell,
            buckets: HashMap::new(),
        };
        for (i, p) in points.into_iter().enumerate() {
            grid.buckets.entry(grid.key(p)).or_default().push(i);
        }
        grid
    }

    fn key(&self, p: &Vector3<f64>) -> (i64, i64) {
        (
            (p.x / self.cell).floor() as i64,
            (p.y / self.cell).floor() as i64,
        )
    }

    /// The indices of every point in the cell of `p` and the eight around it: every point
    /// within one cell width of `p`, and some a little farther.
    pub(crate) fn near(&self, p: &Vector3<f64>) -> impl Iterator<Item = usize> + '_ {
        let (cx, cy) = self.key(p);
        (-1..=1)
            .flat_map(move |dx| (-1..=1).map(move |dy| (cx + dx, cy + dy)))
            .filter_map(|k| self.buckets.get(&k))
            .flatten()
            .copied()
    }
}
