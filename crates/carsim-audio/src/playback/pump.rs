//! The playback thread's loop: render a block from the mixer, hand it to the device, and count
//! what the device took. Kept apart from ALSA so that its handling of under-runs and short
//! writes can be tested with a device made up in the test.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use crate::mixer::Mixer;

/// Stereo, as the mixer renders.
pub(super) const CHANNELS: usize = 2;

/// Why a device refused a write.
#[derive(Debug)]
pub(super) enum WriteError {
    /// The device ran dry before this write (the ALSA error code to recover from).
    Underrun(i32),
    /// Anything else: the code and its description.
    Device(i32, String),
}

/// A device that plays interleaved 16-bit frames.
pub(super) trait Pcm {
    /// Writes whole frames, blocking until the device has room; returns the frames taken
    /// (maybe fewer than given).
    fn write(&mut self, interleaved: &[i16], channels: usize) -> Result<usize, WriteError>;
    /// Restarts the device after `code` (an under-run, a suspend).
    fn recover(&mut self, code: i32) -> Result<(), String>;
}

/// What the loop has done, read by the game thread.
#[derive(Debug, Default)]
pub(super) struct Counters {
    /// Frames rendered from the mixer and given to the device.
    pub(super) given: AtomicU64,
    /// Frames the device took.
    pub(super) taken: AtomicU64,
    /// Times the device ran dry and was restarted.
    pub(super) underruns: AtomicU64,
    /// Why the loop stopped early, if it did.
    pub(super) failure: Mutex<Option<String>>,
}

/// How far the frames given may run ahead of the clock on a device that never makes the loop
/// wait, s: about four blocks of 1024 frames at 48 kHz. ALSA's `null` device (set as the default on servers and in CI) takes
/// frames as fast as they come; unpaced, the loop rendered sound as fast as a core could,
/// holding the mixer the game also needs, and the game drew 4 frames a second.
const LEAD: f64 = 0.085;

/// A write that took this long, s, was held back by the device: the device keeps time itself.
const HELD_BACK: f64 = 0.002;

/// Keeps the loop in time with the clock where the device does not: a device that makes
/// writes wait keeps the time (its clock is the one the listener hears), one that never does
/// is given at most [`LEAD`] ahead of real time.
struct Pace {
    /// The clock time at which the frames given would all have played, less their length.
    start: std::time::Instant,
    rate: f64,
}

impl Pace {
    fn new(rate: u32) -> Self {
        Pace {
            start: std::time::Instant::now(),
            rate: f64::from(rate),
        }
    }

    /// After a write of `took` seconds, `given` frames given in all: how long to wait before
    /// the next block.
    fn after_write(&mut self, given: u64, took: f64) -> std::time::Duration {
        let now = std::time::Instant::now();
        let played = std::time::Duration::from_secs_f64(given as f64 / self.rate);
        if took >= HELD_BACK {
            // The device is keeping time: follow it.
            self.start = now.checked_sub(played).unwrap_or(now);
            return std::time::Duration::ZERO;
        }
        let ahead = played.as_secs_f64() - now.duration_since(self.start).as_secs_f64();
        let (wait, forgive) = pace(ahead);
        // Time lost in a stall (the mixer held, the thread descheduled) is not made up in a
        // burst: the clock's start moves on.
        self.start += std::time::Duration::from_secs_f64(forgive);
        std::time::Duration::from_secs_f64(wait)
    }
}

/// For frames given `ahead` seconds ahead of the clock (negative: behind), how long to wait
/// before the next block and how far to move the clock's start on, both in seconds: ahead
/// by more than [`LEAD`], wait for the excess; behind by more than it, forgive the excess.
fn pace(ahead: f64) -> (f64, f64) {
    if ahead > LEAD {
        (ahead - LEAD, 0.0)
    } else if ahead < -LEAD {
        (0.0, -ahead - LEAD)
    } else {
        (0.0, 0.0)
    }
}

