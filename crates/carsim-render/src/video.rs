//! Frames into a video file as they are drawn: H.264 in MP4 (Cisco's OpenH264, built from
//! source by cargo, and the `mp4` crate's muxer), with a soundtrack in AAC if given (see
//! [`Soundtrack`]), which browsers play, or an animated GIF
//! (the `image` crate's encoder) for short clips. Frames are encoded on a thread of their
//! own while the next one is drawn, and nothing piles up on disk; the file is written under a
//! temporary name and renamed into place once complete, so a failed or interrupted encode
//! never leaves a torn video.

use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use image::RgbaImage;

use crate::video_sound::AacTrack;
pub use crate::video_sound::Soundtrack;

/// The largest video frame the H.264 encoder takes (its level 5.1 limit, 4K UHD): checked before
/// any frame is drawn.
pub const MAX_VIDEO_SIZE: (u32, u32) = (3840, 2160);

/// Why a video could not be made; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    /// The file cannot be created or written.
    #[error("{path}: cannot write the video: {error}")]
    Io {
        /// The video file.
        path: String,
        /// What went wrong.
        #[source]
        error: std::io::Error,
    },
    /// The encoder refused the frames or failed.
    #[error("{path}: cannot encode the video: {message}")]
    Encode {
        /// The video file.
        path: String,
        /// What the encoder said.
        message: String,
    },
    /// A size, rate or name the format cannot take.
    #[error("{path}: {message}")]
    Unsupported {
        /// The video file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// The kind of video, by the file's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VideoFormat {
    /// H.264 in MP4.
    Mp4,
    /// Animated GIF.
    Gif,
}

impl VideoFormat {
    /// The format a file name asks for (`.mp4` or `.gif`, any case).
    pub fn of(path: &Path) -> Option<Self> {
        let extension = path.extension()?.to_str()?.to_ascii_lowercase();
        match extension.as_str() {
            "mp4" => Some(VideoFormat::Mp4),
            "gif" => Some(VideoFormat::Gif),
            _ => None,
        }
    }
}

/// Frames waiting to be encoded: enough to keep the encoder busy while the next is drawn.
const QUEUE: usize = 4;

/// A video being written. Push every frame, then [`VideoWriter::finish`]; dropped without it,
/// the temporary file is removed and nothing appears under the video's name.
pub struct VideoWriter {
    frames: Option<SyncSender<RgbaImage>>,
    encoder: Option<JoinHandle<Result<(), VideoError>>>,
    temporary: PathBuf,
    path: PathBuf,
    size: (u32, u32),
}

impl VideoWriter {
    /// Starts a video of `width`×`height` frames at `fps` frames a second; its format is
    /// chosen by `path`'s extension.
    ///
    /// # Errors
    /// [`VideoError::Unsupported`] for another extension, odd sizes in an MP4 (H.264's 4:2:0
    /// colour needs even ones) or sizes a GIF cannot hold; [`VideoError::Io`] when the file
    /// cannot be created.
    pub fn create(path: &Path, width: u32, height: u32, fps: f64) -> Result<Self, VideoError> {
        Self::open(path, width, height, fps, None)
    }

    /// Starts an MP4 video, as [`VideoWriter::create`] does, that carries `sound` as its
    /// soundtrack (AAC, stereo).
    ///
    /// # Errors
    /// As [`VideoWriter::create`], and [`VideoError::Unsupported`] for a GIF (which holds no
    /// sound) or a sample rate other than 48 or 44.1 kHz.
    pub fn with_soundtrack(
        path: &Path,
        width: u32,
        height: u32,
        fps: f64,
        sound: &Soundtrack,
    ) -> Result<Self, VideoError> {
        Self::open(path, width, height, fps, Some(sound))
    }

