//! `carsim render --video` and `--gif`: the files are read back with independent readers (the
//! mp4 crate's demuxer, OpenH264's decoder, the image crate's GIF decoder) and the pictures
//! compared with the PNG frames of the same render; the sound is decoded by FDK AAC's decoder
//! and compared with the WAV of the same render.
// A test's decibels need no cross-platform bits.
#![allow(clippy::disallowed_methods)]

mod common;

use common::*;

/// Renders, or reports a missing graphics adapter outside CI.
fn render(args: &[&str]) -> Option<String> {
    let out = carsim(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    if !out.status.success()
        && err.contains("no graphics adapter")
        && std::env::var("CARSIM_REQUIRE_GPU").as_deref() != Ok("1")
    {
        eprintln!("SKIPPED: no graphics adapter");
        return None;
    }
    assert!(out.status.success(), "{err}");
    Some(err)
}

type Mp4 = mp4::Mp4Reader<std::io::Cursor<Vec<u8>>>;

/// An MP4 file's demuxer and the id of its first track of `kind`, if it has one.
fn open_mp4(path: &std::path::Path, kind: mp4::TrackType) -> (Mp4, Option<u32>) {
    let bytes = std::fs::read(path).unwrap();
    let size = bytes.len() as u64;
    let reader = mp4::Mp4Reader::read_header(std::io::Cursor::new(bytes), size).unwrap();
    let id = reader
        .tracks()
        .iter()
        .find(|(_, t)| t.track_type().ok() == Some(kind))
        .map(|(&id, _)| id);
    (reader, id)
}

/// Every frame of an MP4's video track, decoded to RGB.
fn decode_mp4(path: &std::path::Path) -> (Vec<image::RgbImage>, Vec<(u64, u32, bool)>) {
    let (mut reader, id) = open_mp4(path, mp4::TrackType::Video);
    let id = id.expect("a video track");
    let track = &reader.tracks()[&id];
    assert_eq!(track.media_type().unwrap(), mp4::MediaType::H264);
    let (w, h) = (track.width() as u32, track.height() as u32);
    // Parameter sets, then each sample's length-prefixed NAL units, as Annex B.
    let mut header = Vec::new();
    for set in [
        track.sequence_parameter_set().unwrap(),
        track.picture_parameter_set().unwrap(),
    ] {
        header.extend_from_slice(&[0, 0, 0, 1]);
        header.extend_from_slice(set);
    }
    let count = reader.sample_count(id).unwrap();
    let mut decoder = openh264::decoder::Decoder::new().unwrap();
    decoder.decode(&header).unwrap();
    let (mut frames, mut timing) = (Vec::new(), Vec::new());
    for k in 1..=count {
        let sample = reader.read_sample(id, k).unwrap().unwrap();
        timing.push((sample.start_time, sample.duration, sample.is_sync));
        let mut annex_b = Vec::new();
        let mut rest = &sample.bytes[..];
        while rest.len() > 4 {
            let len = u32::from_be_bytes(rest[..4].try_into().unwrap()) as usize;
            annex_b.extend_from_slice(&[0, 0, 0, 1]);
            annex_b.extend_from_slice(&rest[4..4 + len]);
            rest = &rest[4 + len..];
        }
        if let Some(yuv) = decoder.decode(&annex_b).unwrap() {
            let mut rgb = vec![0; (w * h * 3) as usize];
            yuv.write_rgb8(&mut rgb);
            frames.push(image::RgbImage::from_raw(w, h, rgb).unwrap());
        }
    }
    (frames, timing)
}

/// An MP4's sound track decoded by FDK AAC's decoder: interleaved stereo at 48 kHz, with
/// the decoder's own delay taken off, and the track's duration in samples. `None` when the
/// file has no sound track.
fn decode_sound(path: &std::path::Path) -> Option<(Vec<i16>, u64)> {
    let (mut reader, id) = open_mp4(path, mp4::TrackType::Audio);
    let id = id?;
    let track = &reader.tracks()[&id];
    assert_eq!(track.media_type().unwrap(), mp4::MediaType::AAC);
    assert_eq!(track.timescale(), 48_000);
    let duration = track.duration().as_secs_f64() * 48_000.0;
    // The AudioSpecificConfig from what the track's header says (ISO 14496-3 1.6.2.1):
    // 5 bits of object type, 4 of the rate's index, 4 of the channel layout.
    let profile = track.audio_profile().unwrap() as u16;
    let rate = track.sample_freq_index().unwrap() as u16;
    let channels = track.channel_config().unwrap() as u16;
    assert_eq!(
        (profile, rate, channels),
        (2, 3, 2),
        "AAC-LC, 48 kHz, stereo"
    );
    let config = ((profile << 11) | (rate << 7) | (channels << 3)).to_be_bytes();
    let mut decoder = fdk_aac::dec::Decoder::new(fdk_aac::dec::Transport::Raw);
    decoder.config_raw(&config).unwrap();
    let mut pcm = Vec::new();
    let mut frame = vec![0i16; 8192];
    for k in 1..=reader.sample_count(id).unwrap() {
        let sample = reader.read_sample(id, k).unwrap().unwrap();
        assert_eq!(sample.duration, 1024);
        assert_eq!(decoder.fill(&sample.bytes).unwrap(), sample.bytes.len());
        decoder.decode_frame(&mut frame).unwrap();
        pcm.extend_from_slice(&frame[..decoder.decoded_frame_size()]);
    }
    let own_delay = 2 * decoder.stream_info().outputDelay as usize;
    Some((pcm.split_off(own_delay), duration.round() as u64))
}

/// A 16-bit stereo WAV's samples (the data chunk of a canonical RIFF file).
fn wav_samples(path: &std::path::Path) -> Vec<i16> {
    let bytes = std::fs::read(path).unwrap();
    let data = bytes.windows(4).position(|w| w == b"data").unwrap() + 8;
    bytes[data..]
        .chunks_exact(2)
        .map(|b| i16::from_le_bytes([b[0], b[1]]))
        .collect()
}

/// The correlation of `a` with `b` shifted by `lag` stereo samples, over `a`'s span.
fn correlation(a: &[i16], b: &[i16], lag: isize) -> f64 {
    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
    for (k, &x) in a.iter().enumerate() {
        let Some(&y) = b.get((k as isize + 2 * lag) as usize) else {
            continue;
        };
        let (x, y) = (f64::from(x), f64::from(y));
        ab += x * y;
        aa += x * x;
        bb += y * y;
    }
    ab / (aa * bb).sqrt().max(1.0)
}

/// The root mean square of samples.
fn rms(samples: &[i16]) -> f64 {
    let sum: f64 = samples.iter().map(|&s| f64::from(s) * f64::from(s)).sum();
    (sum / samples.len() as f64).sqrt()
}

/// The mean absolute difference of two pictures, per channel, 0 to 255.
fn difference(a: &image::RgbImage, b: &image::RgbImage) -> f64 {
    let total: u64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| u64::from(x.abs_diff(*y)))
        .sum();
    total as f64 / a.as_raw().len() as f64
}

