//! What is drawn: the track (road with markings, terrain, walls, the start line) built once,
//! and the cars (the roadster of `car_model`) posed from the simulation every frame.

use carsim_core::CarParams;
use carsim_world::{Pose3, TrackStatics, mesh::SurfaceKind};
use nalgebra::{Matrix3, Vector3};

/// A vertex: position, normal, colour (linear RGB) and where it was a frame before (for the
/// motion blur's velocities), as the shader reads them.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// Position, m.
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
    /// Linear RGB.
    pub colour: [f32; 3],
    /// Position at the previous frame, m (the same for the static track).
    pub previous: [f32; 3],
    /// The ground's surface, for its procedural texture: 0 none (cars, walls, paint),
    /// [`SURFACE_ASPHALT`], [`SURFACE_GRASS`] or [`SURFACE_GRAVEL`].
    pub surface: f32,
}

/// The road's asphalt, fine-grained with darker patches.
pub const SURFACE_ASPHALT: f32 = 1.0;
/// Grass, mottled.
pub const SURFACE_GRASS: f32 = 2.0;
/// A gravel trap's stones, coarse-grained.
pub const SURFACE_GRAVEL: f32 = 3.0;

/// The surface a ground colour is textured as (0: untextured).
fn surface_of(colour: [f32; 3]) -> f32 {
    if colour == colours::ROAD {
        SURFACE_ASPHALT
    } else if colour == colours::TERRAIN {
        SURFACE_GRASS
    } else if colour == colours::GRAVEL {
        SURFACE_GRAVEL
    } else {
        0.0
    }
}

/// Sets where `vertices` (of a car now at `now`) were when the car was at `before`: the
/// same points of the car, carried rigidly with it.
pub fn carry_back(vertices: &mut [Vertex], now: &Pose3, before: &Pose3) {
    let to_local = Matrix3::from_columns(&now.axes).transpose();
    let from_local = Matrix3::from_columns(&before.axes);
    let turn = from_local * to_local;
    for v in vertices {
        let p = Vector3::new(
            f64::from(v.position[0]),
            f64::from(v.position[1]),
            f64::from(v.position[2]),
        );
        v.previous = f3(&(before.position + turn * (p - now.position)));
    }
}

/// Colours of the scene, linear RGB.
pub mod colours {
    /// Asphalt.
    pub const ROAD: [f32; 3] = [0.045, 0.045, 0.05];
    /// Paint.
    pub const MARKING: [f32; 3] = [0.85, 0.85, 0.8];
    /// Grass.
    pub const TERRAIN: [f32; 3] = [0.07, 0.22, 0.05];
    /// A gravel trap: pale brown stones.
    pub const GRAVEL: [f32; 3] = [0.42, 0.36, 0.26];
    /// Concrete walls.
    pub const WALL: [f32; 3] = [0.55, 0.55, 0.58];
    /// Sky and fog.
    pub const SKY: [f32; 3] = [0.42, 0.62, 0.92];
    /// Tyres.
    pub const TYRE: [f32; 3] = [0.02, 0.02, 0.02];
    /// Windows.
    pub const GLASS: [f32; 3] = [0.04, 0.06, 0.09];
    /// The player's car, then the AI's in grid order (blue, green, yellow as the seed), then extras.
    pub const CARS: [[f32; 3]; 8] = [
        [0.80, 0.03, 0.02],
        [0.03, 0.12, 0.80],
        [0.03, 0.55, 0.08],
        [0.85, 0.65, 0.02],
        [0.90, 0.30, 0.02],
        [0.40, 0.05, 0.60],
        [0.02, 0.60, 0.70],
        [0.85, 0.85, 0.85],
    ];
}

