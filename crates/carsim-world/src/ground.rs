//! Ground contact: ray casts against the road and terrain meshes.
//!
//! Each wheel first tests the triangle it touched last step, with a small tolerance on the
//! barycentric coordinates, so a ray that lands exactly on an edge or a vertex shared by two
//! triangles (or on the seam between two meshes) still hits (rapier issues #165 and #524 report
//! misses there). Only when the wheel has moved off that triangle is a grid of all the
//! triangles searched, and if even that misses, the neighbours of the last triangle are tried.

use std::sync::OnceLock;

use nalgebra::Vector3;
use rapier3d::geometry::{ColliderBuilder, Ray};

use crate::colliders::StaticColliders;

use crate::convert::{to_glam, to_na};
use crate::ground_grid::{self, TriangleGrid};
use crate::mesh::{Mesh, SurfaceKind};

/// Barycentric slack of the cached-triangle test: about a micrometre on a 3 m triangle.
const EDGE_TOLERANCE: f64 = 1e-7;
/// How many triangles on either side of the cached one the last-resort search tries.
const NEIGHBOUR_SEARCH: usize = 8;

/// A triangle of one of the ground meshes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct TriangleRef {
    /// Index of the mesh.
    pub mesh: u32,
    /// Index of the triangle in the mesh.
    pub triangle: u32,
}

/// Where a ray met the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundHit {
    /// The contact point.
    pub point: Vector3<f64>,
    /// Distance along the ray.
    pub distance: f64,
    /// Unit normal of the surface, pointing up.
    pub normal: Vector3<f64>,
    /// The triangle hit.
    pub triangle: TriangleRef,
    /// Road or terrain.
    pub kind: SurfaceKind,
}

/// How a hit was found (for tests and statistics).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HitSource {
    /// The triangle touched last time.
    Cached,
    /// The grid of all the ground's triangles.
    Grid,
    /// The neighbours of the last triangle, after the grid missed.
    Neighbours,
}

/// A triangle ready for the ray tests: a corner, the two edges from it, the unit normal
/// (pointing up), and the inverse of its edges seen from above (for the vertical test), all
/// computed once when the ground is built.
#[derive(Debug, Clone, Copy)]
struct Facet {
    a: Vector3<f64>,
    ab: Vector3<f64>,
    ac: Vector3<f64>,
    normal: Vector3<f64>,
    /// Rows of the inverse of the 2×2 matrix [ab.xy ac.xy]: barycentric (u, v) of a point
    /// seen from above; zero for a triangle standing on edge (no vertical ray meets it).
    inverse: [[f64; 2]; 2],
}

impl Facet {
    fn new([a, b, c]: [Vector3<f64>; 3]) -> Self {
        let (ab, ac) = (b - a, c - a);
        let n = ab.cross(&ac);
        let length = n.norm();
        let normal = if length > 0.0 {
            n / length
        } else {
            Vector3::z()
        };
        let det = ab.x * ac.y - ab.y * ac.x;
        let inverse = if det.abs() > 1e-12 {
            let k = 1.0 / det;
            [[ac.y * k, -ac.x * k], [-ab.y * k, ab.x * k]]
        } else {
            [[0.0; 2]; 2]
        };
        Facet {
            a,
            ab,
            ac,
            normal: if normal.z < 0.0 { -normal } else { normal },
            inverse,
        }
    }

    /// The height of the triangle's plane at (x, y), if the point lies over the triangle
    /// (with the same small tolerance on the edges as the ray test).
    #[inline(always)]
    fn height_at(&self, x: f64, y: f64) -> Option<f64> {
        if self.inverse == [[0.0; 2]; 2] {
            return None;
        }
        let (dx, dy) = (x - self.a.x, y - self.a.y);
        let u = self.inverse[0][0] * dx + self.inverse[0][1] * dy;
        let v = self.inverse[1][0] * dx + self.inverse[1][1] * dy;
        let inside = u >= -EDGE_TOLERANCE && v >= -EDGE_TOLERANCE && u + v <= 1.0 + EDGE_TOLERANCE;
        inside.then(|| self.a.z + u * self.ab.z + v * self.ac.z)
    }
}

