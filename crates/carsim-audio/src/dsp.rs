//! The building blocks: phase accumulators, smoothed parameters, filters, noise and envelopes.
//! Everything is f64 and deterministic (the sines are carsim's own, the noise a seeded
//! xorshift), so an offline render gives the same samples on every machine.

use carsim_core::math;

/// The sample rate of everything carsim synthesises, Hz.
pub const SAMPLE_RATE: u32 = 48_000;
/// 1 / SAMPLE_RATE, s.
pub(crate) const DT: f64 = 1.0 / SAMPLE_RATE as f64;
const TAU: f64 = std::f64::consts::TAU;

/// A phase in turns (0..1), advanced by a frequency each sample: the frequency may change
/// from sample to sample without a jump in the waveform.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Phase(f64);

impl Phase {
    /// Advances by `frequency` Hz for one sample and returns the phase before, in turns.
    #[inline]
    pub(crate) fn tick(&mut self, frequency: f64) -> f64 {
        let now = self.0;
        // Frequencies are positive and far below the sample rate: at most one wrap a sample
        // (and `floor` is a library call on baseline x86-64).
        self.0 += frequency * DT;
        if self.0 >= 1.0 {
            self.0 -= 1.0;
        }
        now
    }
}

/// A tone's phase as a unit complex number, turned by a fixed step each sample: a sine and a
/// cosine per sample for two multiplications. The step follows the frequency when it is
/// retuned (every [`RETUNE`] samples for a gliding tone), and the rotor is brought back to
/// unit length then, so rounding never builds up.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rotor {
    cos: f64,
    sin: f64,
    step_cos: f64,
    step_sin: f64,
}

impl Rotor {
    /// At phase 0, turning at `frequency` Hz.
    pub(crate) fn new(frequency: f64) -> Self {
        let mut rotor = Rotor {
            cos: 1.0,
            sin: 0.0,
            step_cos: 1.0,
            step_sin: 0.0,
        };
        rotor.tune(frequency);
        rotor
    }

    /// Turns at `frequency` Hz from now on.
    pub(crate) fn tune(&mut self, frequency: f64) {
        let (s, c) = math::sin_cos(TAU * frequency * DT);
        self.step_sin = s;
        self.step_cos = c;
        let norm = 1.0 / (self.cos * self.cos + self.sin * self.sin).sqrt();
        self.cos *= norm;
        self.sin *= norm;
    }

    /// The (sine, cosine) now, then one sample on.
    #[inline]
    pub(crate) fn tick(&mut self) -> (f64, f64) {
        let now = (self.sin, self.cos);
        let (c, s) = (self.cos, self.sin);
        self.cos = c * self.step_cos - s * self.step_sin;
        self.sin = s * self.step_cos + c * self.step_sin;
        now
    }
}

/// sin of a phase in turns.
#[inline]
pub(crate) fn sine(turns: f64) -> f64 {
    math::sin(TAU * turns)
}

/// A parameter that follows its target with a time constant, so a value set 100 times a
/// second glides at 48 000 samples a second instead of stepping (a step is a click).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Smoothed {
    pub(crate) value: f64,
    pub(crate) target: f64,
    rate: f64,
}

impl Smoothed {
    /// A value starting at `value`, reaching 63 % of a change in `seconds`.
    pub(crate) fn new(value: f64, seconds: f64) -> Self {
        Smoothed {
            value,
            target: value,
            rate: 1.0 - math::exp(-DT / seconds.max(DT)),
        }
    }

    /// One sample closer to the target (and on it once within a billionth, so a volume
    /// turned to zero is silence).
    #[inline]
    pub(crate) fn next(&mut self) -> f64 {
        let gap = self.target - self.value;
        self.value = if gap.abs() < 1e-9 {
            self.target
        } else {
            self.value + gap * self.rate
        };
        self.value
    }
}

/// A state-variable filter (Chamberlin, in Simper's stable form): low- and band-pass outputs
/// from one update. Its coefficients are worked out when the tuning changes ([`Svf::tune`]),
/// not every sample: the tangent they need was a third of the mix's time.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Svf {
    ic1: f64,
    ic2: f64,
    a1: f64,
    a2: f64,
    a3: f64,
}

/// The outputs of one filter update.
pub(crate) struct SvfOut {
    pub(crate) low: f64,
    pub(crate) band: f64,
}