fn f3(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// Appends a triangle with its face normal (flat shading). Faces are drawn from both sides,
/// so a mostly horizontal face gets the normal that points up, whatever its winding.
fn triangle(
    out: &mut Vec<Vertex>,
    a: Vector3<f64>,
    b: Vector3<f64>,
    c: Vector3<f64>,
    colour: [f32; 3],
) {
    let mut n = (b - a).cross(&(c - a));
    let len = n.norm();
    if len < 1e-12 {
        return;
    }
    if n.z < -0.5 * len {
        n = -n;
    }
    let normal = f3(&(n / len));
    let surface = surface_of(colour);
    for p in [a, b, c] {
        out.push(Vertex {
            position: f3(&p),
            normal,
            colour,
            previous: f3(&p),
            surface,
        });
    }
}

fn quad(
    out: &mut Vec<Vertex>,
    a: Vector3<f64>,
    b: Vector3<f64>,
    c: Vector3<f64>,
    d: Vector3<f64>,
    colour: [f32; 3],
) {
    triangle(out, a, b, c, colour);
    triangle(out, a, c, d, colour);
}

/// A point `lateral` metres left of the centreline at sample `s`, on the banked surface, raised by `lift`.
fn on_road(s: &carsim_world::track::Sample, lateral: f64, lift: f64) -> Vector3<f64> {
    let left = s.left * (lateral * s.bank.cos());
    s.position + Vector3::new(left.x, left.y, lateral * s.bank.sin() + lift)
}

/// The static triangles of a track.
pub struct TrackMesh {
    /// Road, terrain, plain, markings, walls, start line, then the hillside skirts.
    pub vertices: Vec<Vertex>,
    /// Where the skirts begin. They run from the terrain's edge down to the plain, 150 m out,
    /// overlapping each other inside every curve: the top view, in which they cannot be told
    /// from the plain, leaves them out, and that halved its frame time.
    pub skirts_start: u32,
    /// The vertices in cells of the ground, for drawing only those in view.
    pub(crate) cells: Vec<crate::culling::Cell>,
}

/// Curvature beyond which a stretch of road is a corner and gets kerbs, 1/m (a 250 m radius).
const KERB_CURVATURE: f64 = 1.0 / 250.0;
/// Kerb red.
const KERB_RED: [f32; 3] = [0.6, 0.03, 0.02];

/// Kerbs along both edges of every corner: red and white blocks a sample long, 0.9 m wide, over
/// the edge line, so the speed shows as they flick past.
fn kerbs(track: &carsim_world::Track, out: &mut Vec<Vertex>) {
    let n = track.samples().len();
    for i in 0..n {
        let (a, b) = (&track.samples()[i], &track.samples()[(i + 1) % n]);
        if a.curvature.abs().max(b.curvature.abs()) < KERB_CURVATURE {
            continue;
        }
        let colour = if i % 2 == 0 {
            KERB_RED
        } else {
            colours::MARKING
        };
        for side in [1.0, -1.0] {
            let (oa, ob) = (side * 0.5 * a.width, side * 0.5 * b.width);
            let (ia, ib) = (oa - side * 0.9, ob - side * 0.9);
            quad(
                out,
                on_road(a, ia, 0.03),
                on_road(b, ib, 0.03),
                on_road(b, ob, 0.05),
                on_road(a, oa, 0.05),
                colour,
            );
        }
    }
}

/// A number in 0..1 from `k` and `salt`, the same every time (the scenery's jitter).
fn jitter(k: usize, salt: u64) -> f64 {
    let mut x = (k as u64 ^ salt.rotate_left(17)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    x ^= x >> 29;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 32;
    (x >> 11) as f64 / (1u64 << 53) as f64
}

/// Trees beyond the terrain aprons and marker posts behind the walls, along both sides, at the
/// spacings the track file gives (not on bridges, whose sides drop away, nor by the gantry).
fn scenery(track: &carsim_world::Track, out: &mut Vec<Vertex>) {
    let apron = track.terrain_width();
    // Where the road passes near itself (a figure eight's crossing, a hairpin), a tree beside
    // one stretch could stand on another: those are left out.
    let clear_of_roads = |p: &Vector3<f64>| {
        track.samples().iter().all(|s| {
            let d = Vector3::new(p.x - s.position.x, p.y - s.position.y, 0.0).norm();
            let beside = s.runoff_left.max(s.runoff_right) + carsim_world::track::WALL_THICKNESS;
            d > 0.5 * s.width + beside + apron + 2.0
        })
    };
    place_along(
        track,
        track.scenery().trees,
        1,
        &mut |wall, outward, key| {
            let reach = apron + 3.0 + 6.0 * jitter(key, 2);
            let foot = wall + outward * reach - Vector3::z() * carsim_world::mesh::TERRAIN_DROP;
            if clear_of_roads(&foot) {
                tree(out, foot, 0.8 + 0.5 * jitter(key, 3), key);
            }
        },
    );
    place_along(track, track.scenery().posts, 4, &mut |wall, outward, _| {
        post(out, wall + outward * 0.6);
    });
}

/// Calls `item` with the foot of the wall's outer face (level with the road's edge), the
/// outward direction and a key for each place on both sides about every `every` metres
/// (jittered by `salt`).
fn place_along(
    track: &carsim_world::Track,
    every: f64,
    salt: u64,
    item: &mut dyn FnMut(Vector3<f64>, Vector3<f64>, usize),
) {
    if every <= 0.0 {
        return;
    }
    let n = track.samples().len();
    let count = (track.length() / every).floor() as usize;
    for k in 0..count {
        for (side_index, side) in [1.0, -1.0].into_iter().enumerate() {
            let key = 2 * k + side_index;
            let distance = (k as f64 + 0.8 * jitter(key, salt)) * every;
            let sample = &track.samples()[((distance / track.spacing()) as usize).min(n - 1)];
            if sample.bridge || distance < 30.0 || distance > track.length() - 15.0 {
                continue;
            }
            let outward = Vector3::new(sample.left.x, sample.left.y, 0.0) * side;
            item(sample.beyond_wall(side, 0.0, 0.0), outward, key);
        }
    }
}

/// A tree standing at `foot`, `scale` times the usual 6 m: a trunk and a six-sided canopy in
/// two tiers, its green a little different from its neighbours'.
fn tree(out: &mut Vec<Vertex>, foot: Vector3<f64>, scale: f64, key: usize) {
    let trunk = [0.16, 0.09, 0.04];
    let shade = 0.8 + 0.4 * jitter(key, 5);
    let leaves = [
        0.03 * shade as f32,
        0.16 * shade as f32,
        0.04 * shade as f32,
    ];
    let ring = |radius: f64, z: f64, turn: f64| -> [Vector3<f64>; 6] {
        std::array::from_fn(|j| {
            let a = turn + std::f64::consts::TAU * j as f64 / 6.0;
            foot + Vector3::new(radius * a.cos(), radius * a.sin(), z)
        })
    };
    let (base, top) = (
        ring(0.18 * scale, -0.5, 0.0),
        ring(0.14 * scale, 2.0 * scale, 0.0),
    );
    for j in 0..6 {
        quad(
            out,
            base[j],
            base[(j + 1) % 6],
            top[(j + 1) % 6],
            top[j],
            trunk,
        );
    }
    for (bottom_z, radius, height, turn) in [(1.4, 2.0, 3.2, 0.0), (3.2, 1.4, 2.8, 0.5)] {
        let rim = ring(radius * scale, bottom_z * scale, turn);
        let apex = foot + Vector3::new(0.0, 0.0, (bottom_z + height) * scale);
        for j in 0..6 {
            triangle(out, rim[j], rim[(j + 1) % 6], apex, leaves);
        }
    }
}

/// A white marker post with a red top, 1.2 m tall.
fn post(out: &mut Vec<Vertex>, foot: Vector3<f64>) {
    let corner = |x: f64, y: f64, z: f64| foot + Vector3::new(x, y, z);
    let w = 0.08;
    for (z0, z1, colour) in [(-0.3, 0.95, colours::MARKING), (0.95, 1.2, KERB_RED)] {
        let ring = [
            corner(-w, -w, 0.0),
            corner(w, -w, 0.0),
            corner(w, w, 0.0),
            corner(-w, w, 0.0),
        ];
        for j in 0..4 {
            let (a, b) = (ring[j], ring[(j + 1) % 4]);
            quad(
                out,
                a + Vector3::z() * z0,
                b + Vector3::z() * z0,
                b + Vector3::z() * z1,
                a + Vector3::z() * z1,
                colour,
            );
        }
        let lid: Vec<Vector3<f64>> = ring.iter().map(|p| p + Vector3::z() * z1).collect();
        quad(out, lid[0], lid[1], lid[2], lid[3], colour);
    }
}

/// A gantry over the start line: a post behind each wall and a beam across the road, with a
/// chequered band on the beam's faces.
fn start_gantry(track: &carsim_world::Track, out: &mut Vec<Vertex>) {
    let line = &track.samples()[0];
    let forward = Vector3::new(line.direction.x, line.direction.y, 0.0);
    let left = Vector3::new(line.left.x, line.left.y, 0.0);
    // Each post stands just behind its wall, however far the run-off sets that back.
    let reach = |side: f64| {
        0.5 * line.width + line.runoff(side) + carsim_world::track::WALL_THICKNESS + 0.4
    };
    let (reach_left, reach_right) = (reach(1.0), reach(-1.0));
    let base = line.position;
    let (height, beam) = (6.0, 0.8);
    let steel = [0.3, 0.3, 0.33];
    let axes = [forward, left, Vector3::z()];
    let block = |out: &mut Vec<Vertex>, centre, half, colour| {
        crate::car_model::solid_box(out, centre, axes, half, colour);
    };
    for side in [1.0, -1.0] {
        let foot = base + left * (side * reach(side));
        block(
            out,
            foot + Vector3::z() * (0.5 * height),
            Vector3::new(0.2, 0.2, 0.5 * height + 1.0),
            steel,
        );
    }
    let span = reach_left + reach_right;
    let middle = 0.5 * (reach_left - reach_right);
    block(
        out,
        base + left * middle + Vector3::z() * (height + 0.5 * beam),
        Vector3::new(0.3, 0.5 * span + 0.2, 0.5 * beam),
        steel,
    );
    // The chequers on the beam's faces, toward and away from the cars.
    let squares = (span / beam).round().max(2.0) as usize;
    for face in [1.0, -1.0] {
        for row in 0..2 {
            for k in 0..squares {
                let y0 = -reach_right + span * k as f64 / squares as f64;
                let y1 = -reach_right + span * (k + 1) as f64 / squares as f64;
                let (z0, z1) = (
                    height + beam * row as f64 * 0.5,
                    height + beam * (row + 1) as f64 * 0.5,
                );
                let colour = if (k + row) % 2 == 0 {
                    colours::MARKING
                } else {
                    [0.01, 0.01, 0.01]
                };
                let at =
                    |y: f64, z: f64| base + forward * (face * 0.31) + left * y + Vector3::z() * z;
                quad(out, at(y0, z0), at(y1, z0), at(y1, z1), at(y0, z1), colour);
            }
        }
    }
}

/// The static triangles of a track.
pub fn track_vertices(statics: &TrackStatics) -> TrackMesh {
    let mut out = Vec::new();
    for mesh in statics.ground().meshes() {
        let colour = match mesh.kind {
            SurfaceKind::Road => colours::ROAD,
            SurfaceKind::Terrain => colours::TERRAIN,
            SurfaceKind::Gravel => colours::GRAVEL,
        };
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|k| mesh.vertices[k as usize]);
            triangle(&mut out, a, b, c, colour);
        }
    }
    let track = statics.track();
    // A wide plain under everything, so the world fades into the fog instead of ending.
    let (lo, hi) = track.bounds();
    // Below the lowest ground, not the lowest centreline: a banked road's low edge and the
    // terrain beside it lie lower, and the plain covered them (the oval's outer aprons).
    let lowest = statics
        .ground()
        .meshes()
        .iter()
        .flat_map(|m| m.vertices.iter().map(|v| v.z))
        .fold(lo.z, f64::min);
    let z = lowest - 0.6;
    // 25 km out: the menu's orbit camera, whose fog is thin, must not see its edge.
    let reach = 25_000.0;
    let (x0, x1, y0, y1) = (lo.x - reach, hi.x + reach, lo.y - reach, hi.y + reach);
    let plain = colours::TERRAIN;
    // Drawn after the track's cells, which cover it: behind them, it costs no shading there.
    let mut plain_quad = Vec::new();
    quad(
        &mut plain_quad,
        Vector3::new(x0, y0, z),
        Vector3::new(x1, y0, z),
        Vector3::new(x1, y1, z),
        Vector3::new(x0, y1, z),
        plain,
    );
    let n = track.samples().len();
    for i in 0..n {
        let (a, b) = (&track.samples()[i], &track.samples()[(i + 1) % n]);
        // Edge lines 30 cm in from the walls, and a dashed centre line.
        for side in [1.0, -1.0] {
            let (wa, wb) = (side * (0.5 * a.width - 0.3), side * (0.5 * b.width - 0.3));
            let (ia, ib) = (wa - side * 0.2, wb - side * 0.2);
            quad(
                &mut out,
                on_road(a, ia, 0.02),
                on_road(b, ib, 0.02),
                on_road(b, wb, 0.02),
                on_road(a, wa, 0.02),
                colours::MARKING,
            );
        }
        if i % 2 == 0 {
            quad(
                &mut out,
                on_road(a, -0.08, 0.02),
                on_road(b, -0.08, 0.02),
                on_road(b, 0.08, 0.02),
                on_road(a, 0.08, 0.02),
                colours::MARKING,
            );
        }
    }
    // Walls: the face toward the road and the top.
    for wall in statics.walls().boxes().iter().filter(|w| !w.boundary) {
        let [along, outward, up] = wall.axes;
        let h = wall.half_extents;
        let corner = |sa: f64, so: f64, su: f64| {
            wall.centre + along * (sa * h.x) + outward * (so * h.y) + up * (su * h.z)
        };
        quad(
            &mut out,
            corner(-1.0, -1.0, -1.0),
            corner(1.0, -1.0, -1.0),
            corner(1.0, -1.0, 1.0),
            corner(-1.0, -1.0, 1.0),
            colours::WALL,
        );
        quad(
            &mut out,
            corner(-1.0, -1.0, 1.0),
            corner(1.0, -1.0, 1.0),
            corner(1.0, 1.0, 1.0),
            corner(-1.0, 1.0, 1.0),
            colours::WALL,
        );
    }
    // The start/finish line: a chequered band across the road.
    let line = &track.samples()[0];
    let half = 0.5 * line.width;
    let squares = (line.width / 1.0).round().max(2.0) as usize;
    for row in 0..2 {
        for k in 0..squares {
            let (l0, l1) = (
                -half + k as f64 * line.width / squares as f64,
                -half + (k + 1) as f64 * line.width / squares as f64,
            );
            let forward = Vector3::new(line.direction.x, line.direction.y, 0.0);
            let (f0, f1) = (row as f64 * 1.0 - 1.0, row as f64 * 1.0);
            let colour = if (k + row) % 2 == 0 {
                colours::MARKING
            } else {
                [0.01, 0.01, 0.01]
            };
            let p = |lat: f64, fwd: f64| on_road(line, lat, 0.03) + forward * fwd;
            quad(&mut out, p(l0, f0), p(l0, f1), p(l1, f1), p(l1, f0), colour);
        }
    }
    kerbs(track, &mut out);
    start_gantry(track, &mut out);
    scenery(track, &mut out);
    let track_end = out.len();
    // Skirts from the terrain aprons down to the plain, 150 m out: hillsides, not cliffs.
    let apron = track.terrain_width();
    for i in 0..n {
        let (a, b) = (&track.samples()[i], &track.samples()[(i + 1) % n]);
        if a.bridge || b.bridge {
            continue;
        }
        for side in [1.0, -1.0] {
            let outer = |s: &carsim_world::track::Sample, reach: f64, height: Option<f64>| {
                let p = s.beyond_wall(side, reach, carsim_world::mesh::TERRAIN_DROP);
                Vector3::new(p.x, p.y, height.unwrap_or(p.z))
            };
            let (a0, b0) = (outer(a, apron, None), outer(b, apron, None));
            // They stop just above the plain, so the two never fight for the same depth.
            let (a1, b1) = (
                outer(a, apron + 150.0, Some(z + 0.3)),
                outer(b, apron + 150.0, Some(z + 0.3)),
            );
            if side > 0.0 {
                quad(&mut out, a0, b0, b1, a1, plain);
            } else {
                quad(&mut out, a0, a1, b1, b0, plain);
            }
        }
    }
    // In cells, each drawn only when in view; then the plain, always; then the skirts, so
    // that the top view can still leave them out.
    let mut skirts = out.split_off(track_end);
    let mut cells = crate::culling::into_cells(&mut out, 0);
    cells.extend(crate::culling::into_cells(
        &mut plain_quad,
        out.len() as u32,
    ));
    out.append(&mut plain_quad);
    let skirts_start = out.len() as u32;
    cells.extend(crate::culling::into_cells(&mut skirts, skirts_start));
    out.append(&mut skirts);
    TrackMesh {
        vertices: out,
        skirts_start,
        cells,
    }
}

