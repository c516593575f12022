//! A closed centripetal Catmull-Rom spline through the control points, resampled at a uniform
//! spacing. Centripetal parametrisation never forms cusps or loops between control points.

use nalgebra::Vector3;

use crate::track_file::ControlPoint;

/// Points per spline segment in the dense polyline that is resampled.
const SUBDIVISIONS: usize = 48;

/// A point of the dense polyline with the values interpolated along the spline.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DensePoint {
    pub position: Vector3<f64>,
    pub width: f64,
    pub bank: f64,
    pub bridge: bool,
}

fn knot(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    (b - a).norm().sqrt().max(1e-9)
}

/// The Barry–Goldman pyramid of a centripetal Catmull-Rom segment between p1 and p2.
fn catmull_rom(p: [&Vector3<f64>; 4], u: f64) -> Vector3<f64> {
    let t0 = 0.0;
    let t1 = t0 + knot(p[0], p[1]);
    let t2 = t1 + knot(p[1], p[2]);
    let t3 = t2 + knot(p[2], p[3]);
    let t = t1 + u * (t2 - t1);
    let lerp = |a: &Vector3<f64>, b: &Vector3<f64>, ta: f64, tb: f64| {
        a * ((tb - t) / (tb - ta)) + b * ((t - ta) / (tb - ta))
    };
    let a1 = lerp(p[0], p[1], t0, t1);
    let a2 = lerp(p[1], p[2], t1, t2);
    let a3 = lerp(p[2], p[3], t2, t3);
    let b1 = lerp(&a1, &a2, t0, t2);
    let b2 = lerp(&a2, &a3, t1, t3);
    lerp(&b1, &b2, t1, t2)
}

/// The dense closed polyline (the last point is not repeated).
pub(crate) fn dense_polyline(points: &[ControlPoint], default_width: f64) -> Vec<DensePoint> {
    let n = points.len();
    let pos: Vec<Vector3<f64>> = points.iter().map(|p| Vector3::new(p.x, p.y, p.z)).collect();
    let mut out = Vec::with_capacity(n * SUBDIVISIONS);
    for i in 0..n {
        let idx = |k: isize| (i as isize + k).rem_euclid(n as isize) as usize;
        let quad = [&pos[idx(-1)], &pos[idx(0)], &pos[idx(1)], &pos[idx(2)]];
        let (a, b) = (&points[idx(0)], &points[idx(1)]);
        let wa = a.width.unwrap_or(default_width);
        let wb = b.width.unwrap_or(default_width);
        for k in 0..SUBDIVISIONS {
            let u = k as f64 / SUBDIVISIONS as f64;
            // Smoothstep for width and bank, so they change without kinks at control points.
            let s = u * u * (3.0 - 2.0 * u);
            out.push(DensePoint {
                position: catmull_rom(quad, u),
                width: wa + (wb - wa) * s,
                bank: a.bank + (b.bank - a.bank) * s,
                bridge: if u < 0.5 { a.bridge } else { b.bridge },
            });
        }
    }
    out
}

/// Cumulative lengths of a closed polyline; the last entry is the total length.
pub(crate) fn cumulative_lengths(points: &[DensePoint]) -> Vec<f64> {
    let mut acc = Vec::with_capacity(points.len() + 1);
    let mut total = 0.0;
    acc.push(0.0);
    for i in 0..points.len() {
        let next = &points[(i + 1) % points.len()];
        total += (next.position - points[i].position).norm();
        acc.push(total);
    }
    acc
}

/// The dense point at arc length `s` (0 ≤ s < total), linearly interpolated; `cursor` is a
/// search start that only moves forward for increasing `s`.
pub(crate) fn point_at(
    points: &[DensePoint],
    lengths: &[f64],
    s: f64,
    cursor: &mut usize,
) -> DensePoint {
    while *cursor + 1 < lengths.len() - 1 && lengths[*cursor + 1] <= s {
        *cursor += 1;
    }
    let i = *cursor;
    let (a, b) = (&points[i], &points[(i + 1) % points.len()]);
    let span = lengths[i + 1] - lengths[i];
    let u = if span > 0.0 {
        ((s - lengths[i]) / span).clamp(0.0, 1.0)
    } else {
        0.0
    };
    DensePoint {
        position: a.position + (b.position - a.position) * u,
        width: a.width + (b.width - a.width) * u,
        bank: a.bank + (b.bank - a.bank) * u,
        bridge: if u < 0.5 { a.bridge } else { b.bridge },
    }
}
