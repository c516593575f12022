//! FNV-1a, 64 bits: the digest of simulated states and the content hash of track and car files.
//!
//! Written out rather than taken from a crate because its output is part of carsim's
//! determinism contract (golden digests, recordings' file hashes): it must never change.

/// An FNV-1a 64-bit hasher.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Fnv1a64(u64);

impl Default for Fnv1a64 {
    fn default() -> Self {
        Fnv1a64::new()
    }
}

impl Fnv1a64 {
    /// The hasher before any input (the FNV offset basis).
    pub const fn new() -> Self {
        Fnv1a64(0xCBF2_9CE4_8422_2325)
    }

    /// Hashes bytes.
    pub fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01B3);
        }
    }

    /// Hashes a 64-bit word, little-endian.
    pub fn word(&mut self, word: u64) {
        self.bytes(&word.to_le_bytes());
    }

    /// Hashes the bits of a float.
    pub fn float(&mut self, value: f64) {
        self.word(value.to_bits());
    }

    /// The hash so far.
    pub fn finish(&self) -> u64 {
        self.0
    }

    /// The hash of some bytes, as 16 hex digits.
    pub fn hex_of(bytes: &[u8]) -> String {
        let mut h = Fnv1a64::new();
        h.bytes(bytes);
        format!("{:016x}", h.finish())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_published_test_vectors() {
        // From the FNV reference (Fowler, Noll, Vo): FNV-1a 64 of "" and of "a" and "foobar".
        assert_eq!(Fnv1a64::hex_of(b""), "cbf29ce484222325");
        assert_eq!(Fnv1a64::hex_of(b"a"), "af63dc4c8601ec8c");
        assert_eq!(Fnv1a64::hex_of(b"foobar"), "85944171f73967e8");
    }
}