/// A car to draw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarView {
    /// Its pose.
    pub pose: Pose3,
    /// Body colour (linear RGB).
    pub colour: [f32; 3],
    /// Front-wheel angle, rad (positive left).
    pub wheel_angle: f64,
    /// Wheel rotation, rad (distance driven / wheel radius).
    pub wheel_spin: f64,
    /// Length, width, height, m.
    pub size: [f64; 3],
    /// Wheelbase and track width, m.
    pub wheelbase: f64,
    /// Track width, m.
    pub track_width: f64,
    /// Wheel radius, m.
    pub wheel_radius: f64,
    /// Its pose a frame before, for the motion blur (`None`: it did not move).
    pub previous: Option<Pose3>,
    /// Whether its brake lights are lit (see [`CarView::braking`]).
    pub brake_lights: bool,
    /// How strongly its front and rear tyres mark the road, 0..1 (see
    /// [`tyre_marks`](crate::tyre_marks)): a renderer drawing frame after frame lays skid
    /// marks behind the wheels while this is above 0.
    pub tyre_marks: [f64; 2],
}

/// The brake pedal past which the brake lights come on (of 0..1): the switch on a real pedal
/// closes within its first few millimetres, before the brakes bite.
pub const BRAKE_LIGHT_PEDAL: f64 = 0.02;