impl Svf {
    /// A filter at `cutoff` Hz with quality `q`, at rest.
    pub(crate) fn new(cutoff: f64, q: f64) -> Self {
        let mut filter = Svf {
            ic1: 0.0,
            ic2: 0.0,
            a1: 0.0,
            a2: 0.0,
            a3: 0.0,
        };
        filter.tune(cutoff, q);
        filter
    }

    /// Retunes to `cutoff` Hz and quality `q` (the state is kept, so nothing jumps).
    pub(crate) fn tune(&mut self, cutoff: f64, q: f64) {
        let g = math::tan(std::f64::consts::PI * (cutoff * DT).clamp(1e-5, 0.45));
        let k = 1.0 / q;
        self.a1 = 1.0 / (1.0 + g * (g + k));
        self.a2 = g * self.a1;
        self.a3 = g * self.a2;
    }

    /// Filters one sample.
    #[inline]
    pub(crate) fn tick(&mut self, input: f64) -> SvfOut {
        let v3 = input - self.ic2;
        let v1 = self.a1 * self.ic1 + self.a2 * v3;
        let v2 = self.ic2 + self.a2 * self.ic1 + self.a3 * v3;
        self.ic1 = 2.0 * v1 - self.ic1;
        self.ic2 = 2.0 * v2 - self.ic2;
        SvfOut { low: v2, band: v1 }
    }
}

/// Samples between retunings of a filter whose cutoff moves (an engine's intake, a squeal's
/// wobble): 0.67 ms, far quicker than the movement.
pub(crate) const RETUNE: u32 = 32;

/// An exponential decay `e^(−t/τ)` kept by one multiplication a sample.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Decay {
    value: f64,
    factor: f64,
}

impl Decay {
    /// Starting at 1, falling with the time constant `seconds`.
    pub(crate) fn new(seconds: f64) -> Self {
        Decay {
            value: 1.0,
            factor: math::exp(-DT / seconds.max(DT)),
        }
    }

    /// The value now, then one sample on.
    #[inline]
    pub(crate) fn next(&mut self) -> f64 {
        let now = self.value;
        self.value *= self.factor;
        now
    }
}

/// A one-pole low-pass: cheap smoothing of noise and of a saw's edge.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct OnePole(f64);

impl OnePole {
    #[inline]
    pub(crate) fn tick(&mut self, input: f64, coefficient: f64) -> f64 {
        self.0 += (input - self.0) * coefficient;
        self.0
    }
}

/// The one-pole coefficient for a cutoff, Hz.
pub(crate) fn one_pole(cutoff: f64) -> f64 {
    1.0 - math::exp(-TAU * cutoff * DT)
}

/// White noise in [−1, 1) from a seeded xorshift: the same seed, the same noise.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Noise(u64);

impl Noise {
    pub(crate) fn new(seed: u64) -> Self {
        Noise(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    #[inline]
    pub(crate) fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// An attack-decay-sustain-release envelope, s and level.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct Adsr {
    /// Rise to full level, s.
    pub attack: f64,
    /// Fall to the sustain level, s.
    pub decay: f64,
    /// Level held while the note is on, 0..1.
    pub sustain: f64,
    /// Fall to silence after the note ends, s.
    pub release: f64,
}

impl Adsr {
    /// The level `t` seconds after the note began, for a note `length` seconds long. Linear
    /// segments, so the level is continuous: a note never starts or ends with a jump.
    pub(crate) fn level(&self, t: f64, length: f64) -> f64 {
        let attack = self.attack.max(0.001);
        let held = |t: f64| {
            if t < attack {
                t / attack
            } else if t < attack + self.decay {
                1.0 - (1.0 - self.sustain) * (t - attack) / self.decay.max(1e-9)
            } else {
                self.sustain
            }
        };
        if t < length {
            held(t)
        } else {
            let release = self.release.max(0.001);
            (held(length) * (1.0 - (t - length) / release)).max(0.0)
        }
    }

    /// How long a note of `length` seconds sounds, release included, s.
    pub(crate) fn duration(&self, length: f64) -> f64 {
        length + self.release.max(0.001)
    }
}

/// Equal-power stereo gains for a pan in −1 (left) … 1 (right).
pub(crate) fn pan(position: f64) -> (f64, f64) {
    let angle = (position.clamp(-1.0, 1.0) + 1.0) * std::f64::consts::FRAC_PI_4;
    let (s, c) = math::sin_cos(angle);
    (c, s)
}
