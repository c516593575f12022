//! Two laps side by side, as motorsport telemetry tools show them: speed, pedals, gear and the
//! running time delta against the distance along the lap, and both driven lines on the map.

use std::path::Path;

use carsim_world::Track;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::error::TelemetryError;
use crate::messages::EventMessage;
use crate::plot::{FONT, FONT_NAME, PLOT_SIZE, gear_tick, save_atomically, track_map};
use crate::read::replay::Recording;
use crate::write::foxglove_out::lap_time as lap_time_text;

/// A lap to compare: a recording, one of its cars, and one of that car's completed laps.
#[derive(Debug, Clone, Copy)]
pub struct LapChoice<'a> {
    /// The recording.
    pub recording: &'a Recording,
    /// What the plot calls it (its file name).
    pub label: &'a str,
    /// The car, 0 the player.
    pub car: usize,
    /// The lap, 1-based: one of [`completed_laps`].
    pub lap: u32,
}

/// The laps car `car` completed in a recording: number and lap time, s.
pub fn completed_laps(rec: &Recording, car: usize) -> Vec<(u32, f64)> {
    rec.events
        .iter()
        .filter_map(|e| match e {
            EventMessage::LapCompleted {
                car: c,
                lap,
                lap_time,
                ..
            } if *c == car => Some((*lap, *lap_time)),
            _ => None,
        })
        .collect()
}

/// One point of a lap: distance from the line (m), time into the lap (s), speed (km/h),
/// throttle and brake (%), gear, and position (x, y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LapPoint {
    pub distance: f64,
    pub time: f64,
    pub speed: f64,
    pub throttle: f64,
    pub brake: f64,
    pub gear: f64,
    pub x: f64,
    pub y: f64,
}

/// The states of a lap, as points along it. The lap begins at its `lap_started` event (lap 1)
/// or where the lap before ended, as the race timed it; distances are unwrapped from the line,
/// so they run from about 0 to the lap's length.
pub(crate) fn lap_points(
    choice: &LapChoice<'_>,
    track: &Track,
) -> Result<(Vec<LapPoint>, f64), String> {
    let rec = choice.recording;
    let start = rec.events.iter().find_map(|e| match e {
        EventMessage::LapStarted { car, time } if *car == choice.car => Some(*time),
        _ => None,
    });
    let laps = completed_laps(rec, choice.car);
    let (Some(start), Some(k)) = (start, laps.iter().position(|(n, _)| *n == choice.lap)) else {
        return Err(format!(
            "car {} did not complete lap {}",
            choice.car, choice.lap
        ));
    };
    let begin = start + laps[..k].iter().map(|(_, t)| t).sum::<f64>();
    let lap_time = laps[k].1;
    let states = rec.states.get(choice.car).map_or(&[][..], Vec::as_slice);
    let mut points: Vec<LapPoint> = Vec::new();
    let mut distance = 0.0;
    for s in states
        .iter()
        .filter(|s| s.time >= begin && s.time <= begin + lap_time)
    {
        distance = match points.last() {
            None => track.signed_gap(0.0, s.distance),
            Some(_) => distance + track.signed_gap(distance, s.distance),
        };
        points.push(LapPoint {
            distance,
            time: s.time - begin,
            speed: s.speed * 3.6,
            throttle: s.throttle * 100.0,
            brake: s.brake * 100.0,
            gear: f64::from(s.gear),
            x: s.x,
            y: s.y,
        });
    }
    if points.len() < 2 {
        return Err(format!(
            "the recording holds no states of car {}'s lap {} (is it cut?)",
            choice.car, choice.lap
        ));
    }
    Ok((points, lap_time))
}

/// The time `reference` took to reach each of `other`'s distances, interpolated linearly, and
/// so the running delta: other's time minus reference's (positive where `other` is behind).
pub(crate) fn time_delta(reference: &[LapPoint], other: &[LapPoint]) -> Vec<(f64, f64)> {
    // Distances can dip for a moment (a car sliding back); a running maximum keeps them in
    // order for the search.
    let mut reached = Vec::with_capacity(reference.len());
    let mut furthest = f64::NEG_INFINITY;
    for p in reference {
        if p.distance > furthest {
            furthest = p.distance;
            reached.push((p.distance, p.time));
        }
    }
    let time_at = |d: f64| -> Option<f64> {
        let k = reached.partition_point(|(x, _)| *x < d);
        if k == 0 || k == reached.len() {
            return None;
        }
        let ((d0, t0), (d1, t1)) = (reached[k - 1], reached[k]);
        Some(t0 + (t1 - t0) * (d - d0) / (d1 - d0))
    };
    other
        .iter()
        .filter_map(|p| time_at(p.distance).map(|t| (p.distance, p.time - t)))
        .collect()
}

