//! Importing circuits in the TUM racetrack database's format, checked against independent
//! figures: the official lengths, the widths in the CSV, synthetic shapes whose geometry is
//! known exactly, and every kind of malformed file.

// Test shapes are drawn with the platform's trigonometry: their exact bits do not matter.
#![allow(clippy::disallowed_methods)]

use std::path::{Path, PathBuf};

use carsim_world::{Track, load_track, track::import_tum};

fn data(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/tracks/tum")
        .join(file)
}

/// The eight circuits and their official lengths, m (the data's README).
const OFFICIAL: [(&str, f64); 8] = [
    ("Monza", 5793.0),
    ("Hockenheim", 4574.0),
    ("Nuerburgring", 5148.0),
    ("Silverstone", 5891.0),
    ("Spielberg", 4318.0),
    ("BrandsHatch", 3908.0),
    ("Zandvoort", 4307.0),
    ("Catalunya", 4655.0),
];

/// The length of (`dx`, `dy`).
fn length(dx: f64, dy: f64) -> f64 {
    (dx * dx + dy * dy).sqrt()
}

/// The points of a TUM CSV: x, y, right width, left width.
fn points_of(path: &Path) -> Vec<[f64; 4]> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|f| f.trim().parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

/// The length of the closed polyline through `points`, m: computed here, from the CSV alone.
fn polyline_length(points: &[[f64; 4]]) -> f64 {
    (0..points.len())
        .map(|k| {
            let (a, b) = (points[k], points[(k + 1) % points.len()]);
            length(b[0] - a[0], b[1] - a[1])
        })
        .sum()
}

/// The unit vector to the left of the line at point `k` (from its neighbours).
fn left_at(points: &[[f64; 4]], k: usize) -> (f64, f64) {
    let n = points.len();
    let (a, c) = (points[(k + n - 1) % n], points[(k + 1) % n]);
    let (dx, dy) = (c[0] - a[0], c[1] - a[1]);
    let l = length(dx, dy);
    (-dy / l, dx / l)
}

#[test]
fn every_circuit_keeps_its_length_edges_and_start_line() {
    for (name, official) in OFFICIAL {
        let path = data(&format!("tracks/{name}.csv"));
        let csv = points_of(&path);
        let (track, toml_text) = load_track(path.to_str().unwrap()).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let imported = import_tum(&text, "x.csv", name, None).unwrap();
        eprintln!("{name}: {:?}", imported.changes);
        // The CSV's data lines start at line 2: point k is line k + 2.
        let smoothed: Vec<usize> = imported.smoothed_lines.iter().map(|l| l - 2).collect();
        // The same file, written as a carsim track file, builds the same track.
        let again = Track::from_toml_str(&toml_text, "again.toml").unwrap();
        assert_eq!(again.length().to_bits(), track.length().to_bits(), "{name}");
        let own = polyline_length(&csv);
        let error = (track.length() - official) / official;
        eprintln!(
            "{name}: {:.1} m, the CSV's polyline {own:.1} m, official {official} m ({:+.3} %)",
            track.length(),
            100.0 * error
        );
        assert!(
            ((track.length() - own) / own).abs() < 0.002,
            "{name} against its polyline"
        );
        if name == "Zandvoort" {
            // Its data are longer than the official figure before anything is done to them
            // (the database's note says 0.05–0.10 % shorter for the rest).
            assert!((own - official) / official > 0.002);
            assert!(error.abs() < 0.0035, "{name}: {} m", track.length());
        } else {
            assert!(
                error.abs() < 0.002,
                "{name}: {} m against {official} m",
                track.length()
            );
        }
        // Both edges where the data puts them, at 20 points round the lap.
        // (Away from the few points eased where a corner was too tight, which the import names.)
        let near_smoothed = |k: usize| smoothed.iter().any(|&m| k.abs_diff(m) <= 3);
        let mut checked = 0;
        for k in (0..csv.len())
            .filter(|&k| !near_smoothed(k))
            .step_by(csv.len() / 20)
        {
            checked += 1;
            let p = csv[k];
            let (lx, ly) = left_at(&csv, k);
            for (side, reach) in [(1.0, p[3]), (-1.0, p[2])] {
                let edge =
                    nalgebra::Vector3::new(p[0] + side * lx * reach, p[1] + side * ly * reach, 0.0);
                let tp = track.project(&edge, None);
                let off = (tp.lateral - side * tp.half_width).abs();
                assert!(
                    off < 0.15,
                    "{name}: point {k}, side {side}: the edge is {off:.3} m off"
                );
            }
        }
        assert!(checked >= 18, "{name}: {checked} points checked");
        assert!(
            smoothed.len() < csv.len() / 50,
            "{name}: {} points eased",
            smoothed.len()
        );
        // The start line at the first point: sample 0 is the first point, moved across the
        // road to its middle.
        let (lx, ly) = left_at(&csv, 0);
        let shift = 0.5 * (csv[0][3] - csv[0][2]);
        let start = track.samples()[0].position;
        let gap = (start.x - (csv[0][0] + lx * shift)).hypot(start.y - (csv[0][1] + ly * shift));
        assert!(
            gap < 0.01,
            "{name}: the start line is {gap:.3} m from the first point"
        );
    }
}

