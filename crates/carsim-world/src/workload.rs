//! The standard workload of a world, measured both by the crate's benchmark
//! (`benches/world_step.rs`) and by `carsim bench`, so that their figures describe the same
//! work.

use std::sync::Arc;

use carsim_core::CarParams;

use crate::follower::CentrelineFollower;
use crate::{CarId, CarInput, CarOptions, Track, World, WorldError};

/// Boxster S cars on a track, each driven along its own lane by a [`CentrelineFollower`],
/// passing through each other (ghosts) so that the work per step stays the same; rolled for
/// 10 s, so they are at speed and spread over the lap.
#[derive(Debug, Clone)]
pub struct FollowerField {
    world: World,
    ids: Vec<CarId>,
    pilots: Vec<CentrelineFollower>,
    inputs: Vec<CarInput>,
}

impl FollowerField {
    /// The step the workload takes, s.
    pub const DT: f64 = 0.01;

    /// `cars` cars on `track`, on the first grid slots, already rolling.
    ///
    /// # Errors
    /// When the track has fewer grid slots than `cars`, or its grades are too steep for the car.
    pub fn rolling(track: Track, cars: usize) -> Result<Self, WorldError> {
        let mut world = World::new(track);
        let params = Arc::new(CarParams::boxster_s());
        let ids = (0..cars)
            .map(|slot| world.add_car(Arc::clone(&params), slot, CarOptions::ghost()))
            .collect::<Result<Vec<_>, _>>()?;
        let pilots = (0..cars)
            .map(|k| CentrelineFollower {
                lane: 1.5 * k as f64 - 2.0,
                ..CentrelineFollower::default()
            })
            .collect();
        let mut field = FollowerField {
            world,
            ids,
            pilots,
            inputs: vec![CarInput::default(); cars],
        };
        for _ in 0..1000 {
            field.step();
        }
        Ok(field)
    }

    /// Each driver's controls, then one world step of [`FollowerField::DT`].
    pub fn step(&mut self) {
        let track = self.world.track();
        for ((input, pilot), car) in self
            .inputs
            .iter_mut()
            .zip(&self.pilots)
            .zip(self.world.cars())
        {
            input.controls = pilot.drive(track, car);
        }
        self.world.step(Self::DT, &self.inputs);
    }

    /// The world the cars drive in.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The cars, in the order they were added.
    pub fn cars(&self) -> &[CarId] {
        &self.ids
    }
}
