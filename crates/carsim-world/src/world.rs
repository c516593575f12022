//! The world: a track, its colliders, and any number of cars stepped together.
//!
//! # One step of one car
//! 1. The core model advances the car on the plane with last step's ground (slope, bank,
//!    friction, grounded).
//! 2. Its box is swept from the old position to the new one against the walls; a hit removes the
//!    velocity into the wall (with a small restitution), keeps the tangential part less friction,
//!    turns a glancing car along the wall, and the rest of the motion slides along it.
//! 3. Four rays along the car's down axis find the ground under the wheels; a plane through the
//!    contacts gives height, pitch and roll. A grounded car follows the ground unless it falls
//!    away faster than gravity could follow (a crest taken too fast): then it is airborne under
//!    carsim's own gravity, with throttle and brakes cut, until it lands on the surface.
//! 4. Progress along the track is measured for gates and for the stuck timer; a car that fell
//!    off, flipped or made no progress while its driver tried is reset at its last gate.

use carsim_core::{Car, CarParams, CarState, Controls, Ground, ParamsError, Shift};
use nalgebra::{Vector2, Vector3};
use serde::Serialize;

use crate::ground::{GroundIndex, HitSource, TriangleRef};
use crate::mesh::{self, SurfaceKind, TrackGeometry};
use crate::track::{Track, TrackPoint};
use crate::walls::{OrientedBox, WallIndex};

/// Standard gravity, m/s² (the same as the core's).
const GRAVITY: f64 = carsim_core::forces::G;
/// Rays start this far above the wheel, m.
const RAY_START: f64 = 1.0;
/// …and reach this far below it while grounded, m.
const RAY_REACH: f64 = 0.8;
/// A wheel counts as touching when its contact is within this of the car's plane, m.
const CONTACT_TOLERANCE: f64 = 0.25;
/// The ground may drop this much below free fall in one step before the car takes off, m
/// (suspension travel; it hides the mesh's small slope changes at speed).
const TAKEOFF_TOLERANCE: f64 = 0.03;
/// A wheel whose ray misses after touching last step keeps its last contact this long, s.
const MISS_GRACE: f64 = 0.1;
/// Gap kept between a car and a wall after contact, m.
const SKIN: f64 = 0.002;
/// Height of the bottom of the car's box above the road, m.
const BOX_CLEARANCE: f64 = 0.12;

/// Identifies a car in a world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct CarId(pub usize);

/// Per-car settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CarOptions {
    /// Whether the car collides with other cars that also do (ghosts do not).
    pub collides_with_cars: bool,
    /// Whether the world resets the car when it falls off, flips or is stuck.
    pub auto_reset: bool,
}

impl Default for CarOptions {
    fn default() -> Self {
        CarOptions {
            collides_with_cars: true,
            auto_reset: true,
        }
    }
}

/// A car's input for one step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, serde::Deserialize)]
pub struct CarInput {
    /// The driver's raw controls.
    pub controls: Controls,
    /// Put the car back on the track at its last gate.
    pub reset: bool,
}

/// World-wide settings, with documented defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WorldSettings {
    /// Share of the speed into a wall that bounces back.
    pub wall_restitution: f64,
    /// Largest bounce off a wall, m/s (a crash is dead, not a trampoline).
    pub max_bounce_speed: f64,
    /// Speed along the wall lost per unit of speed into it.
    pub wall_friction: f64,
    /// A glancing hit turns the heading this share of the way toward the wall's direction.
    pub glancing_alignment: f64,
    /// Hits shallower than this angle to the wall count as glancing, rad.
    pub glancing_angle: f64,
    /// A driver who presses a pedal this long without the car gaining 3 m of track is stuck, s.
    pub stuck_timeout: f64,
    /// A car this far below the lowest point of the track has fallen off the world, m.
    pub fall_depth: f64,
    /// Friction of the terrain relative to the road.
    pub terrain_friction: f64,
}

impl Default for WorldSettings {
    fn default() -> Self {
        WorldSettings {
            wall_restitution: 0.1,
            max_bounce_speed: 1.5,
            wall_friction: 0.3,
            glancing_alignment: 0.5,
            glancing_angle: 35_f64.to_radians(),
            stuck_timeout: 5.0,
            fall_depth: 30.0,
            terrain_friction: 0.6,
        }
    }
}

