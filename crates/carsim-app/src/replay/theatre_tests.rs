use std::io::Cursor;

use carsim_core::CarParams;
use carsim_race::{Race, RaceConfig};
use carsim_render::Shot;
use carsim_telemetry::{EventMessage, RecordFormat, Recorder, Recording, RecordingSession};

use super::*;

/// A recording of 8 s of a race on the oval, the player's autopilot against one AI car, with
/// the countdown; its bytes.
fn recorded() -> Vec<u8> {
    let (track, text) = carsim_world::load_track("oval").unwrap();
    let config = RaceConfig::default()
        .with_laps(1)
        .with_opponents(1)
        .with_time_limit(Some(8.0));
    let mut race = Race::new(track, CarParams::boxster_s(), config).unwrap();
    let session = RecordingSession {
        mode: "race",
        track_name: "oval",
        track_text: &text,
        format: RecordFormat::Protobuf,
    };
    let mut recorder = Recorder::start(Cursor::new(Vec::new()), "t.mcap", &race, session).unwrap();
    while race.phase() != carsim_race::Phase::Finished {
        race.step();
        recorder.record(&race).unwrap();
    }
    recorder.finish(&race.results()).unwrap().into_inner()
}

fn theatre_of(bytes: &[u8]) -> Theatre {
    let recording = Recording::parse(bytes, "t.mcap").unwrap();
    Theatre::new(ReplayScene::new(recording, "t.mcap").unwrap())
}

#[test]
fn it_plays_from_the_countdown_at_each_speed_and_pauses_at_the_end() {
    let mut theatre = theatre_of(&recorded());
    let countdown = theatre.scene().countdown();
    assert!(countdown > 0.0, "the race was recorded with its countdown");
    assert_eq!(theatre.time(), -countdown);
    theatre.advance(1.0);
    assert!((theatre.time() - (1.0 - countdown)).abs() < 1e-12);
    theatre.command(TheatreCommand::Speed(1));
    assert_eq!(theatre.speed(), 2.0);
    theatre.advance(0.5);
    assert!((theatre.time() - (2.0 - countdown)).abs() < 1e-12);
    theatre.command(TheatreCommand::Speed(-2));
    assert_eq!(theatre.speed(), 0.5);
    theatre.command(TheatreCommand::Speed(-1));
    assert_eq!(theatre.speed(), 0.5, "no slower than the slowest");
    theatre.command(TheatreCommand::PlayPause);
    theatre.advance(1.0);
    assert!((theatre.time() - (2.0 - countdown)).abs() < 1e-12, "paused");
    theatre.command(TheatreCommand::PlayPause);
    for _ in 0..100 {
        theatre.advance(1.0);
    }
    assert!(theatre.at_end() && theatre.paused());
    let last = theatre.scene().steps() - 1;
    assert_eq!(theatre.step(), last);
    // Play at the end plays again from the start.
    theatre.command(TheatreCommand::PlayPause);
    assert!(!theatre.paused());
    assert_eq!(theatre.time(), -countdown);
}

#[test]
fn the_step_shown_after_a_scrub_or_a_frame_step_is_the_recorded_step() {
    let bytes = recorded();
    let recording = Recording::parse(&bytes, "t.mcap").unwrap();
    let mut theatre = theatre_of(&bytes);
    let dt = recording.meta.dt;
    theatre.command(TheatreCommand::SeekShare(0.5));
    let (start, end) = theatre.span();
    assert!((theatre.time() - 0.5 * (start + end)).abs() < 1e-9);
    // The state shown is the one recorded at the playhead's time.
    let shown = theatre.step();
    let state = &recording.states[0][shown];
    assert_eq!(theatre.recorded_step(), state.step);
    assert!(
        (state.time - theatre.time()).abs() <= 0.5 * dt + 1e-9,
        "{} {}",
        state.time,
        theatre.time()
    );
    let pose = theatre.frame(0.0).follow.0;
    assert_eq!(pose.position.x, state.x);
    assert_eq!(pose.position.y, state.y);
    // A frame step pauses and shows the next recorded step, then the one before.
    theatre.command(TheatreCommand::Step(1));
    assert!(theatre.paused());
    assert_eq!(theatre.recorded_step(), state.step + 1);
    theatre.command(TheatreCommand::Step(-1));
    theatre.command(TheatreCommand::Step(-1));
    assert_eq!(theatre.recorded_step(), state.step - 1);
    // Scrubbing 5 s forward shows the step recorded 5 s later.
    theatre.command(TheatreCommand::Scrub(SCRUB_SECONDS));
    let later = &recording.states[0][theatre.step()];
    assert!((later.time - (state.time - dt + SCRUB_SECONDS)).abs() <= 0.5 * dt + 1e-9);
    // Scrubs stop at the ends.
    theatre.command(TheatreCommand::Scrub(-1e6));
    assert_eq!(theatre.time(), start);
    theatre.command(TheatreCommand::Scrub(1e6));
    assert_eq!(theatre.time(), end);
}

