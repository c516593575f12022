//! Playing the mixer on the sound card. A playback thread pulls blocks of 1024 frames (21 ms)
//! from the shared mixer, which the game updates between them. Without a device (a server, CI,
//! no ALSA) [`Speaker::open`] says why and the game goes on silently.
//!
//! On Linux the device is ALSA's, with `libasound.so.2` opened when the program runs, so
//! building carsim needs no sound headers; elsewhere it is the system's, through rodio.

#[cfg(target_os = "linux")]
mod alsa_lib;
#[cfg(target_os = "linux")]
mod pump;
#[cfg(not(target_os = "linux"))]
mod rodio_out;

use std::sync::{Arc, Mutex};

use crate::error::AudioError;
use crate::mixer::Mixer;

/// Frames rendered at a time for the device.
#[cfg_attr(not(target_os = "linux"), allow(dead_code))]
const BLOCK: usize = 1024;

/// What a speaker has played so far.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PlaybackStats {
    /// Frames rendered from the mixer and given to the device.
    pub frames_given: u64,
    /// Frames the device took.
    pub frames_taken: u64,
    /// Times the device ran dry (an under-run) and was restarted.
    pub underruns: u64,
}

/// The mixer playing on an output device.
pub struct Speaker {
    device: String,
    #[cfg(target_os = "linux")]
    output: linux::Output,
    #[cfg(not(target_os = "linux"))]
    output: rodio_out::Output,
}

impl std::fmt::Debug for Speaker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Speaker")
            .field("device", &self.device)
            .finish()
    }
}

impl Speaker {
    /// Opens the default output device and starts playing `mixer` on it.
    ///
    /// # Errors
    /// [`AudioError::NoDevice`] when there is no usable device (no sound library, no sound
    /// card, no sound server); the caller carries on without sound.
    pub fn open(mixer: Arc<Mutex<Mixer>>) -> Result<Speaker, AudioError> {
        Speaker::open_device(mixer, "default")
    }

    /// Opens the named output device (on Linux an ALSA name: "default", "null", "hw:0",
    /// "pipewire"…; elsewhere only "default") and starts playing `mixer` on it.
    ///
    /// # Errors
    /// [`AudioError::NoDevice`] naming the device and why it could not be opened.
    pub fn open_device(mixer: Arc<Mutex<Mixer>>, device: &str) -> Result<Speaker, AudioError> {
        #[cfg(target_os = "linux")]
        let output = linux::Output::start(mixer, device)?;
        #[cfg(not(target_os = "linux"))]
        let output = rodio_out::Output::start(mixer, device)?;
        Ok(Speaker {
            device: device.to_owned(),
            output,
        })
    }

    /// The device playing.
    pub fn device(&self) -> &str {
        &self.device
    }

    /// What has been played so far.
    pub fn stats(&self) -> PlaybackStats {
        self.output.stats()
    }

    /// Why playback stopped, if the device failed after it was opened (the game then goes on
    /// silently).
    pub fn failure(&self) -> Option<String> {
        self.output.failure()
    }

    /// Stops playing and closes the device, after the block being written; returns what was
    /// played.
    pub fn stop(self) -> PlaybackStats {
        self.output.stop()
    }
}

#[cfg(target_os = "linux")]
mod linux {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::{Arc, Mutex};
    use std::thread::JoinHandle;

    use super::alsa_lib::AlsaPcm;
    use super::pump::{CHANNELS, Counters, pump};
    use super::{BLOCK, PlaybackStats};
    use crate::dsp::SAMPLE_RATE;
    use crate::error::AudioError;
    use crate::mixer::Mixer;

    /// ALSA's buffer: two blocks, so one plays while the next is rendered (43 ms).
    const LATENCY_US: u32 = (2 * BLOCK as u64 * 1_000_000 / SAMPLE_RATE as u64) as u32;

    pub(super) struct Output {
        counters: Arc<Counters>,
        stop: Arc<AtomicBool>,
        thread: Option<JoinHandle<()>>,
    }

    impl Output {
        pub(super) fn start(mixer: Arc<Mutex<Mixer>>, device: &str) -> Result<Output, AudioError> {
            let mut pcm = AlsaPcm::open(device, CHANNELS as u32, SAMPLE_RATE, LATENCY_US)
                .map_err(AudioError::NoDevice)?;
            let counters = Arc::new(Counters::default());
            let stop = Arc::new(AtomicBool::new(false));
            let thread = {
                let (counters, stop) = (Arc::clone(&counters), Arc::clone(&stop));
                std::thread::Builder::new()
                    .name("carsim-sound".to_owned())
                    .spawn(move || pump(&mut pcm, &mixer, (BLOCK, SAMPLE_RATE), &counters, &stop))
                    .map_err(|e| AudioError::NoDevice(format!("no playback thread: {e}")))?
            };
            Ok(Output {
                counters,
                stop,
                thread: Some(thread),
            })
        }

        pub(super) fn stats(&self) -> PlaybackStats {
            PlaybackStats {
                frames_given: self.counters.given.load(Ordering::Acquire),
                frames_taken: self.counters.taken.load(Ordering::Acquire),
                underruns: self.counters.underruns.load(Ordering::Acquire),
            }
        }

        pub(super) fn failure(&self) -> Option<String> {
            self.counters.failure.lock().ok().and_then(|f| f.clone())
        }

        pub(super) fn stop(mut self) -> PlaybackStats {
            self.halt();
            self.stats()
        }

        fn halt(&mut self) {
            self.stop.store(true, Ordering::Release);
            if let Some(thread) = self.thread.take() {
                // A panicked playback thread has nothing left to stop.
                let _ = thread.join();
            }
        }
    }

    impl Drop for Output {
        fn drop(&mut self) {
            self.halt();
        }
    }
}
