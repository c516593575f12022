//! PNG plots of a recording: speed, rpm, gear and pedals against time for one car, and a map of
//! the track with the driven line coloured by speed.

pub(crate) mod compare;

pub use compare::{LapChoice, compare, completed_laps};

use std::path::Path;

use carsim_world::Track;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::error::TelemetryError;
use crate::messages::{CarStateMessage, EventMessage};
use crate::read::replay::Recording;

/// The colour of the lap marks.
const LAP_MARK: RGBColor = RGBColor(120, 120, 160);

/// DejaVu Sans, bundled so plots have legible text on any machine.
pub(crate) const FONT: &[u8] = carsim_assets::FONT_DEJAVU_SANS;
pub(crate) const FONT_NAME: &str = "sans-serif";

/// One time-series panel: caption, unit, y range, and its lines (points, colour, label).
type Panel<'a> = (
    &'a str,
    &'a str,
    f64,
    f64,
    Vec<(&'a [(f64, f64)], RGBColor, &'a str)>,
);

/// Plot size, pixels.
pub const PLOT_SIZE: (u32, u32) = (1600, 1000);

fn err(path: &Path) -> impl Fn(String) -> TelemetryError + '_ {
    move |message| crate::error::plot_error(path, message)
}

/// A colour from blue (slow) through green to red (fast) for `t` in 0..1.
fn speed_colour(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let (r, g, b) = if t < 0.5 {
        let u = t / 0.5;
        (0.0, u, 1.0 - u)
    } else {
        let u = (t - 0.5) / 0.5;
        (u, 1.0 - u, 0.0)
    };
    RGBColor(
        (40.0 + 215.0 * r) as u8,
        (40.0 + 180.0 * g) as u8,
        (40.0 + 215.0 * b) as u8,
    )
}

/// Draws car `car` of a recording to a PNG.
///
/// # Errors
/// A car the recording does not have, or a PNG that cannot be written (both name the file).
pub fn plot(rec: &Recording, car: usize, out: &Path) -> Result<(), TelemetryError> {
    save_atomically(out, |temporary| draw(rec, car, temporary, out))
}

/// Has `draw` draw into a temporary PNG beside `out`, then renames it over `out`, so a failure
/// (a full disk) never leaves a torn or empty plot; the encoder picks the format by the
/// extension, so the temporary name ends in `.png` too.
pub(crate) fn save_atomically(
    out: &Path,
    draw: impl FnOnce(&Path) -> Result<(), TelemetryError>,
) -> Result<(), TelemetryError> {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temporary = out.with_file_name(format!(".{name}.tmp-{}.png", std::process::id()));
    // Made first, so a folder that cannot be written (read-only, full) is named in the
    // system's words, not the drawing library's.
    std::fs::File::create(&temporary).map_err(|x| crate::error::plot_error(out, x))?;
    let drawn = draw(&temporary).and_then(|()| {
        std::fs::rename(&temporary, out).map_err(|x| crate::error::plot_error(out, x))
    });
    if drawn.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    drawn
}

/// When car `car` completed each lap: the lap number and the recorded time of the first state
/// that counts it.
fn lap_marks(states: &[CarStateMessage]) -> Vec<(u32, f64)> {
    states
        .windows(2)
        .filter(|w| w[1].lap > w[0].lap)
        .map(|w| (w[1].lap, w[1].time))
        .collect()
}

/// The speed range the map's colours span, m/s: the lowest and highest speed driven on a lap
/// (from the car's first lap start on), so that the standing start does not stretch the scale
/// down to 0; all states if the car never began a lap.
fn colour_scale(states: &[CarStateMessage], lap_start: Option<f64>) -> (f64, f64) {
    let range = |from: f64| {
        states
            .iter()
            .filter(|s| s.time >= from)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
                (a.min(s.speed), b.max(s.speed))
            })
    };
    let on_laps = range(lap_start.unwrap_or(f64::NEG_INFINITY));
    if on_laps.0 <= on_laps.1 {
        on_laps
    } else {
        range(f64::NEG_INFINITY)
    }
}

