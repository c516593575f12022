//! The race's only source of randomness: SplitMix64, seeded by the user.
//!
//! Written out here rather than taken from a crate because its output is part of carsim's
//! determinism contract: a seed must give the same race in every future version, and a
//! dependency's generator may change between releases.

/// SplitMix64 (Steele, Lea, Flood 2014).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform number in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// An independent generator for a sub-task (one per car, say).
    pub fn fork(&mut self) -> SplitMix64 {
        SplitMix64(self.next_u64())
    }

    /// The generator of stream `k` of a seed: the `k+1`-th fork of `SplitMix64::new(seed)`.
    /// A race gives each grid slot its own stream, so what drives one car (an autopilot, a
    /// script, a person) never changes the randomness of another.
    pub fn stream(seed: u64, k: u64) -> SplitMix64 {
        let mut root = SplitMix64::new(seed);
        for _ in 0..k {
            root.next_u64();
        }
        root.fork()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_reference_sequence() {
        // First outputs of SplitMix64 seeded with 0, from the reference implementation.
        let mut rng = SplitMix64::new(0);
        assert_eq!(rng.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(rng.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(rng.next_u64(), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn streams_are_the_successive_forks() {
        let mut root = SplitMix64::new(42);
        for k in 0..5 {
            assert_eq!(SplitMix64::stream(42, k), root.fork());
        }
    }
}
