//! Grades: a road steeper than any car can stand on is refused with the track, and one steeper
//! than the car can climb from rest (or hold still on) is refused when that car is added.

// Reference values come from the platform's own functions, independently of carsim's math.
#![allow(clippy::disallowed_methods)]

use std::sync::Arc;

use carsim_core::CarParams;
use carsim_world::{CarOptions, Track, World, WorldError};

/// A loop through the corners of a 200 m square, climbing `rise` m along its first side.
fn ramp(rise: f64) -> String {
    let z = [0.0, rise, rise, 0.0];
    let corners = [(0.0, 0.0), (200.0, 0.0), (200.0, 200.0), (0.0, 200.0)];
    let points: String = corners
        .iter()
        .zip(z)
        .map(|((x, y), z)| format!("[[points]]\nx = {x}\ny = {y}\nz = {z}\n"))
        .collect();
    format!("name = \"Ramp\"\nwidth = 12.0\nfriction = 1.0\n{points}")
}

/// The steepest climb between neighbouring samples, worked out here from the positions.
fn steepest_climb_between_samples(track: &Track) -> f64 {
    let n = track.samples().len();
    (0..n)
        .map(|k| {
            let (a, b) = (
                track.samples()[k].position,
                track.samples()[(k + 1) % n].position,
            );
            (b.z - a.z).atan2((b.x - a.x).hypot(b.y - a.y))
        })
        .fold(0.0, f64::max)
}

#[test]
fn grades_beyond_what_any_car_or_this_car_can_drive_are_refused() {
    // By hand (carsim-core's longitudinal test): the Boxster S starts from rest on at most
    // 33.07° on dry asphalt; no car stands on more than 45° (tan θ = friction 1).
    let boxster = Arc::new(CarParams::boxster_s());
    let (mut refused_for_all, mut refused_for_the_car, mut driven) = (0, 0, 0);
    for rise in [20.0, 40.0, 60.0, 80.0, 100.0, 120.0, 160.0, 200.0, 260.0] {
        let track = match Track::from_toml_str(&ramp(rise), "ramp.toml") {
            Ok(track) => track,
            Err(e) => {
                let m = e.to_string();
                assert!(
                    m.starts_with("ramp.toml") && m.contains("steeper than any car can stand on"),
                    "{m}"
                );
                assert!(m.contains("m after the start line"), "{m}");
                refused_for_all += 1;
                continue;
            }
        };
        let steepest = track.steepest_grades();
        let climb = steepest.uphill.angle.to_degrees();
        let fall = steepest.downhill.angle.to_degrees();
        let between = steepest_climb_between_samples(&track).to_degrees();
        assert!((climb - between).abs() < 1.0, "{climb}° against {between}°");
        assert!(climb <= 45.0 && fall <= 45.0, "{rise} m: {climb}°, {fall}°");
        let mut world = World::new(track);
        match world.add_car(Arc::clone(&boxster), 0, CarOptions::default()) {
            Ok(_) => {
                assert!(
                    climb <= 33.07 && fall <= 45.43,
                    "{rise} m: {climb}°, {fall}°"
                );
                driven += 1;
            }
            Err(WorldError::TooSteep(m)) => {
                assert!(climb > 33.07 || fall > 45.43, "{rise} m: {climb}°: {m}");
                assert!(
                    m.contains("Porsche Boxster S cannot drive track \"Ramp\"")
                        && m.contains("at most 33.1°"),
                    "{m}"
                );
                refused_for_the_car += 1;
            }
            Err(e) => panic!("{e}"),
        }
    }
    // Each outcome happened, so each branch above was tested.
    assert!(driven > 0 && refused_for_the_car > 0 && refused_for_all > 0);
}

#[test]
fn the_bundled_tracks_are_well_within_the_boxsters_limits() {
    for name in carsim_world::bundled_names() {
        let track = carsim_world::bundled_track(name).unwrap();
        let limits = CarParams::boxster_s().grade_limits(track.friction());
        let steepest = track.steepest_grades();
        assert!(steepest.uphill.angle < limits.climb, "{name}");
        assert!(steepest.downhill.angle < limits.descent, "{name}");
    }
}
