//! The one rule for progress: the world counts gates as the lap timer times them, a reset puts
//! a car back at the last gate it was credited with, and gates need not be evenly spaced.

use carsim_core::{CarParams, Controls};
use carsim_world::{CarInput, CarOptions, World, WorldEventKind, gates::GateChange};
use nalgebra::{Vector2, Vector3};

fn oval() -> carsim_world::Track {
    carsim_world::bundled_track("oval").unwrap()
}

/// A point `lateral` metres left of the centreline at lap distance `d`, on the ground there.
fn beside(track: &carsim_world::Track, d: f64, lateral: f64) -> Vector3<f64> {
    let (c, dir, _) = track.at_distance(d);
    let left = Vector2::new(-dir.y, dir.x) * lateral;
    c + Vector3::new(left.x, left.y, 0.0)
}

fn gate_changes(world: &World) -> Vec<GateChange> {
    world
        .events()
        .iter()
        .filter_map(|e| match e.kind {
            WorldEventKind::Gate(change) => Some(change),
            _ => None,
        })
        .collect()
}

#[test]
fn a_gate_passed_outside_the_road_is_not_credited_and_a_reset_returns_to_the_last_credited() {
    let track = oval();
    let gate = track.gates()[2];
    let mut world = World::new(track.clone());
    let id = world
        .add_car(CarParams::boxster_s(), 0, CarOptions::default())
        .unwrap();
    // Drive over the start line and gate 1 on the road.
    let mut changes = Vec::new();
    while world.car(id).unwrap().gates().passages() < 2 {
        world.step(0.01, &[CarInput::from(Controls::full_throttle())]);
        changes.extend(gate_changes(&world));
        assert!(world.time() < 60.0, "gate 1 never reached");
    }
    assert!(matches!(
        changes[..],
        [
            GateChange::Passed {
                gate: 0,
                passage: 1,
                ..
            },
            GateChange::Passed {
                gate: 1,
                passage: 2,
                ..
            }
        ]
    ));
    // Teleport far outside the road (the terrain), just before gate 2, and roll across it.
    let heading = carsim_core::math::atan2(gate.direction.y, gate.direction.x);
    let outside = gate.half_width + carsim_world::gates::GATE_MARGIN + 8.0;
    world
        .place_car(
            id,
            beside(&track, gate.distance - 3.0, outside),
            heading,
            15.0,
        )
        .unwrap();
    for _ in 0..60 {
        world.step(0.01, &[CarInput::default()]);
        assert!(
            gate_changes(&world).is_empty(),
            "gate 2 credited off the road"
        );
    }
    assert!(world.car(id).unwrap().track_point().distance > gate.distance);
    assert_eq!(world.car(id).unwrap().gates().next_gate(), 2);
    // A reset puts it back at gate 1, the last it was credited with (not at gate 2, whose
    // distance it passed): driving on from there passes gate 2 and it counts.
    world.reset_car(id).unwrap();
    let at = world.car(id).unwrap().position();
    assert!(
        (at.xy() - track.gates()[1].centre.xy()).norm() < 0.01,
        "reset at {at:?}"
    );
    let mut credited = false;
    for _ in 0..3000 {
        world.step(0.01, &[CarInput::from(Controls::full_throttle())]);
        if gate_changes(&world).iter().any(|c| {
            matches!(
                c,
                GateChange::Passed {
                    gate: 2,
                    passage: 3,
                    ..
                }
            )
        }) {
            credited = true;
            break;
        }
    }
    assert!(credited, "gate 2 not credited after the reset");
}
