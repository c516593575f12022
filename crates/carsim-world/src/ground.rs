//! Ground contact: ray casts against the road and terrain meshes.
//!
//! Each wheel first tests the triangle it touched last step, with a small tolerance on the
//! barycentric coordinates, so a ray that lands exactly on an edge or a vertex shared by two
//! triangles (or on the seam between two meshes) still hits (rapier issues #165 and #524 report
//! misses there). Only when the wheel has moved off that triangle is rapier's query pipeline
//! asked, and if even that misses, the neighbours of the last triangle are tried.

use nalgebra::Vector3;
use rapier3d::geometry::{ColliderBuilder, Ray};

use crate::colliders::StaticColliders;

use crate::convert::{to_glam, to_na};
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
    /// Rapier's query pipeline.
    Pipeline,
    /// The neighbours of the last triangle, after the pipeline missed.
    Neighbours,
}

/// The ground meshes and their rapier colliders.
pub struct GroundIndex {
    meshes: Vec<Mesh>,
    /// Triangle corners, per mesh, ready for the cached test.
    corners: Vec<Vec<[Vector3<f64>; 3]>>,
    colliders: StaticColliders,
}

impl std::fmt::Debug for GroundIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GroundIndex")
            .field("meshes", &self.meshes.len())
            .finish()
    }
}

impl GroundIndex {
    /// Builds colliders for the meshes. Meshes with no triangles are skipped.
    pub fn new(meshes: Vec<Mesh>) -> Self {
        let meshes: Vec<Mesh> = meshes
            .into_iter()
            .filter(|m| !m.triangles.is_empty())
            .collect();
        let mut builders = Vec::with_capacity(meshes.len());
        let mut corners = Vec::with_capacity(meshes.len());
        let mut kept = Vec::with_capacity(meshes.len());
        for mesh in meshes {
            let vertices = mesh.vertices.iter().map(to_glam).collect();
            // carsim builds these meshes itself from validated tracks; one rapier still refused
            // would leave a hole that the cached-triangle path and the miss bridging cover.
            let Ok(builder) = ColliderBuilder::trimesh(vertices, mesh.triangles.clone()) else {
                continue;
            };
            builders.push(builder);
            corners.push(
                mesh.triangles
                    .iter()
                    .map(|t| t.map(|k| mesh.vertices[k as usize]))
                    .collect(),
            );
            kept.push(mesh);
        }
        let meshes = kept;
        let colliders = StaticColliders::new(builders);
        GroundIndex {
            meshes,
            corners,
            colliders,
        }
    }

    /// The meshes.
    pub fn meshes(&self) -> &[Mesh] {
        &self.meshes
    }

    /// Number of triangles in all meshes.
    pub fn triangle_count(&self) -> usize {
        self.corners.iter().map(Vec::len).sum()
    }

    /// Casts a ray (unit `direction`) up to `max_distance`, trying `cached` first.
    pub fn cast(
        &self,
        origin: &Vector3<f64>,
        direction: &Vector3<f64>,
        max_distance: f64,
        cached: Option<TriangleRef>,
    ) -> Option<(GroundHit, HitSource)> {
        if let Some(tri) = cached {
            if let Some(hit) = self.cast_triangle(tri, origin, direction, max_distance) {
                return Some((hit, HitSource::Cached));
            }
            // A wheel that left its triangle is nearly always on one of the next few of the
            // same ribbon (meshes are laid out along the road).
            if let Some(hit) = self.cast_neighbours(tri, 3, origin, direction, max_distance) {
                return Some((hit, HitSource::Cached));
            }
        }
        if let Some(hit) = self.cast_pipeline(origin, direction, max_distance) {
            return Some((hit, HitSource::Pipeline));
        }
        let hit =
            self.cast_neighbours(cached?, NEIGHBOUR_SEARCH, origin, direction, max_distance)?;
        Some((hit, HitSource::Neighbours))
    }

    fn cast_neighbours(
        &self,
        tri: TriangleRef,
        reach: usize,
        origin: &Vector3<f64>,
        direction: &Vector3<f64>,
        max_distance: f64,
    ) -> Option<GroundHit> {
        let count = self.corners.get(tri.mesh as usize)?.len();
        let t = tri.triangle as usize;
        (1..=reach)
            .flat_map(|k| [t.checked_add(k), t.checked_sub(k)])
            .flatten()
            .filter(|&n| n < count)
            .find_map(|n| {
                self.cast_triangle(
                    TriangleRef {
                        mesh: tri.mesh,
                        triangle: n as u32,
                    },
                    origin,
                    direction,
                    max_distance,
                )
            })
    }

    /// Rapier's query pipeline alone (no cache, no tolerance).
    pub fn cast_pipeline(
        &self,
        origin: &Vector3<f64>,
        direction: &Vector3<f64>,
        max_distance: f64,
    ) -> Option<GroundHit> {
        let pipeline = self.colliders.pipeline();
        let ray = Ray::new(to_glam(origin), to_glam(direction));
        let (handle, hit) = pipeline.cast_ray_and_get_normal(&ray, max_distance, false)?;
        let mesh = self.colliders.index_of(handle)? as u32;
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
        let [a, b, c] = *self
            .corners
            .get(tri.mesh as usize)?
            .get(tri.triangle as usize)?;
        let ab = b - a;
        let ac = c - a;
        let p = direction.cross(&ac);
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
        let q = s.cross(&ab);
        let v = direction.dot(&q) * inv;
        if v < -EDGE_TOLERANCE || u + v > 1.0 + EDGE_TOLERANCE {
            return None;
        }
        let t = ac.dot(&q) * inv;
        if !(0.0..=max_distance).contains(&t) {
            return None;
        }
        let mut normal = ab.cross(&ac).normalize();
        if normal.z < 0.0 {
            normal = -normal;
        }
        Some(GroundHit {
            point: origin + direction * t,
            distance: t,
            normal,
            triangle: tri,
            kind: self.meshes[tri.mesh as usize].kind,
        })
    }
}