#[test]
fn a_video_holds_the_frames_of_its_time_range_and_plays_at_their_rate() {
    let d = dir("video");
    let file = recorded_oval_race(&d);
    let (video, frames) = (d.join("clip.mp4"), d.join("frames"));
    let said = render(&[
        "render",
        &file,
        "--video",
        video.to_str().unwrap(),
        "--out",
        frames.to_str().unwrap(),
        "--from",
        "10",
        "--to",
        "14",
        "--fps",
        "10",
        "--size",
        "320x180",
    ]);
    let Some(said) = said else { return };
    assert!(
        said.contains("40 frames") && said.contains("10.0–14.0 s"),
        "{said}"
    );
    let (decoded, timing) = decode_mp4(&video);
    assert_eq!(decoded.len(), 40, "4 s at 10 frames a second");
    assert_eq!(decoded[0].dimensions(), (320, 180));
    // 90 kHz: 9000 ticks a frame, back to back, starting with a key frame.
    for (k, (start, duration, _)) in timing.iter().enumerate() {
        assert_eq!((*start, *duration), (9000 * k as u64, 9000), "frame {k}");
    }
    assert!(timing[0].2, "the first frame is a key frame");
    // Each decoded frame is the PNG frame of the same moment, up to compression, and not
    // its neighbours (the car moves).
    let png = |k: usize| {
        image::open(frames.join(format!("frame-{k:05}.png")))
            .unwrap()
            .to_rgb8()
    };
    for k in [0, 20, 39] {
        let same = difference(&decoded[k], &png(k));
        assert!(same < 6.0, "frame {k} differs from its PNG by {same:.1}");
        let other = difference(&decoded[k], &png(if k == 39 { 0 } else { 39 }));
        assert!(
            other > 2.0 * same,
            "frame {k}: {same:.1} against {other:.1}"
        );
    }
    // Wrong names, odd sizes and ranges outside the recording are usage errors.
    for (args, says) in [
        (vec!["--video", "clip.mov"], "must end in .mp4"),
        (vec!["--gif", "clip.mp4"], "must end in .gif"),
        (
            vec!["--video", "c.mp4", "--size", "321x180"],
            "even width and height",
        ),
        (
            vec!["--video", "c.mp4", "--from", "500"],
            "past the end of the recording",
        ),
        (
            vec!["--video", "c.mp4", "--from", "5", "--to", "4"],
            "must come after --from 5",
        ),
    ] {
        let mut all = vec!["render", file.as_str()];
        all.extend(args);
        let out = carsim(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{all:?}: {err}");
        assert!(err.contains(says), "{all:?}: {err}");
    }
    assert!(!d.join("c.mp4").exists());
}

#[test]
fn a_gif_loops_its_frames_at_their_rate() {
    use image::AnimationDecoder;
    let d = dir("gif");
    let file = recorded_oval_race(&d);
    let gif = d.join("start.gif");
    if render(&[
        "render",
        &file,
        "--gif",
        gif.to_str().unwrap(),
        "--to",
        "3",
        "--fps",
        "10",
        "--size",
        "160x90",
    ])
    .is_none()
    {
        return;
    }
    let decoder = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(&gif).unwrap(),
    ))
    .unwrap();
    let frames = decoder.into_frames().collect_frames().unwrap();
    assert_eq!(frames.len(), 30);
    for frame in &frames {
        assert_eq!(frame.buffer().dimensions(), (160, 90));
        let (numer, denom) = frame.delay().numer_denom_ms();
        assert_eq!(numer / denom, 100, "a tenth of a second each");
    }
    // Not one picture thirty times: the car drives off.
    let first = frames[0].buffer();
    let last = frames[29].buffer();
    assert_ne!(first, last);
}

