//! A TUM racing line (`# x_m,y_m`) laid onto an imported circuit: where it crosses the road at
//! each control point, as the point's `racing_line` offset from the road's middle.

use super::tum::{TumImport, length, parse_racing_line, round_mm};
use crate::error::{TrackError, invalid};

/// How far past the road's edge a crossing is still looked for, m (the line may graze an
/// edge; beyond that it is not this stretch's).
const EDGE_SLACK: f64 = 2.0;

/// Racing-line segments searched around the last one found before the whole line is.
const SEARCH_WINDOW: usize = 60;

impl TumImport {
    /// Lays the racing line `text` (read from `origin`) onto the track: at each control point,
    /// where the line crosses the road, across the road's direction there. A crossing past an
    /// edge is kept at the edge, and said so in [`TumImport::changes`].
    ///
    /// # Errors
    /// [`TrackError::Invalid`]: a malformed racing line (as [`parse_racing_line`]), or one that
    /// does not cross the road at some point (it belongs to another circuit), naming the point.
    pub fn add_racing_line(&mut self, text: &str, origin: &str) -> Result<(), TrackError> {
        let line = parse_racing_line(text, origin)?;
        let points: Vec<(f64, f64, f64)> = self
            .file
            .points
            .iter()
            .map(|p| (p.x, p.y, p.width.unwrap_or(self.file.width)))
            .collect();
        let n = points.len();
        let mut last = 0;
        let mut clamped = 0;
        let mut offsets = Vec::with_capacity(n);
        for k in 0..n {
            let (before, here, after) = (points[(k + n - 1) % n], points[k], points[(k + 1) % n]);
            let (dx, dy) = (after.0 - before.0, after.1 - before.1);
            let run = length(dx, dy).max(1e-9);
            let left = (-dy / run, dx / run);
            let reach = 0.5 * here.2 + EDGE_SLACK;
            let m = line.len();
            let window = (0..(2 * SEARCH_WINDOW).min(m))
                .map(|j| (last + m * SEARCH_WINDOW + j - SEARCH_WINDOW) % m);
            let found = crossing(&line, window, (here.0, here.1), left, reach)
                .or_else(|| crossing(&line, 0..line.len(), (here.0, here.1), left, reach));
            let Some((offset, segment)) = found else {
                return Err(invalid(
                    origin,
                    format!(
                        "the racing line does not cross the road at control point {} ({:.1}, \
                         {:.1}): is it this circuit's?",
                        k + 1,
                        here.0,
                        here.1
                    ),
                ));
            };
            last = segment;
            let half = 0.5 * here.2;
            if offset.abs() > half {
                clamped += 1;
            }
            offsets.push(round_mm(offset.clamp(-half, half)));
        }
        for (point, offset) in self.file.points.iter_mut().zip(offsets) {
            point.racing_line = Some(offset);
        }
        self.changes.push(format!(
            "laid the racing line of {origin} ({} points) across the road at each point",
            line.len()
        ));
        if clamped > 0 {
            self.changes.push(format!(
                "kept the racing line on the road at {clamped} point{} where it crossed just \
                 past an edge",
                if clamped == 1 { "" } else { "s" }
            ));
        }
        Ok(())
    }
}

/// Where the line through `at` along `across` meets the closed polyline `line` nearest `at`,
/// among the segments `segments`, within `reach`: the signed distance along `across` and the
/// segment.
fn crossing(
    line: &[(f64, f64)],
    segments: impl Iterator<Item = usize>,
    at: (f64, f64),
    across: (f64, f64),
    reach: f64,
) -> Option<(f64, usize)> {
    let cross = |a: (f64, f64), b: (f64, f64)| a.0 * b.1 - a.1 * b.0;
    let mut best: Option<(f64, usize)> = None;
    for j in segments {
        let (a, b) = (line[j], line[(j + 1) % line.len()]);
        let edge = (b.0 - a.0, b.1 - a.1);
        let denominator = cross(across, edge);
        if denominator.abs() < 1e-12 {
            continue;
        }
        let to_a = (a.0 - at.0, a.1 - at.1);
        let t = cross(to_a, edge) / denominator;
        let u = cross(to_a, across) / denominator;
        if (0.0..=1.0).contains(&u)
            && t.abs() <= reach
            && best.is_none_or(|(o, _)| t.abs() < o.abs())
        {
            best = Some((t, j));
        }
    }
    best
}
