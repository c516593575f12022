//! Scores: music as data. A score is a small TOML file (tempo, instruments, and for its intro
//! and its loop one pattern per instrument), rendered by carsim's own synthesiser, so there is
//! no recording and no copyright question. The format is in `assets/music/README.md`.

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::dsp::{Adsr, SAMPLE_RATE};
use crate::error::AudioError;

/// The largest score file accepted, bytes.
pub const MAX_SCORE_BYTES: usize = 256 * 1024;

/// How an instrument makes its sound. Every wave is band-limited (a few harmonics below
/// [`MUSIC_BANDWIDTH`]), so notes start, end and loop without clicks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Wave {
    /// A pure tone.
    Sine,
    /// Odd harmonics falling with 1/k²: soft and round.
    Triangle,
    /// Every harmonic, falling with 1/k: bright (basses, leads).
    Saw,
    /// Odd harmonics with 1/k: hollow (chiptune leads).
    Square,
    /// A sine that falls from 140 Hz to 45 Hz as it decays.
    Kick,
    /// A 185 Hz body and filtered noise.
    Snare,
    /// A short burst of noise around 3.5 kHz (a shaker more than a cymbal: it stays inside the
    /// band).
    Hat,
}

/// The highest frequency the music contains, Hz.
pub const MUSIC_BANDWIDTH: f64 = 4_000.0;

/// An instrument of a score.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Instrument {
    /// Its wave.
    pub wave: Wave,
    /// Its level, 0..1.
    pub gain: f64,
    /// Its envelope (a drum's length comes from its decay).
    #[serde(flatten)]
    pub envelope: Adsr,
    /// Left −1 … right 1.
    #[serde(default)]
    pub pan: f64,
    /// Vibrato depth, semitones, and rate, Hz.
    #[serde(default)]
    pub vibrato: f64,
    /// Vibrato rate, Hz.
    #[serde(default = "default_vibrato_rate")]
    pub vibrato_rate: f64,
}

fn default_vibrato_rate() -> f64 {
    5.5
}

/// One part of a section: an instrument and its pattern.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct PartFile {
    instrument: String,
    pattern: String,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScoreFile {
    title: String,
    tempo: f64,
    #[serde(default = "default_steps")]
    steps_per_beat: u32,
    instruments: BTreeMap<String, Instrument>,
    #[serde(default)]
    intro: Vec<PartFile>,
    #[serde(rename = "loop")]
    looped: Vec<PartFile>,
}

fn default_steps() -> u32 {
    4
}

/// A note, in samples from the start of its section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Note {
    /// When it starts, samples from the section's start.
    pub start: u64,
    /// How long it is held, samples (its release follows).
    pub length: u64,
    /// Its instrument (index into [`Score::instruments`]).
    pub instrument: usize,
    /// Its pitch, Hz (drums ignore it).
    pub frequency: f64,
}

/// A section: its length and its notes, sorted by start.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Its length, samples: a whole number of steps, so loops repeat to the sample.
    pub length: u64,
    /// Its notes.
    pub notes: Vec<Note>,
}

/// A parsed, validated score.
#[derive(Debug, Clone, PartialEq)]
pub struct Score {
    /// Its title.
    pub title: String,
    /// Beats per minute.
    pub tempo: f64,
    /// The instruments, by name.
    pub instruments: Vec<(String, Instrument)>,
    /// The intro, played once.
    pub intro: Section,
    /// The loop, played after the intro until the music stops.
    pub looped: Section,
    /// Samples per step.
    pub step: u64,
}

