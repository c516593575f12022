//! One world step per car (core physics + 4 wheel rays + wall sweep + track progress), and a
//! ground ray cast alone: through rapier's query pipeline, and on the cached triangle.

use std::hint::black_box;

use carsim_world::Autopilot;
use carsim_world::{CarInput, CarOptions, World};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;

fn world_step(c: &mut Criterion) {
    let track = carsim_world::bundled_track("hill")
        .expect("bundled")
        .expect("valid");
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
    let pilots: Vec<Autopilot> = (0..4)
        .map(|k| Autopilot {
            lane: 1.5 * k as f64 - 2.0,
            ..Autopilot::default()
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
}

criterion_group!(benches, world_step);
criterion_main!(benches);
