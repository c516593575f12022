//! A grid over the ground's triangles seen from above, for the ray casts the cached triangle
//! cannot answer: a ray walks the cells it crosses and tests the triangles listed there with
//! parry's ray–triangle test, the one rapier's meshes use, so a hit lands where rapier's would.

use std::sync::OnceLock;

use nalgebra::Vector3;
use rapier3d::geometry::Ray;
use rapier3d::parry::query::RayCast;
use rapier3d::parry::shape::Triangle;

use crate::convert::to_glam;
use crate::footprint_grid::{CellLists, CellRange, Footprint, GridLayout};
use crate::ground::TriangleRef;
use crate::mesh::Mesh;

/// Side of a cell, m: a couple of road samples long, about a road wide.
const CELL: f64 = 8.0;

/// Slack around each triangle's footprint, m, so that a ray meeting a triangle on its edge
/// (where the arithmetic may put the point a rounding outside) still finds it in the cell.
const SLACK: f64 = 1e-6;

/// A hit of a ray on one of the triangles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TriangleHit {
    pub(crate) triangle: TriangleRef,
    /// Distance along the ray.
    pub(crate) distance: f64,
    /// The triangle's unit normal, facing the ray's origin.
    pub(crate) normal: Vector3<f64>,
}

/// The ground's triangles seen from above: one layout of cells for all the meshes, and for
/// each mesh the lists of its triangles in the cells its extent covers, built the first time
/// a ray crosses one of them. Building them all at once was most of building a circuit's
/// world, and a race needs few of them early on (the run-off and terrain far from where the
/// cars are, none at all of a world built only to be looked at or measured).
#[derive(Debug, Clone)]
pub(crate) struct TriangleGrid {
    layout: GridLayout,
    /// Blocks of [`BLOCK`] × [`BLOCK`] cells, each listing the meshes whose extents reach it,
    /// in the meshes' order.
    blocks: CellLists,
    meshes: Vec<MeshCells>,
}

/// Cells a side of a block: a block lists a handful of meshes (the road, the run-off and the
/// terrain of a stretch or two).
const BLOCK: usize = 8;

/// One mesh in the grid: the cells its extent covers, and its triangles in each of them once
/// a ray has needed them (the cells of a triangle are those of its [`footprint`]).
#[derive(Debug, Clone)]
struct MeshCells {
    area: CellRange,
    triangles: OnceLock<CellLists>,
}

/// The corners of a mesh's triangle.
pub(crate) fn corners(mesh: &Mesh, triangle: &[u32; 3]) -> [Vector3<f64>; 3] {
    triangle.map(|k| mesh.vertices[k as usize])
}

/// A mesh's extent seen from above, with the slack: that of all its triangles' footprints
/// when, as in every mesh the world builds, each vertex is a corner of some triangle.
fn extent(mesh: &Mesh) -> Footprint {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    // Comparisons rather than `f64::min`: the same bounds (a NaN is passed over either way),
    // and they compile to single instructions.
    for v in &mesh.vertices {
        for (i, value) in [v.x, v.y].into_iter().enumerate() {
            if value < lo[i] {
                lo[i] = value;
            }
            if value > hi[i] {
                hi[i] = value;
            }
        }
    }
    Footprint {
        lo: [lo[0] - SLACK, lo[1] - SLACK],
        hi: [hi[0] + SLACK, hi[1] + SLACK],
    }
}

/// A triangle's extent seen from above, with the slack.
pub(crate) fn footprint([a, b, c]: &[Vector3<f64>; 3]) -> Footprint {
    Footprint {
        lo: [a.x.min(b.x).min(c.x) - SLACK, a.y.min(b.y).min(c.y) - SLACK],
        hi: [a.x.max(b.x).max(c.x) + SLACK, a.y.max(b.y).max(c.y) + SLACK],
    }
}

