//! Environment steps per second: one environment (what a Python `RaceEnv` steps), and a
//! vector of 64 stepped at once on the thread pool.

use carsim_env::{Env, EnvConfig, OBS_LEN, VecEnv};
use criterion::{Criterion, criterion_group, criterion_main};

fn oval() -> EnvConfig {
    EnvConfig::on(carsim_world::bundled_track("oval").expect("a bundled track"))
}

fn bench(c: &mut Criterion) {
    let mut env = Env::new(oval()).expect("env");
    c.bench_function("env step (state obs, 2 physics steps, 7 rays)", |b| {
        b.iter(|| {
            let step = env.step([0.05, 0.6, 0.0]);
            if step.terminated || step.truncated {
                env.reset(1).expect("reset");
            }
            step.obs[0]
        })
    });
    let n = 64;
    let mut vector = VecEnv::new(&oval(), n).expect("vector");
    let mut obs = vec![0.0; n * OBS_LEN];
    vector.reset(1, &mut obs).expect("reset");
    let actions: Vec<f32> = (0..n).flat_map(|i| [0.01 * i as f32, 0.6, 0.0]).collect();
    let (mut r, mut t, mut u) = (vec![0.0; n], vec![false; n], vec![false; n]);
    c.bench_function("vector of 64 envs, one step of all", |b| {
        b.iter(|| {
            vector
                .step(&actions, &mut obs, &mut r, &mut t, &mut u)
                .expect("step");
            obs[0]
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
