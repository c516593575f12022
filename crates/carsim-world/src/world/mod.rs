//! The world: a shared track and any number of cars stepped together.
//!
//! # One step of one car
//! 1. The core model advances the car on the plane with last step's ground (slope, bank,
//!    friction, grounded).
//! 2. Its box is swept from the old position to the new one against the walls; a hit removes the
//!    velocity into the wall (with a small restitution), keeps the tangential part less friction,
//!    turns a glancing car along the wall, and the rest of the motion slides along it
//!    ([`wall_response`]).
//! 3. Four rays along the car's down axis find the ground under the wheels; a plane through the
//!    contacts gives height, pitch and roll. A grounded car follows the ground unless it falls
//!    away faster than gravity could follow (a crest taken too fast): then it is airborne under
//!    carsim's own gravity, with throttle and brakes cut, until it lands on the surface
//!    ([`contact`]).
//! 4. Progress along the track and through the gates is measured ([`progress`]); a car that
//!    fell off, flipped or made no progress while its driver tried is reset at its last gate
//!    ([`reset`]).
//!
//! # Two halves
//! The static track ([`TrackStatics`]: meshes, the grid of their triangles, walls, gates) is
//! built once and shared behind an `Arc`; the dynamic part ([`WorldState`]: the time and the
//! cars) is small, `Clone` and serialisable, so a world can be snapshotted and restored bit for
//! bit. Events go into a buffer the world reuses: a step allocates nothing, once the ground
//! has readied the meshes under the wheels (each the first time a wheel needs it, for every
//! world on the track).

mod car;
mod contact;
mod events;
mod progress;
mod reset;
mod settings;
mod wall_response;

use std::sync::Arc;

use carsim_core::{CarParams, ParamsError, Vehicle};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

pub use car::{ContactStats, WorldCar};
pub use events::{ResetReason, WorldEvent, WorldEventKind};
pub use settings::{CarInput, CarOptions, WorldSettings};

use crate::gates::GateProgress;
use crate::ground::GroundIndex;
use crate::mesh::SurfaceKind;
use crate::pose::axes;
use crate::statics::TrackStatics;
use crate::track::Track;
use crate::walls::WallIndex;

/// Standard gravity, m/s² (the same as the core's).
const GRAVITY: f64 = carsim_core::forces::G;

/// Identifies a car in a world. [`World::add_car`] gives it out, and [`World::car`] turns it
/// into the car; [`World::car_id`] finds the id of the n-th car added (car numbers in
/// recordings, Python and the CLI).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, Default,
)]
pub struct CarId(usize);

impl CarId {
    /// The car's place in the order cars were added, from 0: its number in recordings, and its
    /// index in per-car lists such as a race's entrants.
    pub fn index(self) -> usize {
        self.0
    }
}

impl std::fmt::Display for CarId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// Why a world refused a request.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WorldError {
    /// No car has this id.
    #[error("there is no car {id} (the world has {cars})", id = .0, cars = .1)]
    NoSuchCar(CarId, usize),
    /// The car's parameters are impossible.
    #[error(transparent)]
    Params(#[from] ParamsError),
    /// The car cannot climb, or hold still on, the track's steepest grade.
    #[error("{0}")]
    TooSteep(String),
    /// A snapshot taken on another track (or another build of this one).
    #[error("the snapshot was taken on another track")]
    OtherTrack,
}

/// The dynamic half of a world: its time and its cars. `Clone` and serialisable: restore it
/// into a world on the same track to continue bit for bit from where it was taken.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WorldState {
    track_id: u64,
    time: f64,
    cars: Vec<WorldCar>,
}

impl WorldState {
    /// World time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The cars.
    pub fn cars(&self) -> &[WorldCar] {
        &self.cars
    }
}

/// A world: a shared track and its cars.
#[derive(Debug, Clone)]
pub struct World {
    statics: Arc<TrackStatics>,
    settings: WorldSettings,
    state: WorldState,
    events: Vec<WorldEvent>,
}

/// What one car's step needs of the world besides the car itself.
struct Ctx<'a> {
    track: &'a Track,
    ground: &'a GroundIndex,
    walls: &'a WallIndex,
    settings: &'a WorldSettings,
    time: f64,
}

impl World {
    /// A world on a newly built track (see [`TrackStatics::new`]), with no cars.
    pub fn new(track: Track) -> Self {
        World::shared(TrackStatics::new(track), WorldSettings::default())
    }

