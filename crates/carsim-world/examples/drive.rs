use carsim_world::autopilot::Autopilot;
use carsim_world::{CarInput, CarOptions, World, WorldEventKind};
fn main() {
    for name in carsim_world::bundled_names() {
        let track = carsim_world::bundled_track(name).unwrap().unwrap();
        let mut world = World::new(track.clone());
        let id = world
            .add_car(
                carsim_core::CarParams::boxster_s(),
                0,
                CarOptions::default(),
            )
            .unwrap();
        let pilot = Autopilot::default();
        let dt = 0.01;
        let (mut hits, mut resets, mut air, mut max_v) = (0, 0, 0, 0.0f64);
        let mut min_h = f64::INFINITY;
        let t0 = std::time::Instant::now();
        let mut steps = 0;
        while world.car(id).progress() < 2.0 * track.length && world.time() < 400.0 {
            let c = pilot.drive(&track, world.car(id));
            for e in world.step(
                dt,
                &[CarInput {
                    controls: c,
                    reset: false,
                }],
            ) {
                match e.kind {
                    WorldEventKind::WallHit { .. } => hits += 1,
                    WorldEventKind::Reset(r) => {
                        resets += 1;
                        println!("reset {r:?} at {:.1}", e.time)
                    }
                    WorldEventKind::Airborne => air += 1,
                    _ => {}
                }
            }
            steps += 1;
            let car = world.car(id);
            max_v = max_v.max(car.state().speed);
            min_h = min_h.min(car.track_point().height);
        }
        let car = world.car(id);
        println!(
            "{name}: 2 laps in {:.1} s, max {:.0} km/h, wall hits {hits}, resets {resets}, airborne {air}, min height over centre {min_h:.2}, stats {:?}, {:.2} us/step",
            world.time(),
            max_v * 3.6,
            car.contact_stats(),
            t0.elapsed().as_secs_f64() * 1e6 / steps as f64
        );
    }
}
