//! The static track in square cells of the ground, each drawn only when its box is in view:
//! the chase camera sees a third of a lap or less, and on lavapipe every vertex drawn costs
//! time whether or not it lands on screen.

use std::ops::Range;

use nalgebra::{Matrix4, Vector3, Vector4};

use crate::scene::Vertex;

/// A cell's side, m: small enough that the camera's view skips most of a lap, large enough
/// that a frame tests a few hundred boxes, not thousands.
pub(crate) const CELL_SIZE: f64 = 60.0;

/// The triangles of one cell: a range of vertices and the box around them.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Cell {
    /// Its vertices in the track's buffer.
    pub range: Range<u32>,
    /// The box's lowest corner, m.
    pub low: Vector3<f64>,
    /// The box's highest corner, m.
    pub high: Vector3<f64>,
}

/// Sorts whole triangles into cells by their centres (in place, keeping their order within a
/// cell) and returns the cells, `first` being the index of `vertices[0]` in the buffer.
pub(crate) fn into_cells(vertices: &mut Vec<Vertex>, first: u32) -> Vec<Cell> {
    let key = |t: &[Vertex]| {
        let centre = |axis: usize| {
            (t.iter().map(|v| f64::from(v.position[axis])).sum::<f64>() / 3.0 / CELL_SIZE).floor()
        };
        (centre(0) as i64, centre(1) as i64)
    };
    let mut triangles: Vec<[Vertex; 3]> = vertices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    triangles.sort_by_key(|t| key(t)); // stable: the order within a cell is kept
    vertices.clear();
    let mut cells: Vec<Cell> = Vec::new();
    let mut last = None;
    for t in &triangles {
        let k = key(t);
        let at = first + vertices.len() as u32;
        if last != Some(k) {
            cells.push(Cell {
                range: at..at,
                low: Vector3::repeat(f64::INFINITY),
                high: Vector3::repeat(f64::NEG_INFINITY),
            });
            last = Some(k);
        }
        if let Some(cell) = cells.last_mut() {
            for v in t {
                let p = Vector3::from(v.position).cast::<f64>();
                cell.low = cell.low.inf(&p);
                cell.high = cell.high.sup(&p);
            }
            cell.range.end = at + 3;
        }
        vertices.extend_from_slice(t);
    }
    cells
}

/// Whether any of the box from `low` to `high` may be inside the view of `view_proj` (clip
/// space with depth 0 to 1): false only when all its corners are beyond one plane of the view.
pub(crate) fn in_view(view_proj: &Matrix4<f64>, low: &Vector3<f64>, high: &Vector3<f64>) -> bool {
    let corners: [Vector4<f64>; 8] = std::array::from_fn(|k| {
        let pick = |bit: usize, axis: usize| {
            if k >> bit & 1 == 0 {
                low[axis]
            } else {
                high[axis]
            }
        };
        view_proj * Vector4::new(pick(0, 0), pick(1, 1), pick(2, 2), 1.0)
    });
    let beyond = |outside: &dyn Fn(&Vector4<f64>) -> bool| corners.iter().all(outside);
    !(beyond(&|c| c.x < -c.w)
        || beyond(&|c| c.x > c.w)
        || beyond(&|c| c.y < -c.w)
        || beyond(&|c| c.y > c.w)
        || beyond(&|c| c.z < 0.0)
        || beyond(&|c| c.z > c.w))
}