/// Why a car was reset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ResetReason {
    /// The driver asked.
    Requested,
    /// Below the world.
    FellOff,
    /// Upside down.
    Flipped,
    /// No progress while the driver tried.
    Stuck,
}

/// Something that happened in a step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum WorldEventKind {
    /// The car hit a wall; the speed into the wall, m/s.
    WallHit {
        /// Speed into the wall at impact, m/s.
        impact_speed: f64,
    },
    /// Two cars touched.
    CarHit {
        /// The other car.
        other: CarId,
        /// Closing speed, m/s.
        impact_speed: f64,
    },
    /// The car left the ground.
    Airborne,
    /// The car landed.
    Landed {
        /// Downward speed at touchdown, m/s.
        vertical_speed: f64,
    },
    /// The gearbox shifted.
    Shift(Shift),
    /// The car was put back on the track.
    Reset(ResetReason),
}

/// An event with its car and time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WorldEvent {
    /// The car.
    pub car: CarId,
    /// World time at the end of the step, s.
    pub time: f64,
    /// What happened.
    pub kind: WorldEventKind,
}

/// A car's pose in 3D.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose3 {
    /// Reference point: the centre of the car on the ground plane of its wheels, m.
    pub position: Vector3<f64>,
    /// Heading, rad (from +x toward +y).
    pub heading: f64,
    /// Pitch, rad (nose up positive).
    pub pitch: f64,
    /// Roll, rad (left side up positive).
    pub roll: f64,
    /// Unit forward, left and up axes.
    pub axes: [Vector3<f64>; 3],
}

impl Pose3 {
    /// The pose at `position` with a heading, pitch and roll, rad.
    pub fn from_angles(position: Vector3<f64>, heading: f64, pitch: f64, roll: f64) -> Self {
        Pose3 {
            position,
            heading,
            pitch,
            roll,
            axes: axes(heading, pitch.tan(), roll.tan()),
        }
    }
}

/// Counters for tests and diagnostics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct ContactStats {
    /// Wheel rays answered by the cached triangle.
    pub cached: u64,
    /// …by rapier's query pipeline.
    pub pipeline: u64,
    /// …by the neighbours of the last triangle after the pipeline missed.
    pub neighbours: u64,
    /// Misses bridged by the last contact of a grounded wheel.
    pub bridged_misses: u64,
}

/// A car in the world.
#[derive(Debug, Clone)]
pub struct WorldCar {
    car: Car,
    options: CarOptions,
    z: f64,
    vertical_speed: f64,
    pitch: f64,
    roll: f64,
    /// tan pitch and tan roll: the ground plane's slopes along and across the heading.
    slope_along: f64,
    slope_across: f64,
    /// The pose after the last step (kept, as it is read many times per step).
    pose: Pose3,
    grounded: bool,
    surface: SurfaceKind,
    wheel_triangles: [Option<TriangleRef>; 4],
    wheel_heights: [f64; 4],
    wheel_missing: [f64; 4],
    track_point: TrackPoint,
    progress: f64,
    progress_mark: f64,
    stuck_time: f64,
    last_gate: usize,
    stats: ContactStats,
}

impl WorldCar {
    /// The core car (state, parameters).
    pub fn car(&self) -> &Car {
        &self.car
    }

    /// The core car's state.
    pub fn state(&self) -> &CarState {
        self.car.state()
    }

    /// The car's 3D pose.
    pub fn pose(&self) -> Pose3 {
        self.pose
    }

    /// Recomputes the kept pose from the state.
    fn refresh_pose(&mut self) {
        let s = self.car.state();
        self.pose = Pose3 {
            position: Vector3::new(s.position.x, s.position.y, self.z),
            heading: s.heading,
            pitch: self.pitch,
            roll: self.roll,
            axes: axes(s.heading, self.slope_along, self.slope_across),
        };
    }

    /// Vertical speed, m/s.
    pub fn vertical_speed(&self) -> f64 {
        self.vertical_speed
    }

    /// Whether the wheels touch the ground.
    pub fn grounded(&self) -> bool {
        self.grounded
    }

    /// What the car stands on.
    pub fn surface(&self) -> SurfaceKind {
        self.surface
    }

    /// The car's place relative to the centreline.
    pub fn track_point(&self) -> &TrackPoint {
        &self.track_point
    }

