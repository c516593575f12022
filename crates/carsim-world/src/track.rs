//! A validated track: the centreline sampled at a uniform spacing from the start line, its
//! checkpoint gates and start grid, and queries for timing and AI.

use carsim_core::{Short, math};
use nalgebra::{Vector2, Vector3};
use serde::Serialize;

use crate::error::{TrackError, invalid, line_column};
use crate::grid::SpatialGrid;
use crate::spline;
use crate::track_file::{ControlPoint, TrackFile};

/// The largest track file accepted, bytes.
pub const MAX_TRACK_FILE_BYTES: usize = 1 << 20;
/// The most control points accepted.
pub const MAX_CONTROL_POINTS: usize = 4096;
/// The longest lap accepted, m.
pub const MAX_LAP_LENGTH: f64 = 100_000.0;
/// The narrowest road, m: twice a car's width and some, so that two cars can pass and a
/// driver can hold a line (the audit's tracks down to 1e-300 m had no finisher).
pub const MIN_WIDTH: f64 = 4.0;
/// The lowest surface friction relative to dry asphalt: packed snow. Below it (ice) no car
/// finishes a lap at the speeds drivers take corners.
pub const MIN_FRICTION: f64 = 0.3;
/// The tightest curve, as the centreline's radius, m. A car with 30° of steering lock (the
/// Boxster's) turns on a 4.4 m radius at walking pace; 10 m leaves a driver room for a line,
/// and still allows the tightest hairpins of real circuits (Monaco's is about 10 m).
pub const MIN_RADIUS: f64 = 10.0;
/// The most the road's direction may turn over two sample spacings, degrees: beyond it the road
/// is a polygon with corners, not a curve, and its edges fold at them.
pub const MAX_TURN_PER_TWO_SAMPLES: f64 = 60.0;
/// The steepest banking, degrees (Daytona's turns are 31°).
pub const MAX_BANK: f64 = 30.0;
/// The most centreline samples a track may have (a 100 km lap every 2.5 m).
pub const MAX_SAMPLES: usize = 40_000;
/// Two stretches of road closer than their widths must differ in height by this much (a bridge).
pub const BRIDGE_CLEARANCE: f64 = 5.0;
/// How far above the road the terrain check looks for an apron over it, m (a car's height
/// and more; terrain higher than this over a road below is a bridge's business).
const TERRAIN_CHECK_HEIGHT: f64 = 3.0;
/// Thickness of the walls, m.
pub const WALL_THICKNESS: f64 = 0.5;

/// One sample of the centreline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// Centreline point (x, y horizontal, z up), m.
    pub position: Vector3<f64>,
    /// Horizontal unit direction of travel.
    pub direction: Vector2<f64>,
    /// Horizontal unit vector to the left of the direction of travel.
    pub left: Vector2<f64>,
    /// Slope along the direction of travel, rad (positive uphill).
    pub slope: f64,
    /// Banking, rad (positive when the left edge is higher).
    pub bank: f64,
    /// Road width, m.
    pub width: f64,
    /// Signed horizontal curvature, 1/m (positive turning left).
    pub curvature: f64,
    /// Distance along the lap from the start line, m.
    pub distance: f64,
    /// Part of a bridge (no terrain below).
    pub bridge: bool,
}

impl Sample {
    /// The road edge on one side (`side` = +1 left, −1 right), on the banked surface.
    pub fn edge(&self, side: f64) -> Vector3<f64> {
        let half = 0.5 * self.width;
        let (sin_bank, cos_bank) = math::sin_cos(self.bank);
        let horizontal = self.left * (side * half * cos_bank);
        self.position + Vector3::new(horizontal.x, horizontal.y, side * half * sin_bank)
    }

    /// A point `out` metres horizontally beyond the road edge on one side, `drop` below it:
    /// where the terrain, its boundary and the render's hillsides are built.
    pub fn beside(&self, side: f64, out: f64, drop: f64) -> Vector3<f64> {
        let edge = self.edge(side);
        let out = self.left * (side * out);
        Vector3::new(edge.x + out.x, edge.y + out.y, edge.z - drop)
    }
}

/// A checkpoint gate: a line across the road.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Gate {
    /// Index of the gate; gate 0 is the start/finish line.
    pub index: usize,
    /// Distance along the lap, m.
    pub distance: f64,
    /// Centre of the gate on the road.
    pub centre: Vector3<f64>,
    /// Direction of travel through the gate (horizontal unit vector).
    pub direction: Vector2<f64>,
    /// Half the road width here, m.
    pub half_width: f64,
}