/// The ground meshes, ready for ray casts.
pub struct GroundIndex {
    meshes: Vec<Mesh>,
    /// Each mesh's triangles, ready for the cached test once a wheel has touched the mesh.
    facets: Vec<OnceLock<Vec<Facet>>>,
    /// All the triangles, for a search from scratch.
    grid: TriangleGrid,
    /// Rapier's colliders for the same meshes, built on first use: only
    /// [`GroundIndex::cast_pipeline`] asks for them.
    colliders: OnceLock<StaticColliders>,
}

impl std::fmt::Debug for GroundIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GroundIndex")
            .field("meshes", &self.meshes.len())
            .finish()
    }
}

impl GroundIndex {
    /// Indexes the meshes. Meshes with no triangles are skipped.
    ///
    /// Little is worked out here: each mesh's triangles are readied for the ray tests, and
    /// listed in the grid's cells, the first time a ray needs them.
    pub fn new(meshes: Vec<Mesh>) -> Self {
        let meshes: Vec<Mesh> = meshes
            .into_iter()
            .filter(|m| !m.triangles.is_empty())
            .collect();
        GroundIndex {
            grid: TriangleGrid::new(&meshes),
            facets: meshes.iter().map(|_| OnceLock::new()).collect(),
            meshes,
            colliders: OnceLock::new(),
        }
    }

    /// Mesh `m`'s triangles, ready for the ray tests.
    #[inline]
    fn facets(&self, m: u32) -> Option<&[Facet]> {
        let facets = self.facets.get(m as usize)?.get_or_init(|| {
            let mesh = &self.meshes[m as usize];
            mesh.triangles
                .iter()
                .map(|t| Facet::new(ground_grid::corners(mesh, t)))
                .collect()
        });
        Some(facets)
    }

    /// Rapier's colliders for the meshes, each tagged with its mesh's index.
    fn colliders(&self) -> &StaticColliders {
        self.colliders.get_or_init(|| {
            StaticColliders::new(self.meshes.iter().enumerate().filter_map(|(k, mesh)| {
                let vertices = mesh.vertices.iter().map(to_glam).collect();
                // A mesh rapier refuses is left out: this is a reference for tests.
                ColliderBuilder::trimesh(vertices, mesh.triangles.clone())
                    .ok()
                    .map(|b| b.user_data(k as u128))
            }))
        })
    }

    /// The meshes.
    pub fn meshes(&self) -> &[Mesh] {
        &self.meshes
    }