    fn open(
        path: &Path,
        width: u32,
        height: u32,
        fps: f64,
        sound: Option<&Soundtrack>,
    ) -> Result<Self, VideoError> {
        let name = path.display().to_string();
        let unsupported = |message: String| VideoError::Unsupported {
            path: name.clone(),
            message,
        };
        let format = VideoFormat::of(path)
            .ok_or_else(|| unsupported("a video is .mp4 (H.264) or .gif; name it so".to_owned()))?;
        if format == VideoFormat::Mp4 && (width % 2 == 1 || height % 2 == 1) {
            return Err(unsupported(format!(
                "H.264 needs an even width and height, not {width}×{height}"
            )));
        }
        let sound = match sound {
            Some(_) if format == VideoFormat::Gif => {
                return Err(unsupported("a GIF holds no sound".to_owned()));
            }
            Some(sound) => Some(AacTrack::new(sound).map_err(unsupported)?),
            None => None,
        };
        if width > MAX_VIDEO_SIZE.0 || height > MAX_VIDEO_SIZE.1 {
            return Err(unsupported(format!(
                "{width}×{height} is too large for a video (at most {}×{})",
                MAX_VIDEO_SIZE.0, MAX_VIDEO_SIZE.1
            )));
        }
        let file_name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let temporary = path.with_file_name(format!(".{file_name}.tmp-{}", std::process::id()));
        let file = File::create(&temporary).map_err(|error| VideoError::Io {
            path: name.clone(),
            error,
        })?;
        let (frames, queue) = sync_channel::<RgbaImage>(QUEUE);
        let spawned = std::thread::Builder::new()
            .name("carsim-video".to_owned())
            .spawn(move || match format {
                VideoFormat::Mp4 => encode_mp4(file, queue, (width, height), fps, sound, &name),
                VideoFormat::Gif => encode_gif(file, queue, fps, &name),
            });
        let encoder = match spawned {
            Ok(encoder) => encoder,
            Err(error) => {
                let _ = std::fs::remove_file(&temporary);
                return Err(VideoError::Io {
                    path: path.display().to_string(),
                    error,
                });
            }
        };
        Ok(VideoWriter {
            frames: Some(frames),
            encoder: Some(encoder),
            temporary,
            path: path.to_owned(),
            size: (width, height),
        })
    }

    /// Adds a frame (of the size the video was created with).
    ///
    /// # Errors
    /// [`VideoError::Unsupported`] for a frame of another size; the encoder's error if it
    /// stopped.
    pub fn push(&mut self, frame: RgbaImage) -> Result<(), VideoError> {
        if frame.dimensions() != self.size {
            return Err(VideoError::Unsupported {
                path: self.path.display().to_string(),
                message: format!(
                    "a {}×{} frame in a {}×{} video",
                    frame.width(),
                    frame.height(),
                    self.size.0,
                    self.size.1
                ),
            });
        }
        let sent = self
            .frames
            .as_ref()
            .is_some_and(|frames| frames.send(frame).is_ok());
        if sent {
            Ok(())
        } else {
            // The encoder stopped: its error says why.
            Err(self
                .join()
                .err()
                .unwrap_or_else(|| self.failed("the encoder stopped")))
        }
    }

    fn failed(&self, message: &str) -> VideoError {
        VideoError::Encode {
            path: self.path.display().to_string(),
            message: message.to_owned(),
        }
    }

    fn join(&mut self) -> Result<(), VideoError> {
        self.frames = None;
        match self.encoder.take() {
            Some(encoder) => encoder
                .join()
                .unwrap_or_else(|_| Err(self.failed("the encoder thread failed"))),
            None => Err(self.failed("the video is closed already")),
        }
    }

    /// Encodes the frames still queued, completes the file and puts it under its name.
    ///
    /// # Errors
    /// The encoder's or the file system's error, naming the video.
    pub fn finish(mut self) -> Result<(), VideoError> {
        self.join()?;
        std::fs::rename(&self.temporary, &self.path).map_err(|error| VideoError::Io {
            path: self.path.display().to_string(),
            error,
        })
    }
}

impl Drop for VideoWriter {
    fn drop(&mut self) {
        if self.encoder.is_some() {
            let _ = self.join();
        }
        // After a successful finish the temporary name is gone already.
        let _ = std::fs::remove_file(&self.temporary);
    }
}

/// Time units per second of the MP4's video track (90 kHz, as broadcast video uses).
const TIMESCALE: u32 = 90_000;