impl CarView {
    /// A car of these parameters at a pose, in a colour, its front wheels turned by
    /// `wheel_angle` and its wheels rolled `rolled` metres.
    pub fn new(
        params: &CarParams,
        pose: Pose3,
        colour: [f32; 3],
        wheel_angle: f64,
        rolled: f64,
    ) -> Self {
        CarView {
            pose,
            colour,
            wheel_angle,
            wheel_spin: rolled / params.tyres.wheel_radius,
            size: [params.body.length, params.body.width, params.body.height],
            wheelbase: params.body.wheelbase,
            track_width: params.body.track_width,
            wheel_radius: params.tyres.wheel_radius,
            previous: None,
            brake_lights: false,
            tyre_marks: [0.0; 2],
        }
    }

    /// Each wheel (front left, front right, rear left, rear right): the point `height` metres
    /// over its tyre's contact with the road, and how strongly that tyre marks the road.
    pub(crate) fn wheels_at(&self, height: f64) -> [(Vector3<f64>, f64); 4] {
        let [forward, left, up] = self.pose.axes;
        let (x, y) = (0.5 * self.wheelbase, 0.5 * self.track_width);
        [(x, y), (x, -y), (-x, y), (-x, -y)].map(|(fx, fy)| {
            (
                self.pose.position + forward * fx + left * fy + up * height,
                self.tyre_marks[usize::from(fx < 0.0)],
            )
        })
    }

