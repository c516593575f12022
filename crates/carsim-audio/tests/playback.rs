//! The real output path: the mixer played through ALSA (opened at run time) on ALSA's `null`
//! device, which every alsa-lib defines and which needs no sound card. Without
//! `libasound.so.2` the test says SKIPPED, unless `CARSIM_REQUIRE_SOUND=1` (as in CI) makes
//! that a failure.
#![cfg(target_os = "linux")]

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use carsim_audio::{AudioError, CarSound, Listener, Mixer, Speaker};
use nalgebra::Vector3;

fn required() -> bool {
    std::env::var("CARSIM_REQUIRE_SOUND").as_deref() == Ok("1")
}

fn mixer_with_an_engine() -> Arc<Mutex<Mixer>> {
    let mut mixer = Mixer::new();
    let car = CarSound {
        position: Vector3::new(5.0, 0.0, 0.0),
        velocity: Vector3::zeros(),
        rpm: 3000.0,
        throttle: 1.0,
        lateral_slip: 0.0,
        wheelspin: false,
    };
    mixer.update(&[car], Listener::default());
    Arc::new(Mutex::new(mixer))
}

#[test]
fn the_null_device_takes_every_frame_it_is_given() {
    let mixer = mixer_with_an_engine();
    let speaker = match Speaker::open_device(Arc::clone(&mixer), "null") {
        Ok(speaker) => speaker,
        Err(e) if !required() => {
            eprintln!("SKIPPED: {e}");
            return;
        }
        Err(e) => panic!("CARSIM_REQUIRE_SOUND=1 but {e}"),
    };
    assert_eq!(speaker.device(), "null");
    // Half a second of sound at least (the null device may take it faster than real time).
    let deadline = Instant::now() + Duration::from_secs(10);
    while speaker.stats().frames_taken < 24_000 {
        assert!(Instant::now() < deadline, "{:?}", speaker.stats());
        assert_eq!(speaker.failure(), None);
        std::thread::sleep(Duration::from_millis(5));
    }
    // Hold the mixer so the playback thread waits for it: the device may run dry meanwhile,
    // and it must go on afterwards.
    {
        let _held = mixer.lock().expect("the mixer");
        std::thread::sleep(Duration::from_millis(100));
    }
    let before = speaker.stats().frames_taken;
    while speaker.stats().frames_taken < before + 4096 {
        assert!(
            Instant::now() < deadline,
            "stalled after the pause: {:?}",
            speaker.stats()
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    assert_eq!(speaker.failure(), None);
    let stats = speaker.stop();
    assert_eq!(
        stats.frames_taken, stats.frames_given,
        "every frame given was taken, under-runs included: {stats:?}"
    );
    assert_eq!(stats.frames_given % 1024, 0, "whole blocks: {stats:?}");
    eprintln!("played {stats:?}");
}

#[test]
fn a_device_that_does_not_exist_is_named_in_the_error() {
    match Speaker::open_device(mixer_with_an_engine(), "carsim_no_such_device") {
        Err(AudioError::NoDevice(why)) => {
            if why.contains("could not be loaded") && !required() {
                eprintln!("SKIPPED: {why}");
                return;
            }
            assert!(why.contains("carsim_no_such_device"), "{why}");
        }
        other => panic!("expected NoDevice, got {other:?}"),
    }
}
