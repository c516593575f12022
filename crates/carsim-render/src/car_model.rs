//! The roadster: a low-poly model generated from the car's dimensions. A body lofted through
//! cross-sections from a rounded tail to a rounded nose, an open cockpit with seats and a
//! raked windscreen, headlights and tail lights, and cylindrical wheels (tyre, sidewall, rim
//! with spokes) that steer and spin.

use nalgebra::{Rotation3, Vector3};

use crate::scene::{CarView, Vertex, colours};

/// Headlights.
const HEADLIGHT: [f32; 3] = [1.0, 0.95, 0.78];
/// Tail lights, unlit: a dark red lens.
const TAIL_LIGHT: [f32; 3] = [0.42, 0.03, 0.02];
/// Brake lights, lit: brighter than any lighting can make a surface (the shader scales a
/// colour by 0.4–1 for the sun), so they glow a saturated red in shade and sun alike.
const BRAKE_LIGHT: [f32; 3] = [2.6, 0.12, 0.06];
// Even in shade (0.4 of its colour) it is brighter than the screen shows (1.0), and red.
const _: () = assert!(BRAKE_LIGHT[0] * 0.4 >= 1.0 && BRAKE_LIGHT[1] < 0.2 * BRAKE_LIGHT[0]);
/// Rims.
const RIM: [f32; 3] = [0.62, 0.63, 0.66];
/// Seats and the cockpit's floor.
const INTERIOR: [f32; 3] = [0.05, 0.05, 0.06];

/// Segments round a wheel.
const WHEEL_SEGMENTS: usize = 16;
/// Spokes of a rim.
const SPOKES: usize = 5;

/// The body's cross-sections from tail to nose: position along the car (−1 tail, 1 nose, in
/// half-lengths), half-width (in half-widths), and the heights of its floor and its top (m).
const STATIONS: [(f64, f64, f64, f64); 8] = [
    (-1.00, 0.78, 0.32, 0.70),
    (-0.95, 0.93, 0.20, 0.83),
    (-0.62, 1.00, 0.17, 0.88),
    (-0.22, 0.98, 0.17, 0.86),
    (0.28, 0.98, 0.17, 0.81),
    (0.62, 0.97, 0.18, 0.72),
    (0.91, 0.86, 0.22, 0.60),
    (1.00, 0.68, 0.30, 0.50),
];

/// Appends a triangle lit from its face normal turned away from `inside` (the model's parts
/// are closed shapes around it), so every face is lit as seen from outside.
fn face(
    out: &mut Vec<Vertex>,
    [a, b, c]: [Vector3<f64>; 3],
    colour: [f32; 3],
    inside: &Vector3<f64>,
) {
    let mut n = (b - a).cross(&(c - a));
    let len = n.norm();
    if len < 1e-12 {
        return;
    }
    if n.dot(&((a + b + c) / 3.0 - inside)) < 0.0 {
        n = -n;
    }
    let normal = (n / len).map(|v| v as f32);
    for p in [a, b, c] {
        let position = p.map(|v| v as f32);
        out.push(Vertex {
            position: position.into(),
            normal: normal.into(),
            colour,
            previous: position.into(),
            surface: 0.0,
        });
    }
}

fn quad(
    out: &mut Vec<Vertex>,
    [a, b, c, d]: [Vector3<f64>; 4],
    colour: [f32; 3],
    inside: &Vector3<f64>,
) {
    face(out, [a, b, c], colour, inside);
    face(out, [a, c, d], colour, inside);
}

/// A box round `centre` with `half` its size along `axes`, each face lit from outside.
pub(crate) fn solid_box(
    out: &mut Vec<Vertex>,
    centre: Vector3<f64>,
    axes: [Vector3<f64>; 3],
    half: Vector3<f64>,
    colour: [f32; 3],
) {
    let corner = |s: [f64; 3]| {
        centre + axes[0] * (s[0] * half.x) + axes[1] * (s[1] * half.y) + axes[2] * (s[2] * half.z)
    };
    // Each face: the axis it faces along, and its side.
    for axis in 0..3 {
        for side in [-1.0, 1.0] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let at = |a: f64, b: f64| {
                let mut s = [0.0; 3];
                s[axis] = side;
                s[u] = a;
                s[v] = b;
                corner(s)
            };
            quad(
                out,
                [at(-1.0, -1.0), at(1.0, -1.0), at(1.0, 1.0), at(-1.0, 1.0)],
                colour,
                &centre,
            );
        }
    }
}

