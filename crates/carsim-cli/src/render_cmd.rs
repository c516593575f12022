//! `carsim render`: a recorded run as a video (MP4, GIF), PNG frames and a soundtrack.

use std::path::Path;

use anyhow::{Context, Result};
use carsim_app::replay::{ReplayScene, Theatre, TheatreCamera};
use carsim_files::Kind;
use carsim_render::{Renderer, Soundtrack, VideoWriter, View};
use carsim_telemetry::Recording;
use indicatif::{ProgressBar, ProgressStyle};

/// Whether `name` is one of the frames this command writes (`frame-NNNNN.png`).
fn is_frame(name: &str) -> bool {
    name.strip_prefix("frame-")
        .and_then(|rest| rest.strip_suffix(".png"))
        .is_some_and(|digits| digits.len() >= 5 && digits.bytes().all(|b| b.is_ascii_digit()))
}

/// Removes the frames an earlier render left in `out`, so the folder holds this render's
/// frames only (a shorter recording would otherwise end in stale ones); other files stay.
fn remove_old_frames(out: &Path) -> Result<usize> {
    let mut removed = 0;
    let entries =
        std::fs::read_dir(out).with_context(|| format!("cannot read {}", out.display()))?;
    for entry in entries {
        let entry = entry.with_context(|| format!("cannot read {}", out.display()))?;
        if entry.file_name().to_str().is_some_and(is_frame) && entry.path().is_file() {
            std::fs::remove_file(entry.path())
                .with_context(|| format!("cannot remove {}", entry.path().display()))?;
            removed += 1;
        }
    }
    Ok(removed)
}

/// What `carsim render` was asked for.
pub struct RenderArgs<'a> {
    /// The recording.
    pub file: &'a Path,
    /// The folder for PNG frames.
    pub out: Option<&'a Path>,
    /// An MP4 video.
    pub video: Option<&'a Path>,
    /// A GIF.
    pub gif: Option<&'a Path>,
    /// The race time range to draw, s from GO (`--from`, `--to`).
    pub range: (Option<f64>, Option<f64>),
    /// The soundtrack's WAV.
    pub audio: Option<&'a Path>,
    /// Frames per second of race time.
    pub fps: f64,
    /// Frame size.
    pub size: (u32, u32),
    /// The camera (the replay theatre's: the same shots, eased and cut alike).
    pub camera: TheatreCamera,
    /// The car followed (its place in the recording).
    pub car: usize,
    /// Blur motion between frames.
    pub motion_blur: bool,
    /// Give the MP4 its soundtrack.
    pub video_sound: bool,
    /// Replace outputs of their own kind that exist.
    pub force: bool,
}

/// The race time range to draw, s from GO: `--from`/`--to` within the recording, which holds
/// `countdown` seconds before GO and `length` after.
fn time_range(
    (from, to): (Option<f64>, Option<f64>),
    countdown: f64,
    length: f64,
) -> Result<(f64, f64)> {
    let usage = |message: String| -> anyhow::Error { crate::status::Usage(message).into() };
    let short = carsim_core::util::Short;
    let from = from.unwrap_or(0.0);
    let to = to.unwrap_or(length);
    if !from.is_finite() || from < -countdown {
        return Err(usage(if countdown > 0.0 {
            format!(
                "--from {} is before the countdown, which starts at -{} s",
                short(from),
                short(countdown)
            )
        } else {
            format!(
                "--from {} must be 0 or more seconds (the recording has no countdown)",
                short(from)
            )
        }));
    }
    if from >= length {
        return Err(usage(format!(
            "--from {} is past the end of the recording ({:.1} s)",
            short(from),
            length
        )));
    }
    if !to.is_finite() || to <= from {
        return Err(usage(format!(
            "--to {} must come after --from {}",
            short(to),
            short(from)
        )));
    }
    Ok((from, to.min(length)))
}