    /// The same car, its front and rear tyres marking the road this strongly (0..1; see
    /// [`tyre_marks`](crate::tyre_marks), which gives them from a car's state).
    pub fn marking(self, tyre_marks: [f64; 2]) -> CarView {
        CarView { tyre_marks, ..self }
    }

    /// The same car with its brake lights lit when `brake` (the brake pedal, 0..1, as in
    /// the car's state) is past [`BRAKE_LIGHT_PEDAL`].
    pub fn braking(self, brake: f64) -> CarView {
        CarView {
            brake_lights: brake > BRAKE_LIGHT_PEDAL,
            ..self
        }
    }

    /// The same car, with where it stood a frame before (its motion is blurred).
    pub fn moved_from(self, previous: Pose3) -> CarView {
        CarView {
            previous: Some(previous),
            ..self
        }
    }

    /// The same car drawn `k` times its size, standing where it stands.
    pub fn scaled(&self, k: f64) -> CarView {
        CarView {
            size: self.size.map(|d| d * k),
            wheelbase: self.wheelbase * k,
            track_width: self.track_width * k,
            wheel_radius: self.wheel_radius * k,
            ..*self
        }
    }
}

/// The triangles of a car: the roadster model, posed, its wheels steered and rolled.
pub fn car_vertices(car: &CarView, out: &mut Vec<Vertex>) {
    crate::car_model::roadster(car, out);
}