/// The body's cross-section at a station: eight points round it, from the floor's right edge
/// up the right side, over the top and down the left (car frame: y left, z up).
fn section(x: f64, half_width: f64, floor: f64, top: f64) -> [Vector3<f64>; 8] {
    let h = top - floor;
    let at = |y: f64, z: f64| Vector3::new(x, y, z);
    [
        at(-0.86 * half_width, floor),
        at(-half_width, floor + 0.32 * h),
        at(-0.97 * half_width, floor + 0.78 * h),
        at(-0.78 * half_width, top),
        at(0.78 * half_width, top),
        at(0.97 * half_width, floor + 0.78 * h),
        at(half_width, floor + 0.32 * h),
        at(0.86 * half_width, floor),
    ]
}

/// The triangles of a car, in its pose.
pub(crate) fn roadster(car: &CarView, out: &mut Vec<Vertex>) {
    let [forward, left, up] = car.pose.axes;
    let origin = car.pose.position;
    let world = move |p: Vector3<f64>| origin + forward * p.x + left * p.y + up * p.z;
    let [length, width, _height] = car.size;
    let r = car.wheel_radius;
    // The model's heights are a Boxster's; a car drawn larger (a marker) scales them too.
    let k = length / 4.32;
    let (half_length, half_width) = (0.5 * length, 0.5 * width - 0.06 * k);
    let centre = world(Vector3::new(0.0, 0.0, 0.5 * k));
    let sections: Vec<[Vector3<f64>; 8]> = STATIONS
        .iter()
        .map(|&(x, w, floor, top)| {
            section(x * half_length, w * half_width, floor * k, top * k).map(world)
        })
        .collect();
    let body = car.colour;
    for pair in sections.windows(2) {
        for j in 0..8 {
            let n = (j + 1) % 8;
            // The top between the seats and the windscreen is the cockpit, drawn below.
            quad(
                out,
                [pair[0][j], pair[1][j], pair[1][n], pair[0][n]],
                body,
                &centre,
            );
        }
    }
    // Tail and nose, closed by fans round their centres.
    for (end, towards) in [(&sections[0], -1.0), (&sections[sections.len() - 1], 1.0)] {
        let hub = end.iter().sum::<Vector3<f64>>() / 8.0;
        let inside = hub - forward * towards;
        for j in 0..8 {
            face(out, [hub, end[j], end[(j + 1) % 8]], body, &inside);
        }
    }
    let deck = |x: f64| {
        // The body's top at x (in half-lengths), between its stations.
        let s = STATIONS
            .windows(2)
            .find(|w| x >= w[0].0 && x <= w[1].0)
            .unwrap_or(&STATIONS[3..5]);
        let t = (x - s[0].0) / (s[1].0 - s[0].0);
        k * (s[0].3 + t * (s[1].3 - s[0].3))
    };
    let lift = 0.004 * k;
    // The open cockpit: a dark opening in the deck, two seats with headrests, a raked screen.
    let (rear, front) = (-0.42, 0.08);
    let opening = 0.72 * half_width;
    quad(
        out,
        [
            Vector3::new(rear * half_length, -opening, deck(rear) + lift),
            Vector3::new(front * half_length, -opening, deck(front) + lift),
            Vector3::new(front * half_length, opening, deck(front) + lift),
            Vector3::new(rear * half_length, opening, deck(rear) + lift),
        ]
        .map(world),
        INTERIOR,
        &centre,
    );
    for side in [-1.0, 1.0] {
        let y = side * 0.36 * half_width;
        let x = (rear + 0.06) * half_length;
        let base = deck(rear + 0.06);
        // Seat back and headrest: the shapes that tell a roadster from above and behind.
        let axes = [forward, left, up];
        solid_box(
            out,
            world(Vector3::new(x, y, base + 0.14 * k)),
            axes,
            Vector3::new(0.05 * k, 0.2 * k, 0.16 * k),
            INTERIOR,
        );
        solid_box(
            out,
            world(Vector3::new(x - 0.02 * k, y, base + 0.34 * k)),
            axes,
            Vector3::new(0.05 * k, 0.1 * k, 0.065 * k),
            INTERIOR,
        );
    }
    // The windscreen leans back from the front of the cockpit over its frame.
    let screen_foot = front * half_length;
    let (rake, screen_height) = (0.28 * k, 0.32 * k);
    let screen_half = 0.8 * half_width;
    let screen = [
        Vector3::new(screen_foot, -screen_half, deck(front)),
        Vector3::new(screen_foot, screen_half, deck(front)),
        Vector3::new(
            screen_foot - rake,
            0.9 * screen_half,
            deck(front) + screen_height,
        ),
        Vector3::new(
            screen_foot - rake,
            -0.9 * screen_half,
            deck(front) + screen_height,
        ),
    ]
    .map(world);
    quad(
        out,
        screen,
        colours::GLASS,
        &world(Vector3::new(0.0, 0.0, 0.0)),
    );
    // Lights: on the nose's slope and across the tail, a hair proud of the body.
    for side in [-1.0, 1.0] {
        let light = |x: f64, y: f64, z: f64, w: f64, h: f64| {
            [
                Vector3::new(x, y - w, z - h),
                Vector3::new(x, y + w, z - h),
                Vector3::new(x, y + w, z + h),
                Vector3::new(x, y - w, z + h),
            ]
            .map(world)
        };
        quad(
            out,
            light(
                half_length * 0.985 + lift,
                side * 0.55 * half_width,
                0.43 * k,
                0.13 * k,
                0.05 * k,
            ),
            HEADLIGHT,
            &centre,
        );
        quad(
            out,
            light(
                -half_length - lift,
                side * 0.55 * half_width,
                0.58 * k,
                0.14 * k,
                0.045 * k,
            ),
            if car.brake_lights {
                BRAKE_LIGHT
            } else {
                TAIL_LIGHT
            },
            &centre,
        );
    }
    for (fx, side) in [(0.5, 1.0), (0.5, -1.0), (-0.5, 1.0), (-0.5, -1.0)] {
        let steer = if fx > 0.0 { car.wheel_angle } else { 0.0 };
        let hub = Vector3::new(fx * car.wheelbase, side * (0.5 * width - 0.13 * k), r);
        wheel(out, &world, hub, side, steer, car.wheel_spin, r, 0.24 * k);
    }
}

