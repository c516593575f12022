//! Crashes: an impact sound for each wall hit, in three intensities chosen by the speed into
//! the wall (as the seed does), each louder the harder the hit within its band.

use crate::dsp::{DT, Decay, Noise, OnePole, Phase, one_pole, sine};

/// The three crash sounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Intensity {
    /// A scrape or a tap, below 4 m/s into the wall: a dull thud.
    Light,
    /// 4 to 12 m/s: a crunch of body panels.
    Medium,
    /// Above 12 m/s: a smash, with the ring of bent metal.
    Heavy,
}

impl Intensity {
    /// The intensity of a hit at `impact_speed` m/s into the wall.
    pub fn of(impact_speed: f64) -> Self {
        if impact_speed < 4.0 {
            Intensity::Light
        } else if impact_speed < 12.0 {
            Intensity::Medium
        } else {
            Intensity::Heavy
        }
    }
}

/// Hits softer than this make no sound, m/s (a car sliding along a wall touches it every step).
pub const QUIETEST_HIT: f64 = 0.5;

/// One crash sounding.
#[derive(Debug, Clone)]
pub(crate) struct CrashVoice {
    t: f64,
    intensity: Intensity,
    gain: f64,
    noise: Noise,
    body: OnePole,
    thump: Phase,
    ring: [Phase; 3],
    /// The decays of the crunch, the thump, the thump's pitch and the ring.
    crunch_decay: Decay,
    thump_decay: Decay,
    sweep: Decay,
    ring_decay: Decay,
    smoothing: f64,
}

/// Length, noise decay, thump pitch and decay, and level of each intensity.
fn shape(intensity: Intensity) -> (f64, f64, f64, f64, f64) {
    match intensity {
        Intensity::Light => (0.35, 0.035, 85.0, 0.08, 0.35),
        Intensity::Medium => (0.8, 0.09, 62.0, 0.16, 0.7),
        Intensity::Heavy => (1.6, 0.2, 48.0, 0.3, 1.0),
    }
}

impl CrashVoice {
    pub(crate) fn new(impact_speed: f64, seed: u64) -> Self {
        let intensity = Intensity::of(impact_speed);
        // Within a band, louder with the speed: from 60 % at its bottom to 100 % at its top.
        let (low, high) = match intensity {
            Intensity::Light => (QUIETEST_HIT, 4.0),
            Intensity::Medium => (4.0, 12.0),
            Intensity::Heavy => (12.0, 30.0),
        };
        let within = ((impact_speed - low) / (high - low)).clamp(0.0, 1.0);
        let (_, noise_decay, _, thump_decay, _) = shape(intensity);
        CrashVoice {
            t: 0.0,
            intensity,
            gain: 0.6 + 0.4 * within,
            noise: Noise::new(seed),
            body: OnePole::default(),
            thump: Phase::default(),
            ring: [Phase::default(); 3],
            crunch_decay: Decay::new(noise_decay),
            thump_decay: Decay::new(thump_decay),
            sweep: Decay::new(0.02),
            ring_decay: Decay::new(0.5),
            smoothing: one_pole(2_500.0),
        }
    }

    pub(crate) fn finished(&self) -> bool {
        self.t >= shape(self.intensity).0
    }

    pub(crate) fn sample(&mut self) -> f64 {
        let (length, _, thump_hz, _, level) = shape(self.intensity);
        let t = self.t;
        self.t += DT;
        if t >= length {
            return 0.0;
        }
        // A 2 ms rise, so the sound does not start with a jump.
        let attack = (t / 0.002).min(1.0);
        // Fade to silence over the last fifth, whatever the decays say.
        let tail = ((length - t) / (0.2 * length)).min(1.0);
        let crunch = self.body.tick(self.noise.next(), self.smoothing) * self.crunch_decay.next();
        // The thump falls in pitch as it decays.
        let thump_f = thump_hz * (1.0 + 1.5 * self.sweep.next());
        let thump = sine(self.thump.tick(thump_f)) * self.thump_decay.next();
        let ring = self.ring_decay.next();
        let mut out = 1.4 * crunch + 0.9 * thump;
        if self.intensity == Intensity::Heavy {
            // Bent metal: inharmonic partials that ring on.
            for (phase, (f, a)) in
                self.ring
                    .iter_mut()
                    .zip([(412.0, 0.12), (1033.0, 0.08), (1777.0, 0.05)])
            {
                out += a * sine(phase.tick(f)) * ring;
            }
        }
        out * level * self.gain * attack * tail
    }
}
