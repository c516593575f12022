//! The mixer: every car on the track a source (its engine and tyres, louder the closer, panned
//! by its bearing, pitched by its approach: the Doppler shift), the crashes, and the music;
//! music and effects volumes and mute. Parameters arrive a hundred times a second and glide
//! at the sample rate.

use std::sync::Arc;

use nalgebra::{Vector2, Vector3};

use crate::crash::{CrashVoice, QUIETEST_HIT};
use crate::dsp::{Smoothed, pan};
use crate::engine::EngineVoice;
use crate::music::{MusicPlayer, Score};
use crate::tyres::{TyreVoice, squeal_level};

/// Speed of sound, m/s.
const SOUND_SPEED: f64 = 343.0;
/// A source this far away is as loud as at the listener, m; beyond, it falls with 1/distance.
const REFERENCE_DISTANCE: f64 = 8.0;
/// The most crashes sounding at once (a car grinding along a wall hits it every step).
const MAX_CRASHES: usize = 6;
/// A car's next crash sound waits this long after its last, s.
const CRASH_SPACING: f64 = 0.25;

/// What a car sounds like this step: from the physics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarSound {
    /// Where it is, m.
    pub position: Vector3<f64>,
    /// Its velocity, m/s.
    pub velocity: Vector3<f64>,
    /// Engine speed, rpm.
    pub rpm: f64,
    /// Throttle (the engine's load), 0..1.
    pub throttle: f64,
    /// Sideways slip, m/s.
    pub lateral_slip: f64,
    /// Whether the driven wheels spin.
    pub wheelspin: bool,
}

/// Where the sound is heard from, and how that point moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Listener {
    /// Position, m.
    pub position: Vector3<f64>,
    /// Velocity, m/s.
    pub velocity: Vector3<f64>,
    /// The horizontal unit vector to the listener's right.
    pub right: Vector2<f64>,
}

impl Default for Listener {
    fn default() -> Self {
        Listener {
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
            right: Vector2::new(0.0, -1.0),
        }
    }
}

#[derive(Debug, Clone)]
struct CarVoice {
    engine: EngineVoice,
    tyres: TyreVoice,
    left: Smoothed,
    right: Smoothed,
    since_crash: f64,
}

/// The mixer.
#[derive(Debug, Clone)]
pub struct Mixer {
    cars: Vec<CarVoice>,
    crashes: Vec<(CrashVoice, f64, f64)>,
    music: Option<MusicPlayer>,
    music_volume: Smoothed,
    effects_volume: Smoothed,
    master: Smoothed,
    listener: Listener,
    seed: u64,
}

impl Default for Mixer {
    fn default() -> Self {
        Mixer::new()
    }
}

impl Mixer {
    /// A silent mixer: no cars, no music, both volumes at 80 %.
    pub fn new() -> Self {
        Mixer {
            cars: Vec::new(),
            crashes: Vec::with_capacity(MAX_CRASHES),
            music: None,
            music_volume: Smoothed::new(0.8, 0.05),
            effects_volume: Smoothed::new(0.8, 0.05),
            master: Smoothed::new(1.0, 0.01),
            listener: Listener::default(),
            seed: 7,
        }
    }

    /// The music's volume, 0..1.
    pub fn set_music_volume(&mut self, volume: f64) {
        self.music_volume.target = volume.clamp(0.0, 1.0);
    }

    /// The effects' volume (engines, tyres, crashes), 0..1.
    pub fn set_effects_volume(&mut self, volume: f64) {
        self.effects_volume.target = volume.clamp(0.0, 1.0);
    }

    /// Mutes everything (or not); the sound fades out and in over 10 ms.
    pub fn set_muted(&mut self, muted: bool) {
        self.master.target = if muted { 0.0 } else { 1.0 };
    }

    /// Starts a score from its intro (`None`: the music stops).
    pub fn play_music(&mut self, score: Option<Arc<Score>>) {
        self.music = score.map(MusicPlayer::new);
    }

    /// The music playing.
    pub fn music(&self) -> Option<&MusicPlayer> {
        self.music.as_ref()
    }

    /// The cars' sounds this step and where they are heard from. The first call sets how many
    /// cars there are; later calls with another number start again.
    pub fn update(&mut self, cars: &[CarSound], listener: Listener) {
        if self.cars.len() != cars.len() {
            self.cars = cars
                .iter()
                .enumerate()
                .map(|(k, c)| CarVoice {
                    engine: EngineVoice::new(c.rpm, 101 + k as u64),
                    tyres: TyreVoice::new(201 + k as u64),
                    left: Smoothed::new(0.0, 0.03),
                    right: Smoothed::new(0.0, 0.03),
                    since_crash: f64::INFINITY,
                })
                .collect();
        }
        self.listener = listener;
        for (voice, car) in self.cars.iter_mut().zip(cars) {
            voice.engine.set(car.rpm, car.throttle);
            voice
                .tyres
                .set(squeal_level(car.lateral_slip, car.wheelspin));
            let (gain, bearing) = placement(&listener, car.position);
            let (l, r) = pan(bearing);
            voice.left.target = gain * l;
            voice.right.target = gain * r;
            voice
                .engine
                .set_pitch(doppler(&listener, car.position, car.velocity));
        }
    }