/// A wheel at `hub` (car frame) on the `side` (+1 left): a tyre of `radius` and `width` with
/// its tread, sidewalls and a rim with spokes on the outer face, turned by `steer` and rolled by
/// `spin`.
#[allow(clippy::too_many_arguments)]
fn wheel(
    out: &mut Vec<Vertex>,
    world: &dyn Fn(Vector3<f64>) -> Vector3<f64>,
    hub: Vector3<f64>,
    side: f64,
    steer: f64,
    spin: f64,
    radius: f64,
    width: f64,
) {
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), steer);
    // A point at angle `a` round the axle, `r` from it, `y` across (outward positive).
    let at = |a: f64, r: f64, y: f64| {
        let roll = a + spin;
        world(hub + turn * Vector3::new(r * roll.cos(), side * y, r * roll.sin()))
    };
    let centre = world(hub);
    let half = 0.5 * width;
    let rim = 0.62 * radius;
    for j in 0..WHEEL_SEGMENTS {
        let (a0, a1) = (
            std::f64::consts::TAU * j as f64 / WHEEL_SEGMENTS as f64,
            std::f64::consts::TAU * (j + 1) as f64 / WHEEL_SEGMENTS as f64,
        );
        // Tread.
        quad(
            out,
            [
                at(a0, radius, -half),
                at(a1, radius, -half),
                at(a1, radius, half),
                at(a0, radius, half),
            ],
            colours::TYRE,
            &centre,
        );
        // Sidewalls, out to the rim on the outer face.
        quad(
            out,
            [
                at(a0, rim, half),
                at(a1, rim, half),
                at(a1, radius, half),
                at(a0, radius, half),
            ],
            colours::TYRE,
            &centre,
        );
        quad(
            out,
            [
                at(a0, 0.0, -half),
                at(a1, 0.0, -half),
                at(a1, radius, -half),
                at(a0, radius, -half),
            ],
            colours::TYRE,
            &centre,
        );
        // The rim's face, a little inside the tyre's.
        let dish = half - 0.02;
        face(
            out,
            [at(a0, 0.0, dish), at(a0, rim, dish), at(a1, rim, dish)],
            RIM,
            &centre,
        );
    }
    // Spokes: dark bands across the rim, turning with the wheel, so its spin shows.
    for s in 0..SPOKES {
        let a = std::f64::consts::TAU * s as f64 / SPOKES as f64;
        let w = 0.12;
        let y = half - 0.015;
        quad(
            out,
            [
                at(a - w, 0.15 * radius, y),
                at(a + w, 0.15 * radius, y),
                at(a + 0.5 * w, 0.95 * rim, y),
                at(a - 0.5 * w, 0.95 * rim, y),
            ],
            [0.25, 0.25, 0.27],
            &centre,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use carsim_core::CarParams;
    use carsim_world::Pose3;

    fn model(wheel_angle: f64) -> (CarView, Vec<Vertex>) {
        let params = CarParams::boxster_s();
        let car = CarView::new(
            &params,
            Pose3::from_angles(Vector3::zeros(), 0.0, 0.0, 0.0),
            [0.8, 0.03, 0.02],
            wheel_angle,
            0.7,
        );
        let mut out = Vec::new();
        roadster(&car, &mut out);
        (car, out)
    }

    #[test]
    fn the_roadster_fills_its_cars_dimensions_and_stands_on_its_wheels() {
        let (car, vertices) = model(0.0);
        let [length, width, height] = car.size;
        assert!(vertices.len() % 3 == 0 && vertices.len() / 3 > 400);
        let along = |k: usize| vertices.iter().map(move |v| f64::from(v.position[k]));
        let (min_x, max_x) = along(0).fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
        let max_y = along(1).fold(0.0f64, |a, y| a.max(y.abs()));
        let (min_z, max_z) = along(2).fold((f64::MAX, f64::MIN), |(a, b), z| (a.min(z), b.max(z)));
        // Nose to tail and side to side within a centimetre of the car; no taller than it.
        assert!((max_x - 0.5 * length).abs() < 0.01 && (min_x + 0.5 * length).abs() < 0.01);
        assert!(
            max_y <= 0.5 * width + 1e-6 && max_y > 0.5 * width - 0.05,
            "{max_y}"
        );
        assert!(
            max_z <= height + 0.01 && max_z > 0.9 * height,
            "{max_z} of {height}"
        );
        // The tyres touch the ground: the lowest point is the bottom of a wheel.
        assert!(min_z.abs() < 0.01, "lowest point {min_z}");
        // Lights: white ones at the nose, red ones at the tail.
        for (colour, front) in [(HEADLIGHT, true), (TAIL_LIGHT, false)] {
            let lights: Vec<_> = vertices.iter().filter(|v| v.colour == colour).collect();
            assert_eq!(lights.len(), 12, "two quads");
            assert!(
                lights
                    .iter()
                    .all(|v| (f64::from(v.position[0]) > 0.45 * length) == front)
            );
        }
        // Every face of the body is lit from outside: no normal points into its middle.
        let inward = vertices
            .chunks(3)
            .filter(|t| t[0].colour == car.colour)
            .filter(|t| {
                let n = Vector3::from(t[0].normal).cast::<f64>();
                let c = t
                    .iter()
                    .map(|v| Vector3::from(v.position).cast::<f64>())
                    .sum::<Vector3<f64>>()
                    / 3.0;
                n.dot(&(c - Vector3::new(0.0, 0.0, 0.5))) < -1e-6 && c.z > 0.4 && c.x.abs() < 1.5
            })
            .count();
        assert_eq!(inward, 0, "faces of the body lit from inside");
    }

    #[test]
    fn the_front_wheels_steer_and_the_rear_ones_do_not() {
        let (car, straight) = model(0.0);
        let (_, turned) = model(0.4);
        assert_eq!(straight.len(), turned.len());
        let moved = |front: bool| {
            straight
                .iter()
                .zip(&turned)
                .filter(|(a, _)| (f64::from(a.position[0]) > 0.0) == front)
                .filter(|(a, b)| a.position != b.position)
                .count()
        };
        assert!(moved(true) > 100, "the front wheels turn");
        assert_eq!(moved(false), 0, "nothing at the back moves");
        assert!(car.wheel_radius > 0.3);
    }

    #[test]
    fn the_tail_lights_glow_when_braking_and_nothing_else_changes() {
        let (car, coasting) = model(0.0);
        let mut braking = Vec::new();
        roadster(&car.braking(0.5), &mut braking);
        let mut feathered = Vec::new();
        roadster(&car.braking(0.01), &mut feathered);
        assert_eq!(feathered, coasting, "a pedal barely touched lights nothing");
        assert_eq!(braking.len(), coasting.len());
        let lit: Vec<_> = braking.iter().filter(|v| v.colour == BRAKE_LIGHT).collect();
        assert_eq!(lit.len(), 12, "both tail-light quads lit");
        assert!(
            lit.iter().all(|v| f64::from(v.position[0]) < 0.0),
            "at the tail"
        );
        assert!(!coasting.iter().any(|v| v.colour == BRAKE_LIGHT));
        let changed = braking
            .iter()
            .zip(&coasting)
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(changed, 12, "only the tail lights' colour changes");
    }
}
