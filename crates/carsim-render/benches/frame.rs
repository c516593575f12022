//! A full race scene (4 cars, the whole track, the HUD) rendered and read back.

use carsim_render::{CameraKind, Hud, HudMode, Renderer};
use carsim_world::{CarOptions, World};
use criterion::{Criterion, criterion_group, criterion_main};

fn frame(c: &mut Criterion) {
    let mut world = World::new(carsim_world::bundled_track("hill").expect("a bundled track"));
    for slot in 0..4 {
        world
            .add_car(
                carsim_core::CarParams::boxster_s(),
                slot,
                CarOptions::default(),
            )
            .expect("valid");
    }
    let first = world.car_id(0).expect("four cars");
    let Ok(renderer) = Renderer::new(world.statics()) else {
        eprintln!("SKIPPED: no graphics adapter");
        return;
    };
    let hud = Hud {
        banner: None,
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
                        .frame(&world, camera, first, w, h, Some(&hud))
                        .expect("frame")
                })
            });
        }
    }
    // Without the scene's detail (the sun's shadows and the ground's texture), as the game's
    // quality draws it on a slow device.
    renderer.set_sun_shadows(false);
    renderer.set_surface_detail(false);
    group.bench_function("chase_plain_1280x720", |b| {
        b.iter(|| {
            renderer
                .frame(&world, CameraKind::Chase, first, 1280, 720, Some(&hud))
                .expect("frame")
        })
    });
    // And drawing only the 600 m nearest the camera, the quality's last step.
    renderer.set_draw_distance(Some(600.0));
    group.bench_function("chase_plain_600m_1280x720", |b| {
        b.iter(|| {
            renderer
                .frame(&world, CameraKind::Chase, first, 1280, 720, Some(&hud))
                .expect("frame")
        })
    });
    renderer.set_draw_distance(None);
    renderer.set_sun_shadows(true);
    renderer.set_surface_detail(true);
    // With the motion blur on and the scene moving: every frame is 1.5 m on from the last
    // (about 160 km/h at 30 frames a second), so each pixel averages its trail.
    renderer.set_motion_blur(true);
    let views = carsim_render::car_views(&world);
    let start = world.car(first).expect("a car").pose();
    // At full quality (six samples a trail) and at the quality's next step (three).
    for (samples, (w, h)) in [(6, (640, 360)), (6, (1280, 720)), (3, (1280, 720))] {
        renderer.set_motion_blur_samples(samples);
        let mut k = 0u32;
        let name = if samples == 6 {
            format!("chase_motion_blur_{w}x{h}")
        } else {
            format!("chase_motion_blur_{samples}_samples_{w}x{h}")
        };
        group.bench_function(name, |b| {
            b.iter(|| {
                k += 1;
                let mut pose = start;
                pose.position += pose.axes[0] * (1.5 * f64::from(k % 2));
                renderer
                    .frame_of(
                        world.track(),
                        &views,
                        CameraKind::Chase,
                        (pose, pose.heading),
                        w,
                        h,
                        Some(&hud),
                    )
                    .expect("frame")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, frame);
criterion_main!(benches);