/// A start-grid slot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GridSlot {
    /// Position on the road surface.
    pub position: Vector3<f64>,
    /// Heading, rad.
    pub heading: f64,
    /// Distance along the lap (just behind the line, so close to the lap length), m.
    pub distance: f64,
}

/// Where a point lies relative to the centreline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct TrackPoint {
    /// Index of the sample that starts the nearest centreline segment.
    pub index: usize,
    /// Distance along the lap, m, in [0, lap length).
    pub distance: f64,
    /// Signed offset from the centreline, m (positive to the left).
    pub lateral: f64,
    /// Height above the centreline point, m.
    pub height: f64,
    /// Horizontal unit direction of travel here.
    pub direction: Vector2<f64>,
    /// Signed curvature here, 1/m.
    pub curvature: f64,
    /// Half the road width here, m.
    pub half_width: f64,
}

/// A loaded, validated track.
#[derive(Debug, Clone, Serialize)]
pub struct Track {
    /// Display name.
    pub name: String,
    /// One line about the track.
    pub description: String,
    /// Wall height, m.
    pub wall_height: f64,
    /// Surface friction relative to dry asphalt.
    pub friction: f64,
    /// Width of the terrain apron, m.
    pub terrain_width: f64,
    /// Centreline samples; sample 0 lies on the start/finish line.
    pub samples: Vec<Sample>,
    /// Lap length, m.
    pub length: f64,
    /// Checkpoint gates, gate 0 at the start line.
    pub gates: Vec<Gate>,
    /// Start grid, pole position first.
    pub grid: Vec<GridSlot>,
    /// Lowest and highest centreline elevation, m.
    pub elevation_range: (f64, f64),
    /// What stands beside it (drawn only).
    pub scenery: crate::Scenery,
    /// `curvature_max[j][i]`: the largest |curvature| of the 2^j samples from sample i on
    /// (round the lap), so the largest over any stretch takes two lookups instead of a loop
    /// over the stretch (the autopilot asks every step, over a braking distance).
    #[serde(skip)]
    curvature_max: Vec<Vec<f64>>,
    /// `length / samples.len()`, kept: several lookups a car-step divide by it, and working it
    /// out each time put a second division on their critical path.
    #[serde(skip)]
    spacing: f64,
}

/// Levels of the curvature table: stretches of up to 2^11 samples in one query.
const CURVATURE_LEVELS: usize = 12;

fn curvature_table(samples: &[Sample]) -> Vec<Vec<f64>> {
    let n = samples.len();
    let mut levels = vec![
        samples
            .iter()
            .map(|s| s.curvature.abs())
            .collect::<Vec<f64>>(),
    ];
    while levels.len() < CURVATURE_LEVELS && (1 << levels.len()) <= n {
        let half = 1 << (levels.len() - 1);
        let below = &levels[levels.len() - 1];
        let next = (0..n)
            .map(|i| below[i].max(below[(i + half) % n]))
            .collect();
        levels.push(next);
    }
    levels
}

/// The closest a track's trees or posts may stand to each other along it, m.
const MIN_SCENERY_SPACING: f64 = 5.0;

/// Checks a track's scenery: each spacing 0 (none) or from 5 m to 10 km.
fn scenery(origin: &str, scenery: &crate::Scenery) -> Result<crate::Scenery, TrackError> {
    for (what, spacing) in [
        ("scenery.trees", scenery.trees),
        ("scenery.posts", scenery.posts),
    ] {
        let spacing = finite(origin, what, spacing)?;
        if spacing != 0.0 && !(MIN_SCENERY_SPACING..=10_000.0).contains(&spacing) {
            return Err(invalid(
                origin,
                format!(
                    "{what} is {}; a spacing is 0 (none) or from {MIN_SCENERY_SPACING} m to 10 km",
                    Short(spacing)
                ),
            ));
        }
    }
    Ok(*scenery)
}

fn finite(origin: &str, what: &str, value: f64) -> Result<f64, TrackError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(invalid(
            origin,
            format!("{what} is {}, not a finite number", Short(value)),
        ))
    }
}

