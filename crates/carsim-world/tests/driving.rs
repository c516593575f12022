//! The autopilot drives two laps of every bundled track: the car stays on the road surface,
//! out of the walls and on the ground, and on the figure eight it goes over and under the bridge.

// Reference values come from the platform's own functions, independently of carsim's math.
#![allow(clippy::disallowed_methods)]

mod common;

use carsim_world::follower::CentrelineFollower;
use carsim_world::{CarInput, CarOptions, World, WorldEventKind};
use common::*;

#[test]
fn two_laps_of_every_track_at_racing_speed() {
    for track in tracks() {
        let name = track.name().to_owned();
        let mut world = World::new(track.clone());
        let id = world
            .add_car(
                carsim_core::CarParams::boxster_s(),
                0,
                CarOptions::default(),
            )
            .unwrap();
        let pilot = CentrelineFollower::default();
        let (mut over_bridge, mut under_bridge, mut top_speed) = (false, false, 0.0_f64);
        // At 55 km/h on average, at least: far below racing speed, but never a crawl.
        let time_limit = 2.0 * track.length() / 15.0;
        while world.car(id).unwrap().progress() < 2.0 * track.length() {
            assert!(
                world.time() < time_limit,
                "{name}: two laps not done in {time_limit:.0} s"
            );
            let controls = pilot.drive(&track, world.car(id).unwrap());
            world.step(
                0.01,
                &[CarInput {
                    controls,
                    reset: false,
                }],
            );
            for event in world.events() {
                match event.kind {
                    WorldEventKind::Airborne
                    | WorldEventKind::Reset(_)
                    | WorldEventKind::WallHit { .. } => {
                        panic!("{name}: unexpected {:?} at {:.2} s", event.kind, event.time)
                    }
                    _ => {}
                }
            }
            let car = world.car(id).unwrap();
            let z = car.pose().position.z;
            for sunk in wheel_sinkage(&world, car) {
                assert!(
                    sunk.abs() < 0.02,
                    "{name}: a wheel is {sunk:.3} m off the road at {:.2} s",
                    world.time()
                );
            }
            let clearance = body_clearance(&world, car);
            assert!(
                clearance > 0.05,
                "{name}: the body is {clearance:.3} m over the road at {:.2} s",
                world.time()
            );
            assert!(
                wall_penetration(&world, car) <= 0.05,
                "{name}: inside a wall"
            );
            assert!(car.grounded());
            top_speed = top_speed.max(car.state().speed);
            let p = car.pose().position;
            if p.x.hypot(p.y) < 5.0 {
                over_bridge |= z > 8.0;
                under_bridge |= z < 1.0;
            }
        }
        assert!(
            top_speed * 3.6 > 130.0,
            "{name}: top speed only {:.0} km/h",
            top_speed * 3.6
        );
        if name == "Figure Eight" {
            assert!(
                over_bridge && under_bridge,
                "figure eight: over {over_bridge}, under {under_bridge}"
            );
        }
    }
}

#[test]
fn identical_inputs_give_bit_identical_worlds() {
    let run = || {
        let track = carsim_world::bundled_track("hill").unwrap();
        let mut world = World::new(track.clone());
        let ids = cars_on_grid(&mut world, 3);
        let pilots: Vec<CentrelineFollower> = (0..3)
            .map(|k| CentrelineFollower {
                lane: k as f64 - 1.0,
                ..CentrelineFollower::default()
            })
            .collect();
        let mut trace = Vec::new();
        for _ in 0..3000 {
            let inputs: Vec<CarInput> = ids
                .iter()
                .zip(&pilots)
                .map(|(id, p)| CarInput {
                    controls: p.drive(&track, world.car(*id).unwrap()),
                    reset: false,
                })
                .collect();
            world.step(0.01, &inputs);
            for id in &ids {
                let pose = world.car(*id).unwrap().pose();
                trace.push([
                    pose.position.x.to_bits(),
                    pose.position.y.to_bits(),
                    pose.position.z.to_bits(),
                    pose.heading.to_bits(),
                ]);
            }
        }
        trace
    };
    assert_eq!(run(), run());
}
