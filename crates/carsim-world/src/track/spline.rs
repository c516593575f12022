//! A closed spline through the control points, resampled at a uniform spacing: a cubic
//! Hermite curve per pair of points whose tangents keep straights straight and arcs round.
//!
//! A Catmull-Rom spline tilts the tangent where a straight meets a curve, so the road swung
//! 0.66 m out before the oval's turns and cut 0.5 m inside them (a visible seam). Here each
//! point's tangent is that of a circle through it and its two neighbours on one side or the
//! other, weighted (as Akima's spline weights its slopes) toward the side whose curvature does
//! not change: at the end of a straight the straight's own direction, on an arc the arc's
//! tangent. The oval now stays within 2 cm of its straights and 90 m circles; on the hill and
//! the figure eight the road turns less in all than it did (9.27 against 9.35 and 8.60
//! against 8.61 rad a lap, fewer wiggles) and its tightest bend is wider.

use nalgebra::Vector3;

use crate::track::track_file::ControlPoint;

/// Points per spline segment in the dense polyline that is resampled.
const SUBDIVISIONS: usize = 48;

/// A point of the dense polyline with the values interpolated along the spline.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DensePoint {
    pub position: Vector3<f64>,
    pub width: f64,
    pub bank: f64,
    pub bridge: bool,
    pub racing_line: f64,
}

/// `v` scaled to length 1, or `fallback` where it has none.
fn unit_or(v: Vector3<f64>, fallback: Vector3<f64>) -> Vector3<f64> {
    let length = v.norm();
    if length > 1e-12 { v / length } else { fallback }
}

/// The unit tangent of the closed curve at each control point (`chords[i]` is the unit
/// direction from point `i` to the next, `lengths[i]` its length).
fn tangents(chords: &[Vector3<f64>], lengths: &[f64]) -> Vec<Vector3<f64>> {
    let n = chords.len();
    let at = |k: isize| (k.rem_euclid(n as isize)) as usize;
    // The discrete curvature at point j: the turn between its chords over their mean length.
    let curvature: Vec<f64> = (0..n as isize)
        .map(|j| {
            let (before, after) = (at(j - 1), at(j));
            (chords[after] - chords[before]).norm() / (0.5 * (lengths[before] + lengths[after]))
        })
        .collect();
    (0..n as isize)
        .map(|i| {
            let (d2, d1, d0, e1) = (
                chords[at(i - 2)],
                chords[at(i - 1)],
                chords[at(i)],
                chords[at(i + 1)],
            );
            // On a circle through p, q and r, the tangent at q halves the turn of the chords,
            // and the tangents at p and r are its mirror images in them.
            let mirrored = |middle: Vector3<f64>, chord: Vector3<f64>| {
                2.0 * middle.dot(&chord) * chord - middle
            };
            let from_behind = mirrored(unit_or(d2 + d1, d1), d1);
            let from_ahead = mirrored(unit_or(d0 + e1, d0), d0);
            // The tangent of the circle through this point's two neighbours.
            let centred = unit_or(d1 + d0, d0);
            // Trust a side's circle as far as the curvature before it stays the same; where
            // both sides' change (an S-bend), lean on the centred circle instead.
            let behind_changes = (curvature[at(i - 2)] - curvature[at(i - 1)]).abs();
            let ahead_changes = (curvature[at(i + 2)] - curvature[at(i + 1)]).abs();
            let both_change = 3.0 * behind_changes.min(ahead_changes);
            let total = behind_changes + ahead_changes + both_change;
            let blend = if total > 1e-12 {
                (from_behind * ahead_changes + from_ahead * behind_changes + centred * both_change)
                    / total
            } else {
                0.5 * (from_behind + from_ahead)
            };
            unit_or(blend, d0)
        })
        .collect()
}

/// The cubic Hermite segment from `a` to `b` with unit tangents `ta` and `tb`, scaled by the
/// chord's `length`, at `u` in 0..1.
fn hermite(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    ta: &Vector3<f64>,
    tb: &Vector3<f64>,
    length: f64,
    u: f64,
) -> Vector3<f64> {
    let (u2, u3) = (u * u, u * u * u);
    a * (2.0 * u3 - 3.0 * u2 + 1.0)
        + ta * (length * (u3 - 2.0 * u2 + u))
        + b * (3.0 * u2 - 2.0 * u3)
        + tb * (length * (u3 - u2))
}

/// The dense closed polyline (the last point is not repeated).
pub(crate) fn dense_polyline(points: &[ControlPoint], default_width: f64) -> Vec<DensePoint> {
    let n = points.len();
    let pos: Vec<Vector3<f64>> = points.iter().map(|p| Vector3::new(p.x, p.y, p.z)).collect();
    let lengths: Vec<f64> = (0..n).map(|i| (pos[(i + 1) % n] - pos[i]).norm()).collect();
    let chords: Vec<Vector3<f64>> = (0..n)
        .map(|i| unit_or(pos[(i + 1) % n] - pos[i], Vector3::x()))
        .collect();
    let tangent = tangents(&chords, &lengths);
    let mut out = Vec::with_capacity(n * SUBDIVISIONS);
    for i in 0..n {
        let next = (i + 1) % n;
        let (a, b) = (&points[i], &points[next]);
        let wa = a.width.unwrap_or(default_width);
        let wb = b.width.unwrap_or(default_width);
        let (ra, rb) = (a.racing_line.unwrap_or(0.0), b.racing_line.unwrap_or(0.0));
        for k in 0..SUBDIVISIONS {
            let u = k as f64 / SUBDIVISIONS as f64;
            // Smoothstep for width and bank, so they change without kinks at control points.
            let s = u * u * (3.0 - 2.0 * u);
            out.push(DensePoint {
                position: hermite(
                    &pos[i],
                    &pos[next],
                    &tangent[i],
                    &tangent[next],
                    lengths[i],
                    u,
                ),
                width: wa + (wb - wa) * s,
                bank: a.bank + (b.bank - a.bank) * s,
                bridge: if u < 0.5 { a.bridge } else { b.bridge },
                racing_line: ra + (rb - ra) * s,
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
        racing_line: a.racing_line + (b.racing_line - a.racing_line) * u,
    }
}
