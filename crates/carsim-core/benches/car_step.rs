//! One `Car::step`: RK4 (four right-hand-side evaluations) + gearbox + input shaping.

use std::hint::black_box;

use carsim_core::{Car, CarParams, Controls, Ground};
use criterion::{Criterion, criterion_group, criterion_main};

fn car_step(c: &mut Criterion) {
    let mut car = Car::new(CarParams::boxster_s()).expect("valid parameters");
    let controls = Controls {
        throttle: 0.8,
        steer: 0.1,
        ..Controls::default()
    };
    let ground = Ground::sloped(0.03);
    // Get the car rolling so every force term is active.
    for _ in 0..500 {
        car.step(0.01, &controls, &ground);
    }
    c.bench_function("car_step", |b| {
        b.iter(|| black_box(car.step(black_box(0.01), black_box(&controls), black_box(&ground))))
    });
}

criterion_group!(benches, car_step);
criterion_main!(benches);
