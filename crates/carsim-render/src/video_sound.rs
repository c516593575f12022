//! A video's soundtrack as AAC-LC in the MP4 (Fraunhofer's FDK AAC encoder, which the
//! `fdk-aac` crate compiles from source with cargo), the codec every browser plays in MP4.

use std::io::{Seek, Write};

use fdk_aac::enc::{AudioObjectType, BitRate, ChannelMode, Encoder, EncoderParams, Transport};

use crate::video::{VideoError, mp4_error};

/// A video's sound: interleaved stereo samples from the video's first frame on.
#[derive(Debug, Clone, PartialEq)]
pub struct Soundtrack {
    /// Left and right samples in turn, −1 to 1, the first pair at the first frame's moment.
    /// Samples past the video's end are welcome (the encoder looks ahead into them); past
    /// their own end, silence.
    pub samples: Vec<f32>,
    /// Samples a second per channel: 48 000 or 44 100.
    pub sample_rate: u32,
}

/// Samples per channel in one AAC-LC access unit.
const FRAME: usize = 1024;

/// Bits a second of the stereo AAC stream: transparent for an engine and music.
const BITRATE: u32 = 160_000;

/// The MP4's audio track being written alongside the video.
pub(crate) struct AacTrack {
    encoder: Encoder,
    /// The soundtrack as 16-bit PCM, with the encoder's delay already skipped.
    pcm: Vec<i16>,
    /// Access units written so far.
    units: u64,
    unit: Vec<u8>,
    config: mp4::AacConfig,
    sample_rate: u32,
}

impl AacTrack {
    /// Prepares the encoder for `sound`, or says why it cannot be encoded.
    pub(crate) fn new(sound: &Soundtrack) -> Result<Self, String> {
        let freq_index = match sound.sample_rate {
            48_000 => mp4::SampleFreqIndex::Freq48000,
            44_100 => mp4::SampleFreqIndex::Freq44100,
            other => return Err(format!("sound at {other} Hz (48000 or 44100 Hz, please)")),
        };
        let encoder = Encoder::new(EncoderParams {
            bit_rate: BitRate::Cbr(BITRATE),
            sample_rate: sound.sample_rate,
            transport: Transport::Raw,
            channels: ChannelMode::Stereo,
            audio_object_type: AudioObjectType::Mpeg4LowComplexity,
        })
        .map_err(|e| format!("the AAC encoder: {e}"))?;
        let info = encoder
            .info()
            .map_err(|e| format!("the AAC encoder: {e}"))?;
        // The decoder's output lags the encoder's input by the encoder's delay. Feeding the
        // sound from that far in puts each sample at its frame's moment (the first few
        // hundredths of a second, which no sample can reach, are silent).
        let delay = info.nDelay as usize;
        let pcm = sound
            .samples
            .iter()
            .skip(2 * delay)
            .map(|s| (s.clamp(-1.0, 1.0) * f32::from(i16::MAX)).round() as i16)
            .collect();
        Ok(AacTrack {
            encoder,
            pcm,
            units: 0,
            unit: vec![0; (info.maxOutBufBytes as usize).max(2048)],
            config: mp4::AacConfig {
                bitrate: BITRATE,
                profile: mp4::AudioObjectType::AacLowComplexity,
                freq_index,
                chan_conf: mp4::ChannelConfig::Stereo,
            },
            sample_rate: sound.sample_rate,
        })
    }

    /// The MP4 track that holds it.
    pub(crate) fn track(&self) -> mp4::TrackConfig {
        mp4::TrackConfig {
            track_type: mp4::TrackType::Audio,
            timescale: self.sample_rate,
            language: "und".to_owned(),
            media_conf: mp4::MediaConfig::AacConfig(self.config.clone()),
        }
    }

    /// Encodes and writes access units to track `track` until the sound reaches `seconds`.
    pub(crate) fn write_until<W: Write + Seek>(
        &mut self,
        muxer: &mut mp4::Mp4Writer<W>,
        track: u32,
        seconds: f64,
        name: &str,
    ) -> Result<(), VideoError> {
        let encode_error = |message: String| VideoError::Encode {
            path: name.to_owned(),
            message,
        };
        let due = (seconds * f64::from(self.sample_rate)).ceil() as u64;
        let mut input = [0i16; 2 * FRAME];
        while self.units * (FRAME as u64) < due {
            let start = (self.units as usize * 2 * FRAME).min(self.pcm.len());
            let end = (start + 2 * FRAME).min(self.pcm.len());
            input.fill(0);
            input[..end - start].copy_from_slice(&self.pcm[start..end]);
            let encoded = self
                .encoder
                .encode(&input, &mut self.unit)
                .map_err(|e| encode_error(format!("the AAC encoder: {e}")))?;
            if encoded.input_consumed != input.len() || encoded.output_size == 0 {
                return Err(encode_error(format!(
                    "the AAC encoder took {} of {} samples and gave {} bytes",
                    encoded.input_consumed,
                    input.len(),
                    encoded.output_size
                )));
            }
            muxer
                .write_sample(
                    track,
                    &mp4::Mp4Sample {
                        start_time: self.units * FRAME as u64,
                        duration: FRAME as u32,
                        rendering_offset: 0,
                        is_sync: true,
                        bytes: mp4::Bytes::copy_from_slice(&self.unit[..encoded.output_size]),
                    },
                )
                .map_err(|e| mp4_error(name, e))?;
            self.units += 1;
        }
        Ok(())
    }
}
