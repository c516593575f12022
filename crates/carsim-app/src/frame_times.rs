//! The distribution of frame times while racing, for `play --report`: a mean hides the
//! stutters a player feels, the 95th and 99th percentiles show them.

use std::time::Duration;

/// The width of a bin, ms: finer than any frame-time difference a player notices.
const BIN_MS: f64 = 0.1;
/// The bins cover 0 to 2 s; longer frames (a window dragged, a machine asleep) count in the
/// last one, so the memory stays fixed (80 KB) however long the game runs.
const BINS: usize = 20_000;

/// Frame times counted into 0.1 ms bins.
#[derive(Debug, Clone)]
pub(crate) struct FrameTimes {
    bins: Vec<u32>,
    count: u64,
    longest: Duration,
}

/// How long the frames took, ms (each figure to 0.1 ms, rounded up).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FrameTimeSummary {
    /// Half the frames took at most this long.
    pub median_ms: f64,
    /// 95 % of the frames took at most this long.
    pub p95_ms: f64,
    /// 99 % of the frames took at most this long.
    pub p99_ms: f64,
    /// The longest frame.
    pub longest_ms: f64,
}

impl FrameTimes {
    pub(crate) fn new() -> Self {
        FrameTimes {
            bins: vec![0; BINS],
            count: 0,
            longest: Duration::ZERO,
        }
    }

    /// Counts one frame that took `elapsed`.
    pub(crate) fn add(&mut self, elapsed: Duration) {
        let bin = ((elapsed.as_secs_f64() * 1e3 / BIN_MS) as usize).min(BINS - 1);
        self.bins[bin] = self.bins[bin].saturating_add(1);
        self.count += 1;
        self.longest = self.longest.max(elapsed);
    }

    /// The time within which `share` (0..1) of the frames were drawn: the nearest rank.
    fn percentile(&self, share: f64) -> f64 {
        let rank = ((share * self.count as f64).ceil() as u64).max(1);
        let mut seen = 0u64;
        for (k, &n) in self.bins.iter().enumerate() {
            seen += u64::from(n);
            if seen >= rank {
                return (k + 1) as f64 * BIN_MS;
            }
        }
        BINS as f64 * BIN_MS
    }

    /// The summary, or `None` before any frame.
    pub(crate) fn summary(&self) -> Option<FrameTimeSummary> {
        (self.count > 0).then(|| FrameTimeSummary {
            median_ms: self.percentile(0.5),
            p95_ms: self.percentile(0.95),
            p99_ms: self.percentile(0.99),
            longest_ms: self.longest.as_secs_f64() * 1e3,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_percentiles_are_the_nearest_ranks_of_the_frames() {
        let mut times = FrameTimes::new();
        assert_eq!(times.summary(), None);
        // 90 frames of 20 ms, 9 of 40 ms and one of 100 ms: ranks 50, 95 and 99 of 100.
        let ms = |m: u64| Duration::from_micros(m * 1000 + 50);
        for _ in 0..90 {
            times.add(ms(20));
        }
        for _ in 0..9 {
            times.add(ms(40));
        }
        times.add(ms(100));
        let s = times.summary().unwrap();
        let near = |a: f64, b: f64| (a - b).abs() < 1e-9;
        assert!(
            near(s.median_ms, 20.1) && near(s.p95_ms, 40.1) && near(s.p99_ms, 40.1),
            "{s:?}"
        );
        assert!(near(s.longest_ms, 100.05), "{s:?}");
        // Ten more slow frames move the 95th and 99th percentiles, not the median.
        for _ in 0..10 {
            times.add(ms(100));
        }
        let s = times.summary().unwrap();
        assert!(
            near(s.median_ms, 20.1) && near(s.p95_ms, 100.1) && near(s.p99_ms, 100.1),
            "{s:?}"
        );
        // A frame past the last bin counts in it; the longest says how long it was.
        times.add(Duration::from_secs(5));
        assert!(near(times.summary().unwrap().longest_ms, 5000.0));
    }
}
