//! Writing sound to WAV: 16-bit PCM, stereo, 48 kHz (what every player and video tool reads).

use std::path::Path;

use crate::dsp::SAMPLE_RATE;
use crate::error::AudioError;

/// The samples as 16-bit PCM: clipped to −1..1, rounded (the same samples give the same bytes).
pub(crate) fn to_pcm16(samples: &[f32]) -> Vec<i16> {
    samples
        .iter()
        .map(|&s| {
            let s = if s.is_finite() {
                s.clamp(-1.0, 1.0)
            } else {
                0.0
            };
            (s * 32767.0).round() as i16
        })
        .collect()
}

/// Writes interleaved stereo samples to a WAV file, atomically (the file is whole or absent).
///
/// # Errors
/// [`AudioError::Wav`] naming the file, when it cannot be written.
pub fn write_wav(path: &Path, samples: &[f32]) -> Result<(), AudioError> {
    let fail = |error| AudioError::Wav {
        path: path.display().to_string(),
        error,
    };
    let spec = hound::WavSpec {
        channels: 2,
        sample_rate: SAMPLE_RATE,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut bytes = std::io::Cursor::new(Vec::with_capacity(44 + samples.len() * 2));
    {
        let mut writer = hound::WavWriter::new(&mut bytes, spec).map_err(fail)?;
        let mut samples16 = writer.get_i16_writer(samples.len() as u32);
        for s in to_pcm16(samples) {
            samples16.write_sample(s);
        }
        samples16.flush().map_err(fail)?;
        writer.finalize().map_err(fail)?;
    }
    carsim_files::write_atomically(path, bytes.get_ref())
        .map_err(|e| fail(hound::Error::IoError(e)))
}