/// Draws laps `a` and `b` to the PNG `out`: `b`'s delta is against `a`. Both laps must be on
/// the same track.
///
/// # Errors
/// [`TelemetryError::Write`] naming `out` when a lap is missing, the tracks differ or the PNG
/// cannot be written.
pub fn compare(a: &LapChoice<'_>, b: &LapChoice<'_>, out: &Path) -> Result<(), TelemetryError> {
    save_atomically(out, |temporary| draw(a, b, temporary, out))
}

fn draw(
    a: &LapChoice<'_>,
    b: &LapChoice<'_>,
    out: &Path,
    named: &Path,
) -> Result<(), TelemetryError> {
    let e = |message: String| crate::error::plot_error(named, message);
    if a.recording.track_toml != b.recording.track_toml {
        return Err(e(format!(
            "{} is on {} and {} on {}: laps compare only on one track",
            a.label, a.recording.meta.track, b.label, b.recording.meta.track
        )));
    }
    let track =
        Track::from_toml_str(&a.recording.track_toml, a.label).map_err(|x| e(x.to_string()))?;
    let lap = |c: &LapChoice<'_>| lap_points(c, &track).map_err(|m| e(format!("{}: {m}", c.label)));
    let (pa, ta) = lap(a)?;
    let (pb, tb) = lap(b)?;
    let delta = time_delta(&pa, &pb);
    let _ = register_font(FONT_NAME, FontStyle::Normal, FONT);
    let root = BitMapBackend::new(out, PLOT_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let name = |c: &LapChoice<'_>, t: f64| {
        format!(
            "{} car {}, lap {}: {}",
            c.label,
            c.car,
            c.lap,
            lap_time_text(t)
        )
    };
    let (name_a, name_b) = (name(a, ta), name(b, tb));
    let title = format!(
        "{}: {} against {} ({:+.3} s)",
        a.recording.meta.track,
        name_b,
        name_a,
        tb - ta
    );
    let root = root
        .titled(&title, (FONT_NAME, 24))
        .map_err(|x| e(x.to_string()))?;
    let (left, right) = root.split_horizontally(1000);
    let panels = left.split_evenly((4, 1));
    let length = pa
        .last()
        .map_or(1.0, |p| p.distance)
        .max(pb.last().map_or(1.0, |p| p.distance))
        .max(1.0);
    const A: RGBColor = RGBColor(210, 40, 30);
    const B: RGBColor = RGBColor(30, 80, 210);
    const BRAKE_A: RGBColor = RGBColor(240, 150, 140);
    const BRAKE_B: RGBColor = RGBColor(140, 165, 240);
    let line = |points: &[LapPoint], f: fn(&LapPoint) -> f64| -> Vec<(f64, f64)> {
        points.iter().map(|p| (p.distance, f(p))).collect()
    };
    let top_speed = pa.iter().chain(&pb).map(|p| p.speed).fold(10.0, f64::max);
    let worst = delta.iter().map(|d| d.1.abs()).fold(0.1, f64::max);
    type Series = (Vec<(f64, f64)>, RGBColor);
    let charts: [(&str, &str, f64, f64, Vec<Series>); 4] = [
        (
            "Speed",
            "km/h",
            0.0,
            top_speed * 1.1,
            vec![(line(&pa, |p| p.speed), A), (line(&pb, |p| p.speed), B)],
        ),
        (
            "Throttle, and brake (thin, pale)",
            "%",
            0.0,
            105.0,
            vec![
                (line(&pa, |p| p.throttle), A),
                (line(&pb, |p| p.throttle), B),
                (line(&pa, |p| p.brake), BRAKE_A),
                (line(&pb, |p| p.brake), BRAKE_B),
            ],
        ),
        (
            "Gear",
            "gear",
            -1.5,
            6.5,
            vec![(line(&pa, |p| p.gear), A), (line(&pb, |p| p.gear), B)],
        ),
        (
            "Time delta, blue − red (above 0: blue behind)",
            "s",
            -worst * 1.1,
            worst * 1.1,
            vec![(delta.clone(), B)],
        ),
    ];
    for (area, (caption, unit, low, high, lines)) in panels.iter().zip(charts) {
        let mut chart = ChartBuilder::on(area)
            .caption(caption, (FONT_NAME, 20))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..length, low..high)
            .map_err(|x| e(x.to_string()))?;
        let decimals = if unit == "s" { 2 } else { 0 };
        let number = |v: &f64| format!("{v:.decimals$}");
        chart
            .configure_mesh()
            .x_desc("distance along the lap (m)")
            .y_desc(unit)
            .x_label_formatter(&|v: &f64| format!("{v:.0}"))
            .y_label_formatter(if unit == "gear" { &gear_tick } else { &number })
            .y_labels(if unit == "gear" { 8 } else { 10 })
            .label_style((FONT_NAME, 14))
            .axis_desc_style((FONT_NAME, 15))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|x| e(x.to_string()))?;
        for (k, (points, colour)) in lines.into_iter().enumerate() {
            // In the pedals panel the brake lines (the last two) are thin.
            let width = if caption.starts_with("Throttle") && k >= 2 {
                1
            } else {
                2
            };
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(width)))
                .map_err(|x| e(x.to_string()))?;
        }
    }
    draw_lines_on_map(&right, &track, [(&pa, A, &name_a), (&pb, B, &name_b)], &e)?;
    root.present().map_err(|x| e(x.to_string()))?;
    Ok(())
}

