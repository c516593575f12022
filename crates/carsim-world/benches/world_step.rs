//! One world step per car (core physics + 4 wheel rays + wall sweep + track progress), and a
//! ground ray cast alone: through rapier's query pipeline, and on the cached triangle.

use std::hint::black_box;

use carsim_world::CentrelineFollower;
use carsim_world::{CarInput, CarOptions, World};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;

fn world_step(c: &mut Criterion) {
    let track = carsim_world::bundled_track("hill").expect("a bundled track");
    let mut world = World::new(track.clone());
    let ids: Vec<_> = (0..4)
        .map(|slot| {
            world
                .add_car(
                    carsim_core::CarParams::boxster_s(),
                    slot,
                    CarOptions::ghost(),
                )
                .expect("valid car")
        })
        .collect();
    let pilots: Vec<CentrelineFollower> = (0..4)
        .map(|k| CentrelineFollower {
            lane: 1.5 * k as f64 - 2.0,
            ..CentrelineFollower::default()
        })
        .collect();
    let mut inputs = vec![CarInput::default(); 4];
    // Roll for 10 s so the cars are at speed, spread over the lap.
    for _ in 0..1000 {
        for (k, id) in ids.iter().enumerate() {
            inputs[k].controls = pilots[k].drive(&track, world.car(*id).unwrap());
        }
        world.step(0.01, &inputs);
    }
    c.bench_function("world_step_4_cars", |b| {
        b.iter(|| {
            for (k, id) in ids.iter().enumerate() {
                inputs[k].controls = pilots[k].drive(&track, world.car(*id).unwrap());
            }
            world.step(0.01, &inputs);
            black_box(world.events().len())
        })
    });

    let ground = world.ground();
    let p = world.car(ids[0]).unwrap().pose().position;
    let origin = Vector3::new(p.x, p.y, p.z + 1.0);
    let down = Vector3::new(0.0, 0.0, -1.0);
    let cached = ground
        .cast(&origin, &down, 3.0, None)
        .map(|(hit, _)| hit.triangle);
    c.bench_function("ground_ray_pipeline", |b| {
        b.iter(|| black_box(ground.cast_pipeline(black_box(&origin), &down, 3.0)))
    });
    c.bench_function("ground_ray_cached", |b| {
        b.iter(|| black_box(ground.cast(black_box(&origin), &down, 3.0, cached)))
    });
    // The distance sensors' fan: seven level rays of 100 m from the car, 0.5 m up.
    let walls = world.walls();
    let eye = Vector3::new(p.x, p.y, p.z + 0.5);
    let fan: Vec<Vector3<f64>> = (0..7)
        .map(|k| {
            let (s, c) = carsim_core::math::sin_cos((k as f64 - 3.0) * 0.5);
            Vector3::new(c, s, 0.0)
        })
        .collect();
    c.bench_function("wall_rays_7_grid", |b| {
        b.iter(|| {
            fan.iter()
                .map(|d| walls.cast_ray(black_box(&eye), d, 100.0).unwrap_or(100.0))
                .sum::<f64>()
        })
    });
    c.bench_function("wall_rays_7_pipeline", |b| {
        b.iter(|| {
            fan.iter()
                .map(|d| {
                    walls
                        .cast_ray_pipeline(black_box(&eye), d, 100.0)
                        .unwrap_or(100.0)
                })
                .sum::<f64>()
        })
    });
}

criterion_group!(benches, world_step);
criterion_main!(benches);