/// Renders a recording's frames to PNGs, an MP4 and a GIF, and its soundtrack to a WAV.
pub fn run(args: &RenderArgs<'_>) -> Result<()> {
    let file = args.file;
    check_request(args)?;
    let scene = ReplayScene::open(file)?;
    let rec = scene.recording();
    crate::status::warn_cut_off(file, rec);
    // Everything that can be refused is read before any file is made.
    let go = crate::soundtrack::go_time(rec);
    let (from, to) = time_range(args.range, go, scene.duration())?;
    if args.car >= scene.cars() {
        return Err(crate::status::Usage(format!(
            "--car {}: {} holds {} cars, 0 to {}",
            args.car,
            file.display(),
            scene.cars(),
            scene.cars() - 1
        ))
        .into());
    }
    let sound = if args.audio.is_some() || (args.video.is_some() && args.video_sound) {
        crate::soundtrack::render(rec, args.car)
            .with_context(|| format!("{}: cannot make its soundtrack", file.display()))?
    } else {
        Vec::new()
    };
    if let Some(wav) = args.audio {
        // The whole soundtrack, countdown included; with --from or --to, the range the video
        // shows.
        let kept = if args.range == (None, None) {
            &sound[..]
        } else {
            soundtrack_between(&sound, go + from, go + to)
        };
        carsim_audio::write_wav(wav, kept)?;
        crate::status!(
            "{:.1} s of sound of {} written to {}",
            kept.len() as f64 / 2.0 / f64::from(carsim_audio::SAMPLE_RATE),
            file.display(),
            wav.display()
        );
    }
    if args.out.is_none() && args.video.is_none() && args.gif.is_none() {
        return Ok(());
    }
    let mut videos = open_videos(args, rec, &sound, from)?;
    if let Some(out) = args.out {
        prepare_frames_folder(out)?;
    }
    let started = std::time::Instant::now();
    let frames = draw_frames(args, scene, (from, to), &mut videos)?;
    let mut written = Vec::new();
    if let Some(out) = args.out {
        written.push(format!("{frames} PNGs in {}", out.display()));
    }
    for (video, path) in videos {
        video.finish()?;
        written.push(path.display().to_string());
    }
    let seconds = started.elapsed().as_secs_f64();
    crate::status!(
        "{frames} frames of {} ({from:.1}–{to:.1} s at {} fps, {:.1} frames/s) written to {}",
        file.display(),
        args.fps,
        frames as f64 / seconds.max(1e-9),
        written.join(" and ")
    );
    Ok(())
}

/// Refuses, before anything is read or drawn, a frame rate or size out of range and any
/// output that may not be written: none may be the recording, another output, a file of
/// another kind or a device (and `--force` replaces one of its own kind).
fn check_request(args: &RenderArgs<'_>) -> Result<()> {
    let (fps, size) = (args.fps, args.size);
    if !(1.0..=240.0).contains(&fps) {
        return Err(crate::status::Usage(format!(
            "--fps {} is out of range (1 to 240)",
            carsim_core::util::Short(fps)
        ))
        .into());
    }
    let mut outputs = crate::outputs::CommandOutputs::new(&[args.file], args.force);
    if let Some(path) = args.video {
        outputs.claim("--video", path, Kind::Mp4)?;
    }
    if let Some(path) = args.gif {
        outputs.claim("--gif", path, Kind::Gif)?;
    }
    if let Some(path) = args.audio {
        outputs.claim("--audio", path, Kind::Wav)?;
    }
    if let Some(dir) = args.out {
        crate::outputs::check_folder("--out", dir)?;
    }
    let (most_w, most_h) = carsim_render::MAX_VIDEO_SIZE;
    if (args.video.is_some() || args.gif.is_some()) && (size.0 > most_w || size.1 > most_h) {
        return Err(crate::status::Usage(format!(
            "--size {}x{}: a video is at most {most_w}x{most_h}",
            size.0, size.1
        ))
        .into());
    }
    if args.video.is_some() && (size.0 % 2 == 1 || size.1 % 2 == 1) {
        return Err(crate::status::Usage(format!(
            "--size {}x{}: H.264 video needs an even width and height",
            size.0, size.1
        ))
        .into());
    }
    Ok(())
}