/// A closed shape written as a TUM CSV: `points` round it, `half` metres of road each side.
fn csv_of(points: &[(f64, f64)], half: f64) -> String {
    let mut text = String::from("# x_m,y_m,w_tr_right_m,w_tr_left_m\n");
    for (x, y) in points {
        text.push_str(&format!("{x:.6},{y:.6},{half},{half}\n"));
    }
    text
}

#[test]
fn a_circle_and_a_stadium_come_back_within_a_centimetre() {
    let radius = 100.0;
    let circle: Vec<(f64, f64)> = (0..126)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 126.0;
            (radius * a.cos(), radius * a.sin())
        })
        .collect();
    let imported = import_tum(&csv_of(&circle, 5.0), "circle.csv", "Circle", None).unwrap();
    let track = Track::from_file(&imported.file, "circle").unwrap();
    for s in track.samples() {
        let off = (length(s.position.x, s.position.y) - radius).abs();
        assert!(off < 0.01, "{off} m off the circle at {} m", s.distance);
        assert!((s.width - 10.0).abs() < 1e-9);
    }
    let circumference = std::f64::consts::TAU * radius;
    assert!(
        (track.length() - circumference).abs() < 0.05,
        "{}",
        track.length()
    );
    assert!(imported.changes.is_empty(), "{:?}", imported.changes);

    // Two 200 m straights joined by half circles of 60 m, a point about every 5 m.
    let (straight, r) = (200.0, 60.0);
    let mut stadium = Vec::new();
    for k in 0..40 {
        stadium.push((-100.0 + 5.0 * f64::from(k), -r));
    }
    for k in 0..38 {
        let a = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * f64::from(k) / 38.0;
        stadium.push((100.0 + r * a.cos(), r * a.sin()));
    }
    for k in 0..40 {
        stadium.push((100.0 - 5.0 * f64::from(k), r));
    }
    for k in 0..38 {
        let a = std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * f64::from(k) / 38.0;
        stadium.push((-100.0 + r * a.cos(), r * a.sin()));
    }
    let imported = import_tum(&csv_of(&stadium, 6.0), "stadium.csv", "Stadium", None).unwrap();
    let track = Track::from_file(&imported.file, "stadium").unwrap();
    let off_shape = |x: f64, y: f64| {
        if x.abs() <= straight / 2.0 {
            (y.abs() - r).abs()
        } else {
            ((x.abs() - straight / 2.0).hypot(y) - r).abs()
        }
    };
    for s in track.samples() {
        let off = off_shape(s.position.x, s.position.y);
        assert!(off < 0.01, "{off} m off the stadium at {} m", s.distance);
    }
    let perimeter = 2.0 * straight + std::f64::consts::TAU * r;
    assert!(
        (track.length() - perimeter).abs() < 0.05,
        "{} against {perimeter}",
        track.length()
    );
}