/// The map: road edges, both driven lines, and a key below it.
fn draw_lines_on_map(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    track: &Track,
    laps: [(&[LapPoint], RGBColor, &str); 2],
    e: &dyn Fn(String) -> TelemetryError,
) -> Result<(), TelemetryError> {
    let (_, h) = area.dim_in_pixel();
    let (map, key) = area.split_vertically(h - 80);
    let mut chart = track_map(&map, track, "Driven lines", 20, e)?;
    let style = TextStyle::from((FONT_NAME, 15).into_font()).color(&BLACK);
    for (k, (points, colour, name)) in laps.into_iter().enumerate() {
        chart
            .draw_series(LineSeries::new(
                points.iter().map(|p| (p.x, p.y)),
                colour.stroke_width(2),
            ))
            .map_err(|x| e(x.to_string()))?;
        let y = 12 + 28 * k as i32;
        key.draw(&Rectangle::new(
            [(20, y + 6), (50, y + 10)],
            colour.filled(),
        ))
        .map_err(|x| e(x.to_string()))?;
        key.draw(&Text::new(name.to_owned(), (60, y), style.clone()))
            .map_err(|x| e(x.to_string()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(distance: f64, time: f64) -> LapPoint {
        LapPoint {
            distance,
            time,
            speed: 0.0,
            throttle: 0.0,
            brake: 0.0,
            gear: 1.0,
            x: 0.0,
            y: 0.0,
        }
    }

    #[test]
    fn the_delta_is_the_time_lost_at_each_distance() {
        // The reference runs at 10 m/s; the other at 10 m/s for 50 m, then 5 m/s.
        let reference: Vec<LapPoint> = (0..=20)
            .map(|k| point(10.0 * f64::from(k), f64::from(k)))
            .collect();
        let other: Vec<LapPoint> = (0..=10)
            .map(|k| point(5.0 * f64::from(k), 0.5 * f64::from(k)))
            .chain((1..=10).map(|k| point(50.0 + 5.0 * f64::from(k), 5.0 + f64::from(k))))
            .collect();
        let delta = time_delta(&reference, &other);
        // Level for the first 50 m, then half a second lost per 5 m.
        for &(d, dt) in &delta {
            let expected = if d <= 50.0 { 0.0 } else { (d - 50.0) / 10.0 };
            assert!(
                (dt - expected).abs() < 1e-12,
                "at {d} m: {dt} against {expected}"
            );
        }
        assert_eq!(delta.last().map(|p| p.0), Some(100.0));
        // A moment sliding back does not confuse the search.
        let mut slid = reference.clone();
        slid.insert(5, point(38.0, 4.5));
        assert_eq!(time_delta(&slid, &other), delta);
    }
}