    /// Distance driven along the track since the car was placed, m (backward counts negative).
    pub fn progress(&self) -> f64 {
        self.progress
    }

    /// Index of the last gate the car crossed going forward.
    pub fn last_gate(&self) -> usize {
        self.last_gate
    }

    /// The car's options.
    pub fn options(&self) -> CarOptions {
        self.options
    }

    /// Time the driver has pressed a pedal without progress, s.
    pub fn stuck_time(&self) -> f64 {
        self.stuck_time
    }

    /// Contact statistics.
    pub fn contact_stats(&self) -> ContactStats {
        self.stats
    }

    /// The car's collision box.
    pub fn collision_box(&self) -> OrientedBox {
        let pose = self.pose();
        let b = &self.car.params().body;
        let half_height = 0.5 * (b.height - BOX_CLEARANCE);
        OrientedBox {
            centre: pose.position + pose.axes[2] * (BOX_CLEARANCE + half_height),
            axes: pose.axes,
            half_extents: Vector3::new(0.5 * b.length, 0.5 * b.width, half_height),
        }
    }

    /// Wheel offsets (forward, left) from the car's centre, m: FL, FR, RL, RR.
    fn wheel_offsets(&self) -> [(f64, f64); 4] {
        let b = &self.car.params().body;
        let (a, w) = (0.5 * b.wheelbase, 0.5 * b.track_width);
        [(a, w), (a, -w), (-a, w), (-a, -w)]
    }
}

/// Forward, left and up axes from a heading and the ground plane's slopes along the heading
/// (`along` = tan pitch) and across it (`across` = tan roll).
fn axes(heading: f64, along: f64, across: f64) -> [Vector3<f64>; 3] {
    let (s, c) = heading.sin_cos();
    let forward = Vector3::new(c, s, along).normalize();
    let left0 = Vector3::new(-s, c, across);
    let up = forward.cross(&left0).normalize();
    let left = up.cross(&forward);
    [forward, left, up]
}

/// The world.
#[derive(Debug)]
pub struct World {
    track: Track,
    geometry: TrackGeometry,
    ground: GroundIndex,
    walls: WallIndex,
    cars: Vec<WorldCar>,
    settings: WorldSettings,
    time: f64,
}

impl World {
    /// A world with the track's road, terrain and walls, and no cars.
    pub fn new(track: Track) -> Self {
        World::with_settings(track, WorldSettings::default())
    }

    /// The same with chosen settings.
    pub fn with_settings(track: Track, settings: WorldSettings) -> Self {
        let geometry = mesh::build(&track);
        World::with_geometry(track, geometry, settings)
    }

    /// A world from a track and geometry built (or altered) by the caller: tests use it to cut
    /// holes in the road.
    pub fn with_geometry(track: Track, geometry: TrackGeometry, settings: WorldSettings) -> Self {
        let ground = GroundIndex::new(geometry.ground.clone());
        let walls = WallIndex::new(geometry.walls.clone());
        World {
            track,
            geometry,
            ground,
            walls,
            cars: Vec::new(),
            settings,
            time: 0.0,
        }
    }

    /// The track.
    pub fn track(&self) -> &Track {
        &self.track
    }

    /// The track's meshes and wall boxes (for rendering).
    pub fn geometry(&self) -> &TrackGeometry {
        &self.geometry
    }

    /// The ground index (ray casts).
    pub fn ground(&self) -> &GroundIndex {
        &self.ground
    }

    /// The wall colliders.
    pub fn walls(&self) -> &WallIndex {
        &self.walls
    }

    /// World time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The settings.
    pub fn settings(&self) -> &WorldSettings {
        &self.settings
    }

    /// All cars, in the order they were added.
    pub fn cars(&self) -> &[WorldCar] {
        &self.cars
    }

    /// One car.
    pub fn car(&self, id: CarId) -> &WorldCar {
        &self.cars[id.0]
    }

    /// Adds a car on grid slot `slot` (modulo the grid size). The parameters are validated.
    pub fn add_car(
        &mut self,
        params: CarParams,
        slot: usize,
        options: CarOptions,
    ) -> Result<CarId, ParamsError> {
        let slot = self.track.grid[slot % self.track.grid.len()];
        self.add_car_at(params, slot.position, slot.heading, options)
    }