#[test]
fn a_video_carries_the_soundtrack_in_time_with_its_frames() {
    let d = dir("video-sound");
    let file = recorded_oval_race(&d);
    let (video, wav, mute) = (d.join("s.mp4"), d.join("s.wav"), d.join("mute.mp4"));
    let range = [
        "--from", "10", "--to", "14", "--fps", "10", "--size", "160x90",
    ];
    let mut args = vec![
        "render",
        &file,
        "--video",
        video.to_str().unwrap(),
        "--audio",
        wav.to_str().unwrap(),
    ];
    args.extend(range);
    if render(&args).is_none() {
        return;
    }
    let (sound, duration) = decode_sound(&video).expect("a sound track");
    // 4 s of sound in whole AAC frames of 1024 samples: 188 of them.
    assert_eq!(duration, 188 * 1024);
    // The WAV of a range is the range the video shows: both begin 10 s after GO.
    let whole = wav_samples(&wav);
    assert_eq!(whole.len(), 2 * 4 * 48_000, "4 s of stereo sound");
    let expected = &whole[..];
    // The encoder's first 2048 samples hold no sound yet; from there on, the track is the
    // soundtrack of the same moments, up to compression.
    let heard = &sound[2 * 2048..];
    let wanted = &expected[2 * 2048..2 * 2048 + heard.len()];
    assert!(heard.len() > 2 * 3 * 48_000, "{} samples", heard.len());
    let in_time = correlation(heard, wanted, 0);
    assert!(in_time > 0.95, "correlation {in_time:.3}");
    // Not merely similar sound: shifted by a millisecond either way it matches less.
    for lag in [-48, 48, -480, 480] {
        let shifted = correlation(heard, wanted, lag);
        assert!(
            shifted < in_time - 0.01,
            "at lag {lag}: {shifted:.3} against {in_time:.3}"
        );
    }
    let (loud, reference) = (rms(heard), rms(wanted));
    assert!(
        reference > 300.0,
        "the soundtrack is not silent: RMS {reference:.0}"
    );
    let db = 20.0 * (loud / reference).log10();
    assert!(db.abs() < 0.5, "the level differs by {db:.2} dB");
    // `--no-sound` leaves the track out; it means nothing without a video.
    let mut args = vec![
        "render",
        &file,
        "--video",
        mute.to_str().unwrap(),
        "--no-sound",
    ];
    args.extend(range);
    render(&args);
    assert!(decode_sound(&mute).is_none());
    assert_eq!(decode_mp4(&mute).0.len(), 40);
    let out = cli("render")
        .arg(&file)
        .words("--gif g.gif --no-sound")
        .run();
    assert_eq!(out.status.code(), Some(2));
}