fn encode_mp4(
    file: File,
    frames: Receiver<RgbaImage>,
    (width, height): (u32, u32),
    fps: f64,
    mut sound: Option<AacTrack>,
    name: &str,
) -> Result<(), VideoError> {
    use openh264::OpenH264API;
    use openh264::encoder::{
        BitRate, Complexity, Encoder, EncoderConfig, FrameRate, IntraFramePeriod, RateControlMode,
        UsageType,
    };
    use openh264::formats::{RgbaSliceU8, YUVBuffer};

    let encode_error = |message: String| VideoError::Encode {
        path: name.to_owned(),
        message,
    };
    // A key frame every two seconds, so a browser can seek. Every frame is kept (a skipped one
    // would shift the timing): OpenH264's rate control cannot keep a bitrate without skipping
    // (it warns on the terminal when asked to), so it is off and the quantiser decides, about
    // 0.1 bits a pixel for a race.
    let bits = (f64::from(width) * f64::from(height) * fps * 0.12).clamp(2e5, 4e7) as u32;
    let config = EncoderConfig::new()
        .bitrate(BitRate::from_bps(bits))
        .rate_control_mode(RateControlMode::Off)
        .complexity(Complexity::Low)
        .max_frame_rate(FrameRate::from_hz(fps as f32))
        .usage_type(UsageType::CameraVideoRealTime)
        .skip_frames(false)
        .intra_frame_period(IntraFramePeriod::from_num_frames((2.0 * fps).round() as u32));
    let mut encoder = Encoder::with_api_config(OpenH264API::from_source(), config)
        .map_err(|e| encode_error(e.to_string()))?;
    let mut muxer: Option<mp4::Mp4Writer<BufWriter<File>>> = None;
    let mut out = Some(BufWriter::new(file));
    let mut sample = Vec::new();
    let mut frame_count: u64 = 0;
    // One YUV buffer for the whole video: a fresh 1.4 MB one per frame cost page faults.
    let mut yuv = YUVBuffer::new(width as usize, height as usize);
    let time_of = |k: u64| (k as f64 * f64::from(TIMESCALE) / fps).round() as u64;
    for frame in frames {
        yuv.read_rgba8(RgbaSliceU8::new(
            frame.as_raw(),
            (width as usize, height as usize),
        ));
        let stream = encoder
            .encode(&yuv)
            .map_err(|e| encode_error(e.to_string()))?;
        // Annex B NAL units into MP4's length-prefixed form; the parameter sets go into the
        // track's header instead.
        let (mut sps, mut pps) = (None, None);
        sample.clear();
        let mut key = false;
        for layer in (0..stream.num_layers()).filter_map(|k| stream.layer(k)) {
            for nal in (0..layer.nal_count()).filter_map(|k| layer.nal_unit(k)) {
                let body = strip_start_code(nal);
                match body.first().map(|b| b & 0x1f) {
                    Some(7) => sps = Some(body.to_vec()),
                    Some(8) => pps = Some(body.to_vec()),
                    Some(kind) => {
                        key |= kind == 5;
                        sample.extend_from_slice(&(body.len() as u32).to_be_bytes());
                        sample.extend_from_slice(body);
                    }
                    None => {}
                }
            }
        }
        if muxer.is_none() {
            let (Some(sps), Some(pps), Some(file)) = (sps, pps, out.take()) else {
                return Err(encode_error(
                    "the first frame came without its parameter sets".to_owned(),
                ));
            };
            let sound_track = sound.as_ref().map(AacTrack::track);
            muxer = Some(
                start_mp4(file, (width, height), sps, pps, sound_track)
                    .map_err(|e| mp4_error(name, e))?,
            );
        }
        if sample.is_empty() {
            continue; // a skipped frame: the previous one stays on screen longer
        }
        let start = time_of(frame_count);
        let duration = (time_of(frame_count + 1) - start) as u32;
        frame_count += 1;
        if let Some(muxer) = muxer.as_mut() {
            muxer
                .write_sample(
                    1,
                    &mp4::Mp4Sample {
                        start_time: start,
                        duration,
                        rendering_offset: 0,
                        is_sync: key,
                        bytes: mp4::Bytes::copy_from_slice(&sample),
                    },
                )
                .map_err(|e| mp4_error(name, e))?;
            // The sound that goes with the frame, interleaved with it in the file.
            if let Some(sound) = sound.as_mut() {
                sound.write_until(muxer, SOUND_TRACK, frame_count as f64 / fps, name)?;
            }
        }
    }
    let Some(mut muxer) = muxer else {
        return Err(encode_error("no frames to encode".to_owned()));
    };
    muxer.write_end().map_err(|e| mp4_error(name, e))?;
    let mut file = muxer.into_writer();
    file.flush()
        .and_then(|()| file.get_ref().sync_all())
        .map_err(|error| VideoError::Io {
            path: name.to_owned(),
            error,
        })
}

