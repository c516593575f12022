//! The game loop's fixed step: for frame times from a wide spread, the physics runs exactly
//! ⌊total time / step⌋ steps, and what it computes (and records) is what a headless race fed
//! the same controls computes, bit for bit.

use std::sync::Arc;
use std::time::Duration;

use carsim_app::{Mode, Session, Setup, Storage, TrackChoice};
use carsim_core::{CarParams, Controls};
use carsim_race::{PlayerDriver, Race, RaceConfig};
use carsim_world::TrackStatics;

fn choice() -> TrackChoice {
    let (track, text) = carsim_world::load_track("hill").unwrap();
    TrackChoice {
        name: "hill".to_owned(),
        statics: TrackStatics::new(track),
        text,
    }
}

#[test]
fn frames_of_any_length_step_the_physics_as_a_headless_race_does() {
    let folder = tempfile::tempdir().unwrap();
    let dir = folder.path().join("fixed-step");
    let setup = Setup {
        mode: Mode::Race,
        laps: 1,
        opponents: 3,
        rubber_band: true,
        ghost: false,
        manual: false,
        model: carsim_core::CarModel::Seed,
    };
    let params = Arc::new(CarParams::boxster_s());
    let storage = Storage {
        recordings: Some(dir.clone()),
        records: None,
        live: None,
    };
    let mut session = Session::new(&setup, choice(), Arc::clone(&params), storage, None).unwrap();
    // carsim's one deterministic generator (the race's), for the frame lengths and controls.
    let mut rng = carsim_race::drivers::SplitMix64::new(7);
    let mut total_ns: u64 = 0;
    let mut frames = Vec::new();
    for frame in 0..3_000 {
        // Frame times from 0.1 ms to 200 ms, log-uniform: a fast display, a slow one, hitches.
        let ms = 0.1 * carsim_core::math::powf(2000.0, rng.next_f64());
        let elapsed = Duration::from_nanos((ms * 1e6) as u64);
        // A person's hands: keys (all or nothing) and a pad's analogue pedals now and then.
        let analog = frame % 400 > 300;
        let controls = Controls {
            throttle: if analog {
                rng.next_f64()
            } else {
                f64::from(rng.next_f64() < 0.8)
            },
            brake: if rng.next_f64() < 0.05 { 1.0 } else { 0.0 },
            steer: if analog {
                rng.next_f64() * 2.0 - 1.0
            } else {
                (rng.next_f64() * 3.0).floor() - 1.0
            },
            analog,
            ..Controls::default()
        };
        let tick = session.advance(elapsed, controls, false, |_| {});
        assert!((0.0..1.0).contains(&tick.alpha));
        total_ns += elapsed.as_nanos() as u64;
        assert_eq!(session.frames(), total_ns / 10_000_000, "frame {frame}");
        frames.push((controls, tick.steps));
        if session.finished() {
            break;
        }
    }
    assert!(session.race().steps() > 5_000, "the race got going");
    // The same controls, frame by frame, into a headless race.
    let config = RaceConfig::default()
        .with_player(PlayerDriver::External)
        .with_laps(1)
        .with_opponents(3)
        .with_seed(1);
    let mut headless = Race::new(choice().statics, params, config).unwrap();
    for (controls, steps) in &frames {
        headless.set_controls(headless.player(), *controls).unwrap();
        for _ in 0..*steps {
            if headless.phase() == carsim_race::Phase::Finished {
                break;
            }
            headless.step();
        }
    }
    assert_eq!(headless.steps(), session.race().steps());
    for (a, b) in headless
        .world()
        .cars()
        .iter()
        .zip(session.race().world().cars())
    {
        let (a, b) = (a.state(), b.state());
        assert_eq!(a.position.x.to_bits(), b.position.x.to_bits());
        assert_eq!(a.position.y.to_bits(), b.position.y.to_bits());
        assert_eq!(a.speed.to_bits(), b.speed.to_bits());
        assert_eq!(a.heading.to_bits(), b.heading.to_bits());
    }
    // And the session's recording re-simulates bit for bit.
    let report = session.end();
    let path = report.recording.expect("recorded");
    let rec = carsim_telemetry::Recording::load(std::path::Path::new(&path)).unwrap();
    match carsim_telemetry::verify(&rec).unwrap() {
        carsim_telemetry::Verdict::Verified { steps, .. } => assert_eq!(steps, report.steps),
        other => panic!("{other:?}"),
    }
}
