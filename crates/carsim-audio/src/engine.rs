//! The engine: synthesised from the physics' rpm and load, not a looped sample.
//!
//! The Boxster's flat-six fires three times per crankshaft revolution, so its fundamental is
//! the firing frequency `rpm / 20` Hz. On it: harmonics whose balance follows the load (full
//! throttle is rich and rasping, a lifted foot dark and soft), a half order from the firing
//! pairs of a boxer (the "burble"), and intake noise in a band that follows the rpm. Every
//! component is kept below [`ENGINE_BANDWIDTH`], so the voice is band-limited and a change of
//! rpm glides on a continuous phase: it cannot click. A gear shift is heard as the rpm drop the
//! physics makes and a short dip of the load as the clutch opens and closes.

use crate::dsp::{Noise, RETUNE, Rotor, Smoothed, Svf};

/// The highest frequency the engine voice contains, Hz: its harmonics fade out below it and
/// its noise is filtered under it.
pub const ENGINE_BANDWIDTH: f64 = 3_000.0;
/// Harmonics of the firing frequency in the voice.
const HARMONICS: usize = 8;
/// Their levels at full load and at no load: the fundamental strongest, then a slow fall.
const FULL_LOAD: [f64; HARMONICS] = [1.0, 0.72, 0.55, 0.42, 0.33, 0.25, 0.18, 0.12];
const NO_LOAD: [f64; HARMONICS] = [1.0, 0.45, 0.22, 0.12, 0.06, 0.03, 0.015, 0.008];
/// The shift's dip: how deep, how long in and out, s.
const SHIFT_DIP: f64 = 0.45;
const SHIFT_DOWN: f64 = 0.025;
const SHIFT_UP: f64 = 0.07;

/// One car's engine.
#[derive(Debug, Clone)]
pub struct EngineVoice {
    firing: Rotor,
    half_order: Rotor,
    rpm: Smoothed,
    load: Smoothed,
    pitch: Smoothed,
    noise: Noise,
    intake: Svf,
    since_shift: f64,
    /// Samples until the intake filter and the harmonics' levels follow the rpm again.
    retune: u32,
    /// The harmonics' levels (normalised), worked out every [`RETUNE`] samples.
    levels: [f64; HARMONICS],
}

impl EngineVoice {
    /// An engine idling at `rpm`; `seed` makes its intake noise its own.
    pub fn new(rpm: f64, seed: u64) -> Self {
        EngineVoice {
            firing: Rotor::new(rpm / 20.0),
            half_order: Rotor::new(rpm / 40.0),
            rpm: Smoothed::new(rpm, 0.012),
            load: Smoothed::new(0.0, 0.03),
            pitch: Smoothed::new(1.0, 0.05),
            noise: Noise::new(seed),
            intake: Svf::new(2.5 * rpm / 20.0, 1.2),
            since_shift: f64::INFINITY,
            retune: 0,
            levels: [0.0; HARMONICS],
        }
    }

    /// The physics' engine speed, rpm, and the throttle (the load), 0..1.
    pub fn set(&mut self, rpm: f64, throttle: f64) {
        self.rpm.target = if rpm.is_finite() {
            rpm.clamp(300.0, 12_000.0)
        } else {
            800.0
        };
        self.load.target = if throttle.is_finite() {
            throttle.clamp(0.0, 1.0)
        } else {
            0.0
        };
    }

    /// A Doppler factor on the pitch (1: none).
    pub fn set_pitch(&mut self, factor: f64) {
        self.pitch.target = factor.clamp(0.5, 2.0);
    }

    /// The gearbox shifted: the load dips for a moment.
    pub fn shift(&mut self) {
        self.since_shift = 0.0;
    }

    /// The firing frequency now, Hz (after the glide and the Doppler factor).
    pub fn frequency(&self) -> f64 {
        self.rpm.value / 20.0 * self.pitch.value
    }

    /// The next sample, about −1..1.
    #[inline]
    pub fn sample(&mut self) -> f64 {
        let rpm = self.rpm.next();
        let load = self.load.next();
        let pitch = self.pitch.next();
        let f0 = rpm / 20.0 * pitch;
        self.since_shift += crate::dsp::DT;
        let dip = shift_dip(self.since_shift);
        let load = load * (1.0 - dip);
        if self.retune == 0 {
            self.intake
                .tune((2.5 * f0).min(0.8 * ENGINE_BANDWIDTH), 1.2);
            self.levels = harmonic_levels(f0, load);
            self.firing.tune(f0);
            self.half_order.tune(0.5 * f0);
            self.retune = RETUNE;
        }
        self.retune -= 1;
        // The harmonics by angle addition from one sine and cosine.
        let (s1, c1) = self.firing.tick();
        let (mut s, mut c) = (s1, c1);
        let mut tone = 0.0;
        for level in self.levels {
            tone += level * s;
            (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
        }
        // A boxer's half order, a little stronger off the throttle.
        let burble = 0.14 * (1.2 - 0.5 * load) * self.half_order.tick().0;
        // Intake noise in a band around 2.5× the firing frequency, with the throttle.
        let hiss = self.intake.tick(self.noise.next()).band * (0.05 + 0.25 * load);
        let loudness = 0.45 + 0.55 * load;
        (tone + burble + hiss) * loudness * 0.7
    }
}

/// The harmonics' levels at a firing frequency and load: between the no-load and full-load
/// spectra, each faded out over the 600 Hz below the band's edge, normalised so they never sum
/// past 1.
fn harmonic_levels(f0: f64, load: f64) -> [f64; HARMONICS] {
    let mut levels = [0.0; HARMONICS];
    let mut sum = 0.0;
    for (k, level) in levels.iter_mut().enumerate() {
        let f = f0 * (k + 1) as f64;
        let fade = ((ENGINE_BANDWIDTH - f) / 600.0).clamp(0.0, 1.0);
        *level = (NO_LOAD[k] + (FULL_LOAD[k] - NO_LOAD[k]) * load) * fade;
        sum += *level;
    }
    let norm = 1.0 / sum.max(1.0);
    levels.map(|l| l * norm)
}

/// How far the load dips `t` seconds after a shift: smoothly down, then smoothly back.
fn shift_dip(t: f64) -> f64 {
    let smooth = |x: f64| {
        let x = x.clamp(0.0, 1.0);
        x * x * (3.0 - 2.0 * x)
    };
    if t < SHIFT_DOWN {
        SHIFT_DIP * smooth(t / SHIFT_DOWN)
    } else {
        SHIFT_DIP * (1.0 - smooth((t - SHIFT_DOWN) / SHIFT_UP))
    }
}