/// The horizontal distance between two pieces of centreline, and the heights of each at
/// their closest points.
fn closest_between(
    a: (&Vector3<f64>, &Vector3<f64>),
    b: (&Vector3<f64>, &Vector3<f64>),
) -> (f64, f64, f64) {
    let height = |(p, q): (&Vector3<f64>, &Vector3<f64>), t: f64| p.z + (q.z - p.z) * t;
    // Where the point lies along the piece (0..1), and how far from it.
    let project = |point: &Vector3<f64>, (p, q): (&Vector3<f64>, &Vector3<f64>)| {
        let d = (q - p).xy();
        let len2 = d.norm_squared();
        let t = if len2 > 0.0 {
            ((point - p).xy().dot(&d) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (t, (p.xy() + d * t - point.xy()).norm())
    };
    // Pieces that cross meet at distance 0.
    let (da, db) = ((a.1 - a.0).xy(), (b.1 - b.0).xy());
    let denominator = da.perp(&db);
    if denominator != 0.0 {
        let w = (b.0 - a.0).xy();
        let (s, t) = (w.perp(&db) / denominator, w.perp(&da) / denominator);
        if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t) {
            return (0.0, height(a, s), height(b, t));
        }
    }
    let candidates = [
        (project(a.0, b), 0.0, true),
        (project(a.1, b), 1.0, true),
        (project(b.0, a), 0.0, false),
        (project(b.1, a), 1.0, false),
    ];
    let ((t, gap), end, on_b) = candidates
        .into_iter()
        .min_by(|x, y| x.0.1.total_cmp(&y.0.1))
        .unwrap_or(((0.0, f64::INFINITY), 0.0, true));
    if on_b {
        (gap, height(a, end), height(b, t))
    } else {
        (gap, height(a, t), height(b, end))
    }
}

fn in_range(origin: &str, what: &str, value: f64, low: f64, high: f64) -> Result<f64, TrackError> {
    let value = finite(origin, what, value)?;
    if value < low || value > high {
        return Err(invalid(
            origin,
            format!(
                "{what} is {}; it must lie between {low} and {high}",
                Short(value)
            ),
        ));
    }
    Ok(value)
}

impl Track {
    /// Parses and validates a track file's text; `origin` (the file path) is named in errors.
    ///
    /// # Errors
    /// [`TrackError::Syntax`] with the line and column, or [`TrackError::Invalid`] naming the
    /// field or control point, as [`Track::from_file`].
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Track, TrackError> {
        if text.len() > MAX_TRACK_FILE_BYTES {
            return Err(invalid(
                origin,
                format!(
                    "the file is {} bytes; track files are at most {MAX_TRACK_FILE_BYTES} bytes",
                    text.len()
                ),
            ));
        }
        let file: TrackFile = toml::from_str(text).map_err(|e| {
            let (line, column) = e.span().map_or((1, 1), |s| line_column(text, s.start));
            TrackError::Syntax {
                origin: origin.to_owned(),
                line,
                column,
                message: e.message().to_owned(),
            }
        })?;
        Track::from_file(&file, origin)
    }

    /// Reads, parses and validates a track file.
    ///
    /// # Errors
    /// A file that cannot be read, is not a regular file, is larger than
    /// [`MAX_TRACK_FILE_BYTES`] (found by reading at most one byte more, so a device or a pipe
    /// cannot make it read without end), is not valid TOML or describes an impossible track.
    pub fn load(path: &std::path::Path) -> Result<Track, TrackError> {
        Track::load_with_text(path).map(|(track, _)| track)
    }

    /// The same, with the file's text (recordings attach it so a run can be re-simulated).
    ///
    /// # Errors
    /// As [`Track::load`].
    pub fn load_with_text(path: &std::path::Path) -> Result<(Track, String), TrackError> {
        use std::io::Read;
        let origin = path.display().to_string();
        let io = |error: std::io::Error| TrackError::Io {
            origin: origin.clone(),
            error,
        };
        // Look before opening: opening a FIFO for reading blocks until a writer comes.
        if !std::fs::metadata(path).map_err(io)?.is_file() {
            return Err(invalid(&origin, "not a regular file"));
        }
        let file = std::fs::File::open(path).map_err(io)?;
        let mut bytes = Vec::new();
        file.take(MAX_TRACK_FILE_BYTES as u64 + 1)
            .read_to_end(&mut bytes)
            .map_err(io)?;
        if bytes.len() > MAX_TRACK_FILE_BYTES {
            return Err(invalid(
                &origin,
                format!(
                    "the file is larger than {MAX_TRACK_FILE_BYTES} bytes, the most a track file may be"
                ),
            ));
        }
        let text = String::from_utf8(bytes)
            .map_err(|e| invalid(&origin, format!("the file is not UTF-8 text ({e})")))?;
        let track = Track::from_toml_str(&text, &origin)?;
        Ok((track, text))
    }

    /// Validates a parsed track file and builds the track.
    ///
    /// # Errors
    /// [`TrackError::Invalid`] for a value out of range, too few or too many points, points
    /// closer than 1 m, a lap too long, or a road that crosses itself without a bridge.
    pub fn from_file(file: &TrackFile, origin: &str) -> Result<Track, TrackError> {
        let points = &file.points;
        if points.len() < 4 {
            return Err(invalid(
                origin,
                format!(
                    "{} control points given; a track needs at least 4",
                    points.len()
                ),
            ));
        }
        if points.len() > MAX_CONTROL_POINTS {
            return Err(invalid(
                origin,
                format!(
                    "{} control points given; at most {MAX_CONTROL_POINTS} are accepted",
                    points.len()
                ),
            ));
        }
        let width = finite(origin, "width", file.width)?;
        if width <= 0.0 {
            return Err(invalid(
                origin,
                format!(
                    "width is {}; the road width must be greater than zero",
                    Short(width)
                ),
            ));
        }
        in_range(origin, "width", width, MIN_WIDTH, 100.0)?;
        in_range(origin, "wall_height", file.wall_height, 0.1, 20.0)?;
        in_range(origin, "friction", file.friction, MIN_FRICTION, 2.0)?;
        in_range(origin, "terrain_width", file.terrain_width, 0.0, 500.0)?;
        in_range(origin, "sample_spacing", file.sample_spacing, 0.5, 20.0)?;
        in_range(origin, "grid_spacing", file.grid_spacing, 5.0, 50.0)?;
        finite(origin, "start_distance", file.start_distance)?;
        if !(2..=256).contains(&file.checkpoints) {
            return Err(invalid(
                origin,
                format!(
                    "checkpoints is {}; 2 to 256 gates are supported",
                    file.checkpoints
                ),
            ));
        }
        if !(8..=64).contains(&file.grid_slots) {
            return Err(invalid(
                origin,
                format!("grid_slots is {}; 8 to 64 are supported", file.grid_slots),
            ));
        }
        for (i, p) in points.iter().enumerate() {
            let at = |field: &str| format!("points[{i}].{field}");
            finite(origin, &at("x"), p.x)?;
            finite(origin, &at("y"), p.y)?;
            finite(origin, &at("z"), p.z)?;
            if p.x.abs() > MAX_LAP_LENGTH || p.y.abs() > MAX_LAP_LENGTH || p.z.abs() > 10_000.0 {
                return Err(invalid(
                    origin,
                    format!("{} lies absurdly far from the origin", at("x/y/z")),
                ));
            }
            if let Some(w) = p.width {
                let w = finite(origin, &at("width"), w)?;
                if w <= 0.0 {
                    return Err(invalid(
                        origin,
                        format!(
                            "{} is {w}; the road width must be greater than zero",
                            at("width")
                        ),
                    ));
                }
                in_range(origin, &at("width"), w, MIN_WIDTH, 100.0)?;
            }
            in_range(origin, &at("bank"), p.bank, -MAX_BANK, MAX_BANK)?;
            // A car standing on a cross-slope steeper than its grip slides down it: off-camber
            // hairpins at 30° on snow had no finisher.
            let steepest = math::atan(file.friction).to_degrees();
            if p.bank.abs() > steepest {
                return Err(invalid(
                    origin,
                    format!(
                        "{} is {}°, steeper than a car can stand on with friction {} (at most \
                         {steepest:.1}°, where tan(bank) equals the friction)",
                        at("bank"),
                        Short(p.bank),
                        Short(file.friction)
                    ),
                ));
            }
            let next = &points[(i + 1) % points.len()];
            let gap = (Vector3::new(next.x, next.y, next.z) - Vector3::new(p.x, p.y, p.z)).norm();
            if gap < 1.0 {
                return Err(invalid(
                    origin,
                    format!(
                        "points[{i}] and points[{}] are {gap:.2} m apart; control points must be at least 1 m apart",
                        (i + 1) % points.len()
                    ),
                ));
            }
        }
        let track = Track::sample(file, origin)?;
        track.check_curves(origin)?;
        track.check_grades(origin)?;
        track.check_no_crossing(origin)?;
        track.check_terrain_below_road(origin)?;
        Ok(track)
    }

    fn sample(file: &TrackFile, origin: &str) -> Result<Track, TrackError> {
        let points: Vec<ControlPoint> = file
            .points
            .iter()
            .map(|p| ControlPoint {
                bank: p.bank.to_radians(),
                ..*p
            })
            .collect();
        let dense = spline::dense_polyline(&points, file.width);
        let lengths = spline::cumulative_lengths(&dense);
        let length = *lengths.last().unwrap_or(&0.0);
        if !(length.is_finite() && length > 0.0) {
            return Err(invalid(origin, "the centreline has no length"));
        }
        if length > MAX_LAP_LENGTH {
            return Err(invalid(
                origin,
                format!("the lap is {length:.0} m long; at most {MAX_LAP_LENGTH} m are accepted"),
            ));
        }
        let count = ((length / file.sample_spacing).round() as usize).max(16);
        if count > MAX_SAMPLES {
            return Err(invalid(
                origin,
                format!(
                    "the lap of {length:.0} m sampled every {} m needs {count} samples; at most \
                     {MAX_SAMPLES} are accepted (its meshes would outgrow a graphics device and \
                     memory): set sample_spacing to at least {:.1} m",
                    file.sample_spacing,
                    (length / MAX_SAMPLES as f64 * 10.0).ceil() / 10.0
                ),
            ));
        }
        let spacing = length / count as f64;
        let start = file.start_distance.rem_euclid(length);
        // Resample from the start line; the cursor restarts once when the lap wraps.
        let mut raw = Vec::with_capacity(count);
        let mut cursor = 0;
        let mut wrapped = false;
        for k in 0..count {
            let mut s = start + k as f64 * spacing;
            if s >= length {
                s -= length;
                if !wrapped {
                    cursor = 0;
                    wrapped = true;
                }
            }
            raw.push(spline::point_at(&dense, &lengths, s, &mut cursor));
        }
        let mut samples = Vec::with_capacity(count);
        for k in 0..count {
            let prev = &raw[(k + count - 1) % count];
            let next = &raw[(k + 1) % count];
            let delta = next.position - prev.position;
            let horizontal = Vector2::new(delta.x, delta.y);
            let run = horizontal.norm();
            if run < 1e-6 {
                return Err(invalid(
                    origin,
                    format!(
                        "the centreline is vertical near {:.0} m along the lap",
                        k as f64 * spacing
                    ),
                ));
            }
            let direction = horizontal / run;
            samples.push(Sample {
                position: raw[k].position,
                direction,
                left: Vector2::new(-direction.y, direction.x),
                slope: math::atan2(delta.z, run),
                bank: raw[k].bank,
                width: raw[k].width,
                curvature: 0.0,
                distance: k as f64 * spacing,
                bridge: raw[k].bridge,
            });
        }
        for k in 0..count {
            let a = samples[(k + count - 1) % count].direction;
            let b = samples[(k + 1) % count].direction;
            let turn = math::atan2(a.x * b.y - a.y * b.x, a.dot(&b));
            samples[k].curvature = turn / (2.0 * spacing);
        }
        let low = samples
            .iter()
            .map(|s| s.position.z)
            .fold(f64::INFINITY, f64::min);
        let high = samples
            .iter()
            .map(|s| s.position.z)
            .fold(f64::NEG_INFINITY, f64::max);
        let mut track = Track {
            name: file.name.clone(),
            description: file.description.clone(),
            wall_height: file.wall_height,
            friction: file.friction,
            terrain_width: file.terrain_width,
            samples,
            length,
            gates: Vec::new(),
            grid: Vec::new(),
            elevation_range: (low, high),
            scenery: scenery(origin, &file.scenery)?,
            curvature_max: Vec::new(),
            spacing: length / count as f64,
        };
        track.curvature_max = curvature_table(&track.samples);
        let grid_length = (file.grid_slots as f64 / 2.0 + 1.0) * file.grid_spacing;
        if grid_length > 0.5 * length {
            return Err(invalid(
                origin,
                format!(
                    "the start grid needs {grid_length:.0} m of road, more than half the {length:.0} m lap"
                ),
            ));
        }
        track.gates = (0..file.checkpoints)
            .map(|i| {
                let distance = i as f64 * length / file.checkpoints as f64;
                let at = track.at_distance(distance);
                Gate {
                    index: i,
                    distance,
                    centre: at.0,
                    direction: at.1,
                    half_width: 0.5 * at.2,
                }
            })
            .collect();
        track.grid = (0..file.grid_slots)
            .map(|slot| {
                let row = (slot / 2) as f64;
                let stagger = if slot % 2 == 1 { 0.5 } else { 0.0 };
                let distance = length - (row + 1.0 + stagger) * file.grid_spacing;
                let (centre, direction, road_width) = track.at_distance(distance);
                let side = if slot % 2 == 0 { 0.25 } else { -0.25 } * road_width;
                let left = Vector2::new(-direction.y, direction.x) * side;
                let sample = track.sample_near(distance);
                let position = centre + Vector3::new(left.x, left.y, side * math::sin(sample.bank));
                GridSlot {
                    position,
                    heading: math::atan2(direction.y, direction.x),
                    distance,
                }
            })
            .collect();
        Ok(track)
    }

    /// Refuses a terrain apron that lies over the road anywhere: one wider than the inside of a
    /// curve folds across it (the oval with `terrain_width = 300` put its banked turns' aprons
    /// over the straights, and every car on the terrain). Rays cast down onto the built ground
    /// across the road at every sample must meet the road first.
    fn check_terrain_below_road(&self, origin: &str) -> Result<(), TrackError> {
        if self.terrain_width <= 0.0 {
            return Ok(());
        }
        let geometry = crate::mesh::build_geometry(self);
        let ground = crate::ground::GroundIndex::new(geometry.ground);
        let down = Vector3::new(0.0, 0.0, -1.0);
        for s in &self.samples {
            let (sin_bank, cos_bank) = math::sin_cos(s.bank);
            for across in [-0.9, -0.45, 0.0, 0.45, 0.9] {
                let half = across * 0.5 * s.width;
                let horizontal = s.left * (half * cos_bank);
                let road = s.position + Vector3::new(horizontal.x, horizontal.y, half * sin_bank);
                let above = road + Vector3::new(0.0, 0.0, TERRAIN_CHECK_HEIGHT);
                let hit = ground.cast_pipeline(&above, &down, 2.0 * TERRAIN_CHECK_HEIGHT);
                // Terrain below the road's level (a ray slipping between two road triangles)
                // is where it belongs.
                let over = hit.filter(|h| {
                    h.kind == crate::mesh::SurfaceKind::Terrain && h.point.z > road.z - 0.01
                });
                if let Some(hit) = over {
                    let radius = if s.curvature == 0.0 {
                        String::new()
                    } else {
                        format!(
                            " (the curve's radius there is {:.0} m)",
                            1.0 / s.curvature.abs()
                        )
                    };
                    return Err(invalid(
                        origin,
                        format!(
                            "terrain_width = {} m: the terrain apron lies over the road at {:.0} m \
                             along the lap ({:.2} m above it), reaching across the inside of a \
                             curve or onto another part of the track{radius}; make terrain_width \
                             smaller",
                            Short(self.terrain_width),
                            s.distance,
                            hit.point.z - road.z
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Refuses curves no car can follow: tighter than [`MIN_RADIUS`], so tight for the road's
    /// width that its inside edge would fold over itself, or sampled too coarsely to be a curve.
    fn check_curves(&self, origin: &str) -> Result<(), TrackError> {
        let spacing = self.spacing();
        for s in &self.samples {
            let radius = 1.0 / s.curvature.abs();
            let inside_edge = 0.5 * s.width + 1.0;
            if radius < MIN_RADIUS.max(inside_edge) {
                let why = if inside_edge > MIN_RADIUS {
                    format!(
                        "a {:.1} m wide road needs {inside_edge:.1} m, so that its inside edge \
                         keeps 1 m of radius",
                        s.width
                    )
                } else {
                    format!("curves need at least {MIN_RADIUS} m, so that a car can follow them")
                };
                return Err(invalid(
                    origin,
                    format!(
                        "the curve at {:.0} m along the lap has a radius of {:.1} m; {why}",
                        s.distance, radius
                    ),
                ));
            }
            let turn = (2.0 * spacing * s.curvature.abs()).to_degrees();
            if turn > MAX_TURN_PER_TWO_SAMPLES {
                return Err(invalid(
                    origin,
                    format!(
                        "the road turns {turn:.0}° within {:.1} m at {:.0} m along the lap; \
                         sampled every {:.1} m a curve may turn at most \
                         {MAX_TURN_PER_TWO_SAMPLES}° over two samples: make sample_spacing \
                         smaller",
                        2.0 * spacing,
                        s.distance,
                        spacing
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Refuses a road that crosses or overlaps itself without a bridge's clearance. The
    /// pieces of centreline between samples are compared, not the samples alone: two narrow
    /// roads sampled every 20 m can cross between samples that are all far apart.
    fn check_no_crossing(&self, origin: &str) -> Result<(), TrackError> {
        let n = self.samples.len();
        let max_width = self.samples.iter().map(|s| s.width).fold(0.0, f64::max);
        let spacing = self.spacing();
        // A piece within reach of another has an end within reach + spacing of its start.
        let cell = max_width + 2.0 * WALL_THICKNESS + 1.0 + spacing;
        let grid = SpatialGrid::new(self.samples.iter().map(|s| &s.position), cell);
        let neighbourhood = 2.0 * max_width + 20.0 + spacing;
        for (i, a) in self.samples.iter().enumerate() {
            let a_end = &self.samples[(i + 1) % n];
            for j in grid.near(&a.position).filter(|&j| j > i) {
                let b = &self.samples[j];
                let b_end = &self.samples[(j + 1) % n];
                let along = (b.distance - a.distance).abs();
                if along.min(self.length - along) < neighbourhood {
                    continue;
                }
                let (gap, za, zb) = closest_between(
                    (&a.position, &a_end.position),
                    (&b.position, &b_end.position),
                );
                let reach = 0.5 * (a.width + b.width) + 2.0 * WALL_THICKNESS;
                let rise = (zb - za).abs();
                if gap < reach && rise < BRIDGE_CLEARANCE {
                    return Err(invalid(
                        origin,
                        format!(
                            "the road at {:.0} m and at {:.0} m along the lap crosses or overlaps itself at the same level \
                             (elevations {:.1} m and {:.1} m; a bridge needs {BRIDGE_CLEARANCE} m of clearance)",
                            a.distance, b.distance, a.position.z, b.position.z
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The corners of the box around the centreline: lowest and highest x, y and z.
    pub fn bounds(&self) -> (Vector3<f64>, Vector3<f64>) {
        let start = (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        );
        self.samples.iter().fold(start, |(lo, hi), s| {
            (lo.inf(&s.position), hi.sup(&s.position))
        })
    }

    /// The gate at or behind `distance` along the lap (the last gate, for a distance before
    /// gate 0's): the gates may be spaced as the track likes.
    pub fn gate_before(&self, distance: f64) -> usize {
        let d = self.wrap(distance);
        let after = self.gates.partition_point(|g| g.distance <= d);
        after
            .checked_sub(1)
            .unwrap_or(self.gates.len().saturating_sub(1))
    }

    /// Spacing of the samples, m.
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// The sample at or just before `distance` along the lap.
    pub fn sample_near(&self, distance: f64) -> &Sample {
        let d = self.wrap(distance);
        let i = ((d / self.spacing()) as usize).min(self.samples.len() - 1);
        &self.samples[i]
    }

    /// Centreline point, horizontal direction and road width at `distance` along the lap.
    pub fn at_distance(&self, distance: f64) -> (Vector3<f64>, Vector2<f64>, f64) {
        let n = self.samples.len();
        let d = self.wrap(distance);
        let f = d / self.spacing();
        let i = (f as usize).min(n - 1);
        let u = f - i as f64;
        let (a, b) = (&self.samples[i], &self.samples[(i + 1) % n]);
        let dir = (a.direction * (1.0 - u) + b.direction * u).normalize();
        (
            a.position + (b.position - a.position) * u,
            dir,
            a.width + (b.width - a.width) * u,
        )
    }

    /// Projects a point onto the centreline. `hint` (the index of a previous projection)
    /// makes it a local search; without it, or when the local result is far off, the whole
    /// centreline is searched. Heights count, so the two levels at a bridge are told apart.
    pub fn project(&self, point: &Vector3<f64>, hint: Option<usize>) -> TrackPoint {
        let n = self.samples.len();
        if let Some(best) = hint.filter(|&h| h < n).and_then(|h| self.walk(h, point)) {
            return self.track_point(best, point);
        }
        let best = self.nearest_segment(0..n, point);
        self.track_point(best.0, point)
    }

    /// The nearest segment found by walking from `start` toward nearer segments, forward
    /// first, then backward: a car moves a fraction of a segment per step, so this takes two
    /// or three distance tests where a window around the hint took eight. `None` when the walk
    /// runs long or ends far from the road (a jump, a reset), for a search of the whole lap.
    fn walk(&self, start: usize, point: &Vector3<f64>) -> Option<usize> {
        const MOST: usize = 32;
        let n = self.samples.len();
        let distance = |i: usize| self.segment_param(i, point).1;
        let mut best = (start, distance(start));
        for step in [1, n - 1] {
            let mut walked = 0;
            loop {
                let next = (best.0 + step) % n;
                let d = distance(next);
                if d >= best.1 {
                    break;
                }
                best = (next, d);
                walked += 1;
                if walked == MOST {
                    return None;
                }
            }
            if walked > 0 {
                break;
            }
        }
        let reach = self.samples[best.0].width + 10.0;
        (best.1 < reach * reach).then_some(best.0)
    }

    fn segment_param(&self, i: usize, point: &Vector3<f64>) -> (f64, f64) {
        let a = &self.samples[i];
        let b = &self.samples[(i + 1) % self.samples.len()];
        let ab = b.position - a.position;
        let ap = point - a.position;
        let horizontal = ab.xy().norm_squared();
        let t = if horizontal > 0.0 {
            (ap.xy().dot(&ab.xy()) / horizontal).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = a.position + ab * t;
        (t, (point - q).norm_squared())
    }

    fn nearest_segment(
        &self,
        indices: impl Iterator<Item = usize>,
        point: &Vector3<f64>,
    ) -> (usize, f64) {
        let mut best = (0, f64::INFINITY);
        for i in indices {
            let (_, d2) = self.segment_param(i, point);
            if d2 < best.1 {
                best = (i, d2);
            }
        }
        best
    }

    fn track_point(&self, i: usize, point: &Vector3<f64>) -> TrackPoint {
        let n = self.samples.len();
        let (t, _) = self.segment_param(i, point);
        let a = &self.samples[i];
        let b = &self.samples[(i + 1) % n];
        let q = a.position + (b.position - a.position) * t;
        let direction = (a.direction * (1.0 - t) + b.direction * t).normalize();
        let left = Vector2::new(-direction.y, direction.x);
        TrackPoint {
            index: i,
            distance: self.wrap(a.distance + t * self.spacing()),
            lateral: (point.xy() - q.xy()).dot(&left),
            height: point.z - q.z,
            direction,
            curvature: a.curvature * (1.0 - t) + b.curvature * t,
            half_width: 0.5 * (a.width * (1.0 - t) + b.width * t),
        }
    }

    /// The largest |curvature| between `from` and `from + ahead` along the lap, 1/m.
    pub fn max_curvature_ahead(&self, from: f64, ahead: f64) -> f64 {
        let n = self.samples.len();
        let spacing = self.spacing();
        let count = ((ahead.max(0.0) / spacing).ceil() as usize + 1).min(n);
        let start = ((self.wrap(from) / spacing) as usize).min(n - 1);
        let top = self.curvature_max.len() - 1;
        // Whole blocks of the largest level, then two overlapping blocks for the rest.
        let (mut best, mut at, mut left) = (0.0_f64, start, count);
        while left > 1 << top {
            best = best.max(self.curvature_max[top][at]);
            at = (at + (1 << top)) % n;
            left -= 1 << top;
        }
        let level = (usize::BITS - 1 - left.leading_zeros()) as usize;
        let table = &self.curvature_max[level];
        best.max(table[at])
            .max(table[(at + left - (1 << level)) % n])
    }

    /// A distance along the lap brought into [0, lap length]: `rem_euclid`, without the
    /// library call (`fmod`) for the distances of one lap either side, which are nearly all of
    /// them and for which the result is the same to the bit (the subtraction is exact).
    #[inline]
    pub fn wrap(&self, distance: f64) -> f64 {
        let length = self.length;
        if (0.0..length).contains(&distance) {
            distance
        } else if (length..2.0 * length).contains(&distance) {
            distance - length
        } else if distance > -length && distance < 0.0 {
            // As `rem_euclid`, a distance a hair below zero gives the length itself.
            distance + length
        } else {
            distance.rem_euclid(length)
        }
    }

    /// Signed distance from `a` forward to `b` along the lap, in (−L/2, L/2].
    pub fn signed_gap(&self, a: f64, b: f64) -> f64 {
        let d = self.wrap(b - a);
        if d > 0.5 * self.length {
            d - self.length
        } else {
            d
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_curvature_table_gives_the_largest_curvature_of_any_stretch() {
        for name in crate::bundled_names() {
            let track = crate::bundled_track(name).unwrap().unwrap();
            let n = track.samples.len();
            let spacing = track.spacing();
            for k in 0..200 {
                let from = (k as f64 * 37.3) % track.length;
                let ahead = (k as f64 * 13.7) % (1.5 * track.length);
                let count = ((ahead / spacing).ceil() as usize + 1).min(n);
                let start = (from / spacing) as usize;
                let brute = (0..count)
                    .map(|j| track.samples[(start + j) % n].curvature.abs())
                    .fold(0.0, f64::max);
                assert_eq!(
                    track.max_curvature_ahead(from, ahead),
                    brute,
                    "{name} {from} {ahead}"
                );
            }
        }
    }

    #[test]
    fn wrap_is_rem_euclid_to_the_bit() {
        let track = crate::bundled_track("oval").unwrap().unwrap();
        let l = track.length;
        for d in [
            0.0,
            -0.0,
            1e-300,
            -1e-300,
            -1e-20,
            l,
            -l,
            2.0 * l,
            3.7 * l,
            -2.5 * l,
            l - 1e-12,
            0.5 * l,
            -0.3 * l,
            1.3 * l,
        ] {
            assert_eq!(track.wrap(d).to_bits(), d.rem_euclid(l).to_bits(), "{d}");
        }
    }
}
