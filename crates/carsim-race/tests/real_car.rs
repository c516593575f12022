//! The 992 Carrera's car file (`docs/cars/carrera-992.toml`) against what Porsche publishes,
//! and carsim's lap-time estimate for it at Hockenheim against its real lap, 1:57.6.

use carsim_core::{CarParams, Transmission, dyno::DynoSetup, engine::torque_at};
use carsim_race::laptime::quasi_steady_lap_on_line;

fn carrera() -> CarParams {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/cars/carrera-992.toml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    CarParams::from_toml_str(&text, path).unwrap()
}

#[test]
fn the_carrera_file_has_porsches_published_figures() {
    let car = carrera();
    let curve = &car.engine.torque_curve;
    // 450 N·m from 1950 to 5000 rpm; 283 kW (385 PS) at 6500 rpm, the peak.
    for rpm in [1950.0, 3000.0, 5000.0] {
        assert!((torque_at(curve, rpm) - 450.0).abs() < 0.5, "{rpm} rpm");
    }
    let kw = |rpm: f64| torque_at(curve, rpm) * rpm * std::f64::consts::TAU / 60.0 / 1000.0;
    assert!((kw(6500.0) - 283.0).abs() < 1.0, "{} kW", kw(6500.0));
    for rpm in (5000..=7500).step_by(100) {
        assert!(kw(f64::from(rpm)) <= kw(6500.0) + 1e-9, "{rpm} rpm");
    }
    assert_eq!(car.drivetrain.gear_ratios.len(), 8, "PDK's eight gears");
    // 0–100 km/h in 4.2 s (Porsche, without the Sport Chrono package).
    let dyno = carsim_core::dyno::dyno_report(
        &car,
        DynoSetup {
            transmission: Transmission::Automatic,
            traction_limit: true,
        },
    )
    .unwrap();
    let sprint = dyno.zero_to_100_s.unwrap();
    assert!(
        (sprint / 4.2 - 1.0).abs() < 0.1,
        "0–100 km/h in {sprint:.2} s"
    );
    // Porsche's top speed is 293 km/h; carsim's drivetrain has no losses, so it is faster
    // (as the Boxster's 271 against 264): within 12 %.
    assert!(
        (dyno.top_speed_kmh / 293.0 - 1.0).abs() < 0.12,
        "{:.0} km/h",
        dyno.top_speed_kmh
    );
}

#[test]
fn with_a_track_tyres_grip_the_hockenheim_estimate_is_near_the_real_lap() {
    let circuit = carsim_world::track::bundled_circuit("hockenheim").unwrap();
    let line =
        carsim_world::track::parse_racing_line(circuit.racing_line, circuit.racing_line_origin)
            .unwrap();
    // With carsim's tyres (μ_k 0.8) the point-mass estimate is 15 % slower than the real 1:57.6;
    // with the grip such a car shows on a skidpad (about 1.1–1.15 g sideways, 1.2 braking and
    // driving), within 5 % of it.
    let mut car = carrera();
    let own = quasi_steady_lap_on_line(&line, 1.0, &car).lap_time;
    assert!((130.0..140.0).contains(&own), "{own:.1} s");
    car.tyres.kinetic_friction = 1.15;
    car.tyres.static_friction = 1.2;
    let grippy = quasi_steady_lap_on_line(&line, 1.0, &car).lap_time;
    assert!((grippy / 117.6 - 1.0).abs() < 0.05, "{grippy:.1} s");
}
