//! Driving a race from outside: external controls equal a headless run fed the same inputs,
//! the fixed-step clock runs exactly the physics a headless run does, snapshots restore bit for
//! bit, and each grid slot's randomness is its own.

use std::sync::Arc;
use std::time::Duration;

use carsim::prelude::*;
use carsim::race::drivers::{ControlsScript, SplitMix64};
use carsim::telemetry::CarStateMessage;

fn oval() -> Arc<TrackStatics> {
    TrackStatics::new(carsim::world::bundled_track("oval").unwrap())
}

/// Controls that vary with the step, as a person's might.
fn person(step: u64) -> Controls {
    let t = step as f64 * 0.01;
    Controls {
        throttle: if (t % 7.0) < 5.0 { 1.0 } else { 0.0 },
        brake: if (t % 7.0) > 6.0 { 0.6 } else { 0.0 },
        steer: 0.3 * carsim::core::math::sin(t * 0.7),
        ..Controls::default()
    }
}

/// Every car's state after every step.
fn states(race: &Race) -> Vec<CarStateMessage> {
    race.world()
        .car_ids()
        .map(|car| CarStateMessage::of(race, car))
        .collect()
}

#[test]
fn an_external_driver_gives_the_race_a_headless_run_of_the_same_inputs_gives() {
    let statics = oval();
    let config = RaceConfig::default()
        .with_player(PlayerDriver::External)
        .with_laps(1)
        .with_time_limit(Some(30.0));
    let mut live = Race::new(Arc::clone(&statics), CarParams::boxster_s(), config.clone()).unwrap();
    let player = live.player();
    let mut fed = Vec::new();
    let mut live_states = Vec::new();
    while live.phase() != Phase::Finished {
        let input = CarInput::from(person(live.steps()));
        live.set_controls(player, input.controls).unwrap();
        live.step();
        if matches!(live.phase(), Phase::Running | Phase::Finished)
            && live.steps() as usize > fed.len()
        {
            fed.push(live.last_inputs()[player.index()]);
            live_states.push(states(&live));
        }
    }
    let replayed_config = config.with_player(PlayerDriver::Recorded(fed.into()));
    let mut replay = Race::new(statics, CarParams::boxster_s(), replayed_config).unwrap();
    let mut k = 0;
    while replay.phase() != Phase::Finished {
        let before = replay.steps();
        replay.step();
        if replay.steps() > before {
            assert_eq!(states(&replay), live_states[k], "step {}", k + 1);
            k += 1;
        }
    }
    assert_eq!(k, live_states.len());
    assert_eq!(replay.results(), live.results());
}

#[test]
fn controls_can_only_be_set_for_a_car_driven_from_outside() {
    let mut race = Race::new(oval(), CarParams::boxster_s(), RaceConfig::default()).unwrap();
    let err = race
        .set_controls(race.player(), Controls::full_throttle())
        .unwrap_err();
    assert!(err.to_string().contains("not driven from outside"), "{err}");
    // An id another world gave out, for a car this race does not have.
    let mut crowded = World::new(carsim::world::bundled_track("oval").unwrap());
    let params = Arc::new(CarParams::boxster_s());
    let mut stranger = crowded
        .add_car(Arc::clone(&params), 0, carsim::world::CarOptions::ghost())
        .unwrap();
    for slot in 1..6 {
        stranger = crowded
            .add_car(
                Arc::clone(&params),
                slot,
                carsim::world::CarOptions::ghost(),
            )
            .unwrap();
    }
    assert!(race.set_controls(stranger, Controls::default()).is_err());
    assert!(
        race.world().car(stranger).is_err(),
        "a bad car id is an error, not a panic"
    );
}

#[test]
fn a_fixed_step_clock_runs_exactly_the_headless_physics_at_any_frame_rate() {
    let statics = oval();
    let config = RaceConfig::default()
        .with_player(PlayerDriver::External)
        .with_countdown(0.0)
        .with_opponents(1);
    let mut race = Race::new(Arc::clone(&statics), CarParams::boxster_s(), config.clone()).unwrap();
    let player = race.player();
    let mut clock = FixedStep::new(config.dt, 10_000).unwrap();
    let mut rng = SplitMix64::new(99);
    let mut total = Duration::ZERO;
    let mut fed = Vec::new();
    // 20 s of frames between 0.2 ms and 100 ms (plus a few long ones).
    while total < Duration::from_secs(20) {
        let ms = if rng.next_f64() < 0.02 {
            250.0
        } else {
            0.2 + 99.8 * rng.next_f64()
        };
        let frame = Duration::from_secs_f64(ms / 1000.0);
        total += frame;
        let tick = clock.advance(frame);
        for _ in 0..tick.steps {
            race.set_controls(player, person(race.steps())).unwrap();
            race.step();
            fed.push(race.last_inputs()[player.index()]);
        }
        let whole_steps = (total.as_nanos() / 10_000_000) as u64;
        assert_eq!(race.steps(), whole_steps, "after {total:?}");
    }
    // The same inputs, headless.
    let mut headless = Race::new(
        statics,
        CarParams::boxster_s(),
        config.with_player(PlayerDriver::Recorded(fed.into())),
    )
    .unwrap();
    while headless.steps() < race.steps() {
        headless.step();
    }
    assert_eq!(states(&headless), states(&race));
    assert_eq!(headless.results().state_digest, race.results().state_digest);
}

