//! One second of the full mix: four engines with their tyres, a crash, and the race theme.

use std::hint::black_box;
use std::sync::Arc;

use carsim_audio::{CarSound, Listener, Mixer, SAMPLE_RATE, music::Theme};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;

fn one_second(c: &mut Criterion) {
    let mut mixer = Mixer::new();
    mixer.play_music(Some(Arc::new(Theme::Race.score().expect("bundled"))));
    let cars: Vec<CarSound> = (0..4)
        .map(|k| CarSound {
            position: Vector3::new(6.0 + 30.0 * k as f64, 2.0 * k as f64, 0.0),
            velocity: Vector3::new(40.0, 0.0, 0.0),
            rpm: 4_000.0 + 700.0 * k as f64,
            throttle: 0.8,
            lateral_slip: 1.5 * k as f64,
            wheelspin: k == 3,
        })
        .collect();
    let mut out = vec![0.0f32; 2 * SAMPLE_RATE as usize / 100];
    c.bench_function("mix_one_second_4_cars_and_music", |b| {
        b.iter(|| {
            // A second is a hundred physics steps, each updating the mixer.
            for step in 0..100 {
                mixer.update(&cars, Listener::default());
                if step == 50 {
                    mixer.crash(1, 9.0, Vector3::new(20.0, 3.0, 0.0));
                }
                mixer.render(&mut out);
            }
            black_box(out[0])
        })
    });
}

criterion_group!(benches, one_second);
criterion_main!(benches);