/// A car seen from above: an arrow in its colour, pointing where it heads, on a white arrow a
/// little larger (so it stands out on road and grass alike), both flat and lifted clear of the
/// ground (`above` metres more: the arrow drawn highest covers the others).
pub fn arrow_vertices(car: &CarView, above: f64, out: &mut Vec<Vertex>) {
    let [forward, left, up] = car.pose.axes;
    let [length, width, _] = car.size;
    let at = |x: f64, y: f64, z: f64| car.pose.position + forward * x + left * y + up * z;
    let white = [0.9, 0.9, 0.9];
    for (grow, lift, colour) in [(1.3, 1.0, white), (1.0, 1.1, car.colour)] {
        let (l, w) = (0.5 * length * grow, 0.55 * width * grow);
        let lift = lift * length / 4.32 + above;
        let (tip, port, notch, starboard) = (
            at(l, 0.0, lift),
            at(-l, w, lift),
            at(-0.45 * l, 0.0, lift),
            at(-l, -w, lift),
        );
        triangle(out, tip, port, notch, colour);
        triangle(out, tip, notch, starboard, colour);
    }
}

/// Darkness at a shadow's centre (its alpha), fading to nothing at its rim.
const SHADOW_ALPHA: f32 = 0.6;

/// A soft blob shadow under a car: a quad a little larger than its footprint in the plane of its
/// wheels, 3 cm up, and a ring around it fading out, all in proportion to the car (so a car
/// drawn larger as a marker keeps its shadow). Its vertices carry the alpha in the colour's
/// first channel (the shadow pipeline draws black with that alpha); it leans a little away
/// from the sun. `strength` (0 to 1) scales its darkness: fainter where the sun's shadow map
/// shades the car too.
pub fn shadow_vertices(car: &CarView, light: [f32; 3], strength: f32, out: &mut Vec<Vertex>) {
    let [forward, left, up] = car.pose.axes;
    let [length, width, height] = car.size;
    let lean = 0.2 * height / f64::from(light[2]).max(0.2);
    let away = Vector3::new(
        -f64::from(light[0]) * lean,
        -f64::from(light[1]) * lean,
        0.0,
    );
    let origin = car.pose.position + up * 0.03 + away;
    let at = |x: f64, y: f64| origin + forward * x + left * y;
    let (hx, hy) = (0.52 * length, 0.53 * width);
    let fade = 0.25 * width;
    let inner = [at(hx, hy), at(-hx, hy), at(-hx, -hy), at(hx, -hy)];
    let outer = [
        at(hx + fade, hy + fade),
        at(-hx - fade, hy + fade),
        at(-hx - fade, -hy - fade),
        at(hx + fade, -hy - fade),
    ];
    let vertex = |p: Vector3<f64>, alpha: f32| Vertex {
        position: f3(&p),
        normal: f3(&up),
        colour: [alpha, 0.0, 0.0],
        previous: f3(&p),
        surface: 0.0,
    };
    let mut tri = |a: Vertex, b: Vertex, c: Vertex| out.extend([a, b, c]);
    let (i, o) = (
        inner.map(|p| vertex(p, SHADOW_ALPHA * strength.clamp(0.0, 1.0))),
        outer.map(|p| vertex(p, 0.0)),
    );
    tri(i[0], i[1], i[2]);
    tri(i[0], i[2], i[3]);
    for k in 0..4 {
        let n = (k + 1) % 4;
        tri(i[k], o[k], o[n]);
        tri(i[k], o[n], i[n]);
    }
}
