//! `carsim render`: a recorded run as a video (MP4, GIF), PNG frames and a soundtrack.

use std::path::Path;

use anyhow::{Context, Result, bail};
use carsim_core::CarParams;
use carsim_files::Kind;
use carsim_render::{CameraKind, CarView, Hud, HudMode, Renderer, Soundtrack, VideoWriter};
use carsim_telemetry::Recording;
use carsim_telemetry::{CarStateMessage, EventMessage};
use carsim_world::{Pose3, Track, TrackStatics};
use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::Vector3;

/// The pose of a recorded state.
fn pose(s: &CarStateMessage) -> Pose3 {
    Pose3::from_angles(Vector3::new(s.x, s.y, s.z), s.heading, s.pitch, s.roll)
}

/// The smallest turn from `from` to `to`, rad.
fn angle_between(from: f64, to: f64) -> f64 {
    (to - from + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

/// A car's lap clock, from its recorded lap events: when each lap began (lap 1 at its
/// `lap_started` event, each next one a lap time later, as the race timed it) and each
/// completed lap's time.
#[derive(Debug, Default, PartialEq)]
struct LapClock {
    starts: Vec<f64>,
    laps: Vec<f64>,
}

impl LapClock {
    fn of(events: &[EventMessage], car: usize) -> Self {
        let mut clock = LapClock::default();
        for event in events {
            match *event {
                EventMessage::LapStarted { car: c, time } if c == car => {
                    clock.starts = vec![time];
                    clock.laps.clear();
                }
                EventMessage::LapCompleted {
                    car: c, lap_time, ..
                } if c == car => {
                    if let Some(&start) = clock.starts.last() {
                        clock.starts.push(start + lap_time);
                        clock.laps.push(lap_time);
                    }
                }
                _ => {}
            }
        }
        clock
    }

    /// What a time trial's HUD shows at race time `now`, with `completed` laps done: the lap
    /// in progress (0 before the first lap begins) and the best lap so far.
    fn trial_hud(&self, completed: u32, now: f64) -> HudMode {
        let done = (completed as usize).min(self.laps.len());
        let current = self
            .starts
            .get(done)
            .or(self.starts.last())
            .map_or(0.0, |start| (now - start).max(0.0));
        HudMode::Trial {
            current,
            best: self.laps[..done].iter().copied().reduce(f64::min),
        }
    }
}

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
    /// The camera.
    pub camera: CameraKind,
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
    let rec = Recording::load(file)?;
    crate::status::warn_cut_off(file, &rec);
    // Everything that can be refused is read before any file is made.
    let steps = rec.states.iter().map(Vec::len).min().unwrap_or(0);
    if steps == 0 {
        bail!("{}: the recording holds no car states", file.display());
    }
    let go = crate::soundtrack::go_time(&rec);
    let (from, to) = time_range(args.range, go, steps as f64 * rec.meta.dt)?;
    let sound = if args.audio.is_some() || (args.video.is_some() && args.video_sound) {
        crate::soundtrack::render(&rec)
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
    let track = Track::from_toml_str(&rec.track_toml, &format!("{}:track.toml", file.display()))?;
    let params = CarParams::from_toml_str(&rec.car_toml, &format!("{}:car.toml", file.display()))?;
    let mut videos = open_videos(args, &rec, &sound, from)?;
    if let Some(out) = args.out {
        prepare_frames_folder(out)?;
    }
    let started = std::time::Instant::now();
    let scene = (TrackStatics::new(track), &params);
    let frames = draw_frames(args, &rec, scene, (from, to), &mut videos)?;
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

/// Draws the frames of `range` (s after GO) on the recording's track with its car into the
/// PNG folder and the videos, and returns how many.
fn draw_frames(
    args: &RenderArgs<'_>,
    rec: &Recording,
    (statics, params): (std::sync::Arc<TrackStatics>, &CarParams),
    (from, to): (f64, f64),
    videos: &mut [(VideoWriter, &Path)],
) -> Result<usize> {
    let (fps, size) = (args.fps, args.size);
    let steps = rec.states.iter().map(Vec::len).min().unwrap_or(0);
    let dt = rec.meta.dt;
    let renderer = Renderer::new(&statics)?;
    renderer.set_motion_blur(args.motion_blur);
    let frames = ((to - from) * fps).ceil().max(1.0) as usize;
    let bar = ProgressBar::new(frames as u64);
    bar.set_style(
        ProgressStyle::with_template("{spinner} frame {pos}/{len} [{bar:30}] {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let time_at = |frame: usize| from + frame as f64 / fps;
    // Before GO (the countdown) the cars stand where the first step left them, on the grid.
    let step_at = |frame: usize| ((time_at(frame).max(0.0) / dt).round() as usize).min(steps - 1);
    let counted_down = crate::soundtrack::go_time(rec) > 0.0;
    // Wheel rotation follows the distance each car has rolled.
    let mut rolled = vec![0.0; rec.states.len()];
    let mut step_done = 0;
    let mut camera_heading = rec.states[0][step_at(0)].heading;
    let lap_clock = LapClock::of(&rec.events, 0);
    for frame in 0..frames {
        let step = step_at(frame);
        for (car, states) in rec.states.iter().enumerate() {
            rolled[car] += states[step_done.min(step)..=step]
                .iter()
                .map(|s| s.speed * dt)
                .sum::<f64>();
        }
        step_done = step + 1;
        let views: Vec<CarView> = rec
            .states
            .iter()
            .enumerate()
            .map(|(car, states)| {
                let s = &states[step];
                CarView::new(
                    params,
                    pose(s),
                    carsim_render::livery(car),
                    s.wheel_angle,
                    rolled[car],
                )
                .braking(s.brake)
                .marking(carsim_render::tyre_marks(
                    s.lateral_slip,
                    s.wheelspin,
                    s.grounded,
                ))
            })
            .collect();
        let player = &rec.states[0][step];
        // The chase camera eases toward the car's heading with a 0.4 s time constant.
        camera_heading +=
            angle_between(camera_heading, player.heading) * (1.0 - (-1.0 / (fps * 0.4)).exp());
        let mut hud = hud_of(rec, player, &lap_clock);
        if counted_down {
            hud.banner = carsim_render::countdown_banner(time_at(frame));
        }
        renderer.set_time(time_at(frame));
        let image = renderer.frame_of(
            statics.track(),
            &views,
            args.camera,
            (pose(player), camera_heading),
            size.0,
            size.1,
            Some(&hud),
        )?;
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

/// The HUD of the player's recorded state: speed, rpm, gear, and the lap and place (a race) or
/// the lap clock (a trial).
fn hud_of(rec: &Recording, player: &CarStateMessage, lap_clock: &LapClock) -> Hud {
    let mode = if rec.meta.mode == "trial" {
        lap_clock.trial_hud(player.lap, player.time)
    } else {
        HudMode::Race {
            lap: (player.lap + 1).min(rec.meta.laps),
            laps: rec.meta.laps,
            // The race's own standings, as recorded.
            position: player.position,
            cars: rec.states.len(),
        }
    };
    Hud {
        speed_kmh: player.speed * 3.6,
        rpm: player.rpm,
        gear: player.gear_label.to_string(),
        throttle: player.throttle,
        mode,
        banner: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trials_hud_shows_the_lap_in_progress_and_the_best_lap_so_far() {
        let lap = |lap, lap_time| EventMessage::LapCompleted {
            car: 0,
            lap,
            lap_time,
            splits: Vec::new(),
        };
        let events = [
            EventMessage::Go,
            EventMessage::LapStarted { car: 1, time: 2.0 },
            EventMessage::LapStarted { car: 0, time: 4.5 },
            lap(1, 64.0),
            EventMessage::LapCompleted {
                car: 1,
                lap: 1,
                lap_time: 50.0,
                splits: Vec::new(),
            },
            lap(2, 62.5),
            lap(3, 63.0),
        ];
        let clock = LapClock::of(&events, 0);
        let trial = |current, best| HudMode::Trial { current, best };
        // On the way from the grid to the line: no lap yet.
        assert_eq!(clock.trial_hud(0, 3.0), trial(0.0, None));
        // 10 s into lap 1, which began at 4.5 s.
        assert_eq!(clock.trial_hud(0, 14.5), trial(10.0, None));
        // Lap 2 began at 4.5 + 64 = 68.5 s; the best so far is lap 1's.
        assert_eq!(clock.trial_hud(1, 70.5), trial(2.0, Some(64.0)));
        // Lap 4 began at 68.5 + 62.5 + 63 = 194 s; the best is lap 2's, not car 1's 50 s.
        assert_eq!(clock.trial_hud(3, 200.0), trial(6.0, Some(62.5)));
    }
}