/// Plays `mixer` on `pcm` in blocks of `block` frames at `rate` frames a second until `stop`
/// is set or the device fails for good. Every block given is written whole before `stop` is
/// looked at, so at the end the device has taken every frame given unless it failed. A
/// device that takes frames faster than they play is given them at the pace they play
/// ([`LEAD`] ahead at most).
pub(super) fn pump(
    pcm: &mut impl Pcm,
    mixer: &Mutex<Mixer>,
    (block, rate): (usize, u32),
    counters: &Counters,
    stop: &AtomicBool,
) {
    let mut samples = vec![0.0f32; CHANNELS * block];
    let mut pace = Pace::new(rate);
    let mut given = 0u64;
    while !stop.load(Ordering::Acquire) {
        match mixer.lock() {
            Ok(mut mixer) => mixer.render(&mut samples),
            // A game thread that panicked while holding the mixer: play silence.
            Err(_) => samples.fill(0.0),
        }
        let pcm16 = crate::wav::to_pcm16(&samples);
        counters.given.fetch_add(block as u64, Ordering::Release);
        given += block as u64;
        let writing = std::time::Instant::now();
        if let Err(why) = write_whole(pcm, &pcm16, counters) {
            if let Ok(mut failure) = counters.failure.lock() {
                *failure = Some(why);
            }
            return;
        }
        let wait = pace.after_write(given, writing.elapsed().as_secs_f64());
        if !wait.is_zero() {
            std::thread::sleep(wait);
        }
    }
}

