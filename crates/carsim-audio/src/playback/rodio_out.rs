//! Playing the mixer on the system's sound output through rodio and cpal (macOS, Windows):
//! the device pulls samples in blocks of 1024 frames from the shared mixer.

use std::num::NonZero;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use std::sync::atomic::{AtomicU64, Ordering};

use super::{BLOCK, PlaybackStats};
use crate::dsp::SAMPLE_RATE;
use crate::error::AudioError;
use crate::mixer::Mixer;

/// The mixer playing on the default output device.
pub(super) struct Output {
    _sink: rodio::MixerDeviceSink,
    given: Arc<AtomicU64>,
}

struct Feed {
    mixer: Arc<Mutex<Mixer>>,
    given: Arc<AtomicU64>,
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
            self.given
                .fetch_add((self.block.len() / 2) as u64, Ordering::Release);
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

impl Output {
    pub(super) fn start(mixer: Arc<Mutex<Mixer>>, device: &str) -> Result<Output, AudioError> {
        if device != "default" {
            return Err(AudioError::NoDevice(format!(
                "{device}: only the default output can be chosen on this system"
            )));
        }
        let mut sink = rodio::DeviceSinkBuilder::open_default_sink()
            .map_err(|e| AudioError::NoDevice(e.to_string()))?;
        sink.log_on_drop(false);
        let given = Arc::new(AtomicU64::new(0));
        sink.mixer().add(Feed {
            mixer,
            given: Arc::clone(&given),
            block: vec![0.0; 2 * BLOCK],
            at: 2 * BLOCK,
        });
        Ok(Output { _sink: sink, given })
    }

    pub(super) fn stats(&self) -> PlaybackStats {
        // The system's device pulls what it plays, so what was given was taken.
        let frames = self.given.load(Ordering::Acquire);
        PlaybackStats {
            frames_given: frames,
            frames_taken: frames,
            underruns: 0,
        }
    }

    pub(super) fn failure(&self) -> Option<String> {
        None
    }

    pub(super) fn stop(self) -> PlaybackStats {
        self.stats()
    }
}