    /// A world on a track shared with other worlds, with chosen settings.
    pub fn shared(statics: Arc<TrackStatics>, settings: WorldSettings) -> Self {
        World {
            state: WorldState {
                // Set when a snapshot is taken: the digest is worked out only if one is.
                track_id: 0,
                time: 0.0,
                cars: Vec::new(),
            },
            statics,
            settings,
            // Room for a busy step (a shift, a wall hit and a gate for a dozen cars), so the
            // buffer does not grow while racing.
            events: Vec::with_capacity(64),
        }
    }

    /// The shared static half.
    pub fn statics(&self) -> &Arc<TrackStatics> {
        &self.statics
    }

    /// The track.
    pub fn track(&self) -> &Track {
        self.statics.track()
    }

    /// The ground index (meshes, ray casts).
    pub fn ground(&self) -> &GroundIndex {
        self.statics.ground()
    }

    /// The wall colliders.
    pub fn walls(&self) -> &WallIndex {
        self.statics.walls()
    }

    /// World time, s: the sum of the steps taken.
    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// The settings.
    pub fn settings(&self) -> &WorldSettings {
        &self.settings
    }

    /// All cars, in the order they were added.
    pub fn cars(&self) -> &[WorldCar] {
        &self.state.cars
    }

    /// One car.
    ///
    /// # Errors
    /// [`WorldError::NoSuchCar`] for an id the world never gave out.
    pub fn car(&self, id: CarId) -> Result<&WorldCar, WorldError> {
        self.state
            .cars
            .get(id.0)
            .ok_or(WorldError::NoSuchCar(id, self.state.cars.len()))
    }

    /// The id of the car added `index`-th, from 0.
    ///
    /// # Errors
    /// [`WorldError::NoSuchCar`] when the world has no more than `index` cars.
    pub fn car_id(&self, index: usize) -> Result<CarId, WorldError> {
        let id = CarId(index);
        self.car(id).map(|_| id)
    }

    /// The ids of all cars, in the order they were added (the order of [`World::cars`]).
    pub fn car_ids(&self) -> impl ExactSizeIterator<Item = CarId> + use<> {
        (0..self.state.cars.len()).map(CarId)
    }

    /// One car to change, and the rest of the world to change it in.
    fn ctx_and_car(&mut self, id: CarId) -> Result<(Ctx<'_>, &mut WorldCar), WorldError> {
        let count = self.state.cars.len();
        let wc = self
            .state
            .cars
            .get_mut(id.0)
            .ok_or(WorldError::NoSuchCar(id, count))?;
        let ctx = Ctx {
            track: self.statics.track(),
            ground: self.statics.ground(),
            walls: self.statics.walls(),
            settings: &self.settings,
            time: self.state.time,
        };
        Ok((ctx, wc))
    }

    /// What happened in the last step.
    pub fn events(&self) -> &[WorldEvent] {
        &self.events
    }

