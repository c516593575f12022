//! A grid over the ground's triangles seen from above, for the ray casts the cached triangle
//! cannot answer: a ray walks the cells it crosses and tests the triangles listed there with
//! parry's ray–triangle test, the one rapier's meshes use, so a hit lands where rapier's would.

use nalgebra::Vector3;
use rapier3d::geometry::Ray;
use rapier3d::parry::query::RayCast;
use rapier3d::parry::shape::Triangle;

use crate::convert::to_glam;
use crate::footprint_grid::{Footprint, FootprintGrid};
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

#[derive(Debug, Clone)]
pub(crate) struct TriangleGrid {
    grid: FootprintGrid,
    /// Where each mesh's triangles start in the grid's numbering (all the meshes' triangles
    /// in order).
    starts: Vec<u32>,
}

/// The corners of a mesh's triangle.
pub(crate) fn corners(mesh: &Mesh, triangle: &[u32; 3]) -> [Vector3<f64>; 3] {
    triangle.map(|k| mesh.vertices[k as usize])
}

/// A triangle's extent seen from above, with the slack.
pub(crate) fn footprint([a, b, c]: &[Vector3<f64>; 3]) -> Footprint {
    Footprint {
        lo: [a.x.min(b.x).min(c.x) - SLACK, a.y.min(b.y).min(c.y) - SLACK],
        hi: [a.x.max(b.x).max(c.x) + SLACK, a.y.max(b.y).max(c.y) + SLACK],
    }
}

impl TriangleGrid {
    /// The grid over the meshes' triangles, given their [`footprint`]s in the meshes' order;
    /// [`TriangleGrid::cast`] must be given the same meshes.
    pub(crate) fn new(meshes: &[Mesh], footprints: &[Footprint]) -> Self {
        let mut starts = Vec::with_capacity(meshes.len());
        let mut count = 0;
        for mesh in meshes {
            starts.push(count);
            count += mesh.triangles.len() as u32;
        }
        debug_assert_eq!(count as usize, footprints.len(), "one footprint a triangle");
        TriangleGrid {
            grid: FootprintGrid::new(footprints, CELL),
            starts,
        }
    }

    /// Which mesh and triangle the `n`-th triangle is.
    fn triangle_ref(&self, n: u32) -> TriangleRef {
        let mesh = self.starts.partition_point(|&s| s <= n) - 1;
        TriangleRef {
            mesh: mesh as u32,
            triangle: n - self.starts[mesh],
        }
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
        self.grid.walk(
            [origin.x, origin.y],
            [direction.x, direction.y],
            max_distance,
            |list, exit| {
                for &n in list {
                    let at = self.triangle_ref(n);
                    let mesh = &meshes[at.mesh as usize];
                    let [a, b, c] = corners(mesh, &mesh.triangles[at.triangle as usize]);
                    let triangle = Triangle::new(to_glam(&a), to_glam(&b), to_glam(&c));
                    let Some(hit) =
                        triangle.cast_local_ray_and_get_normal(&ray, best_distance, false)
                    else {
                        continue;
                    };
                    let nearer = hit.time_of_impact < best_distance;
                    let first = |(m, d, _): (TriangleRef, f64, Vector3<f64>)| {
                        hit.time_of_impact == d && (at.mesh, at.triangle) < (m.mesh, m.triangle)
                    };
                    if nearer || best.is_some_and(first) {
                        best_distance = hit.time_of_impact;
                        let normal = Vector3::new(hit.normal.x, hit.normal.y, hit.normal.z);
                        best = Some((at, hit.time_of_impact, normal));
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