pub(crate) fn mp4_error(name: &str, error: mp4::Error) -> VideoError {
    match error {
        mp4::Error::IoError(error) => VideoError::Io {
            path: name.to_owned(),
            error,
        },
        other => VideoError::Encode {
            path: name.to_owned(),
            message: other.to_string(),
        },
    }
}

/// The MP4's track of the sound, after the video's (track ids count from 1).
const SOUND_TRACK: u32 = 2;

fn start_mp4<W: Write + Seek>(
    out: W,
    (width, height): (u32, u32),
    sps: Vec<u8>,
    pps: Vec<u8>,
    sound: Option<mp4::TrackConfig>,
) -> mp4::Result<mp4::Mp4Writer<W>> {
    let brand = |b: &[u8; 4]| mp4::FourCC { value: *b };
    let mut writer = mp4::Mp4Writer::write_start(
        out,
        &mp4::Mp4Config {
            major_brand: brand(b"isom"),
            minor_version: 512,
            compatible_brands: vec![
                brand(b"isom"),
                brand(b"iso2"),
                brand(b"avc1"),
                brand(b"mp41"),
            ],
            timescale: 1000,
        },
    )?;
    writer.add_track(&mp4::TrackConfig {
        track_type: mp4::TrackType::Video,
        timescale: TIMESCALE,
        language: "und".to_owned(),
        media_conf: mp4::MediaConfig::AvcConfig(mp4::AvcConfig {
            // Checked to fit when the video was created.
            width: u16::try_from(width).unwrap_or(u16::MAX),
            height: u16::try_from(height).unwrap_or(u16::MAX),
            seq_param_set: sps,
            pic_param_set: pps,
        }),
    })?;
    if let Some(sound) = sound {
        writer.add_track(&sound)?;
    }
    Ok(writer)
}

/// A NAL unit without its Annex B start code (`00 00 01` or `00 00 00 01`).
fn strip_start_code(nal: &[u8]) -> &[u8] {
    if let Some(rest) = nal.strip_prefix(&[0, 0, 0, 1]) {
        rest
    } else if let Some(rest) = nal.strip_prefix(&[0, 0, 1]) {
        rest
    } else {
        nal
    }
}

fn encode_gif(
    file: File,
    frames: Receiver<RgbaImage>,
    fps: f64,
    name: &str,
) -> Result<(), VideoError> {
    use image::codecs::gif::{GifEncoder, Repeat};
    use image::{Delay, Frame};

    let encode_error = |e: image::ImageError| match e {
        image::ImageError::IoError(error) => VideoError::Io {
            path: name.to_owned(),
            error,
        },
        other => VideoError::Encode {
            path: name.to_owned(),
            message: other.to_string(),
        },
    };
    let mut out = BufWriter::new(file);
    {
        // Speed 10 of 1..30: a palette per frame good enough for a track and its colours.
        let mut gif = GifEncoder::new_with_speed(&mut out, 10);
        gif.set_repeat(Repeat::Infinite).map_err(encode_error)?;
        // GIF delays are in hundredths of a second: the frames keep their times on average.
        let mut shown = 0u64;
        for (k, frame) in frames.into_iter().enumerate() {
            let due = ((k as f64 + 1.0) * 100.0 / fps).round() as u64;
            let delay = due.saturating_sub(shown).max(1);
            shown += delay;
            let delay = Delay::from_numer_denom_ms(delay as u32 * 10, 1);
            gif.encode_frame(Frame::from_parts(frame, 0, 0, delay))
                .map_err(encode_error)?;
        }
    }
    out.flush()
        .and_then(|()| out.get_ref().sync_all())
        .map_err(|error| VideoError::Io {
            path: name.to_owned(),
            error,
        })
}