    /// Adds a car at a position (on or above the road) and heading.
    pub fn add_car_at(
        &mut self,
        params: CarParams,
        position: Vector3<f64>,
        heading: f64,
        options: CarOptions,
    ) -> Result<CarId, ParamsError> {
        let car = Car::new(params)?;
        let track_point = self.track.project(&position, None);
        let mut world_car = WorldCar {
            car,
            options,
            z: position.z,
            vertical_speed: 0.0,
            pitch: 0.0,
            roll: 0.0,
            slope_along: 0.0,
            slope_across: 0.0,
            pose: Pose3 {
                position,
                heading,
                pitch: 0.0,
                roll: 0.0,
                axes: axes(heading, 0.0, 0.0),
            },
            grounded: true,
            surface: SurfaceKind::Road,
            wheel_triangles: [None; 4],
            wheel_heights: [position.z; 4],
            wheel_missing: [0.0; 4],
            track_point,
            progress: 0.0,
            progress_mark: 0.0,
            stuck_time: 0.0,
            last_gate: self.gate_before(track_point.distance),
            stats: ContactStats::default(),
        };
        self.place(&mut world_car, position, heading);
        self.cars.push(world_car);
        Ok(CarId(self.cars.len() - 1))
    }

    /// The gate at or behind a lap distance.
    fn gate_before(&self, distance: f64) -> usize {
        let n = self.track.gates.len();
        let spacing = self.track.length / n as f64;
        ((distance / spacing).floor() as usize).min(n - 1)
    }

    /// Puts a car at rest at a position and heading, settled on the ground below.
    fn place(&self, wc: &mut WorldCar, position: Vector3<f64>, heading: f64) {
        wc.car
            .set_pose(Vector2::new(position.x, position.y), heading);
        wc.car.reset_motion();
        wc.z = position.z + 0.5;
        wc.vertical_speed = 0.0;
        wc.pitch = 0.0;
        wc.roll = 0.0;
        wc.slope_along = 0.0;
        wc.slope_across = 0.0;
        wc.wheel_triangles = [None; 4];
        wc.wheel_missing = [0.0; 4];
        wc.grounded = false;
        // Find the ground from 0.5 m above the given point, reaching 3 m down.
        if let Some(contact) = self.probe(wc, 3.5) {
            wc.z = contact.height;
            wc.pitch = contact.along.atan();
            wc.roll = contact.across.atan();
            wc.slope_along = contact.along;
            wc.slope_across = contact.across;
            wc.grounded = contact.wheels >= 3;
            wc.surface = contact.surface;
        }
        wc.track_point = self.track.project(
            &Vector3::new(position.x, position.y, wc.z),
            Some(wc.track_point.index),
        );
        wc.progress_mark = wc.progress;
        wc.stuck_time = 0.0;
        wc.refresh_pose();
    }

    /// Moves a car to a position and heading (settled on the ground there) with a forward
    /// speed: for test scenarios and editors. The gate and progress bookkeeping follow.
    pub fn place_car(&mut self, id: CarId, position: Vector3<f64>, heading: f64, speed: f64) {
        let mut wc = self.cars[id.0].clone();
        wc.track_point = self.track.project(&position, None);
        wc.last_gate = self.gate_before(wc.track_point.distance);
        self.place(&mut wc, position, heading);
        wc.car.set_velocity(speed, 0.0);
        self.cars[id.0] = wc;
    }

    /// Puts a car back on the track at its last gate, at rest.
    pub fn reset_car(&mut self, id: CarId) {
        let mut wc = self.cars[id.0].clone();
        self.reset(&mut wc);
        self.cars[id.0] = wc;
    }

    fn reset(&self, wc: &mut WorldCar) {
        let gate = self.track.gates[wc.last_gate];
        let heading = gate.direction.y.atan2(gate.direction.x);
        // Re-anchor the progress at the gate so it stays continuous for timing.
        let gap = self
            .track
            .signed_gap(wc.track_point.distance, gate.distance);
        wc.progress += gap;
        wc.track_point = self.track.project(&gate.centre, None);
        self.place(wc, gate.centre, heading);
    }

