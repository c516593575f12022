//! The track's geometry: road surface and terrain as triangle meshes in chunks (so the world
//! has seams, as real content does), and the walls as thin boxes along both road edges.

use nalgebra::{Vector2, Vector3};
use serde::Serialize;

use crate::track::{Track, WALL_THICKNESS};

/// Samples per mesh chunk.
pub const CHUNK_SAMPLES: usize = 64;
/// How far walls reach below the road edge, m (no gap under them on bumps).
pub const WALL_FOOTING: f64 = 0.5;
/// Terrain lies this far below the road edge, m, so it never shows through the road.
pub const TERRAIN_DROP: f64 = 0.05;

/// What a triangle mesh is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum SurfaceKind {
    /// The road itself.
    Road,
    /// The apron outside the walls.
    Terrain,
}

/// A triangle mesh.
#[derive(Debug, Clone, Serialize)]
pub struct Mesh {
    /// Road or terrain.
    pub kind: SurfaceKind,
    /// Vertex positions.
    pub vertices: Vec<Vector3<f64>>,
    /// Triangles, counter-clockwise seen from above (normals up).
    pub triangles: Vec<[u32; 3]>,
}

/// A wall segment: a box.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct WallBox {
    /// Centre of the box.
    pub centre: Vector3<f64>,
    /// Box axes: along the wall, outward from the road, and up.
    pub axes: [Vector3<f64>; 3],
    /// Half extents along the axes, m.
    pub half_extents: Vector3<f64>,
    /// +1 for the left wall, −1 for the right.
    pub side: f64,
}

/// All of a track's geometry.
#[derive(Debug, Clone, Serialize)]
pub struct TrackGeometry {
    /// Ground meshes (road chunks first, then terrain chunks).
    pub ground: Vec<Mesh>,
    /// Wall boxes.
    pub walls: Vec<WallBox>,
}

/// Builds the geometry of a track.
pub fn build(track: &Track) -> TrackGeometry {
    let n = track.samples.len();
    let mut ground = Vec::new();
    let chunk_starts: Vec<usize> = (0..n).step_by(CHUNK_SAMPLES).collect();
    for &start in &chunk_starts {
        let end = (start + CHUNK_SAMPLES).min(n);
        ground.push(ribbon(track, start, end, SurfaceKind::Road, |s| {
            (s.edge(-1.0), s.edge(1.0))
        }));
    }
    for side in [1.0, -1.0] {
        for &start in &chunk_starts {
            let end = (start + CHUNK_SAMPLES).min(n);
            let mesh = terrain_ribbon(track, start, end, side);
            if !mesh.triangles.is_empty() {
                ground.push(mesh);
            }
        }
    }
    let mut walls = Vec::with_capacity(2 * n);
    for side in [1.0, -1.0] {
        for i in 0..n {
            walls.push(wall_box(track, i, side));
        }
    }
    TrackGeometry { ground, walls }
}

/// Two vertices per sample from `start` to `end` (inclusive of the next chunk's first sample,
/// so chunks share their seam edge exactly), triangulated.
fn ribbon(
    track: &Track,
    start: usize,
    end: usize,
    kind: SurfaceKind,
    edges: impl Fn(&crate::track::Sample) -> (Vector3<f64>, Vector3<f64>),
) -> Mesh {
    let n = track.samples.len();
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for k in start..=end {
        let (right, left) = edges(&track.samples[k % n]);
        vertices.push(right);
        vertices.push(left);
    }
    for k in 0..(end - start) as u32 {
        let (r0, l0, r1, l1) = (2 * k, 2 * k + 1, 2 * k + 2, 2 * k + 3);
        triangles.push([r0, r1, l0]);
        triangles.push([l0, r1, l1]);
    }
    Mesh {
        kind,
        vertices,
        triangles,
    }
}

/// The apron on one side, skipping bridge samples.
fn terrain_ribbon(track: &Track, start: usize, end: usize, side: f64) -> Mesh {
    let n = track.samples.len();
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    let width = track.terrain_width;
    let corner = |k: usize, outer: bool| {
        let s = &track.samples[k % n];
        let edge = s.edge(side);
        let offset = WALL_THICKNESS + if outer { width } else { 0.0 };
        let out = s.left * (side * offset);
        Vector3::new(edge.x + out.x, edge.y + out.y, edge.z - TERRAIN_DROP)
    };
    if width <= 0.0 {
        return Mesh {
            kind: SurfaceKind::Terrain,
            vertices,
            triangles,
        };
    }
    for k in start..end {
        if track.samples[k % n].bridge || track.samples[(k + 1) % n].bridge {
            continue;
        }
        let base = vertices.len() as u32;
        let (a, b, c, d) = (
            corner(k, false),
            corner(k, true),
            corner(k + 1, false),
            corner(k + 1, true),
        );
        vertices.extend([a, b, c, d]);
        // Counter-clockwise from above on either side.
        if side > 0.0 {
            triangles.push([base, base + 2, base + 1]);
            triangles.push([base + 1, base + 2, base + 3]);
        } else {
            triangles.push([base, base + 1, base + 2]);
            triangles.push([base + 1, base + 3, base + 2]);
        }
    }
    Mesh {
        kind: SurfaceKind::Terrain,
        vertices,
        triangles,
    }
}

fn wall_box(track: &Track, i: usize, side: f64) -> WallBox {
    let n = track.samples.len();
    let (a, b) = (&track.samples[i], &track.samples[(i + 1) % n]);
    let (ea, eb) = (a.edge(side), b.edge(side));
    let along = (eb - ea).normalize();
    let out2 = (a.left + b.left).normalize() * side;
    let outward = Vector3::new(out2.x, out2.y, 0.0);
    // Orthonormal: along the edge (with its slope), outward (horizontal), and up.
    let outward = (outward - along * along.dot(&outward)).normalize();
    let up = along.cross(&outward) * side.signum();
    let up = if up.z < 0.0 { -up } else { up };
    let length = (eb - ea).norm();
    let height = track.wall_height + WALL_FOOTING;
    let mid = (ea + eb) * 0.5;
    let centre = mid + outward * (0.5 * WALL_THICKNESS) + up * (0.5 * height - WALL_FOOTING);
    // Overlap neighbours a little so the joints have no gaps on curves.
    let overlap =
        0.25 + (a.curvature.abs().max(b.curvature.abs()) * WALL_THICKNESS * length).min(0.5);
    WallBox {
        centre,
        axes: [along, outward, up],
        half_extents: Vector3::new(0.5 * length + overlap, 0.5 * WALL_THICKNESS, 0.5 * height),
        side,
    }
}

/// Horizontal outward normal of a wall: the direction that points into the road.
pub fn inward(wall: &WallBox) -> Vector2<f64> {
    -wall.axes[1].xy().normalize()
}