/// The vertex ranges of the cells in view of a camera at `eye`, nearest first (so the depth
/// test spares the shading of what they hide: 10 % of a 640×360 chase frame), neighbours
/// merged into one draw; with a `reach`, only the cells with a point that near the eye.
pub(crate) fn visible(
    cells: &[Cell],
    view_proj: &Matrix4<f64>,
    eye: &Vector3<f64>,
    reach: Option<f64>,
) -> Vec<Range<u32>> {
    let mut ranges: Vec<Range<u32>> = Vec::new();
    // From the eye to the nearest point of each box.
    let distance = |c: &Cell| (eye.sup(&c.low).inf(&c.high) - eye).norm();
    let mut seen: Vec<&Cell> = cells
        .iter()
        .filter(|c| reach.is_none_or(|r| distance(c) <= r))
        .filter(|c| in_view(view_proj, &c.low, &c.high))
        .collect();
    seen.sort_by(|a, b| distance(a).total_cmp(&distance(b)));
    for cell in seen {
        match ranges.last_mut() {
            Some(last) if last.end == cell.range.start => last.end = cell.range.end,
            _ => ranges.push(cell.range.clone()),
        }
    }
    ranges
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vertex(x: f32, y: f32, z: f32) -> Vertex {
        Vertex {
            position: [x, y, z],
            normal: [0.0, 0.0, 1.0],
            colour: [1.0; 3],
            previous: [x, y, z],
            surface: 0.0,
        }
    }

    /// A strip of triangles along the x axis from −500 to 500 m, 10 m each.
    fn strip() -> Vec<Vertex> {
        (0..100)
            .flat_map(|k| {
                let x = -500.0 + 10.0 * k as f32;
                [
                    vertex(x, 0.0, 0.0),
                    vertex(x + 10.0, 0.0, 0.0),
                    vertex(x, 5.0, 0.0),
                ]
            })
            .collect()
    }

    #[test]
    fn every_triangle_lands_in_one_cell_whose_box_holds_it() {
        let original = strip();
        let mut sorted = original.clone();
        let cells = into_cells(&mut sorted, 30);
        assert_eq!(sorted.len(), original.len());
        assert_eq!(cells.first().map(|c| c.range.start), Some(30));
        assert_eq!(cells.last().map(|c| c.range.end), Some(30 + 300));
        for pair in cells.windows(2) {
            assert_eq!(pair[0].range.end, pair[1].range.start);
        }
        // Centres from −496.7 to 493.3 m: cells −9 (from −540 m) to 8, each box within its
        // cell plus a triangle's reach.
        assert_eq!(cells.len(), 18);
        for cell in &cells {
            for v in &sorted[(cell.range.start - 30) as usize..(cell.range.end - 30) as usize] {
                let p = Vector3::from(v.position).cast::<f64>();
                assert!(p >= cell.low && p <= cell.high, "{p:?} outside {cell:?}");
            }
            assert!(cell.high.x - cell.low.x <= CELL_SIZE + 10.0);
        }
        // The same triangles, none lost or doubled.
        let key = |v: &Vertex| v.position.map(f32::to_bits);
        let mut a: Vec<_> = original.iter().map(key).collect();
        let mut b: Vec<_> = sorted.iter().map(key).collect();
        a.sort();
        b.sort();
        assert_eq!(a, b);
    }

    #[test]
    fn a_camera_looking_along_the_strip_draws_what_is_ahead_and_not_what_is_behind() {
        let mut vertices = strip();
        let cells = into_cells(&mut vertices, 0);
        // At the origin, 2 m up, looking toward +x; 60° wide, 1 km deep.
        let eye = nalgebra::Point3::new(0.0, 2.5, 2.0);
        let view =
            Matrix4::look_at_rh(&eye, &nalgebra::Point3::new(100.0, 2.5, 0.0), &Vector3::z());
        let proj = nalgebra::Perspective3::new(16.0 / 9.0, 1.0, 0.5, 1000.0).to_homogeneous();
        // nalgebra's depth runs −1 to 1; wgpu's 0 to 1.
        let depth = Matrix4::new(
            1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.0, 0.0, 0.0, 1.0,
        );
        let view_proj = depth * proj * view;
        let drawn = visible(&cells, &view_proj, &eye.coords, None);
        assert_eq!(drawn.len(), 1, "one merged range: {drawn:?}");
        // With a reach of 200 m, what lies farther is left out, and what is nearer kept.
        let near = visible(&cells, &view_proj, &eye.coords, Some(200.0));
        let near_kept: Vec<&Vertex> = near
            .iter()
            .flat_map(|r| &vertices[r.start as usize..r.end as usize])
            .collect();
        assert!(
            near_kept
                .iter()
                .all(|v| f64::from(v.position[0]) < 200.0 + CELL_SIZE)
        );
        assert!(near_kept.iter().any(|v| v.position[0] > 150.0));
        assert!(near_kept.len() < (drawn[0].end - drawn[0].start) as usize);
        let kept = &vertices[drawn[0].start as usize..drawn[0].end as usize];
        // Conservative: every triangle with a corner on screen is drawn...
        for t in vertices.chunks_exact(3) {
            let on_screen = t.iter().any(|v| {
                let c = view_proj
                    * Vector4::new(
                        f64::from(v.position[0]),
                        f64::from(v.position[1]),
                        f64::from(v.position[2]),
                        1.0,
                    );
                c.w > 0.0 && c.x.abs() <= c.w && c.y.abs() <= c.w && (0.0..=c.w).contains(&c.z)
            });
            if on_screen {
                assert!(kept.chunks_exact(3).any(|k| k == t), "{t:?} is on screen");
            }
        }
        // ...and what lies behind the camera (x < −60 m) is not.
        assert!(kept.iter().all(|v| v.position[0] > -60.0));
        assert!(
            kept.len() < vertices.len() * 6 / 10,
            "{} of {}",
            kept.len(),
            vertices.len()
        );
        // Turned round at x = 300 m, it draws the cells toward −x, nearest first.
        let view = Matrix4::look_at_rh(
            &nalgebra::Point3::new(300.0, 2.5, 2.0),
            &nalgebra::Point3::new(200.0, 2.5, 0.0),
            &Vector3::z(),
        );
        let drawn = visible(
            &cells,
            &(depth * proj * view),
            &Vector3::new(300.0, 2.5, 2.0),
            None,
        );
        let first_x = |r: &Range<u32>| f64::from(vertices[r.start as usize].position[0]);
        assert!(drawn.len() > 5, "{drawn:?}");
        assert!(first_x(&drawn[0]) >= 240.0, "{drawn:?}");
        for pair in drawn.windows(2) {
            assert!(first_x(&pair[1]) < first_x(&pair[0]), "{drawn:?}");
        }
    }
}
