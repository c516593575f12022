//! A validated track: the centreline sampled at a uniform spacing from the start line, its
//! checkpoint gates and start grid, and queries for timing and AI.
//!
//! The track's static half lives here: the file format (`track_file`), the spline through
//! its control points (`spline`), building and checking a track from a file (`build`,
//! `checks`, `grades`), the questions timing and drivers ask of it (`queries`), and the
//! tracks that ship with carsim (`bundled`). What a user needs of them is re-exported here,
//! with the limits a track file must keep to.

use carsim_core::math;
use nalgebra::{Vector2, Vector3};
use serde::Serialize;

mod build;
pub use build::read_track_text;
pub(crate) mod bundled;
mod checks;
pub(crate) mod grades;
mod queries;
mod runoff;
pub(crate) mod spline;
pub(crate) mod track_file;
pub(crate) mod tum;
mod tum_racing_line;

pub use bundled::{
    BUNDLED_CIRCUITS, BUNDLED_TRACKS, Circuit, DEFAULT_TRACK, bundled_circuit, bundled_names,
    bundled_title, bundled_track, load_track,
};
pub use grades::{Steepest, SteepestGrades};
pub use track_file::{ControlPoint, RunoffSurface, Scenery, TrackFile};
pub use tum::{TumImport, import_tum, is_tum_csv, parse_racing_line};

/// The largest track file accepted, bytes.
pub const MAX_TRACK_FILE_BYTES: usize = 1 << 20;
/// The most control points accepted.
pub const MAX_CONTROL_POINTS: usize = 4096;
/// The longest lap accepted, m.
pub const MAX_LAP_LENGTH: f64 = 100_000.0;
/// The narrowest road, m: twice a car's width and some, so that two cars can pass and a
/// driver can hold a line (crafted tracks down to 1e-300 m wide had no finisher).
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
/// Friction between a car and a concrete wall when a track file names none: a car scrapes a
/// barrier with its body panels and its tyres' sidewalls and rims, and rubber and metal on
/// rough concrete grip at about 0.8 (a smooth steel barrier grips less: give it its own).
pub const DEFAULT_WALL_FRICTION: f64 = 0.8;
/// The widest run-off between a road's edge and its wall, m (the widest gravel traps).
pub const MAX_RUNOFF: f64 = 50.0;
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
    /// Where the racing line crosses the road here, m from the centreline (positive left): 0
    /// on a track without one.
    pub racing_line: f64,
    /// Run-off between the left edge and its wall, m (0: the wall stands at the edge).
    pub runoff_left: f64,
    /// Run-off between the right edge and its wall, m.
    pub runoff_right: f64,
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
    /// where the run-off and the walls are built.
    pub fn beside(&self, side: f64, out: f64, drop: f64) -> Vector3<f64> {
        self.beside_edge(self.edge(side), side, out, drop)
    }

    /// [`Sample::beside`] from the road's edge on that side, already worked out (meshing a
    /// track asks for the same edge many times, and each costs a sine and a cosine).
    pub(crate) fn beside_edge(
        &self,
        edge: Vector3<f64>,
        side: f64,
        out: f64,
        drop: f64,
    ) -> Vector3<f64> {
        let out = self.left * (side * out);
        Vector3::new(edge.x + out.x, edge.y + out.y, edge.z - drop)
    }

    /// The run-off on one side (`side` = +1 left, −1 right): how far its wall stands from the
    /// road's edge, m.
    pub fn runoff(&self, side: f64) -> f64 {
        if side > 0.0 {
            self.runoff_left
        } else {
            self.runoff_right
        }
    }

    /// A point `out` metres horizontally beyond the outer face of the wall on one side, `drop`
    /// below the road's edge: where the terrain, its boundary, the scenery and the render's
    /// hillsides are built.
    pub fn beyond_wall(&self, side: f64, out: f64, drop: f64) -> Vector3<f64> {
        self.beside(side, self.runoff(side) + WALL_THICKNESS + out, drop)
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
    /// The wider run-off beside the road here, m: a car that runs wide onto it still
    /// crosses the gate.
    pub runoff: f64,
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
///
/// Its parts are read through methods ([`Track::samples`], [`Track::length`], …): everything
/// in it was checked together when it was built, and the caches beside them are derived from
/// them, so none of it can be changed alone. To change a track, change its [`TrackFile`] and
/// build it again.
///
/// [`TrackFile`]: crate::track::TrackFile
#[derive(Debug, Clone, Serialize)]
pub struct Track {
    /// Display name.
    pub(crate) name: String,
    /// One line about the track.
    pub(crate) description: String,
    /// Wall height, m.
    pub(crate) wall_height: f64,
    /// Surface friction relative to dry asphalt.
    pub(crate) friction: f64,
    /// Friction between a car and the walls.
    pub(crate) wall_friction: f64,
    /// Width of the terrain apron, m.
    pub(crate) terrain_width: f64,
    /// What the run-off is made of.
    pub(crate) runoff_surface: RunoffSurface,
    /// Centreline samples; sample 0 lies on the start/finish line.
    pub(crate) samples: Vec<Sample>,
    /// Lap length, m.
    pub(crate) length: f64,
    /// Checkpoint gates, gate 0 at the start line.
    pub(crate) gates: Vec<Gate>,
    /// Start grid, pole position first.
    pub(crate) grid: Vec<GridSlot>,
    /// Lowest and highest centreline elevation, m.
    pub(crate) elevation_range: (f64, f64),
    /// What stands beside it (drawn only).
    pub(crate) scenery: crate::track::Scenery,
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