    /// Advances every car by `dt` with `inputs[i]` for car `i` (missing inputs are released
    /// controls) and returns what happened.
    pub fn step(&mut self, dt: f64, inputs: &[CarInput]) -> Vec<WorldEvent> {
        let mut events = Vec::new();
        self.time += dt;
        let mut cars = std::mem::take(&mut self.cars);
        for (i, wc) in cars.iter_mut().enumerate() {
            let input = inputs.get(i).copied().unwrap_or_default();
            self.step_car(CarId(i), wc, dt, &input, &mut events);
        }
        self.collide_cars(&mut cars, &mut events);
        self.cars = cars;
        events
    }

    fn step_car(
        &self,
        id: CarId,
        wc: &mut WorldCar,
        dt: f64,
        input: &CarInput,
        events: &mut Vec<WorldEvent>,
    ) {
        let push = |events: &mut Vec<WorldEvent>, kind| {
            events.push(WorldEvent {
                car: id,
                time: self.time,
                kind,
            })
        };
        if input.reset {
            self.reset(wc);
            push(events, WorldEventKind::Reset(ResetReason::Requested));
            return;
        }
        let ground = Ground {
            grounded: wc.grounded,
            slope: wc.pitch,
            bank: wc.roll,
            friction: self.track.friction
                * if wc.surface == SurfaceKind::Terrain {
                    self.settings.terrain_friction
                } else {
                    1.0
                },
        };
        let before = *wc.car.state();
        let old_box = wc.collision_box();
        let outcome = wc.car.step(dt, &input.controls, &ground);
        if let Some(shift) = outcome.shift {
            push(events, WorldEventKind::Shift(shift));
        }

        // Vertical motion before the walls, so the sweep covers the whole displacement.
        let predicted_z = if wc.grounded {
            wc.z
        } else {
            wc.z + wc.vertical_speed * dt - 0.5 * GRAVITY * dt * dt
        };
        let after = *wc.car.state();
        let motion = Vector3::new(
            after.position.x - before.position.x,
            after.position.y - before.position.y,
            predicted_z - wc.z,
        );
        self.resolve_walls(wc, &old_box, motion, &before, events, id);
        self.settle_vertical(wc, dt, events, id);
        wc.refresh_pose();
        self.track_progress(wc, dt, input);
        if let Some(reason) = self.needs_reset(wc).filter(|_| wc.options.auto_reset) {
            self.reset(wc);
            push(events, WorldEventKind::Reset(reason));
        }
    }

    /// Sweeps the car's box along its motion; on contact, responds and slides along the wall.
    fn resolve_walls(
        &self,
        wc: &mut WorldCar,
        old_box: &OrientedBox,
        motion: Vector3<f64>,
        before: &CarState,
        events: &mut Vec<WorldEvent>,
        id: CarId,
    ) {
        // Far from both walls nothing can be hit: skip the sweep (the common case).
        let tp = &wc.track_point;
        let reach = old_box.bounding_radius() + motion.norm() + 0.5;
        let on_this_road = tp.height.abs() < 3.0;
        if on_this_road && tp.lateral.abs() + reach < tp.half_width {
            return;
        }
        let s = *wc.car.state();
        let mut start = OrientedBox {
            axes: axes(s.heading, wc.slope_along, wc.slope_across),
            ..*old_box
        };
        let mut remaining = motion;
        let mut heading = s.heading;
        let (hs, hc) = heading.sin_cos();
        let mut velocity = Vector2::new(hc, hs) * s.speed + Vector2::new(-hs, hc) * s.lateral_slip;
        let mut hit_any = false;
        for _ in 0..4 {
            let Some(hit) = self.walls.sweep(&start, &remaining) else {
                start.centre += remaining;
                break;
            };
            hit_any = true;
            start.centre += remaining * hit.fraction;
            start.centre.x += hit.normal.x * SKIN;
            start.centre.y += hit.normal.y * SKIN;
            let into = velocity.dot(&hit.normal);
            if into < 0.0 {
                let impact = -into;
                events.push(WorldEvent {
                    car: id,
                    time: self.time,
                    kind: WorldEventKind::WallHit {
                        impact_speed: impact,
                    },
                });
                let tangent_part = velocity - hit.normal * into;
                let bounce =
                    (self.settings.wall_restitution * impact).min(self.settings.max_bounce_speed);
                let tangential_speed = tangent_part.norm();
                let kept = (tangential_speed - self.settings.wall_friction * impact).max(0.0);
                let tangent_dir = if tangential_speed > 1e-9 {
                    tangent_part / tangential_speed
                } else {
                    Vector2::zeros()
                };
                velocity = tangent_dir * kept + hit.normal * bounce;
                // A glancing hit turns the car along the wall.
                if tangential_speed > 1e-6 {
                    let facing = Vector2::new(heading.cos(), heading.sin());
                    let along = if facing.dot(&tangent_dir) >= 0.0 {
                        tangent_dir
                    } else {
                        -tangent_dir
                    };
                    let angle = facing.perp(&along).atan2(facing.dot(&along));
                    if angle.abs() < self.settings.glancing_angle {
                        heading += angle * self.settings.glancing_alignment;
                    }
                }
            }
            // The rest of the motion slides along the wall.
            remaining *= 1.0 - hit.fraction;
            let normal3 = Vector3::new(hit.normal.x, hit.normal.y, 0.0);
            let into_wall = remaining.dot(&normal3);
            if into_wall < 0.0 {
                remaining -= normal3 * into_wall;
            }
        }
        // Push out of any wall the rotation or a rounding left the box in.
        let mut pushed = false;
        for _ in 0..3 {
            let penetrations = self.walls.penetrations(&start);
            if penetrations.is_empty() {
                break;
            }
            pushed = true;
            for p in penetrations {
                start.centre.x += p.normal.x * (p.depth + SKIN);
                start.centre.y += p.normal.y * (p.depth + SKIN);
                let into = velocity.dot(&p.normal);
                if into < 0.0 {
                    velocity -= p.normal * into;
                }
            }
        }
        if hit_any || pushed {
            let offset = start.centre - old_box.centre;
            let position = before.position + offset.xy();
            wc.car.set_pose(position, heading);
            let (hs, hc) = heading.sin_cos();
            let forward = Vector2::new(hc, hs);
            let left = Vector2::new(-hs, hc);
            wc.car
                .set_velocity(velocity.dot(&forward), velocity.dot(&left));
        }
    }

