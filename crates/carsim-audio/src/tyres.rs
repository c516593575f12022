//! Tyre squeal: noise through two narrow resonances around 1.4 and 2.3 kHz with a slow
//! wobble, louder with the car's sideways slip and with wheelspin. Band-limited below
//! [`TYRE_BANDWIDTH`].

use crate::dsp::{Noise, Phase, RETUNE, Smoothed, Svf, sine};

/// The highest frequency of the squeal, Hz.
pub const TYRE_BANDWIDTH: f64 = 3_000.0;
/// Sideways slip at which the squeal starts and at which it is loudest, m/s.
const SLIP_QUIET: f64 = 0.4;
const SLIP_LOUD: f64 = 4.0;

/// How hard the tyres squeal for a sideways slip (m/s) and wheelspin, 0..1: nothing below
/// 0.4 m/s, rising smoothly to full at 4 m/s; wheelspin alone gives 0.35.
pub fn squeal_level(lateral_slip: f64, wheelspin: bool) -> f64 {
    let x = ((lateral_slip.abs() - SLIP_QUIET) / (SLIP_LOUD - SLIP_QUIET)).clamp(0.0, 1.0);
    let slide = x * x * (3.0 - 2.0 * x);
    slide.max(if wheelspin { 0.35 } else { 0.0 })
}

/// One car's tyres.
#[derive(Debug, Clone)]
pub struct TyreVoice {
    level: Smoothed,
    noise: Noise,
    low: Svf,
    high: Svf,
    wobble: Phase,
    retune: u32,
}

impl TyreVoice {
    /// Quiet tyres; `seed` makes the noise their own.
    pub fn new(seed: u64) -> Self {
        TyreVoice {
            level: Smoothed::new(0.0, 0.04),
            noise: Noise::new(seed),
            low: Svf::new(1400.0, 14.0),
            high: Svf::new(2300.0, 11.0),
            wobble: Phase::default(),
            retune: 0,
        }
    }

    /// The squeal's level, 0..1 (see [`squeal_level`]).
    pub fn set(&mut self, level: f64) {
        self.level.target = if level.is_finite() {
            level.clamp(0.0, 1.0)
        } else {
            0.0
        };
    }

    /// The next sample.
    #[inline]
    pub fn sample(&mut self) -> f64 {
        let level = self.level.next();
        let wobble = self.wobble.tick(5.3);
        if self.retune == 0 {
            let bend = 60.0 * sine(wobble);
            self.low.tune(1400.0 + bend, 14.0);
            self.high.tune(2300.0 - bend, 11.0);
            self.retune = RETUNE;
        }
        self.retune -= 1;
        if level < 1e-5 {
            // Keep the filters running quietly, so the squeal starts without a jump.
            let n = self.noise.next() * 1e-3;
            self.low.tick(n);
            self.high.tick(n);
            return 0.0;
        }
        let n = self.noise.next();
        let a = self.low.tick(n).band;
        let b = self.high.tick(n).band;
        (a + 0.6 * b) * level * 0.45
    }
}
