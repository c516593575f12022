//! The soundtrack of a recording: the mixer fed from the recorded states and events, as the
//! game feeds it from a live race. The race theme starts with the countdown.

use std::sync::Arc;

use anyhow::{Result, bail};
use carsim_app::replay::car_sound;
use carsim_audio::{CarSound, Mixer, SAMPLE_RATE, chase_listener, music::Theme};
use carsim_telemetry::{EventMessage, Recording};
use nalgebra::Vector3;

/// When GO sounds in the recording's soundtrack, s from its start: after the countdown.
pub fn go_time(rec: &Recording) -> f64 {
    let dt = rec.meta.dt;
    let countdown = rec.meta.config.as_ref().map_or(0.0, |c| c.countdown);
    (countdown / dt).round() * dt
}

/// The recording's sound from its first countdown step to its end, heard from behind car
/// `heard_from` (its place in the recording), interleaved stereo at 48 kHz.
pub fn render(rec: &Recording, heard_from: usize) -> Result<Vec<f32>> {
    let steps = rec.states.iter().map(Vec::len).min().unwrap_or(0);
    if steps == 0 {
        bail!("the recording holds no car states");
    }
    if heard_from >= rec.states.len() {
        bail!(
            "the recording holds {} cars, no car {heard_from}",
            rec.states.len()
        );
    }
    let dt = rec.meta.dt;
    let countdown = rec.meta.config.as_ref().map_or(0.0, |c| c.countdown);
    let countdown_frames = (countdown / dt).round() as usize;
    let frames = countdown_frames + steps;
    let mut mixer = Mixer::new();
    mixer.play_music(Some(Arc::new(Theme::Race.score()?)));
    let mut sounds: Vec<CarSound> = rec.states.iter().map(|s| car_sound(&s[0])).collect();
    for s in &mut sounds {
        s.velocity = Vector3::zeros();
    }
    let mut events = rec.events.iter().zip(&rec.event_times).peekable();
    let mut out = Vec::new();
    let mut written = 0u64;
    for frame in 1..=frames {
        let step = frame.saturating_sub(countdown_frames);
        if step >= 1 {
            for (car, states) in rec.states.iter().enumerate() {
                sounds[car] = car_sound(&states[step - 1]);
            }
        }
        let followed = &sounds[heard_from];
        let heading = rec.states[heard_from][step.saturating_sub(1).min(steps - 1)].heading;
        mixer.update(
            &sounds,
            chase_listener(followed.position, heading, followed.velocity),
        );
        let now = (frame as f64 * dt * 1e9).round() as u64;
        while let Some((event, _)) = events.next_if(|(_, t)| **t <= now) {
            match event {
                EventMessage::Shift { car, .. } => mixer.shift(*car),
                EventMessage::WallHit { car, impact_speed } => {
                    let at = sounds.get(*car).map_or(followed.position, |s| s.position);
                    mixer.crash(*car, *impact_speed, at);
                }
                _ => {}
            }
        }
        // Samples up to the end of this step, so the total is exact whatever the step.
        let through = (frame as f64 * dt * f64::from(SAMPLE_RATE)).round() as u64;
        let mut block = vec![0.0f32; 2 * (through - written) as usize];
        mixer.render(&mut block);
        written = through;
        out.extend_from_slice(&block);
    }
    Ok(out)
}