fn draw(rec: &Recording, car: usize, out: &Path, named: &Path) -> Result<(), TelemetryError> {
    let e = err(named);
    let states = rec
        .states
        .get(car)
        .filter(|s| !s.is_empty())
        .ok_or_else(|| e(format!("the recording has no states for car {car}")))?;
    let track = Track::from_toml_str(&rec.track_toml, "recording").map_err(|x| e(x.to_string()))?;
    // Registering the same font twice is harmless; a failure only costs the text.
    let _ = register_font(FONT_NAME, FontStyle::Normal, FONT);
    let root = BitMapBackend::new(out, PLOT_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let who = if car == 0 {
        "the player".to_owned()
    } else {
        format!("car {car}")
    };
    let laps = if rec.meta.laps == 1 {
        "1 lap".to_owned()
    } else {
        format!("{} laps", rec.meta.laps)
    };
    let title = format!(
        "{} — {who} — {} ({laps}, seed {})",
        rec.meta.track, rec.meta.car, rec.meta.seed
    );
    let root = root
        .titled(&title, (FONT_NAME, 28))
        .map_err(|x| e(x.to_string()))?;
    let (left, right) = root.split_horizontally(1000);
    let panels = left.split_evenly((4, 1));
    let t_max = states.last().map_or(1.0, |s| s.time).max(1.0);
    let series = |f: &dyn Fn(&crate::messages::CarStateMessage) -> f64| -> Vec<(f64, f64)> {
        states.iter().map(|s| (s.time, f(s))).collect()
    };

    let marks = lap_marks(states);
    let lap_start = rec.events.iter().find_map(|ev| match ev {
        EventMessage::LapStarted { car: c, time } if *c == car => Some(*time),
        _ => None,
    });
    let speed = series(&|s| s.speed * 3.6);
    let rpm = series(&|s| s.rpm);
    let gear = series(&|s| f64::from(s.gear));
    let throttle = series(&|s| s.throttle * 100.0);
    let brake = series(&|s| s.brake * 100.0);
    let max_of = |v: &[(f64, f64)]| v.iter().map(|p| p.1).fold(0.0, f64::max);
    let charts: [Panel<'_>; 4] = [
        (
            "Speed",
            "km/h",
            0.0,
            (max_of(&speed) * 1.1).max(10.0),
            vec![(&speed, RGBColor(30, 90, 200), "speed")],
        ),
        (
            "Engine speed",
            "rpm",
            0.0,
            (max_of(&rpm) * 1.1).max(1000.0),
            vec![(&rpm, RGBColor(200, 60, 30), "rpm")],
        ),
        (
            "Gear",
            "gear",
            -1.5,
            6.5,
            vec![(&gear, RGBColor(90, 90, 90), "gear")],
        ),
        (
            "Pedals",
            "%",
            0.0,
            105.0,
            vec![
                (&throttle, RGBColor(30, 160, 60), "throttle"),
                (&brake, RGBColor(210, 40, 40), "brake"),
            ],
        ),
    ];
    for (area, (caption, unit, low, high, lines)) in panels.iter().zip(charts) {
        let is_gear = caption == "Gear";
        let mut chart = ChartBuilder::on(area)
            .caption(caption, (FONT_NAME, 22))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..t_max, low..high)
            .map_err(|x| e(x.to_string()))?;
        let number = |v: &f64| format!("{v:.0}");
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc(unit)
            .x_label_formatter(&number)
            .y_label_formatter(if is_gear { &gear_tick } else { &number })
            .y_labels(if is_gear { 8 } else { 6 })
            .label_style((FONT_NAME, 15))
            .axis_desc_style((FONT_NAME, 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|x| e(x.to_string()))?;
        // Laps: a line where each began (and the first where it began at the line), labelled
        // in the top panel.
        let starts = lap_start
            .map(|t| (0, t))
            .into_iter()
            .chain(marks.iter().copied());
        for (done, t) in starts {
            chart
                .draw_series(LineSeries::new(
                    [(t, low), (t, high)],
                    LAP_MARK.stroke_width(1),
                ))
                .map_err(|x| e(x.to_string()))?;
            if caption == "Speed" {
                let text = match done {
                    0 => "lap 1".to_owned(),
                    n if n >= rec.meta.laps => "finish".to_owned(),
                    n => format!("lap {}", n + 1),
                };
                chart
                    .draw_series(std::iter::once(Text::new(
                        text,
                        // Just right of the line, so the line does not cross the text.
                        (t + 0.004 * t_max, high),
                        (FONT_NAME, 14).into_font().color(&LAP_MARK),
                    )))
                    .map_err(|x| e(x.to_string()))?;
            }
        }
        let many = lines.len() > 1;
        for (points, colour, label) in lines {
            let drawn = chart
                .draw_series(LineSeries::new(
                    points.iter().copied(),
                    colour.stroke_width(2),
                ))
                .map_err(|x| e(x.to_string()))?;
            if many {
                drawn.label(label).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3))
                });
            }
        }
        if many {
            chart
                .configure_series_labels()
                .label_font((FONT_NAME, 15))
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(|x| e(x.to_string()))?;
        }
    }
    draw_map(&right, &track, states, colour_scale(states, lap_start), &e)?;
    root.present().map_err(|x| e(x.to_string()))?;
    Ok(())
}