impl Score {
    /// Parses and validates a score's TOML text; `origin` is named in errors.
    ///
    /// # Errors
    /// [`AudioError::Score`] naming the file and what is wrong: TOML that is not a score, a
    /// tempo whose step is not a whole number of samples, an unknown instrument, a bad note, or
    /// parts of one section with different lengths.
    pub fn parse(text: &str, origin: &str) -> Result<Score, AudioError> {
        let bad = |message: String| AudioError::Score {
            origin: origin.to_owned(),
            message,
        };
        if text.len() > MAX_SCORE_BYTES {
            return Err(bad(format!("more than {MAX_SCORE_BYTES} bytes")));
        }
        let file: ScoreFile = toml::from_str(text).map_err(|e| {
            let (line, column) = e
                .span()
                .map_or((1, 1), |s| carsim_core::util::line_column(text, s.start));
            bad(format!("{line}:{column}: {}", e.message()))
        })?;
        if !(file.tempo.is_finite() && (30.0..=300.0).contains(&file.tempo)) {
            return Err(bad(format!(
                "tempo {} is not between 30 and 300",
                file.tempo
            )));
        }
        if !(1..=16).contains(&file.steps_per_beat) {
            return Err(bad(format!(
                "steps_per_beat {} is not between 1 and 16",
                file.steps_per_beat
            )));
        }
        let step = f64::from(SAMPLE_RATE) * 60.0 / file.tempo / f64::from(file.steps_per_beat);
        if (step - step.round()).abs() > 1e-9 {
            return Err(bad(format!(
                "at tempo {} a step is {step:.3} samples; choose a tempo that makes it a whole \
                 number (120, 125, 150…) so the loop repeats to the sample",
                file.tempo
            )));
        }
        let step = step.round() as u64;
        let instruments: Vec<(String, Instrument)> = file.instruments.into_iter().collect();
        for (name, i) in &instruments {
            let e = &i.envelope;
            let ok = [i.gain, e.attack, e.decay, e.sustain, e.release, i.vibrato]
                .iter()
                .all(|v| v.is_finite() && *v >= 0.0)
                && i.gain <= 1.0
                && e.sustain <= 1.0
                && e.attack + e.decay + e.release <= 10.0
                && i.pan.abs() <= 1.0;
            if !ok {
                return Err(bad(format!(
                    "instrument {name}: gain and sustain lie in 0..1, times are positive \
                     seconds, pan in −1..1"
                )));
            }
        }
        let section = |parts: &[PartFile], which: &str| -> Result<Section, AudioError> {
            let mut notes = Vec::new();
            let mut steps = None;
            for part in parts {
                let index = instruments
                    .iter()
                    .position(|(n, _)| *n == part.instrument)
                    .ok_or_else(|| {
                        bad(format!(
                            "{which}: no instrument named {:?}",
                            part.instrument
                        ))
                    })?;
                let (part_notes, length) = parse_pattern(&part.pattern)
                    .map_err(|m| bad(format!("{which}, {}: {m}", part.instrument)))?;
                if *steps.get_or_insert(length) != length {
                    return Err(bad(format!(
                        "{which}, {}: {length} steps where the section's other parts have {}",
                        part.instrument,
                        steps.unwrap_or(0)
                    )));
                }
                notes.extend(part_notes.into_iter().map(|(start, len, frequency)| Note {
                    start: start * step,
                    length: len * step,
                    instrument: index,
                    frequency,
                }));
            }
            notes.sort_by_key(|n| (n.start, n.instrument));
            Ok(Section {
                length: steps.unwrap_or(0) as u64 * step,
                notes,
            })
        };
        let intro = section(&file.intro, "intro")?;
        let looped = section(&file.looped, "loop")?;
        if looped.length == 0 {
            return Err(bad("the loop is empty".to_owned()));
        }
        Ok(Score {
            title: file.title,
            tempo: file.tempo,
            instruments,
            intro,
            looped,
            step,
        })
    }
}

/// A note of a pattern: (start step, length in steps, frequency).
type PatternNote = (u64, u64, f64);

/// A pattern's notes and its length in steps.
/// Tokens: a note name (`C4`, `F#2`, `Bb3`) or `x` (a drum hit) starts a note, `-` holds the
/// note before for one more step, `.` is a step of silence; `|` only helps the eye.
fn parse_pattern(pattern: &str) -> Result<(Vec<PatternNote>, usize), String> {
    let mut notes: Vec<PatternNote> = Vec::new();
    let mut step = 0u64;
    let mut holding = false;
    for token in pattern.split_whitespace().filter(|t| *t != "|") {
        match token {
            "." => holding = false,
            "-" => {
                if !holding {
                    return Err(format!("step {step}: '-' holds nothing"));
                }
                if let Some(last) = notes.last_mut() {
                    last.1 += 1;
                }
            }
            "x" => {
                notes.push((step, 1, 440.0));
                holding = true;
            }
            name => {
                let frequency = note_frequency(name)
                    .ok_or_else(|| format!("step {step}: {name:?} is not a note"))?;
                notes.push((step, 1, frequency));
                holding = true;
            }
        }
        step += 1;
        if step > 4096 {
            return Err("more than 4096 steps".to_owned());
        }
    }
    Ok((notes, step as usize))
}

/// The frequency of a note name (A4 = 440 Hz, equal temperament), octaves 0 to 8.
pub fn note_frequency(name: &str) -> Option<f64> {
    let mut chars = name.chars();
    let letter = chars.next()?;
    let base = match letter.to_ascii_uppercase() {
        'C' => -9,
        'D' => -7,
        'E' => -5,
        'F' => -4,
        'G' => -2,
        'A' => 0,
        'B' => 2,
        _ => return None,
    };
    let rest: String = chars.collect();
    let (accidental, octave) = if let Some(o) = rest.strip_prefix('#') {
        (1, o)
    } else if let Some(o) = rest.strip_prefix('b') {
        (-1, o)
    } else {
        (0, rest.as_str())
    };
    let octave: i32 = octave.parse().ok().filter(|o| (0..=8).contains(o))?;
    let semitones = base + accidental + 12 * (octave - 4);
    Some(440.0 * carsim_core::math::powf(2.0, f64::from(semitones) / 12.0))
}
