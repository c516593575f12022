//! A full race scene (4 cars, the whole track, the HUD) rendered and read back.

use carsim_render::{CameraKind, Hud, HudMode, Renderer};
use carsim_world::{CarId, CarOptions, World};
use criterion::{Criterion, criterion_group, criterion_main};

fn frame(c: &mut Criterion) {
    let mut world = World::new(
        carsim_world::bundled_track("hill")
            .expect("bundled")
            .expect("valid"),
    );
    for slot in 0..4 {
        world
            .add_car(
                carsim_core::CarParams::boxster_s(),
                slot,
                CarOptions::default(),
            )
            .expect("valid");
    }
    let Ok(renderer) = Renderer::new(world.statics()) else {
        eprintln!("SKIPPED: no graphics adapter");
        return;
    };
    let hud = Hud {
        speed_kmh: 123.0,
        rpm: 5400.0,
        gear: "3".into(),
        throttle: 0.8,
        mode: HudMode::Race {
            lap: 2,
            laps: 3,
            position: 2,
            cars: 4,
        },
    };
    let mut group = c.benchmark_group("frame");
    group.sample_size(20);
    for (w, h) in [(640, 360), (1280, 720)] {
        for (name, camera) in [("chase", CameraKind::Chase), ("top", CameraKind::Top)] {
            group.bench_function(format!("{name}_{w}x{h}"), |b| {
                b.iter(|| {
                    renderer
                        .frame(&world, camera, CarId(0), w, h, Some(&hud))
                        .expect("frame")
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, frame);
criterion_main!(benches);