/// A chart of the ground's east and north, m, with equal scales (so the track keeps its shape)
/// fitted to `track` in `area`, and the road drawn edge to edge in grey: the map that driven
/// lines are drawn on.
pub(crate) fn track_map<'a, 'b>(
    area: &'a DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>,
    track: &Track,
    caption: &str,
    caption_size: u32,
    e: &dyn Fn(String) -> TelemetryError,
) -> Result<MapChart<'a, 'b>, TelemetryError> {
    let (x0, x1, y0, y1) = track.samples().iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), s| {
            (
                a.min(s.position.x),
                b.max(s.position.x),
                c.min(s.position.y),
                d.max(s.position.y),
            )
        },
    );
    let (w, h) = area.dim_in_pixel();
    let plot_w = (w as f64 - 110.0).max(10.0);
    let plot_h = (h as f64 - 160.0).max(10.0);
    let scale = ((x1 - x0 + 40.0) / plot_w).max((y1 - y0 + 40.0) / plot_h);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (hx, hy) = (0.5 * plot_w * scale, 0.5 * plot_h * scale);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT_NAME, caption_size))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(cx - hx..cx + hx, cy - hy..cy + hy)
        .map_err(|x| e(x.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("east (m)")
        .y_desc("north (m)")
        .x_label_formatter(&|v: &f64| format!("{v:.0}"))
        .y_label_formatter(&|v: &f64| format!("{v:.0}"))
        .label_style((FONT_NAME, 14))
        .axis_desc_style((FONT_NAME, 15))
        .light_line_style(RGBColor(240, 240, 240))
        .draw()
        .map_err(|x| e(x.to_string()))?;
    for side in [1.0, -1.0] {
        let edge: Vec<(f64, f64)> = track
            .samples()
            .iter()
            .chain(track.samples().first())
            .map(|s| {
                let p = s.edge(side);
                (p.x, p.y)
            })
            .collect();
        chart
            .draw_series(LineSeries::new(
                edge,
                RGBColor(170, 170, 170).stroke_width(1),
            ))
            .map_err(|x| e(x.to_string()))?;
    }
    Ok(chart)
}

/// A map chart: east and north in metres.
pub(crate) type MapChart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    plotters::coord::cartesian::Cartesian2d<
        plotters::coord::types::RangedCoordf64,
        plotters::coord::types::RangedCoordf64,
    >,
>;

/// A recorded gear number's label on an axis: R, N or the number.
pub(crate) fn gear_tick(v: &f64) -> String {
    crate::messages::label_of_gear_number(v.round() as i8).into_owned()
}

fn draw_map(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    track: &Track,
    states: &[CarStateMessage],
    (vmin, vmax): (f64, f64),
    e: &dyn Fn(String) -> TelemetryError,
) -> Result<(), TelemetryError> {
    let (w, h) = area.dim_in_pixel();
    let (area, legend) = area.split_vertically(h - 70);
    let mut chart = track_map(&area, track, "Driven line, coloured by speed", 22, e)?;
    let span = (vmax - vmin).max(1e-6);
    chart
        .draw_series(states.windows(2).map(|w| {
            let colour = speed_colour((0.5 * (w[0].speed + w[1].speed) - vmin) / span);
            PathElement::new(
                vec![(w[0].x, w[0].y), (w[1].x, w[1].y)],
                colour.stroke_width(3),
            )
        }))
        .map_err(|x| e(x.to_string()))?;
    let start = &track.gates()[0];
    chart
        .draw_series(std::iter::once(Circle::new(
            (start.centre.x, start.centre.y),
            6,
            BLACK.filled(),
        )))
        .map_err(|x| e(x.to_string()))?;
    // A colour bar for the speed scale, in its own strip below the map.
    let (bar_x0, bar_y, bar_w) = (70, 10, w as i32 - 140);
    for k in 0..bar_w {
        let c = speed_colour(k as f64 / bar_w as f64);
        legend
            .draw(&Rectangle::new(
                [(bar_x0 + k, bar_y), (bar_x0 + k + 1, bar_y + 16)],
                c.filled(),
            ))
            .map_err(|x| e(x.to_string()))?;
    }
    let style = TextStyle::from((FONT_NAME, 15).into_font()).color(&BLACK);
    // The key to the start marker sits in this strip too, never over the map.
    legend
        .draw(&Circle::new((bar_x0 + 6, bar_y + 50), 5, BLACK.filled()))
        .map_err(|x| e(x.to_string()))?;
    let labels = [
        (format!("{:.0} km/h", (vmin * 3.6).max(0.0)), bar_x0),
        (
            "speed (lowest to highest on a lap)".to_owned(),
            bar_x0 + bar_w / 2 - 120,
        ),
        (format!("{:.0} km/h", vmax * 3.6), bar_x0 + bar_w - 70),
        ("start / finish".to_owned(), bar_x0 + 16),
    ];
    for (k, (text, x)) in labels.into_iter().enumerate() {
        let y = if k == 3 { bar_y + 42 } else { bar_y + 22 };
        legend
            .draw(&Text::new(text, (x, y), style.clone()))
            .map_err(|x| e(x.to_string()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(time: f64, speed: f64, lap: u32) -> CarStateMessage {
        let mut bytes = Vec::new();
        let mut json: serde_json::Value = serde_json::from_str(
            r#"{"step":0,"time":0,"x":0,"y":0,"z":0,"heading":0,"pitch":0,"roll":0,"speed":0,
            "acceleration":0,"rpm":900,"gear":1,"gear_label":"1","throttle":0,"brake":0,
            "steer":0,"wheel_angle":0,"grounded":true,"lateral_slip":0,"wheelspin":false,
            "lap":0,"gate":0,"distance":0,"position":1,"rubber_band":null}"#,
        )
        .unwrap();
        json["time"] = time.into();
        json["speed"] = speed.into();
        json["lap"] = lap.into();
        serde_json::to_writer(&mut bytes, &json).unwrap();
        CarStateMessage::read_json(&bytes).unwrap()
    }

    #[test]
    fn the_colour_scale_spans_the_laps_not_the_standing_start() {
        // From rest on the grid to 20 m/s at the line (lap 1 begins at 2 s), then 15..40 m/s.
        let states = [
            state(0.0, 0.0, 0),
            state(1.0, 10.0, 0),
            state(2.0, 20.0, 0),
            state(3.0, 15.0, 0),
            state(4.0, 40.0, 1),
            state(5.0, 30.0, 1),
        ];
        assert_eq!(colour_scale(&states, Some(2.0)), (15.0, 40.0));
        // A car that never reached the line: everything it drove.
        assert_eq!(colour_scale(&states, None), (0.0, 40.0));
        assert_eq!(colour_scale(&states, Some(9.0)), (0.0, 40.0));
        assert_eq!(lap_marks(&states), vec![(1, 4.0)]);
    }
}