    fn ctx(&self) -> Ctx<'_> {
        Ctx {
            track: self.statics.track(),
            ground: self.statics.ground(),
            walls: self.statics.walls(),
            settings: &self.settings,
            time: self.state.time,
        }
    }

    /// Adds a car on grid slot `slot` (modulo the grid size).
    ///
    /// # Errors
    /// The parameters are validated: [`WorldError::Params`] names an impossible value, and
    /// [`WorldError::TooSteep`] a car that cannot climb (from rest) or hold still on the
    /// track's steepest grade.
    pub fn add_car(
        &mut self,
        params: impl Into<Arc<CarParams>>,
        slot: usize,
        options: CarOptions,
    ) -> Result<CarId, WorldError> {
        let grid = &self.track().grid;
        let slot = grid[slot % grid.len()];
        self.add_car_at(params, slot.position, slot.heading, options)
    }

    /// Adds a car at a position (on or above the road) and heading.
    ///
    /// # Errors
    /// As [`World::add_car`].
    pub fn add_car_at(
        &mut self,
        params: impl Into<Arc<CarParams>>,
        position: Vector3<f64>,
        heading: f64,
        options: CarOptions,
    ) -> Result<CarId, WorldError> {
        let params: Arc<CarParams> = params.into();
        // Checked parameters first: the grade limits are worked out from them.
        let car = Vehicle::shared(Arc::clone(&params))?.with_transmission(options.transmission);
        let track = self.statics.track();
        track
            .check_drivable_by(&params)
            .map_err(WorldError::TooSteep)?;
        let track_point = track.project(&position, None);
        let mut world_car = WorldCar {
            car,
            options,
            z: position.z,
            vertical_speed: 0.0,
            slope_along: 0.0,
            slope_across: 0.0,
            placed: car::Placement {
                position,
                heading,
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
            passing_through: false,
            overlaps_a_car: false,
            gates: GateProgress::new(track, track_point.distance),
            stats: ContactStats::default(),
            heading_trig: None,
        };
        self.ctx().place(&mut world_car, position, heading);
        self.state.cars.push(world_car);
        Ok(CarId(self.state.cars.len() - 1))
    }

    /// Moves a car to a position and heading (settled on the ground there) with a forward
    /// speed: for test scenarios and editors. Its gate count is kept; a car that has passed no
    /// gate yet counts from the gate behind its new place.
    ///
    /// # Errors
    /// [`WorldError::NoSuchCar`] for an unknown id.
    pub fn place_car(
        &mut self,
        id: CarId,
        position: Vector3<f64>,
        heading: f64,
        speed: f64,
    ) -> Result<(), WorldError> {
        let (ctx, wc) = self.ctx_and_car(id)?;
        wc.track_point = ctx.track.project(&position, None);
        if wc.gates.passages() == 0 {
            wc.gates = GateProgress::new(ctx.track, wc.track_point.distance);
        }
        ctx.place(wc, position, heading);
        wc.car.set_velocity(speed, 0.0);
        Ok(())
    }

    /// Puts a car back on the track at its last gate, at rest.
    ///
    /// # Errors
    /// [`WorldError::NoSuchCar`] for an unknown id.
    pub fn reset_car(&mut self, id: CarId) -> Result<(), WorldError> {
        let (ctx, wc) = self.ctx_and_car(id)?;
        ctx.reset(wc);
        Ok(())
    }

    /// Advances every car by `dt` with `inputs[i]` for car `i` (missing inputs are released
    /// controls); [`World::events`] then says what happened.
    pub fn step(&mut self, dt: f64, inputs: &[CarInput]) {
        self.events.clear();
        self.state.time += dt;
        let ctx = Ctx {
            track: self.statics.track(),
            ground: self.statics.ground(),
            walls: self.statics.walls(),
            settings: &self.settings,
            time: self.state.time,
        };
        for (i, wc) in self.state.cars.iter_mut().enumerate() {
            let input = inputs.get(i).copied().unwrap_or_default();
            ctx.step_car(CarId(i), wc, dt, &input, &mut self.events);
        }
        ctx.collide_cars(&mut self.state.cars, &mut self.events);
    }

    /// The dynamic half: time and cars (a clone; cheap, the parameters are shared).
    pub fn snapshot(&self) -> WorldState {
        WorldState {
            track_id: self.statics.id(),
            ..self.state.clone()
        }
    }

    /// Continues from a snapshot.
    ///
    /// # Errors
    /// [`WorldError::OtherTrack`] for a snapshot taken on another track.
    pub fn restore(&mut self, snapshot: &WorldState) -> Result<(), WorldError> {
        if snapshot.track_id != self.statics.id() {
            return Err(WorldError::OtherTrack);
        }
        self.state.clone_from(snapshot);
        Ok(())
    }
}

impl Ctx<'_> {
    /// One car's step (see the module documentation).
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
        let ground = self.ground_under(wc);
        let before = *wc.car.state();
        let old_box = wc.collision_box();
        let old_position = wc.placed.position;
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
        self.resolve_walls(wc, &old_box, motion, &before, id, events);
        self.settle_vertical(wc, dt, id, events);
        wc.refresh_pose();
        if let Some(change) = self.track_progress(wc, &old_position, dt, input) {
            push(events, WorldEventKind::Gate(change));
        }
        if let Some(reason) = self.needs_reset(wc).filter(|_| wc.options.auto_reset) {
            self.reset(wc);
            push(events, WorldEventKind::Reset(reason));
        }
    }

    /// The ground the core car drives on this step: last step's contact.
    fn ground_under(&self, wc: &WorldCar) -> carsim_core::Ground {
        let (surface_friction, rolling_resistance) = match wc.surface {
            SurfaceKind::Road => (1.0, 0.0),
            SurfaceKind::Terrain => (self.settings.terrain_friction, 0.0),
            SurfaceKind::Gravel => (
                self.settings.gravel_friction,
                self.settings.gravel_rolling_resistance,
            ),
        };
        carsim_core::Ground {
            grounded: wc.grounded,
            grade: wc.slope_along,
            cross_grade: wc.slope_across,
            friction: self.track.friction * surface_friction,
            rolling_resistance,
        }
    }
}