    /// Car `car` shifted gear.
    pub fn shift(&mut self, car: usize) {
        if let Some(voice) = self.cars.get_mut(car) {
            voice.engine.shift();
        }
    }

    /// Car `car` hit a wall at `impact_speed` m/s at `position`.
    pub fn crash(&mut self, car: usize, impact_speed: f64, position: Vector3<f64>) {
        if !(impact_speed.is_finite() && impact_speed >= QUIETEST_HIT) {
            return;
        }
        if let Some(voice) = self.cars.get_mut(car) {
            if voice.since_crash < CRASH_SPACING {
                return;
            }
            voice.since_crash = 0.0;
        }
        if self.crashes.len() >= MAX_CRASHES {
            self.crashes.remove(0);
        }
        let (gain, bearing) = placement(&self.listener, position);
        let (l, r) = pan(bearing);
        self.seed = self.seed.wrapping_add(1);
        self.crashes
            .push((CrashVoice::new(impact_speed, self.seed), gain * l, gain * r));
    }

    /// Renders interleaved stereo samples (left, right, left…) into `out`.
    pub fn render(&mut self, out: &mut [f32]) {
        let frames = out.len() / 2;
        for voice in &mut self.cars {
            voice.since_crash += frames as f64 * crate::dsp::DT;
        }
        for frame in out.chunks_exact_mut(2) {
            let (l, r) = self.frame();
            frame[0] = l as f32;
            frame[1] = r as f32;
        }
    }

    /// One stereo frame.
    #[inline]
    fn frame(&mut self) -> (f64, f64) {
        let (mut l, mut r) = (0.0, 0.0);
        for voice in &mut self.cars {
            let s = voice.engine.sample() + voice.tyres.sample();
            l += s * voice.left.next();
            r += s * voice.right.next();
        }
        self.crashes.retain_mut(|(crash, gl, gr)| {
            let s = crash.sample();
            l += s * *gl;
            r += s * *gr;
            !crash.finished()
        });
        let effects = self.effects_volume.next();
        let (mut ml, mut mr) = (0.0, 0.0);
        if let Some(music) = &mut self.music {
            (ml, mr) = music.sample();
        }
        let music = self.music_volume.next();
        let master = self.master.next() * 0.5;
        (
            (l * effects + ml * music) * master,
            (r * effects + mr * music) * master,
        )
    }
}

/// A source's gain for its distance and its pan (−1 left … 1 right) for its bearing.
fn placement(listener: &Listener, position: Vector3<f64>) -> (f64, f64) {
    let to = position - listener.position;
    let distance = to.norm();
    let gain = REFERENCE_DISTANCE / (REFERENCE_DISTANCE + distance);
    let horizontal = to.xy();
    let bearing = if horizontal.norm() > 1.0 {
        // Never hard to one side: a little of each ear, as a room (or a helmet) gives.
        0.8 * horizontal.normalize().dot(&listener.right)
    } else {
        0.0
    };
    (gain, bearing)
}

/// The Doppler factor of a source moving at `velocity` heard by the listener: `(c + v_l)/(c − v_s)`
/// with both speeds along the line between them (positive toward each other).
fn doppler(listener: &Listener, position: Vector3<f64>, velocity: Vector3<f64>) -> f64 {
    let to = listener.position - position;
    let distance = to.norm();
    if distance < 1.0 {
        return 1.0;
    }
    let toward = to / distance;
    let source = velocity.dot(&toward);
    let hearer = -listener.velocity.dot(&toward);
    ((SOUND_SPEED + hearer) / (SOUND_SPEED - source).max(1.0)).clamp(0.5, 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_approaching_car_sounds_higher_and_a_receding_one_lower() {
        let listener = Listener::default();
        let at = Vector3::new(100.0, 0.0, 0.0);
        let toward = doppler(&listener, at, Vector3::new(-40.0, 0.0, 0.0));
        let away = doppler(&listener, at, Vector3::new(40.0, 0.0, 0.0));
        assert!((toward - 343.0 / 303.0).abs() < 1e-12, "{toward}");
        assert!((away - 343.0 / 383.0).abs() < 1e-12, "{away}");
        assert_eq!(doppler(&listener, at, Vector3::new(0.0, 40.0, 0.0)), 1.0);
    }
}
