//! Playing a score: the intro once, then the loop for as long as the music plays. Notes are
//! scheduled to the sample and voices ring on across the seams, so the intro runs into the
//! loop and the loop into itself without a gap or a click, and rendering in chunks of any
//! size gives the same samples as rendering in one go.

use std::sync::Arc;

use super::score::{Instrument, MUSIC_BANDWIDTH, Note, Score, Section, Wave};
use crate::dsp::{DT, Decay, Noise, Phase, RETUNE, Rotor, Svf, pan, sine};
use carsim_core::math;

/// Which part of the score is playing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// The intro, once.
    Intro,
    /// The loop, over and over.
    Loop,
}

#[derive(Debug, Clone)]
struct Voice {
    note: Note,
    age: u64,
    phase: Phase,
    tone_rotor: Rotor,
    vibrato: Phase,
    noise: Noise,
    filter: Svf,
    /// The level of each harmonic of a tuned wave, worked out when the note starts.
    harmonics: [f64; MAX_HARMONICS],
    /// How many of them are not zero.
    count: usize,
    /// Left and right gains of its instrument's pan.
    gains: (f64, f64),
    /// A drum's fall, its pitch sweep, and a snare's tone.
    fall: Decay,
    sweep: Decay,
    tone: Decay,
}

/// The most harmonics a tuned wave has (a low bass note below the band's edge).
const MAX_HARMONICS: usize = 16;

/// A score playing.
#[derive(Debug, Clone)]
pub struct MusicPlayer {
    score: Arc<Score>,
    part: Part,
    position: u64,
    next_note: usize,
    voices: Vec<Voice>,
    loops: u64,
}

impl MusicPlayer {
    /// The score from the start of its intro (or of its loop, when it has no intro).
    pub fn new(score: Arc<Score>) -> Self {
        let part = if score.intro.length == 0 {
            Part::Loop
        } else {
            Part::Intro
        };
        MusicPlayer {
            score,
            part,
            position: 0,
            next_note: 0,
            voices: Vec::with_capacity(32),
            loops: 0,
        }
    }

    /// The score.
    pub fn score(&self) -> &Arc<Score> {
        &self.score
    }

    /// The part playing and the sample within it.
    pub fn position(&self) -> (Part, u64) {
        (self.part, self.position)
    }

    /// How many times the loop has been completed.
    pub fn loops(&self) -> u64 {
        self.loops
    }

    fn section(&self) -> &Section {
        match self.part {
            Part::Intro => &self.score.intro,
            Part::Loop => &self.score.looped,
        }
    }

    /// The next stereo sample.
    pub fn sample(&mut self) -> (f64, f64) {
        // Start the notes that begin here.
        while let Some(&note) = self
            .section()
            .notes
            .get(self.next_note)
            .filter(|n| n.start == self.position)
        {
            // The noise of a note depends on the note alone, so every pass of the loop is the
            // same to the sample.
            let seed = (self.next_note as u64) << 1 | u64::from(self.part == Part::Loop);
            let instrument = &self.score.instruments[note.instrument].1;
            self.voices.push(Voice::new(note, instrument, seed + 1));
            self.next_note += 1;
        }
        let (mut left, mut right) = (0.0, 0.0);
        let score = Arc::clone(&self.score);
        self.voices.retain_mut(|voice| {
            let instrument = &score.instruments[voice.note.instrument].1;
            match voice.sample(instrument) {
                Some(s) => {
                    left += s * voice.gains.0;
                    right += s * voice.gains.1;
                    true
                }
                None => false,
            }
        });
        self.position += 1;
        if self.position >= self.section().length {
            if self.part == Part::Loop {
                self.loops += 1;
            }
            self.part = Part::Loop;
            self.position = 0;
            self.next_note = 0;
        }
        (left, right)
    }
}