/// Writes one block, resuming after short writes and recovering from under-runs.
fn write_whole(pcm: &mut impl Pcm, pcm16: &[i16], counters: &Counters) -> Result<(), String> {
    let mut at = 0;
    // A device that takes nothing, over and over, without an error would spin here forever.
    let mut idle = 0;
    while at < pcm16.len() {
        match pcm.write(&pcm16[at..], CHANNELS) {
            Ok(0) => {
                idle += 1;
                if idle > 1000 {
                    return Err("the sound device stopped taking samples".to_owned());
                }
                std::thread::yield_now();
            }
            Ok(frames) => {
                idle = 0;
                let frames = frames.min((pcm16.len() - at) / CHANNELS);
                at += frames * CHANNELS;
                counters.taken.fetch_add(frames as u64, Ordering::Release);
            }
            Err(WriteError::Underrun(code)) => {
                counters.underruns.fetch_add(1, Ordering::Release);
                pcm.recover(code).map_err(|e| {
                    format!("the sound device did not restart after running dry: {e}")
                })?;
            }
            Err(WriteError::Device(code, what)) => {
                // A suspended device (ESTRPIPE) or similar may come back; one that does not
                // ends playback, and the game goes on silently.
                pcm.recover(code)
                    .map_err(|_| format!("the sound device failed: {what}"))?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A device that takes at most `chunk` frames a write and runs dry on the writes listed.
    struct Fake {
        chunk: usize,
        dry_on: Vec<usize>,
        writes: usize,
        recovered: usize,
        frames: Vec<i16>,
    }

    impl Pcm for Fake {
        fn write(&mut self, interleaved: &[i16], channels: usize) -> Result<usize, WriteError> {
            self.writes += 1;
            if self.dry_on.contains(&self.writes) {
                return Err(WriteError::Underrun(-32));
            }
            let frames = (interleaved.len() / channels).min(self.chunk);
            self.frames
                .extend_from_slice(&interleaved[..frames * channels]);
            Ok(frames)
        }

        fn recover(&mut self, _code: i32) -> Result<(), String> {
            self.recovered += 1;
            Ok(())
        }
    }

    #[test]
    fn short_writes_and_under_runs_lose_no_frame() {
        let mut fake = Fake {
            chunk: 300,
            dry_on: vec![2, 7],
            writes: 0,
            recovered: 0,
            frames: Vec::new(),
        };
        let counters = Counters::default();
        let block: Vec<i16> = (0..2048).map(|i| i as i16).collect();
        write_whole(&mut fake, &block, &counters).expect("the fake recovers");
        write_whole(&mut fake, &block, &counters).expect("the fake recovers");
        // 1024 frames in writes of 300: 4 writes a block, plus the two that ran dry.
        assert_eq!(fake.recovered, 2);
        assert_eq!(counters.underruns.load(Ordering::Acquire), 2);
        assert_eq!(counters.taken.load(Ordering::Acquire), 2048);
        let mut expected = block.clone();
        expected.extend_from_slice(&block);
        assert_eq!(fake.frames, expected, "every sample, once, in order");
    }

    #[test]
    fn a_device_that_never_takes_a_frame_is_given_up() {
        struct Stuck;
        impl Pcm for Stuck {
            fn write(&mut self, _: &[i16], _: usize) -> Result<usize, WriteError> {
                Ok(0)
            }
            fn recover(&mut self, _: i32) -> Result<(), String> {
                Ok(())
            }
        }
        let counters = Counters::default();
        let error = write_whole(&mut Stuck, &[0; 8], &counters).expect_err("gives up");
        assert!(error.contains("stopped taking samples"), "{error}");
    }

    #[test]
    fn a_device_that_fails_for_good_ends_the_loop_with_its_reason() {
        struct Broken;
        impl Pcm for Broken {
            fn write(&mut self, _: &[i16], _: usize) -> Result<usize, WriteError> {
                Err(WriteError::Device(-19, "No such device".to_owned()))
            }
            fn recover(&mut self, _: i32) -> Result<(), String> {
                Err("No such device".to_owned())
            }
        }
        let counters = Counters::default();
        let mixer = Mutex::new(Mixer::new());
        pump(
            &mut Broken,
            &mixer,
            (64, 48_000),
            &counters,
            &AtomicBool::new(false),
        );
        let failure = counters.failure.lock().map(|f| f.clone()).ok().flatten();
        assert_eq!(
            failure.as_deref(),
            Some("the sound device failed: No such device")
        );
        assert_eq!(counters.given.load(Ordering::Acquire), 64);
        assert_eq!(counters.taken.load(Ordering::Acquire), 0);
    }

    #[test]
    fn the_pace_waits_when_ahead_and_forgives_a_stall() {
        assert_eq!(pace(0.0), (0.0, 0.0));
        assert_eq!(pace(LEAD), (0.0, 0.0));
        assert_eq!(pace(-LEAD), (0.0, 0.0));
        let (wait, forgive) = pace(LEAD + 0.25);
        assert!((wait - 0.25).abs() < 1e-12 && forgive == 0.0);
        let (wait, forgive) = pace(-LEAD - 2.0);
        assert!(wait == 0.0 && (forgive - 2.0).abs() < 1e-12);
    }

    /// A device that takes every frame at once, as ALSA's `null` does, is given them in real
    /// time, not as fast as the mixer renders. Only the upper bound is asserted: a slow or busy
    /// machine renders less, never more.
    #[test]
    fn a_device_that_never_waits_is_given_frames_in_real_time() {
        struct Instant;
        impl Pcm for Instant {
            fn write(&mut self, interleaved: &[i16], channels: usize) -> Result<usize, WriteError> {
                Ok(interleaved.len() / channels)
            }
            fn recover(&mut self, _: i32) -> Result<(), String> {
                Ok(())
            }
        }
        let counters = std::sync::Arc::new(Counters::default());
        let stop = std::sync::Arc::new(AtomicBool::new(false));
        let started = std::time::Instant::now();
        let thread = {
            let (counters, stop) = (counters.clone(), stop.clone());
            std::thread::spawn(move || {
                let mixer = Mutex::new(Mixer::new());
                pump(&mut Instant, &mixer, (1024, 48_000), &counters, &stop);
            })
        };
        std::thread::sleep(std::time::Duration::from_millis(300));
        stop.store(true, Ordering::Release);
        thread.join().expect("the loop ends");
        let elapsed = started.elapsed().as_secs_f64();
        let given = counters.given.load(Ordering::Acquire) as f64;
        // Unpaced, a core renders minutes of silence in that time.
        assert!(
            given <= 48_000.0 * (elapsed + LEAD) + 1024.0,
            "{given} frames given in {elapsed:.3} s"
        );
        assert!(given >= 1024.0, "it played");
    }
}