/// The video writers asked for, each with its path: the MP4 (with its soundtrack from `from`
/// s after GO, if asked) and the GIF.
fn open_videos<'a>(
    args: &RenderArgs<'a>,
    rec: &Recording,
    sound: &[f32],
    from: f64,
) -> Result<Vec<(VideoWriter, &'a Path)>> {
    let (size, fps) = (args.size, args.fps);
    let mut videos = Vec::new();
    if let Some(path) = args.video {
        let video = if args.video_sound {
            // The soundtrack begins with the countdown; the video at `from` after GO.
            let start = crate::soundtrack::go_time(rec) + from;
            let sound = Soundtrack {
                samples: soundtrack_between(sound, start, f64::INFINITY).to_vec(),
                sample_rate: carsim_audio::SAMPLE_RATE,
            };
            VideoWriter::with_soundtrack(path, size.0, size.1, fps, &sound)?
        } else {
            VideoWriter::create(path, size.0, size.1, fps)?
        };
        videos.push((video, path));
    }
    if let Some(path) = args.gif {
        videos.push((VideoWriter::create(path, size.0, size.1, fps)?, path));
    }
    Ok(videos)
}

/// The interleaved stereo `sound` from `start` to `end` seconds after its first sample.
fn soundtrack_between(sound: &[f32], start: f64, end: f64) -> &[f32] {
    let rate = f64::from(carsim_audio::SAMPLE_RATE);
    let frames = sound.len() / 2;
    let at = |t: f64| ((t.max(0.0) * rate).round() as usize).min(frames);
    &sound[2 * at(start)..2 * at(end.max(start))]
}

/// Makes the PNG frames' folder, removing the frames of an earlier render from it.
fn prepare_frames_folder(out: &Path) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let stale = remove_old_frames(out)?;
    if stale > 0 {
        crate::status!(
            "removed {stale} frames of an earlier render from {}",
            out.display()
        );
    }
    Ok(())
}

/// Draws the frames of `range` (s after GO) of the recording into the PNG folder and the
/// videos, with the replay theatre's camera following the chosen car, and returns how many.
fn draw_frames(
    args: &RenderArgs<'_>,
    scene: ReplayScene,
    (from, to): (f64, f64),
    videos: &mut [(VideoWriter, &Path)],
) -> Result<usize> {
    let (fps, size) = (args.fps, args.size);
    let renderer = Renderer::new(scene.statics())?;
    renderer.set_motion_blur(args.motion_blur);
    let frames = ((to - from) * fps).ceil().max(1.0) as usize;
    let bar = ProgressBar::new(frames as u64);
    bar.set_style(
        ProgressStyle::with_template("{spinner} frame {pos}/{len} [{bar:30}] {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let time_at = |frame: usize| from + frame as f64 / fps;
    let mut theatre = Theatre::new(scene);
    theatre.set_camera(args.camera);
    // The car was checked against the recording before any file was made.
    theatre.follow(args.car);
    for frame in 0..frames {
        let time = time_at(frame);
        theatre.play_to(time);
        let shown = theatre.frame(1.0 / fps);
        if shown.cut && frame > 0 {
            renderer.forget_motion();
        }
        let view = View {
            cars: &shown.cars,
            camera: shown.camera,
            follow: shown.follow,
            orbit: None,
            shot: shown.shot,
            room_for_hud: true,
        };
        let hud = theatre.scene().hud(args.car, time);
        renderer.set_time(time);
        let statics = theatre.scene().statics();
        let image = renderer.frame_of_view(statics.track(), &view, size.0, size.1, Some(&hud))?;
        if let Some(out) = args.out {
            let path = out.join(format!("frame-{frame:05}.png"));
            crate::status::save_png(&image, &path, false)?;
        }
        // The last consumer takes the frame itself; the others a copy.
        let mut image = Some(image);
        let count = videos.len();
        for (k, (video, _)) in videos.iter_mut().enumerate() {
            let frame = if k + 1 == count {
                image.take()
            } else {
                image.clone()
            };
            if let Some(frame) = frame {
                video.push(frame)?;
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(frames)
}
