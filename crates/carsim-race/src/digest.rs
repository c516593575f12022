//! The state digest of a race: every car's position, heading and speed at every step folded
//! into 64 bits, so equal digests mean bit-identical runs (the golden test checks it).
//!
//! Word by word, one rotate, xor and multiply each (the Fx hash of rustc): the digest sees five
//! words per car and step, and FNV-1a's byte-wise loop was 5 % of a race's time. Any change of
//! any word changes the digest (each round is a bijection of the running value).

use serde::{Deserialize, Serialize};

const SEED: u64 = 0xCBF2_9CE4_8422_2325;
const K: u64 = 0x517C_C1B7_2722_0A95;

/// A running digest of floats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct StateDigest(u64);

impl StateDigest {
    pub(crate) fn new() -> Self {
        StateDigest(SEED)
    }

    /// Folds in the bits of a float.
    #[inline]
    pub(crate) fn add(&mut self, value: f64) {
        self.0 = (self.0.rotate_left(5) ^ value.to_bits()).wrapping_mul(K);
    }

    pub(crate) fn finish(&self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn any_single_bit_changes_the_digest() {
        let values = [1.0, -2.5, 1e-300, 7.25, 0.0];
        let digest = |vs: &[f64]| {
            let mut d = StateDigest::new();
            vs.iter().for_each(|&v| d.add(v));
            d.finish()
        };
        let reference = digest(&values);
        for k in 0..values.len() {
            for bit in 0..64 {
                let mut changed = values;
                changed[k] = f64::from_bits(changed[k].to_bits() ^ (1 << bit));
                assert_ne!(digest(&changed), reference, "value {k}, bit {bit}");
            }
        }
    }
}
