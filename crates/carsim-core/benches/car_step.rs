//! One `Car::step`: RK4 (four right-hand-side evaluations) + gearbox + input shaping, on the
//! workload `carsim bench` times too.

use std::hint::black_box;

use carsim_core::workload::RollingCar;
use criterion::{Criterion, criterion_group, criterion_main};

fn car_step(c: &mut Criterion) {
    let mut rolling = RollingCar::new();
    c.bench_function("car_step", |b| b.iter(|| black_box(rolling.step())));
}

criterion_group!(benches, car_step);
criterion_main!(benches);
