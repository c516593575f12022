//! `carsim render`: the frames of a recorded run as PNGs.

use std::path::Path;

use anyhow::{Context, Result, bail};
use carsim_core::CarParams;
use carsim_render::{CameraKind, CarView, Hud, HudMode, Renderer};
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

/// Renders a recording's frames to `out/frame-NNNNN.png` and its soundtrack to `audio`.
pub fn run(
    file: &Path,
    out: Option<&Path>,
    audio: Option<&Path>,
    fps: f64,
    size: (u32, u32),
    camera: CameraKind,
) -> Result<()> {
    if !(1.0..=240.0).contains(&fps) {
        return Err(crate::status::Usage(format!(
            "--fps {} is out of range (1 to 240)",
            carsim_core::Short(fps)
        ))
        .into());
    }
    let rec = Recording::load(file)?;
    crate::status::warn_cut_off(file, &rec);
    if let Some(wav) = audio {
        let samples = crate::soundtrack::render(&rec)
            .with_context(|| format!("{}: cannot make its soundtrack", file.display()))?;
        carsim_audio::write_wav(wav, &samples)?;
        crate::status!(
            "{:.1} s of sound of {} written to {}",
            samples.len() as f64 / 2.0 / f64::from(carsim_audio::SAMPLE_RATE),
            file.display(),
            wav.display()
        );
    }
    let Some(out) = out else {
        return Ok(());
    };
    let track = Track::from_toml_str(&rec.track_toml, &format!("{}:track.toml", file.display()))?;
    let params = CarParams::from_toml_str(&rec.car_toml, &format!("{}:car.toml", file.display()))?;
    let steps = rec.states.iter().map(Vec::len).min().unwrap_or(0);
    if steps == 0 {
        bail!("{}: the recording holds no car states", file.display());
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let stale = remove_old_frames(out)?;
    if stale > 0 {
        crate::status!(
            "removed {stale} frames of an earlier render from {}",
            out.display()
        );
    }
    let statics = TrackStatics::new(track);
    let renderer = Renderer::new(&statics)?;
    let dt = rec.meta.dt;
    let frames = ((steps as f64 * dt) * fps).floor() as usize;
    let bar = ProgressBar::new(frames as u64);
    bar.set_style(
        ProgressStyle::with_template("{spinner} frame {pos}/{len} [{bar:30}] {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    // Wheel rotation follows the distance each car has rolled.
    let mut rolled = vec![0.0; rec.states.len()];
    let mut step_done = 0;
    let mut camera_heading = rec.states[0][0].heading;
    let lap_clock = LapClock::of(&rec.events, 0);
    for frame in 0..frames {
        let step = (((frame as f64 / fps) / dt).round() as usize).min(steps - 1);
        for (car, states) in rec.states.iter().enumerate() {
            rolled[car] += states[step_done..=step]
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
                    &params,
                    pose(s),
                    carsim_render::livery(car),
                    s.wheel_angle,
                    rolled[car],
                )
            })
            .collect();
        let player = &rec.states[0][step];
        // The chase camera eases toward the car's heading with a 0.4 s time constant.
        camera_heading +=
            angle_between(camera_heading, player.heading) * (1.0 - (-1.0 / (fps * 0.4)).exp());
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
        let hud = Hud {
            speed_kmh: player.speed * 3.6,
            rpm: player.rpm,
            gear: player.gear_label.to_string(),
            throttle: player.throttle,
            mode,
        };
        let image = renderer.frame_of(
            statics.track(),
            &views,
            camera,
            (pose(player), camera_heading),
            size.0,
            size.1,
            Some(&hud),
        )?;
        let path = out.join(format!("frame-{frame:05}.png"));
        crate::status::save_png(&image, &path, false)?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    crate::status!(
        "{frames} frames of {} at {fps} fps written to {}",
        file.display(),
        out.display()
    );
    Ok(())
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