#[test]
fn an_elevation_profile_is_applied_along_the_line() {
    let circle: Vec<(f64, f64)> = (0..126)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 126.0;
            (100.0 * a.cos(), 100.0 * a.sin())
        })
        .collect();
    // Up 6 m over the first half of the lap and down again.
    let profile = "# distance_m,height_m\n0,0\n314.16,6\n628.32,0\n";
    let imported = import_tum(
        &csv_of(&circle, 5.0),
        "circle.csv",
        "Hill circle",
        Some((profile, "profile.csv")),
    )
    .unwrap();
    let heights: Vec<f64> = imported.file.points.iter().map(|p| p.z).collect();
    assert_eq!(heights[0], 0.0);
    assert!((heights[63] - 6.0).abs() < 0.01, "{}", heights[63]);
    // Point 31 of 126 is 31/63 of the way up.
    assert!(
        (heights[31] - 6.0 * 31.0 / 63.0).abs() < 0.01,
        "{}",
        heights[31]
    );
    assert!(imported.changes.iter().any(|c| c.contains("profile.csv")));
    // Without one the track is flat.
    let flat = import_tum(&csv_of(&circle, 5.0), "circle.csv", "Flat", None).unwrap();
    assert!(flat.file.points.iter().all(|p| p.z == 0.0));
}

#[test]
fn a_tum_csv_with_a_fault_is_refused_naming_it() {
    let square: Vec<(f64, f64)> = (0..80)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 80.0;
            (60.0 * a.cos(), 60.0 * a.sin())
        })
        .collect();
    let good = csv_of(&square, 5.0);
    assert!(import_tum(&good, "good.csv", "Good", None).is_ok());
    let line_3 = good.lines().nth(2).unwrap().to_owned();
    // A figure of eight drawn without a bridge crosses itself.
    let eight: Vec<(f64, f64)> = (0..160)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 160.0;
            (120.0 * a.sin(), 60.0 * (2.0 * a).sin())
        })
        .collect();
    let faults = [
        (
            "NaN",
            good.replacen(&line_3, "NaN,1.0,5,5", 1),
            "line 3: value 1 is \"NaN\"",
        ),
        (
            "a negative width",
            good.replacen(
                &line_3,
                &format!("{},-2,5", &line_3[..line_3.rfind(',').unwrap() - 2]),
                1,
            ),
            "line 3: a negative width",
        ),
        ("a self-crossing", csv_of(&eight, 4.0), "cross"),
        (
            "two points",
            "# x_m,y_m,w_tr_right_m,w_tr_left_m\n0,0,5,5\n10,0,5,5\n".into(),
            "2 points",
        ),
        (
            "a duplicated point",
            good.replacen(&line_3, &format!("{line_3}\n{line_3}"), 1),
            "line 4: the point repeats the one before it (line 3)",
        ),
        ("a BOM", format!("\u{feff}{good}"), "byte-order mark"),
        ("`;` separators", good.replace(',', ";"), "separated by `;`"),
        (
            "a narrow road",
            good.replacen(
                &line_3,
                &format!("{},1,1", &line_3[..line_3.rfind(',').unwrap() - 2]),
                1,
            ),
            "line 3: the road is 2.00 m wide",
        ),
    ];
    for (fault, text, says) in faults {
        let error = import_tum(&text, "bad.csv", "Bad", None)
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("bad.csv") && error.contains(says),
            "{fault}: {error}"
        );
    }
}