    /// Ground contact of the four wheels at the car's current horizontal position.
    fn probe(&self, wc: &mut WorldCar, reach: f64) -> Option<Contact> {
        let s = *wc.car.state();
        let [forward, left, up] = axes(s.heading, wc.slope_along, wc.slope_across);
        let centre = Vector3::new(s.position.x, s.position.y, wc.z);
        let down = -up;
        let mut heights = [None; 4];
        let mut surface = SurfaceKind::Road;
        for (k, (f, l)) in wc.wheel_offsets().into_iter().enumerate() {
            let wheel = centre + forward * f + left * l;
            let origin = wheel + up * RAY_START;
            match self
                .ground
                .cast(&origin, &down, RAY_START + reach, wc.wheel_triangles[k])
            {
                Some((hit, source)) => {
                    match source {
                        HitSource::Cached => wc.stats.cached += 1,
                        HitSource::Pipeline => wc.stats.pipeline += 1,
                        HitSource::Neighbours => wc.stats.neighbours += 1,
                    }
                    wc.wheel_triangles[k] = Some(hit.triangle);
                    heights[k] = Some(hit.point.z);
                    if k == 0 {
                        surface = hit.kind;
                    }
                }
                None => wc.wheel_triangles[k] = None,
            }
        }
        Contact::fit(heights, &wc.wheel_offsets(), surface)
    }