impl Voice {
    fn new(note: Note, instrument: &Instrument, seed: u64) -> Self {
        let decay = instrument.envelope.decay.max(0.01);
        let harmonics = harmonic_levels(instrument.wave, note.frequency);
        let filter = match instrument.wave {
            Wave::Snare => Svf::new(3_500.0, 0.7),
            _ => Svf::new(3_300.0, 1.6),
        };
        Voice {
            note,
            age: 0,
            phase: Phase::default(),
            tone_rotor: Rotor::new(note.frequency),
            vibrato: Phase::default(),
            noise: Noise::new(seed),
            filter,
            harmonics,
            count: harmonics
                .iter()
                .rposition(|&l| l != 0.0)
                .map_or(0, |k| k + 1),
            gains: pan(instrument.pan),
            fall: Decay::new(decay),
            sweep: Decay::new(0.03),
            tone: Decay::new(0.06),
        }
    }

    /// The voice's next sample, or `None` once it has died away.
    fn sample(&mut self, instrument: &Instrument) -> Option<f64> {
        let t = self.age as f64 * DT;
        self.age += 1;
        let length = self.note.length as f64 * DT;
        let envelope = &instrument.envelope;
        let out = match instrument.wave {
            Wave::Sine | Wave::Triangle | Wave::Saw | Wave::Square => {
                if t >= envelope.duration(length) {
                    return None;
                }
                // Vibrato retunes the tone every few samples (it moves at a few hertz).
                let vibrato_phase = self.vibrato.tick(instrument.vibrato_rate);
                if instrument.vibrato > 0.0 && self.age % u64::from(RETUNE) == 1 {
                    let bend = instrument.vibrato * sine(vibrato_phase);
                    let f = self.note.frequency * math::exp(bend / 12.0 * std::f64::consts::LN_2);
                    self.tone_rotor.tune(f);
                }
                let (s1, c1) = self.tone_rotor.tick();
                wave_at(instrument.wave, &self.harmonics[..self.count], s1, c1)
                    * envelope.level(t, length)
            }
            Wave::Kick | Wave::Snare | Wave::Hat => {
                let decay = envelope.decay.max(0.01);
                let end = 6.0 * decay;
                if t >= end {
                    return None;
                }
                // A 1 ms rise and a fade over the last fifth: no jump at either end.
                let edges = (t / 0.001).min(1.0) * ((end - t) / (0.2 * end)).min(1.0);
                let fall = self.fall.next();
                let body = match instrument.wave {
                    Wave::Kick => {
                        let f = 45.0 + 95.0 * self.sweep.next();
                        sine(self.phase.tick(f))
                    }
                    Wave::Snare => {
                        let tone = 0.6 * sine(self.phase.tick(185.0)) * self.tone.next();
                        tone + self.filter.tick(self.noise.next()).low
                    }
                    _ => 2.0 * self.filter.tick(self.noise.next()).band,
                };
                body * fall * edges
            }
        };
        Some(out * instrument.gain)
    }
}

/// The levels of a tuned wave's harmonics for a note at `f` Hz: those below the music's band,
/// each fading out over the 500 Hz below its edge (sines need none).
fn harmonic_levels(wave: Wave, f: f64) -> [f64; MAX_HARMONICS] {
    let mut levels = [0.0; MAX_HARMONICS];
    let scale = if wave == Wave::Triangle { 0.81 } else { 0.6 };
    for (k, level) in (1u32..).zip(levels.iter_mut()) {
        let fk = f * f64::from(k);
        if fk >= MUSIC_BANDWIDTH {
            break;
        }
        let fade = ((MUSIC_BANDWIDTH - fk) / 500.0).min(1.0);
        let kf = f64::from(k);
        let a = match wave {
            Wave::Saw => 1.0 / kf,
            Wave::Square if k % 2 == 1 => 1.0 / kf,
            Wave::Triangle if k % 2 == 1 => {
                let sign = if (k / 2) % 2 == 0 { 1.0 } else { -1.0 };
                sign / (kf * kf)
            }
            _ => 0.0,
        };
        *level = a * fade * scale;
    }
    levels
}

/// A band-limited wave with these harmonic levels at the phase whose sine and cosine are
/// `s1`, `c1`: the harmonics by angle addition.
fn wave_at(wave: Wave, levels: &[f64], s1: f64, c1: f64) -> f64 {
    if wave == Wave::Sine {
        return s1;
    }
    let (mut s, mut c) = (s1, c1);
    let mut out = 0.0;
    for &level in levels {
        out += level * s;
        (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
    }
    out
}