/// The distance from `(x, y)` to the closed polyline `line`, m.
fn distance_to_line(line: &[(f64, f64)], x: f64, y: f64) -> f64 {
    (0..line.len())
        .map(|j| {
            let (a, b) = (line[j], line[(j + 1) % line.len()]);
            let (ex, ey) = (b.0 - a.0, b.1 - a.1);
            let t = (((x - a.0) * ex + (y - a.1) * ey) / (ex * ex + ey * ey)).clamp(0.0, 1.0);
            length(x - (a.0 + t * ex), y - (a.1 + t * ey))
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_racing_line_is_kept_as_where_it_crosses_the_road() {
    // A circle of 100 m driven anticlockwise, 10 m wide, and a racing line 3 m outside its
    // middle, on the right: −3 m at every point, where the spline puts it.
    let circle = |radius: f64| -> Vec<(f64, f64)> {
        (0..126)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / 126.0;
                (radius * a.cos(), radius * a.sin())
            })
            .collect()
    };
    let mut imported =
        import_tum(&csv_of(&circle(100.0), 5.0), "circle.csv", "Circle", None).unwrap();
    let mut line = String::from("# x_m,y_m\n");
    for (x, y) in circle(103.0) {
        line.push_str(&format!("{x:.6},{y:.6}\n"));
    }
    imported.add_racing_line(&line, "line.csv").unwrap();
    assert!(
        imported
            .changes
            .iter()
            .any(|c| c.contains("racing line of line.csv"))
    );
    for p in &imported.file.points {
        let offset = p.racing_line.unwrap();
        // The line's chords cut inside its circle by up to 103·(1 − cos(π/126)) = 3.2 cm.
        assert!((offset + 3.0).abs() < 0.04, "{offset}");
    }
    let track = Track::from_file(&imported.file, "circle").unwrap();
    for s in track.samples() {
        assert!((s.racing_line + 3.0).abs() < 0.04, "{}", s.racing_line);
    }
    // The track file keeps it.
    let text = toml::to_string(&imported.file).unwrap();
    assert!(text.contains("racing_line = -3."), "{}", &text[..400]);

    // Another circuit's racing line crosses nowhere near this road.
    let mut imported =
        import_tum(&csv_of(&circle(100.0), 5.0), "circle.csv", "Circle", None).unwrap();
    let far = std::fs::read_to_string(data("racelines/Monza.csv")).unwrap();
    let message = imported
        .add_racing_line(&far, "Monza.csv")
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("Monza.csv")
            && message.contains("does not cross the road at control point 1"),
        "{message}"
    );
}

#[test]
fn the_bundled_circuits_carry_their_racing_lines() {
    for circuit in carsim_world::track::BUNDLED_CIRCUITS {
        let track = carsim_world::bundled_track(circuit.name).unwrap();
        let line: Vec<(f64, f64)> = circuit
            .racing_line
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
            .map(|l| {
                let mut v = l.split(',').map(|v| v.trim().parse::<f64>().unwrap());
                (v.next().unwrap(), v.next().unwrap())
            })
            .collect();
        let mut worst: f64 = 0.0;
        let mut swing: f64 = 0.0;
        for s in track.samples().iter().step_by(7) {
            assert!(
                s.racing_line.abs() <= 0.5 * s.width + 1e-9,
                "{}",
                circuit.name
            );
            swing = swing.max(s.racing_line.abs());
            let p = s.position.xy() + s.left * s.racing_line;
            worst = worst.max(distance_to_line(&line, p.x, p.y));
        }
        // The road's middle was moved and its corners eased, so the spline's line lies within
        // a few decimetres of the data's; the line does swing across the road.
        assert!(
            worst < 0.35,
            "{}: {worst:.2} m from the data's racing line",
            circuit.name
        );
        assert!(
            swing > 2.0,
            "{}: the racing line swings only {swing:.2} m",
            circuit.name
        );
    }
}

#[test]
fn a_bundled_track_has_the_title_a_menu_shows() {
    assert_eq!(
        carsim_world::track::bundled_title("hill").as_deref(),
        Some("Hill Circuit")
    );
    assert_eq!(
        carsim_world::track::bundled_title("spielberg").as_deref(),
        Some("Red Bull Ring")
    );
    assert_eq!(carsim_world::track::bundled_title("no-such-track"), None);
}