    /// Ground following, take-off and landing.
    fn settle_vertical(&self, wc: &mut WorldCar, dt: f64, events: &mut Vec<WorldEvent>, id: CarId) {
        let free_z = wc.z + wc.vertical_speed * dt - 0.5 * GRAVITY * dt * dt;
        let free_vz = wc.vertical_speed - GRAVITY * dt;
        let reach = RAY_REACH + (wc.z - free_z).max(0.0);
        let grounded_before = wc.grounded;
        let mut contact = self.probe(wc, reach);
        if grounded_before {
            // A wheel that touched last step and misses now keeps its last height for a moment.
            let mut heights = contact.map_or([None; 4], |c| c.heights);
            let mut bridged = false;
            for ((height, missing), last) in heights
                .iter_mut()
                .zip(&mut wc.wheel_missing)
                .zip(wc.wheel_heights)
            {
                if height.is_some() {
                    *missing = 0.0;
                } else if *missing < MISS_GRACE {
                    *height = Some(last);
                    *missing += dt;
                    bridged = true;
                }
            }
            if bridged {
                wc.stats.bridged_misses += 1;
                contact = Contact::fit(
                    heights,
                    &wc.wheel_offsets(),
                    contact.map_or(wc.surface, |c| c.surface),
                );
            }
        }
        let touching = contact.filter(|c| c.wheels >= 3);
        match touching {
            Some(c) if grounded_before && c.height >= free_z - TAKEOFF_TOLERANCE => {
                wc.vertical_speed = (c.height - wc.z) / dt;
                self.apply_contact(wc, &c);
            }
            Some(c) if !grounded_before && c.height >= free_z => {
                events.push(WorldEvent {
                    car: id,
                    time: self.time,
                    kind: WorldEventKind::Landed {
                        vertical_speed: -free_vz,
                    },
                });
                wc.vertical_speed = 0.0;
                wc.grounded = true;
                self.apply_contact(wc, &c);
            }
            _ => {
                if grounded_before {
                    events.push(WorldEvent {
                        car: id,
                        time: self.time,
                        kind: WorldEventKind::Airborne,
                    });
                }
                wc.grounded = false;
                wc.z = free_z;
                wc.vertical_speed = free_vz;
            }
        }
    }

    fn apply_contact(&self, wc: &mut WorldCar, c: &Contact) {
        wc.z = c.height;
        wc.pitch = c.along.atan();
        wc.roll = c.across.atan();
        wc.slope_along = c.along;
        wc.slope_across = c.across;
        wc.grounded = true;
        wc.surface = c.surface;
        for (last, height) in wc.wheel_heights.iter_mut().zip(c.heights) {
            if let Some(h) = height {
                *last = h;
            }
        }
    }

    /// Distance along the track, gates passed and the stuck timer.
    fn track_progress(&self, wc: &mut WorldCar, dt: f64, input: &CarInput) {
        let s = wc.car.state();
        let point = Vector3::new(s.position.x, s.position.y, wc.z);
        let previous = wc.track_point;
        wc.track_point = self.track.project(&point, Some(previous.index));
        let moved = self
            .track
            .signed_gap(previous.distance, wc.track_point.distance);
        wc.progress += moved;
        // Gates passed going forward (a jump of more than a gate spacing is not a crossing).
        let n = self.track.gates.len();
        let next = (wc.last_gate + 1) % n;
        let gate_distance = self.track.gates[next].distance;
        if moved > 0.0 && moved < self.track.length / n as f64 {
            let before = self.track.signed_gap(gate_distance, previous.distance);
            let after = self
                .track
                .signed_gap(gate_distance, wc.track_point.distance);
            if before < 0.0 && after >= 0.0 {
                wc.last_gate = next;
            }
        }
        if wc.progress > wc.progress_mark + 3.0 {
            wc.progress_mark = wc.progress;
            wc.stuck_time = 0.0;
        } else {
            let c = &input.controls;
            let trying = c.throttle > 0.05 || c.brake > 0.05;
            if trying {
                wc.stuck_time += dt;
            }
        }
    }

    fn needs_reset(&self, wc: &WorldCar) -> Option<ResetReason> {
        if wc.z < self.track.elevation_range.0 - self.settings.fall_depth {
            return Some(ResetReason::FellOff);
        }
        if wc.pose().axes[2].z < 0.2 {
            return Some(ResetReason::Flipped);
        }
        if wc.stuck_time > self.settings.stuck_timeout {
            return Some(ResetReason::Stuck);
        }
        None
    }

