//! The track's geometry: road surface, run-off and terrain as triangle meshes in chunks (so
//! the world has seams, as real content does), the walls as thin boxes beyond the run-off on
//! both sides of the road, and invisible boundary walls along the terrain's outer edges.

use nalgebra::{Vector2, Vector3};
use serde::Serialize;

use crate::footprint_grid::{Footprint, FootprintGrid};
use crate::track::{RunoffSurface, Track, WALL_THICKNESS};

/// Samples per mesh chunk.
pub(crate) const CHUNK_SAMPLES: usize = 64;
/// How far walls reach below the road edge, m (no gap under them on bumps).
pub const WALL_FOOTING: f64 = 0.5;
/// Terrain lies this far below the road edge, m, so it never shows through the road.
pub const TERRAIN_DROP: f64 = 0.05;
/// Height of the invisible boundary walls at the terrain's outer edge, m.
pub const BOUNDARY_HEIGHT: f64 = 4.0;
/// A boundary wall is left out where it would come closer than this to any road's edge, m.
pub const BOUNDARY_CLEARANCE: f64 = 4.0;

/// What a triangle mesh is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
pub enum SurfaceKind {
    /// The road itself.
    Road,
    /// Grass: the apron outside the walls, and run-off of grass.
    Terrain,
    /// A gravel trap between a road's edge and its wall.
    Gravel,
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
    /// An invisible wall at the terrain's outer edge (not drawn).
    pub boundary: bool,
}

/// All of a track's geometry.
#[derive(Debug, Clone, Serialize)]
pub struct TrackGeometry {
    /// Ground meshes (road chunks first, then run-off chunks, then terrain chunks).
    pub ground: Vec<Mesh>,
    /// Wall boxes.
    pub walls: Vec<WallBox>,
}

/// Builds the geometry of a track.
pub fn build_geometry(track: &Track) -> TrackGeometry {
    let n = track.samples.len();
    let edges = RoadEdges::new(track);
    let chunk_starts: Vec<usize> = (0..n).step_by(CHUNK_SAMPLES).collect();
    // Road, then run-off and terrain on each side.
    let mut ground = Vec::with_capacity(5 * chunk_starts.len());
    for &start in &chunk_starts {
        let end = (start + CHUNK_SAMPLES).min(n);
        ground.push(ribbon(track, start, end, SurfaceKind::Road, |k| {
            (edges.edge(k, -1.0), edges.edge(k, 1.0))
        }));
    }
    for side in [1.0, -1.0] {
        for &start in &chunk_starts {
            let end = (start + CHUNK_SAMPLES).min(n);
            let mesh = runoff_ribbon(track, &edges, start, end, side);
            if !mesh.triangles.is_empty() {
                ground.push(mesh);
            }
        }
    }
    for side in [1.0, -1.0] {
        for &start in &chunk_starts {
            let end = (start + CHUNK_SAMPLES).min(n);
            let mesh = terrain_ribbon(track, &edges, start, end, side);
            if !mesh.triangles.is_empty() {
                ground.push(mesh);
            }
        }
    }
    let mut walls = Vec::with_capacity(4 * n);
    for side in [1.0, -1.0] {
        for i in 0..n {
            walls.push(wall_box(track, &edges, i, side, WallLine::Road));
        }
    }
    walls.extend(boundary_walls(track, &edges));
    TrackGeometry { ground, walls }
}

/// Each sample's road edges, worked out once: the meshes and walls start from them many
/// times over, and each costs a sine and a cosine of the bank. The points are those of
/// [`Sample::edge`](crate::track::Sample::edge), [`Sample::beside`](crate::track::Sample::beside)
/// and [`Sample::beyond_wall`](crate::track::Sample::beyond_wall), to the bit.
struct RoadEdges<'a> {
    track: &'a Track,
    /// Left edge, then right, per sample.
    at: Vec<[Vector3<f64>; 2]>,
}

impl<'a> RoadEdges<'a> {
    fn new(track: &'a Track) -> Self {
        let at = track
            .samples
            .iter()
            .map(|s| [s.edge(1.0), s.edge(-1.0)])
            .collect();
        RoadEdges { track, at }
    }

    fn edge(&self, k: usize, side: f64) -> Vector3<f64> {
        self.at[k][usize::from(side <= 0.0)]
    }

    fn beside(&self, k: usize, side: f64, out: f64, drop: f64) -> Vector3<f64> {
        self.track.samples[k].beside_edge(self.edge(k, side), side, out, drop)
    }

