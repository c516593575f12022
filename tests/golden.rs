//! Golden values: any change of the physics' output fails here until it is made deliberately.
//!
//! `tests/golden/goldens.json` holds the physics version and the digest of the default race;
//! `tests/golden/race.mcap` is a short recorded race (a scripted player and one AI opponent on
//! the oval, 10 s) that must still verify bit for bit. After a deliberate change of the physics:
//! bump `carsim_race::PHYSICS_VERSION`, then regenerate both with
//! `CARSIM_REGENERATE_GOLDENS=1 cargo test -p carsim --test golden` and commit them.

use std::path::PathBuf;
use std::sync::Arc;

use carsim::prelude::*;
use carsim::race::drivers::ControlsScript;
use carsim::telemetry::{Recorder, Recording, RecordingMeta, Verdict, verify};
use serde::{Deserialize, Serialize};

#[derive(Debug, PartialEq, Serialize, Deserialize)]
struct Goldens {
    physics_version: u32,
    default_race_digest: String,
    /// A car thrown from wall to wall, full throttle, on every bundled track: the walls of
    /// both sides in curves and on straights (the AI of the default race rarely touches one).
    wall_scrape_digests: Vec<String>,
    /// The default race with every car driven by the tyre model.
    tyre_model_race_digest: String,
    /// The wall scrapes with the tyre model.
    tyre_model_wall_scrape_digests: Vec<String>,
}

/// The Boxster driven by `model`.
fn boxster(model: CarModel) -> CarParams {
    CarParams {
        model,
        ..CarParams::boxster_s()
    }
}

/// The state digest of a race whose player's car swings full left and full right every
/// 2.5 s at full throttle for 40 s. The player must hit a wall, and on a circuit with gravel
/// traps drive on one, or the digest would not cover them.
fn wall_scrape_digest(name: &str, model: CarModel) -> String {
    let track = carsim::world::bundled_track(name).unwrap();
    let gravel = track.runoff_surface() == carsim::world::track::RunoffSurface::Gravel
        && track.samples().iter().any(|s| s.runoff_left > 0.0);
    let config = RaceConfig::default()
        .with_opponents(1)
        .with_player(PlayerDriver::External);
    let mut race = Race::new(track, boxster(model), config).unwrap();
    let player = race.player();
    let (mut wall_hits, mut on_gravel) = (0, 0);
    while race.time() < 40.0 {
        let left = (race.steps() / 250).is_multiple_of(2);
        let mut controls = Controls::full_throttle();
        controls.steer = if left { 1.0 } else { -1.0 };
        race.set_controls(player, controls).unwrap();
        race.step();
        let world = race.world();
        wall_hits += world
            .events()
            .iter()
            .filter(|e| {
                e.car == player && matches!(e.kind, carsim::world::WorldEventKind::WallHit { .. })
            })
            .count();
        if world.car(player).unwrap().surface() == carsim::world::mesh::SurfaceKind::Gravel {
            on_gravel += 1;
        }
    }
    assert!(wall_hits > 0, "{name}: the player never hit a wall");
    assert!(
        !gravel || on_gravel > 0,
        "{name}: the player never drove on the gravel"
    );
    race.results().state_digest
}

fn golden(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name)
}

fn regenerating() -> bool {
    std::env::var_os("CARSIM_REGENERATE_GOLDENS").is_some()
}

const HOW: &str = "if the change is deliberate, bump carsim_race::PHYSICS_VERSION and run \
                   CARSIM_REGENERATE_GOLDENS=1 cargo test -p carsim --test golden";

/// The state digest of the default race (3 laps of the hill, three AI cars) in `model`.
fn default_race_digest(model: CarModel) -> String {
    let track = carsim::world::bundled_track("hill").unwrap();
    Race::new(track, boxster(model), RaceConfig::default())
        .unwrap()
        .run(|_| {})
        .state_digest
}

#[test]
fn the_default_race_gives_the_golden_digest() {
    let scrapes = |model| {
        carsim::world::bundled_names()
            .map(|name| wall_scrape_digest(name, model))
            .collect()
    };
    let now = Goldens {
        physics_version: PHYSICS_VERSION,
        default_race_digest: default_race_digest(CarModel::Seed),
        wall_scrape_digests: scrapes(CarModel::Seed),
        tyre_model_race_digest: default_race_digest(CarModel::Std),
        tyre_model_wall_scrape_digests: scrapes(CarModel::Std),
    };
    let path = golden("goldens.json");
    if regenerating() {
        std::fs::write(&path, serde_json::to_string_pretty(&now).unwrap() + "\n").unwrap();
        return;
    }
    let kept: Goldens = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(
        kept.physics_version, now.physics_version,
        "PHYSICS_VERSION changed but the goldens were not regenerated: {HOW}"
    );
    assert_eq!(
        kept.default_race_digest, now.default_race_digest,
        "the default race's state digest changed, so the physics' output changed: {HOW}"
    );
    assert_eq!(
        kept.wall_scrape_digests, now.wall_scrape_digests,
        "the wall-scrape races' state digests changed, so the walls' response changed: {HOW}"
    );
    assert_eq!(
        (
            kept.tyre_model_race_digest,
            kept.tyre_model_wall_scrape_digests
        ),
        (
            now.tyre_model_race_digest,
            now.tyre_model_wall_scrape_digests
        ),
        "the tyre model's races changed, so its physics' output changed: {HOW}"
    );
}

