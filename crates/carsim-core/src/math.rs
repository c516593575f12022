//! The transcendental functions of the physics, the same to the last bit on every platform.
//!
//! The platform's `sin`, `atan2`, `exp`… come from its C library (or from LLVM's intrinsics),
//! and C libraries differ in the last bit: a replay recorded on one machine would drift on
//! another. Everything on the step path of carsim-core, carsim-world and carsim-race calls these
//! functions instead (clippy's `disallowed-methods` in `clippy.toml` refuses the `f64` methods
//! there).
//!
//! * [`sin_cos`] (and [`sin`], [`cos`]) are fdlibm's kernels with a two-constant reduction by
//!   π/2, written out here because the car calls them several times a step: accurate to about
//!   one ulp and about twice as fast as the library call for the angles a car sees.
//! * The rest are the `libm` crate's: the Rust port of musl's libm (itself fdlibm's lineage), in
//!   pure Rust with no platform code, so it gives the same bits on every target. It is what
//!   `compiler-builtins` ships and what rapier's `enhanced-determinism` feature (which carsim
//!   turns on) uses inside parry and glam, so the whole step path uses one implementation.
//! * `sqrt`, `abs`, `floor`, `rem_euclid` and the arithmetic operators are exactly rounded by
//!   IEEE 754 and need nothing; `powi` is not (LLVM may reorder its multiplications), so the
//!   step path multiplies instead.
//!
//! The kernel coefficients are from fdlibm: "Copyright (C) 1993 by Sun Microsystems, Inc.
//! All rights reserved. Developed at SunSoft, a Sun Microsystems, Inc. business. Permission to
//! use, copy, modify, and distribute this software is freely granted, provided that this notice
//! is preserved."

// The coefficients are fdlibm's, digit for digit, so they can be checked against the source.
#![allow(clippy::excessive_precision)]

const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;

const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// 2/π.
const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
/// The first 33 bits of π/2 (so k·PIO2_HI is exact for small k), and the rest.
const PIO2_HI: f64 = 1.570_796_326_734_125_614_17;
const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11;

/// sin on [−π/4, π/4].
#[inline(always)]
fn kernel_sin(x: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    x + z * x * (S1 + z * r)
}

/// cos on [−π/4, π/4].
#[inline(always)]
fn kernel_cos(x: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_minus_hz = 1.0 - hz;
    one_minus_hz + (((1.0 - one_minus_hz) - hz) + z * r)
}

/// `(sin x, cos x)`, accurate to about an ulp. Beyond |x| = 1e6 (or for a non-finite x) the
/// two-constant reduction loses precision, and libm's full reduction is used.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() > 1e6 {
        return (libm::sin(x), libm::cos(x));
    }
    // Round to the nearest integer by the add-and-subtract trick: `f64::round` is a library
    // call on baseline x86-64, which has no rounding instruction.
    const TO_INT: f64 = 1.5 / f64::EPSILON;
    let k = (x * INV_PIO2 + TO_INT) - TO_INT;
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let (s, c) = (kernel_sin(r), kernel_cos(r));
    match (k as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// sin x (see [`sin_cos`]).
#[inline]
pub fn sin(x: f64) -> f64 {
    sin_cos(x).0
}

/// cos x (see [`sin_cos`]).
#[inline]
pub fn cos(x: f64) -> f64 {
    sin_cos(x).1
}

/// tan x.
#[inline]
pub fn tan(x: f64) -> f64 {
    libm::tan(x)
}

/// atan x, in [−π/2, π/2].
#[inline]
pub fn atan(x: f64) -> f64 {
    libm::atan(x)
}

/// tanh x.
#[inline]
pub fn tanh(x: f64) -> f64 {
    libm::tanh(x)
}

/// The angle of the point (x, y) from the +x axis, in [−π, π] (`y.atan2(x)`).
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// asin x, in [−π/2, π/2].
#[inline]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}

/// acos x, in [0, π].
#[inline]
pub fn acos(x: f64) -> f64 {
    libm::acos(x)
}

/// eˣ.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// The natural logarithm of x.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// xʸ.
#[inline]
pub fn powf(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::disallowed_methods)] // the platform's functions are the reference here
    fn agrees_with_the_platform_to_an_ulp_or_two() {
        let mut worst: f64 = 0.0;
        for i in -200_000..=200_000 {
            let x = i as f64 * 1.7e-5 * std::f64::consts::PI;
            let (s, c) = sin_cos(x);
            let (rs, rc) = x.sin_cos();
            worst = worst.max((s - rs).abs()).max((c - rc).abs());
        }
        assert!(worst < 3e-16, "largest difference {worst:e}");
        for x in [0.0, 1e-300, -0.5, 3.0, 1e5, 123_456.789] {
            let (s, c) = sin_cos(x);
            assert!(
                (s - x.sin()).abs() < 1e-15 && (c - x.cos()).abs() < 1e-15,
                "{x}"
            );
        }
        assert!(sin_cos(f64::NAN).0.is_nan());
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(1e7), (libm::sin(1e7), libm::cos(1e7)));
    }

    #[test]
    fn known_values_hold_to_the_last_bit() {
        // Values whose correctly rounded results are known exactly.
        assert_eq!(atan2(1.0, 1.0), std::f64::consts::FRAC_PI_4);
        assert_eq!(atan2(0.0, -1.0), std::f64::consts::PI);
        assert_eq!(atan(1.0), std::f64::consts::FRAC_PI_4);
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(ln(1.0), 0.0);
        assert_eq!(powf(2.0, 10.0), 1024.0);
        assert_eq!(tan(0.0), 0.0);
        assert_eq!(acos(1.0), 0.0);
        assert_eq!(asin(1.0), std::f64::consts::FRAC_PI_2);
    }

    #[test]
    #[allow(clippy::disallowed_methods)] // the platform's functions are the reference here
    fn each_wrapper_computes_its_own_function() {
        let close = |a: f64, b: f64| (a - b).abs() <= 2.0 * f64::EPSILON * b.abs().max(1.0);
        for i in -50..=50 {
            let x = i as f64 * 0.037;
            assert!(close(sin(x), x.sin()) && close(cos(x), x.cos()), "{x}");
            assert!(close(tan(x), x.tan()) && close(atan(x), x.atan()), "{x}");
            assert!(close(atan2(x, 0.7), x.atan2(0.7)), "{x}");
            assert!(close(asin(x * 0.5), (x * 0.5).asin()), "{x}");
            assert!(close(acos(x * 0.5), (x * 0.5).acos()), "{x}");
            assert!(
                close(exp(x), x.exp()) && close(powf(1.5, x), 1.5f64.powf(x)),
                "{x}"
            );
            assert!(close(ln(x.abs() + 0.1), (x.abs() + 0.1).ln()), "{x}");
        }
    }
}