    fn beyond_wall(&self, k: usize, side: f64, out: f64, drop: f64) -> Vector3<f64> {
        let s = &self.track.samples[k];
        self.beside(k, side, s.runoff(side) + WALL_THICKNESS + out, drop)
    }
}

/// The surface kind of a track's run-off meshes.
fn runoff_kind(track: &Track) -> SurfaceKind {
    match track.runoff_surface {
        RunoffSurface::Grass => SurfaceKind::Terrain,
        RunoffSurface::Gravel => SurfaceKind::Gravel,
    }
}

/// The run-off on one side: from the road's edge, level with it, out to its wall. Only where
/// there is some.
fn runoff_ribbon(track: &Track, edges: &RoadEdges, start: usize, end: usize, side: f64) -> Mesh {
    let n = track.samples.len();
    let mut vertices = Vec::with_capacity(4 * (end - start));
    let mut triangles = Vec::with_capacity(2 * (end - start));
    for k in start..end {
        let (a, b) = (&track.samples[k], &track.samples[(k + 1) % n]);
        if a.runoff(side) <= 0.0 && b.runoff(side) <= 0.0 {
            continue;
        }
        let base = vertices.len() as u32;
        let next = (k + 1) % n;
        vertices.extend([
            edges.edge(k, side),
            edges.beside(k, side, a.runoff(side), 0.0),
            edges.edge(next, side),
            edges.beside(next, side, b.runoff(side), 0.0),
        ]);
        push_quad(&mut triangles, base, side);
    }
    Mesh {
        kind: runoff_kind(track),
        vertices,
        triangles,
    }
}

/// Two triangles over the quad `base..base + 4` (inner and outer corner of one sample, then of
/// the next), counter-clockwise from above on either side.
fn push_quad(triangles: &mut Vec<[u32; 3]>, base: u32, side: f64) {
    if side > 0.0 {
        triangles.push([base, base + 2, base + 1]);
        triangles.push([base + 1, base + 2, base + 3]);
    } else {
        triangles.push([base, base + 1, base + 2]);
        triangles.push([base + 1, base + 3, base + 2]);
    }
}

