//! Prints the figures of each bundled track: length, samples, height range, steepest grade,
//! tightest radius, and the size of its mesh and walls.
//! Run with `cargo run -p carsim-world --example track_stats`.

fn main() {
    for name in carsim_world::bundled_names() {
        let t = match carsim_world::bundled_track(name) {
            Ok(t) => t,
            Err(e) => {
                println!("{e}");
                continue;
            }
        };
        let max_grade = t
            .samples()
            .iter()
            .map(|s| carsim_core::math::tan(s.slope).abs())
            .fold(0.0, f64::max);
        let min_radius = t
            .samples()
            .iter()
            .map(|s| 1.0 / s.curvature.abs().max(1e-9))
            .fold(f64::INFINITY, f64::min);
        let w = carsim_world::World::new(t.clone());
        println!(
            "{name}: {:.0} m, {} samples, z {:.1}..{:.1}, max grade {:.1} %, min radius {:.0} m, {} triangles, {} walls ({} boundary)",
            t.length(),
            t.samples().len(),
            t.elevation_range().0,
            t.elevation_range().1,
            max_grade * 100.0,
            min_radius,
            w.ground().triangle_count(),
            w.walls().len(),
            w.walls().boxes().iter().filter(|b| b.boundary).count()
        );
    }
}