#[test]
fn each_camera_follows_the_chosen_car() {
    let mut theatre = theatre_of(&recorded());
    theatre.command(TheatreCommand::SeekShare(0.8));
    let mut seen = Vec::new();
    for _ in 0..TheatreCamera::ALL.len() {
        let frame = theatre.frame(1.0 / 30.0);
        seen.push(theatre.camera());
        match theatre.camera() {
            TheatreCamera::Free => {
                assert!(matches!(frame.shot, Some(Shot::Around { .. })))
            }
            TheatreCamera::Trackside => {
                let Some(Shot::Trackside { eye }) = frame.shot else {
                    panic!("a trackside shot");
                };
                // It stands off the road, within sight of the car.
                let off = (eye - frame.follow.0.position).norm();
                assert!((5.0..400.0).contains(&off), "{off}");
                assert!(frame.trackside.is_some());
            }
            _ => assert!(frame.shot.is_none()),
        }
        theatre.command(TheatreCommand::Camera);
        assert!(theatre.frame(0.0).cut, "a new camera is a cut");
    }
    assert_eq!(seen, TheatreCamera::ALL);
    // Following the other car: the camera's car is car 1's recorded pose.
    theatre.command(TheatreCommand::Follow(1));
    let frame = theatre.frame(0.0);
    let other = theatre.scene().state(1, theatre.step());
    assert_eq!(frame.follow.0.position.x, other.x);
    assert_eq!(theatre.followed(), 1);
    theatre.command(TheatreCommand::Follow(1));
    assert_eq!(theatre.followed(), 0, "round to the first");
    // The free camera turns, tilts within its limits, and zooms.
    theatre.command(TheatreCommand::Turn(0.0, 10.0));
    theatre.command(TheatreCommand::Zoom(1e9));
    assert_eq!(theatre.free.1, carsim_render::cameras::AROUND_PITCH.1);
    assert_eq!(theatre.free.2, carsim_render::cameras::AROUND_DISTANCE.1);
}

#[test]
fn the_events_passed_are_heard_once_and_none_across_a_jump() {
    let mut theatre = theatre_of(&recorded());
    let mut gos = 0;
    let mut shifts = 0;
    while !theatre.at_end() {
        theatre.advance(1.0 / 60.0);
        for event in theatre.take_events() {
            match event {
                EventMessage::Go => gos += 1,
                EventMessage::Shift { car: 0, .. } => shifts += 1,
                _ => {}
            }
        }
    }
    assert_eq!(gos, 1, "GO is heard once");
    let recorded_shifts = theatre
        .scene()
        .recording()
        .events
        .iter()
        .filter(|e| matches!(e, EventMessage::Shift { car: 0, .. }))
        .count();
    assert!(recorded_shifts > 0, "the car shifted in 8 s of racing");
    assert_eq!(shifts, recorded_shifts);
    theatre.command(TheatreCommand::Scrub(-30.0));
    theatre.advance(1.0 / 60.0);
    assert!(theatre.take_events().is_empty() || theatre.time() < 0.0);
}

#[test]
fn a_cut_off_recording_plays_to_the_cut_and_says_so() {
    let bytes = recorded();
    let whole = Recording::parse(&bytes, "t.mcap").unwrap();
    let cut = &bytes[..bytes.len() * 2 / 3];
    let recording = Recording::parse(cut, "cut.mcap").unwrap();
    assert!(recording.cut_off.is_some(), "the cut is noticed");
    let steps = recording.states.iter().map(Vec::len).min().unwrap();
    assert!(steps > 0 && steps < whole.states[0].len(), "{steps}");
    let mut theatre = Theatre::new(ReplayScene::new(recording, "cut.mcap").unwrap());
    assert!(theatre.scene().cut_off().is_some());
    for _ in 0..100 {
        theatre.advance(1.0);
    }
    assert!(theatre.at_end() && theatre.paused());
    assert_eq!(theatre.step(), steps - 1);
    assert_eq!(
        theatre.recorded_step(),
        whole.states[0][steps - 1].step,
        "the last step before the cut"
    );
}