    /// Number of triangles in all meshes.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.triangles.len()).sum()
    }

    /// Casts a ray (unit `direction`) up to `max_distance`, trying `cached` first.
    pub fn cast(
        &self,
        origin: &Vector3<f64>,
        direction: &Vector3<f64>,
        max_distance: f64,
        cached: Option<TriangleRef>,
    ) -> Option<(GroundHit, HitSource)> {
        let (tri, t, source) = self.cast_lean(origin, direction, max_distance, cached)?;
        Some((self.hit(tri, origin, direction, t), source))
    }

    /// [`GroundIndex::cast`] without the hit's details: the triangle, the distance along the
    /// ray and how it was found (the wheel rays' path, four per car and step).
    pub(crate) fn cast_lean(
        &self,
        origin: &Vector3<f64>,
        direction: &Vector3<f64>,
        max_distance: f64,
        cached: Option<TriangleRef>,
    ) -> Option<(TriangleRef, f64, HitSource)> {
        if let Some(tri) = cached {
            if let Some(t) = self.ray(tri, origin, direction, max_distance) {
                return Some((tri, t, HitSource::Cached));
            }
            // A wheel that left its triangle is nearly always on one of the next few of the
            // same ribbon (meshes are laid out along the road).
            if let Some((tri, t)) = self.cast_neighbours(tri, 3, origin, direction, max_distance) {
                return Some((tri, t, HitSource::Cached));
            }
        }
        if let Some(hit) = self
            .grid
            .cast(&self.meshes, origin, direction, max_distance)
        {
            return Some((hit.triangle, hit.distance, HitSource::Grid));
        }
        let (tri, t) =
            self.cast_neighbours(cached?, NEIGHBOUR_SEARCH, origin, direction, max_distance)?;
        Some((tri, t, HitSource::Neighbours))
    }

    /// The highest ground below `top` and above `bottom` at (x, y): a vertical ray, as the
    /// wheels cast them. The cached triangle and its neighbours are tested from above (a
    /// point-in-triangle test and the plane's height, no division); the grid of all the
    /// triangles only when they all miss. Returns the triangle, the height and how it was found.
    pub fn height_below(
        &self,
        x: f64,
        y: f64,
        top: f64,
        bottom: f64,
        cached: Option<TriangleRef>,
    ) -> Option<(TriangleRef, f64, HitSource)> {
        if let Some(tri) = cached {
            let facets = self.facets(tri.mesh)?;
            let t = tri.triangle as usize;
            // The cached triangle, then the next few of the same ribbon either side (a plain
            // loop: as an iterator chain this search cost a tenth of the step).
            for offset in [0, 1, -1, 2, -2, 3, -3] {
                let Some(facet) = t.checked_add_signed(offset).and_then(|n| facets.get(n)) else {
                    continue;
                };
                if let Some(z) = facet.height_at(x, y)
                    && (bottom..=top).contains(&z)
                {
                    let triangle = (t as isize + offset) as u32;
                    let tri = TriangleRef {
                        mesh: tri.mesh,
                        triangle,
                    };
                    return Some((tri, z, HitSource::Cached));
                }
            }
        }
        let down = Vector3::new(0.0, 0.0, -1.0);
        let origin = Vector3::new(x, y, top);
        if let Some(hit) = self.grid.cast(&self.meshes, &origin, &down, top - bottom) {
            let z = (origin + down * hit.distance).z;
            return Some((hit.triangle, z, HitSource::Grid));
        }
        let (tri, t) =
            self.cast_neighbours(cached?, NEIGHBOUR_SEARCH, &origin, &down, top - bottom)?;
        Some((tri, top - t, HitSource::Neighbours))
    }

    /// What a mesh is: road or terrain.
    pub(crate) fn kind(&self, mesh: u32) -> SurfaceKind {
        self.meshes
            .get(mesh as usize)
            .map_or(SurfaceKind::Terrain, |m| m.kind)
    }

    fn hit(
        &self,
        triangle: TriangleRef,
        origin: &Vector3<f64>,
        direction: &Vector3<f64>,
        t: f64,
    ) -> GroundHit {
        let normal = self
            .facet(triangle)
            .map_or(Vector3::z(), |facet| facet.normal);
        GroundHit {
            point: origin + direction * t,
            distance: t,
            normal,
            triangle,
            kind: self.kind(triangle.mesh),
        }
    }

    fn facet(&self, tri: TriangleRef) -> Option<&Facet> {
        self.facets(tri.mesh)?.get(tri.triangle as usize)
    }

    fn ray(
        &self,
        tri: TriangleRef,
        origin: &Vector3<f64>,
        direction: &Vector3<f64>,
        max_distance: f64,
    ) -> Option<f64> {
        self.facet(tri)?.ray(origin, direction, max_distance)
    }

    fn cast_neighbours(
        &self,
        tri: TriangleRef,
        reach: usize,
        origin: &Vector3<f64>,
        direction: &Vector3<f64>,
        max_distance: f64,
    ) -> Option<(TriangleRef, f64)> {
        let facets = self.facets(tri.mesh)?;
        let t = tri.triangle as usize;
        (1..=reach)
            .flat_map(|k| [t.checked_add(k), t.checked_sub(k)])
            .flatten()
            .filter_map(|n| Some((n, facets.get(n)?)))
            .find_map(|(n, facet)| {
                let distance = facet.ray(origin, direction, max_distance)?;
                Some((
                    TriangleRef {
                        mesh: tri.mesh,
                        triangle: n as u32,
                    },
                    distance,
                ))
            })
    }

    /// The grid of all the triangles alone (no cache, no tolerance): the nearest triangle
    /// along the ray, with parry's normal for it (pointing up).
    pub fn cast_uncached(
        &self,
        origin: &Vector3<f64>,
        direction: &Vector3<f64>,
        max_distance: f64,
    ) -> Option<GroundHit> {
        let hit = self
            .grid
            .cast(&self.meshes, origin, direction, max_distance)?;
        let normal = if hit.normal.z < 0.0 {
            -hit.normal
        } else {
            hit.normal
        };
        Some(GroundHit {
            point: origin + direction * hit.distance,
            distance: hit.distance,
            normal,
            triangle: hit.triangle,
            kind: self.kind(hit.triangle.mesh),
        })
    }

    /// Rapier's query pipeline alone (no cache, no tolerance), over colliders built on the
    /// first call: a reference for tests and benchmarks, which must agree with
    /// [`GroundIndex::cast_uncached`].
    pub fn cast_pipeline(
        &self,
        origin: &Vector3<f64>,
        direction: &Vector3<f64>,
        max_distance: f64,
    ) -> Option<GroundHit> {
        let colliders = self.colliders();
        let pipeline = colliders.pipeline();
        let ray = Ray::new(to_glam(origin), to_glam(direction));
        let (handle, hit) = pipeline.cast_ray_and_get_normal(&ray, max_distance, false)?;
        let mesh = colliders.index_of(handle)? as u32;
        let triangle = TriangleRef {
            mesh,
            triangle: hit.subshape,
        };
        let mut normal = to_na(hit.normal);
        if normal.z < 0.0 {
            normal = -normal;
        }
        Some(GroundHit {
            point: origin + direction * hit.time_of_impact,
            distance: hit.time_of_impact,
            normal,
            triangle,
            kind: self.meshes[mesh as usize].kind,
        })
    }

    /// One triangle, Möller–Trumbore with a tolerance on the edges; both faces count.
    pub fn cast_triangle(
        &self,
        tri: TriangleRef,
        origin: &Vector3<f64>,
        direction: &Vector3<f64>,
        max_distance: f64,
    ) -> Option<GroundHit> {
        let t = self.ray(tri, origin, direction, max_distance)?;
        Some(self.hit(tri, origin, direction, t))
    }
}

impl Facet {
    /// Where a ray meets the triangle (Möller–Trumbore with a tolerance on the edges; both
    /// faces count): the distance along it, if within `max_distance`.
    #[inline(always)]
    fn ray(
        &self,
        origin: &Vector3<f64>,
        direction: &Vector3<f64>,
        max_distance: f64,
    ) -> Option<f64> {
        let Facet { a, ab, ac, .. } = self;
        let p = direction.cross(ac);
        let det = ab.dot(&p);
        if det.abs() < 1e-12 {
            return None;
        }
        let inv = 1.0 / det;
        let s = origin - a;
        let u = s.dot(&p) * inv;
        if !(-EDGE_TOLERANCE..=1.0 + EDGE_TOLERANCE).contains(&u) {
            return None;
        }
        let q = s.cross(ab);
        let v = direction.dot(&q) * inv;
        if v < -EDGE_TOLERANCE || u + v > 1.0 + EDGE_TOLERANCE {
            return None;
        }
        let t = ac.dot(&q) * inv;
        (0.0..=max_distance).contains(&t).then_some(t)
    }
}

#[cfg(test)]
#[path = "ground_tests.rs"]
mod tests;