    /// Pushes overlapping cars apart and exchanges their speeds along the contact normal.
    fn collide_cars(&self, cars: &mut [WorldCar], events: &mut Vec<WorldEvent>) {
        for i in 0..cars.len() {
            for j in (i + 1)..cars.len() {
                if !(cars[i].options.collides_with_cars && cars[j].options.collides_with_cars) {
                    continue;
                }
                let (a, b) = (cars[i].collision_box(), cars[j].collision_box());
                if (a.centre - b.centre).norm() > a.bounding_radius() + b.bounding_radius() {
                    continue;
                }
                let Some(p) = crate::walls::box_overlap(&a, &b) else {
                    continue;
                };
                let velocity = |wc: &WorldCar| {
                    let s = wc.car.state();
                    let (hs, hc) = s.heading.sin_cos();
                    Vector2::new(hc, hs) * s.speed + Vector2::new(-hs, hc) * s.lateral_slip
                };
                let (va, vb) = (velocity(&cars[i]), velocity(&cars[j]));
                // p.normal points from a toward b.
                let closing = (va - vb).dot(&p.normal);
                let shift = p.normal * (0.5 * p.depth + SKIN);
                for (k, sign, v) in [(i, -1.0, va), (j, 1.0, vb)] {
                    let wc = &mut cars[k];
                    let s = *wc.car.state();
                    wc.car.set_pose(s.position + shift * sign, s.heading);
                    wc.refresh_pose();
                    let mut v = v;
                    if closing > 0.0 {
                        // Equal masses, restitution 0.2: each takes half the closing speed back.
                        v += p.normal * (sign * 0.6 * closing);
                    }
                    let (hs, hc) = s.heading.sin_cos();
                    wc.car
                        .set_velocity(v.dot(&Vector2::new(hc, hs)), v.dot(&Vector2::new(-hs, hc)));
                }
                if closing > 0.0 {
                    events.push(WorldEvent {
                        car: CarId(i),
                        time: self.time,
                        kind: WorldEventKind::CarHit {
                            other: CarId(j),
                            impact_speed: closing,
                        },
                    });
                    events.push(WorldEvent {
                        car: CarId(j),
                        time: self.time,
                        kind: WorldEventKind::CarHit {
                            other: CarId(i),
                            impact_speed: closing,
                        },
                    });
                }
            }
        }
    }
}

/// The ground under a car's four wheels.
#[derive(Debug, Clone, Copy)]
struct Contact {
    /// Height of the plane at the car's centre, m.
    height: f64,
    /// Slope of the plane along the heading (tan pitch) and across it (tan roll).
    along: f64,
    across: f64,
    /// Wheels that touch.
    wheels: usize,
    heights: [Option<f64>; 4],
    surface: SurfaceKind,
}

impl Contact {
    /// The plane through the contacts: a least-squares fit of four (symmetric for a rectangle of
    /// wheels), or the exact plane of three with the fourth completed (on a plane the diagonal
    /// sums of a rectangle's corner heights are equal).
    fn fit(
        heights: [Option<f64>; 4],
        offsets: &[(f64, f64); 4],
        surface: SurfaceKind,
    ) -> Option<Contact> {
        let wheels = heights.iter().filter(|h| h.is_some()).count();
        let z: [f64; 4] = match wheels {
            4 => heights.map(|h| h.unwrap_or(0.0)),
            3 => {
                let mut z = heights.map(|h| h.unwrap_or(f64::NAN));
                // FL + RR = FR + RL.
                let (fl, fr, rl, rr) = (z[0], z[1], z[2], z[3]);
                if fl.is_nan() {
                    z[0] = fr + rl - rr
                }
                if fr.is_nan() {
                    z[1] = fl + rr - rl
                }
                if rl.is_nan() {
                    z[2] = fl + rr - fr
                }
                if rr.is_nan() {
                    z[3] = fr + rl - fl
                }
                z
            }
            _ => {
                let known: Vec<f64> = heights.iter().flatten().copied().collect();
                if known.is_empty() {
                    return None;
                }
                let h = known.iter().sum::<f64>() / known.len() as f64;
                return Some(Contact {
                    height: h,
                    along: 0.0,
                    across: 0.0,
                    wheels,
                    heights,
                    surface,
                });
            }
        };
        let height = z.iter().sum::<f64>() / 4.0;
        let sx: f64 = offsets.iter().map(|o| o.0 * o.0).sum();
        let sy: f64 = offsets.iter().map(|o| o.1 * o.1).sum();
        let along = (0..4).map(|k| z[k] * offsets[k].0).sum::<f64>() / sx;
        let across = (0..4).map(|k| z[k] * offsets[k].1).sum::<f64>() / sy;
        // A wheel far off the plane (over an edge) does not touch.
        let touching = (0..4)
            .filter(|&k| {
                heights[k].is_some_and(|h| {
                    (h - (height + along * offsets[k].0 + across * offsets[k].1)).abs()
                        < CONTACT_TOLERANCE
                })
            })
            .count();
        Some(Contact {
            height,
            along,
            across,
            wheels: touching,
            heights,
            surface,
        })
    }
}