impl TriangleGrid {
    /// The grid over the meshes' triangles; [`TriangleGrid::cast`] must be given the same
    /// meshes. Only each mesh's extent is worked out here.
    pub(crate) fn new(meshes: &[Mesh]) -> Self {
        let extents: Vec<Footprint> = meshes.iter().map(extent).collect();
        let layout = GridLayout::around(&extents, CELL);
        let areas: Vec<CellRange> = extents
            .iter()
            .map(|e| layout.cell_range(e.lo, e.hi))
            .collect();
        let block = |v: u32| v / BLOCK as u32;
        let block_ranges: Vec<CellRange> = areas.iter().map(|a| a.map(block)).collect();
        TriangleGrid {
            blocks: CellLists::new(&block_ranges, layout.all().map(block)),
            layout,
            meshes: areas
                .into_iter()
                .map(|area| MeshCells {
                    area,
                    triangles: OnceLock::new(),
                })
                .collect(),
        }
    }

    /// How many meshes have had their triangles listed (for tests).
    #[cfg(test)]
    pub(crate) fn listed(&self) -> usize {
        self.meshes
            .iter()
            .filter(|m| m.triangles.get().is_some())
            .count()
    }

    /// The triangles of mesh `m` in a cell, listing the mesh's triangles first if no ray has
    /// needed them yet.
    fn triangles_in(&self, meshes: &[Mesh], m: usize, cell: [usize; 2]) -> &[u32] {
        let here = &self.meshes[m];
        let [x0, x1, y0, y1] = here.area.map(|v| v as usize);
        if cell[0] < x0 || cell[0] > x1 || cell[1] < y0 || cell[1] > y1 {
            return &[];
        }
        here.triangles
            .get_or_init(|| {
                let mesh = &meshes[m];
                let ranges: Vec<CellRange> = mesh
                    .triangles
                    .iter()
                    .map(|t| {
                        let f = footprint(&corners(mesh, t));
                        self.layout.cell_range(f.lo, f.hi)
                    })
                    .collect();
                CellLists::new(&ranges, here.area)
            })
            .at(cell)
    }

    /// The nearest triangle along a ray (unit `direction`) nearer than `max_distance`; both
    /// faces count. Of two at the same distance, the first in the meshes' order.
    pub(crate) fn cast(
        &self,
        meshes: &[Mesh],
        origin: &Vector3<f64>,
        direction: &Vector3<f64>,
        max_distance: f64,
    ) -> Option<TriangleHit> {
        let ray = Ray::new(to_glam(origin), to_glam(direction));
        let mut best: Option<(TriangleRef, f64, Vector3<f64>)> = None;
        let mut best_distance = max_distance;
        self.layout.walk(
            [origin.x, origin.y],
            [direction.x, direction.y],
            max_distance,
            |cell, exit| {
                // Mesh by mesh, each mesh's triangles in order: the order of the meshes'
                // triangles, which settles a tie.
                let block = cell.map(|v| v / BLOCK);
                for &m in self.blocks.at(block) {
                    let mesh = &meshes[m as usize];
                    for &n in self.triangles_in(meshes, m as usize, cell) {
                        let at = TriangleRef {
                            mesh: m,
                            triangle: n,
                        };
                        let [a, b, c] = corners(mesh, &mesh.triangles[n as usize]);
                        let triangle = Triangle::new(to_glam(&a), to_glam(&b), to_glam(&c));
                        let Some(hit) =
                            triangle.cast_local_ray_and_get_normal(&ray, best_distance, false)
                        else {
                            continue;
                        };
                        let nearer = hit.time_of_impact < best_distance;
                        let first = |(r, d, _): (TriangleRef, f64, Vector3<f64>)| {
                            hit.time_of_impact == d && (at.mesh, at.triangle) < (r.mesh, r.triangle)
                        };
                        if nearer || best.is_some_and(first) {
                            best_distance = hit.time_of_impact;
                            let normal = Vector3::new(hit.normal.x, hit.normal.y, hit.normal.z);
                            best = Some((at, hit.time_of_impact, normal));
                        }
                    }
                }
                best.is_some_and(|(_, d, _)| d <= exit)
            },
        );
        best.map(|(triangle, distance, normal)| TriangleHit {
            triangle,
            distance,
            normal,
        })
    }
}