#[test]
fn a_snapshot_restores_the_race_bit_for_bit() {
    let script = ControlsScript::parse(
        "time,throttle,brake,steer\n0,1,0,0\n3,0.6,0,0.4\n6,0,1,-0.2\n8,1,0,0\n",
        "s.csv",
    )
    .unwrap();
    let config = RaceConfig::default()
        .with_player(PlayerDriver::Script(Arc::new(script)))
        .with_laps(1);
    let mut race = Race::new(oval(), CarParams::boxster_s(), config).unwrap();
    for _ in 0..900 {
        race.step();
    }
    let snapshot = race.snapshot();
    // Through JSON and back, as a snapshot kept on disk or sent to another process would be.
    let text = serde_json::to_string(&snapshot).unwrap();
    let from_text: RaceSnapshot = serde_json::from_str(&text).unwrap();
    let run_on = |race: &mut Race| {
        let mut seen = Vec::new();
        for _ in 0..1500 {
            race.step();
            seen.push(states(race));
        }
        (seen, race.results())
    };
    let first = run_on(&mut race);
    race.restore(&snapshot).unwrap();
    let second = run_on(&mut race);
    race.restore(&from_text).unwrap();
    let third = run_on(&mut race);
    assert_eq!(first, second);
    assert_eq!(first, third);
}

#[test]
fn a_snapshot_of_another_race_is_refused() {
    let mut four = Race::new(oval(), CarParams::boxster_s(), RaceConfig::default()).unwrap();
    let two = Race::new(
        oval(),
        CarParams::boxster_s(),
        RaceConfig::default().with_opponents(1),
    )
    .unwrap();
    assert!(four.restore(&two.snapshot()).is_err());
    let hill = TrackStatics::new(carsim::world::bundled_track("hill").unwrap());
    let elsewhere = Race::new(hill, CarParams::boxster_s(), RaceConfig::default()).unwrap();
    let err = four.restore(&elsewhere.snapshot()).unwrap_err();
    assert!(err.to_string().contains("another track"), "{err}");
}

#[test]
fn the_opponents_are_the_same_whoever_drives_the_player() {
    // With rubber-banding off the opponents do not react to the player, so each must drive
    // exactly the same race whether the player is the autopilot, a script or a person.
    let script = ControlsScript::parse("time,throttle,brake,steer\n0,0.3,0,0\n", "s.csv").unwrap();
    let base = RaceConfig::default().with_rubber_band(false).with_laps(1);
    let results = [
        PlayerDriver::Autopilot { skill: 0.5 },
        PlayerDriver::Script(Arc::new(script)),
        PlayerDriver::External,
    ]
    .map(|player| {
        let mut race = Race::new(
            oval(),
            CarParams::boxster_s(),
            base.clone().with_player(player),
        )
        .unwrap();
        let mut opponents = Vec::new();
        for _ in 0..3000 {
            race.step();
            opponents.push(
                states(&race)[1..]
                    .iter()
                    .map(|s| (s.x, s.y, s.speed))
                    .collect::<Vec<_>>(),
            );
        }
        opponents
    });
    assert_eq!(results[0], results[1]);
    assert_eq!(results[0], results[2]);
}

#[test]
fn many_races_share_one_track() {
    let statics = oval();
    let races: Vec<Race> = (0..8)
        .map(|seed| {
            Race::new(
                Arc::clone(&statics),
                CarParams::boxster_s(),
                RaceConfig::default().with_seed(seed),
            )
            .unwrap()
        })
        .collect();
    // One copy of the meshes and colliders: the statics are shared, not rebuilt.
    assert_eq!(Arc::strong_count(&statics), 1 + races.len());
    for race in &races {
        assert!(Arc::ptr_eq(race.world().statics(), &statics));
    }
}