/// The golden race: a scripted player and one AI opponent, 10 s on the oval at 50 Hz (small
/// enough to commit: about 0.7 MB, most of it the Foxglove scene).
fn golden_race() -> (Race, RaceConfig, String) {
    let (track, text) = carsim::world::load_track("oval").unwrap();
    let script = ControlsScript::parse(
        "time,throttle,brake,steer\n0,1,0,0\n4,0.7,0,0.15\n6,0,0.8,-0.1\n7,1,0,0.05\n10,0.5,0,-0.3\n",
        "golden.csv",
    )
    .unwrap();
    let config = RaceConfig::default()
        .with_player(PlayerDriver::Script(Arc::new(script)))
        .with_opponents(1)
        .with_countdown(1.0)
        .with_dt(0.02)
        .with_time_limit(Some(10.0));
    let race = Race::new(track, CarParams::boxster_s(), config.clone()).unwrap();
    (race, config, text)
}

/// The golden recording's path, written first when regenerating (once per test process).
fn golden_recording() -> PathBuf {
    static WRITTEN: std::sync::Once = std::sync::Once::new();
    let path = golden("race.mcap");
    if regenerating() {
        WRITTEN.call_once(|| write_golden_recording(&path));
    }
    path
}

fn write_golden_recording(path: &std::path::Path) {
    {
        let (mut race, config, track_text) = golden_race();
        let params = CarParams::boxster_s();
        let car_text = params.to_toml_string();
        let meta = RecordingMeta::new("race", "Oval", &track_text, &params, &car_text, &config);
        let file = std::fs::File::create(path).unwrap();
        let mut recorder = Recorder::new(
            file,
            "golden",
            &meta,
            &track_text,
            &car_text,
            &race,
            carsim::telemetry::RecordFormat::Json,
        )
        .unwrap();
        while race.phase() != Phase::Finished {
            race.step();
            recorder.record(&race).unwrap();
        }
        recorder.finish(&race.results()).unwrap();
    }
}

#[test]
fn the_golden_recording_still_verifies_bit_for_bit() {
    let recording = Recording::load(&golden_recording()).unwrap();
    match verify(&recording).unwrap() {
        Verdict::Verified { steps, cars, .. } => {
            assert_eq!(cars, 2);
            assert_eq!(steps, 500);
        }
        Verdict::OtherPhysicsVersion { recorded, current } => panic!(
            "the golden recording is of physics version {recorded}, this build is {current}: \
             regenerate the goldens (CARSIM_REGENERATE_GOLDENS=1 cargo test -p carsim --test golden)"
        ),
        other => panic!("the golden recording no longer re-simulates: {other:?}; {HOW}"),
    }
}

#[test]
fn the_golden_race_has_the_recorded_results() {
    // The recording's stored results are the ones the race gives now (lap and finish times are
    // part of the physics' output, too).
    let recording = Recording::load(&golden_recording()).unwrap();
    let stored = recording.events.iter().rev().find_map(|e| match e {
        carsim::telemetry::EventMessage::RaceFinished { results } => Some(results),
        _ => None,
    });
    let (mut race, _, _) = golden_race();
    let now = race.run(|_| {});
    assert_eq!(stored.map(|r| &**r), Some(&now), "{HOW}");
}

#[test]
fn a_seed_cars_text_and_so_its_records_key_are_what_they_were_before_the_tyre_model() {
    // Records and ghosts are found by the hash of the car's text as the model driving it
    // reads it. 89d658664e80ec46 is the hash of the Boxster's text as carsim wrote it before
    // cars had a model, a chassis and a Magic Formula (the text in the golden recording of
    // that time): a player's records must not be lost.
    let now = CarParams::boxster_s().as_driven().to_toml_string();
    assert_eq!(
        carsim::core::util::Fnv1a64::hex_of(now.as_bytes()),
        "89d658664e80ec46",
        "the seed Boxster's text changed, so its records and ghosts would be lost:\n{now}"
    );
    // The tyre model's car is another car, with records of its own.
    let track = "[track]";
    assert_ne!(
        carsim::telemetry::ghost::record_key(track, &boxster(CarModel::Std)),
        carsim::telemetry::ghost::record_key(track, &boxster(CarModel::Seed))
    );
}