/// Two vertices per sample from `start` to `end` (inclusive of the next chunk's first sample,
/// so chunks share their seam edge exactly), triangulated.
fn ribbon(
    track: &Track,
    start: usize,
    end: usize,
    kind: SurfaceKind,
    edges: impl Fn(usize) -> (Vector3<f64>, Vector3<f64>),
) -> Mesh {
    let n = track.samples.len();
    let mut vertices = Vec::with_capacity(2 * (end - start + 1));
    let mut triangles = Vec::with_capacity(2 * (end - start));
    for k in start..=end {
        let (right, left) = edges(k % n);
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
fn terrain_ribbon(track: &Track, edges: &RoadEdges, start: usize, end: usize, side: f64) -> Mesh {
    let n = track.samples.len();
    let width = track.terrain_width;
    let room = if width > 0.0 { end - start } else { 0 };
    let mut vertices = Vec::with_capacity(4 * room);
    let mut triangles = Vec::with_capacity(2 * room);
    let corner = |k: usize, outer: bool| {
        let out = if outer { width } else { 0.0 };
        edges.beyond_wall(k % n, side, out, TERRAIN_DROP)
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
        push_quad(&mut triangles, base, side);
    }
    Mesh {
        kind: SurfaceKind::Terrain,
        vertices,
        triangles,
    }
}

/// Which wall a [`WallBox`] is built for.
#[derive(Clone, Copy, PartialEq)]
enum WallLine {
    /// A road's own wall, beyond its run-off (at the edge where there is none).
    Road,
    /// The invisible wall at the terrain's outer edge.
    Boundary,
}

/// The wall from sample `i` to the next on one side.
fn wall_box(track: &Track, edges: &RoadEdges, i: usize, side: f64, line: WallLine) -> WallBox {
    let n = track.samples.len();
    let (a, b) = (&track.samples[i], &track.samples[(i + 1) % n]);
    let boundary = line == WallLine::Boundary;
    // A road's wall stands level with the road's edge at the end of its run-off; a boundary
    // wall stands on the terrain, which lies a little below the road's edge.
    let foot = |k: usize| {
        let s = &track.samples[k];
        match line {
            WallLine::Road => edges.beside(k, side, s.runoff(side), 0.0),
            WallLine::Boundary => edges.beyond_wall(k, side, track.terrain_width, TERRAIN_DROP),
        }
    };
    let (ea, eb) = (foot(i), foot((i + 1) % n));
    let along = (eb - ea).normalize();
    let out2 = (a.left + b.left).normalize() * side;
    let outward = Vector3::new(out2.x, out2.y, 0.0);
    // Orthonormal: along the edge (with its slope), outward (horizontal), and up.
    let outward = (outward - along * along.dot(&outward)).normalize();
    let up = along.cross(&outward) * side.signum();
    let up = if up.z < 0.0 { -up } else { up };
    let length = (eb - ea).norm();
    let height = if boundary {
        BOUNDARY_HEIGHT
    } else {
        track.wall_height
    } + WALL_FOOTING;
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
        boundary,
    }
}

/// Invisible walls along the terrain's outer edges, so that a car which jumps a wall cannot
/// drive off the world. None where there is no terrain (bridges), where the edge folds back on
/// itself (inside a curve tighter than the terrain is wide), or where a wall would stand within
/// [`BOUNDARY_CLEARANCE`] of any road or its run-off at its level: they must never be in
/// anyone's way.
fn boundary_walls(track: &Track, edges: &RoadEdges) -> Vec<WallBox> {
    let n = track.samples.len();
    if track.terrain_width <= 0.0 || n < 3 {
        return Vec::new();
    }
    // Each sample's reach: how near a wall may come to its centre before it is in the way.
    // Only samples whose reach overlaps a wall's footprint can block it, so the grid of their
    // reaches leaves a wall a handful to check (most walls none).
    let reach = |s: &crate::track::Sample| 0.5 * s.width + widest_runoff(s) + BOUNDARY_CLEARANCE;
    let reaches: Vec<Footprint> = track
        .samples
        .iter()
        .map(|s| {
            let r = reach(s);
            Footprint {
                lo: [s.position.x - r, s.position.y - r],
                hi: [s.position.x + r, s.position.y + r],
            }
        })
        .collect();
    let grid = FootprintGrid::new(&reaches, 16.0);
    let clear_of_roads = |wall: &WallBox| {
        let along = Vector2::new(wall.axes[0].x, wall.axes[0].y);
        let half_length = wall.half_extents.x * along.norm();
        let along = along.normalize();
        // Horizontal distance from a point to the wall's middle line.
        let distance = |p: Vector2<f64>| {
            let d = p - wall.centre.xy();
            let t = d.dot(&along).clamp(-half_length, half_length);
            (d - along * t).norm()
        };
        let (bottom, top) = (
            wall.centre.z - wall.half_extents.z,
            wall.centre.z + wall.half_extents.z,
        );
        let ends = [
            wall.centre.xy() - along * half_length,
            wall.centre.xy() + along * half_length,
        ];
        let lo = [ends[0].x.min(ends[1].x), ends[0].y.min(ends[1].y)];
        let hi = [ends[0].x.max(ends[1].x), ends[0].y.max(ends[1].y)];
        let mut clear = true;
        grid.for_each_near(lo, hi, |j| {
            // A sample whose reach misses the wall's line by a millimetre or more cannot
            // block it (the grid's cells give a few times as many as can).
            let r = &reaches[j as usize];
            let misses = (0..2).any(|i| r.hi[i] + 1e-3 < lo[i] || r.lo[i] - 1e-3 > hi[i]);
            if misses {
                return;
            }
            let s = &track.samples[j as usize];
            // Clear of the road and its run-off (another stretch's apron may reach onto it).
            let gap = distance(s.position.xy()) - 0.5 * s.width - widest_runoff(s);
            // A road passing well above or below the wall (a bridge) is not blocked.
            let apart = s.position.z > top + 3.0 || s.position.z + 1.0 < bottom;
            clear &= gap > BOUNDARY_CLEARANCE || apart;
        });
        clear
    };
    let mut walls = Vec::new();
    for side in [1.0, -1.0] {
        for i in 0..n {
            let (a, b) = (&track.samples[i], &track.samples[(i + 1) % n]);
            if a.bridge || b.bridge {
                continue;
            }
            let wall = wall_box(track, edges, i, side, WallLine::Boundary);
            let forward = Vector2::new(wall.axes[0].x, wall.axes[0].y);
            let folded = forward.dot(&(a.direction + b.direction)) <= 0.0;
            if !folded && clear_of_roads(&wall) {
                walls.push(wall);
            }
        }
    }
    walls
}

/// The wider of a sample's two run-offs, m.
fn widest_runoff(sample: &crate::track::Sample) -> f64 {
    sample.runoff_left.max(sample.runoff_right)
}

/// The horizontal unit normal of a wall that points away from it, into the road.
pub(crate) fn inward(wall: &WallBox) -> Vector2<f64> {
    -wall.axes[1].xy().normalize()
}
