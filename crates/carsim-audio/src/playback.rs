//! Playing the mixer on the sound card, through rodio and cpal. The device pulls samples in
//! blocks of 1024 frames (21 ms) from the shared mixer, which the game updates between them;
//! without a device (a server, CI) [`Speaker::open`] says why and the game goes on silently.

use std::num::NonZero;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use crate::dsp::SAMPLE_RATE;
use crate::error::AudioError;
use crate::mixer::Mixer;

/// Frames rendered at a time for the device.
const BLOCK: usize = 1024;

/// The mixer playing on the default output device.
pub struct Speaker {
    _sink: rodio::MixerDeviceSink,
    device: String,
}

impl std::fmt::Debug for Speaker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Speaker")
            .field("device", &self.device)
            .finish()
    }
}

struct Feed {
    mixer: Arc<Mutex<Mixer>>,
    block: Vec<f32>,
    at: usize,
}

impl Iterator for Feed {
    type Item = f32;

    fn next(&mut self) -> Option<f32> {
        if self.at == self.block.len() {
            match self.mixer.lock() {
                Ok(mut mixer) => mixer.render(&mut self.block),
                // A game thread that panicked while holding the mixer: play silence.
                Err(_) => self.block.fill(0.0),
            }
            self.at = 0;
        }
        let sample = self.block[self.at];
        self.at += 1;
        Some(sample)
    }
}

impl rodio::Source for Feed {
    fn current_span_len(&self) -> Option<usize> {
        None
    }

    fn channels(&self) -> rodio::ChannelCount {
        NonZero::<u16>::MIN.saturating_add(1)
    }

    fn sample_rate(&self) -> rodio::SampleRate {
        NonZero::new(SAMPLE_RATE).unwrap_or(NonZero::<u32>::MIN)
    }

    fn total_duration(&self) -> Option<Duration> {
        None
    }
}

impl Speaker {
    /// Opens the default output device and starts playing `mixer` on it.
    ///
    /// # Errors
    /// [`AudioError::NoDevice`] when there is no usable device (no sound card, no sound
    /// server); the caller carries on without sound.
    pub fn open(mixer: Arc<Mutex<Mixer>>) -> Result<Speaker, AudioError> {
        let mut sink = rodio::DeviceSinkBuilder::open_default_sink()
            .map_err(|e| AudioError::NoDevice(e.to_string()))?;
        sink.log_on_drop(false);
        sink.mixer().add(Feed {
            mixer,
            block: vec![0.0; 2 * BLOCK],
            at: 2 * BLOCK,
        });
        Ok(Speaker {
            _sink: sink,
            device: "the default output".to_owned(),
        })
    }

    /// The device playing.
    pub fn device(&self) -> &str {
        &self.device
    }
}
