use carsim_race::{Race, RaceConfig};
fn main() {
    for name in carsim_world::bundled_names() {
        for rb in [true, false] {
            let track = carsim_world::bundled_track(name).unwrap().unwrap();
            let mut race = Race::new(
                track,
                carsim_core::CarParams::boxster_s(),
                RaceConfig {
                    rubber_band: rb,
                    ..RaceConfig::default()
                },
            )
            .unwrap();
            let t = std::time::Instant::now();
            let r = race.run(|_| {});
            let wall = t.elapsed().as_secs_f64();
            println!(
                "{name} rb={rb}: {:.0} s simulated in {:.3} s = {:.0}x, digest {}",
                r.race_time,
                wall,
                r.race_time / wall,
                r.state_digest
            );
            for row in &r.rows {
                println!(
                    "  {} {:8} fin={} total={:?} best={:?} resets={} laps={:?}",
                    row.position,
                    row.driver,
                    row.finished,
                    row.total_time.map(|t| (t * 100.0).round() / 100.0),
                    row.best_lap.map(|t| (t * 100.0).round() / 100.0),
                    row.resets,
                    row.lap_times
                        .iter()
                        .map(|t| (t * 10.0).round() / 10.0)
                        .collect::<Vec<_>>()
                );
            }
        }
    }
}
