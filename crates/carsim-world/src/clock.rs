//! A fixed-step clock for real-time callers: the physics advances in steps of one size whatever
//! the frame rate, and a renderer draws the poses interpolated between the last two steps.
//!
//! Time is kept in whole nanoseconds, so the number of steps run after any sequence of frames is
//! exactly ⌊total time / step⌋ (floating-point accumulators drift by a step now and then), and a
//! long frame (a window dragged, a breakpoint) runs at most a bounded number of steps: the rest
//! of that frame's time is dropped rather than caught up later, so a slow frame never spirals
//! into slower ones.

use std::time::Duration;

/// What a frame should do: run `steps` physics steps, then draw at `alpha` of the way from the
/// second-to-last step to the last.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// Physics steps to run now.
    pub steps: u32,
    /// Interpolation factor for drawing, in [0, 1).
    pub alpha: f64,
    /// Time dropped this frame because it would have needed more than the maximum number of
    /// steps.
    pub dropped: Duration,
}

/// An accumulator of elapsed time that releases it in fixed steps.
#[derive(Debug, Clone, PartialEq)]
pub struct FixedStep {
    step_ns: u64,
    max_steps: u32,
    pending_ns: u64,
    total_steps: u64,
}

/// Why a fixed step could not be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("a fixed step of {step_s} s is impossible: it must be a finite time of at least 1 µs")]
pub struct StepError {
    /// The step asked for, s.
    pub step_s: f64,
}

impl FixedStep {
    /// A clock of steps of `step_s` seconds (rounded to the nanosecond) that runs at most
    /// `max_steps_per_frame` steps for one frame.
    ///
    /// # Errors
    /// A step that is not finite, or shorter than a microsecond, is refused.
    pub fn new(step_s: f64, max_steps_per_frame: u32) -> Result<Self, StepError> {
        if !(step_s.is_finite() && (1e-6..=3600.0).contains(&step_s)) {
            return Err(StepError { step_s });
        }
        Ok(FixedStep {
            step_ns: (step_s * 1e9).round() as u64,
            max_steps: max_steps_per_frame.max(1),
            pending_ns: 0,
            total_steps: 0,
        })
    }

    /// The step, s.
    pub fn step(&self) -> f64 {
        self.step_ns as f64 * 1e-9
    }

    /// Steps released so far.
    pub fn total_steps(&self) -> u64 {
        self.total_steps
    }

    /// Adds a frame's elapsed time and says how many steps to run and how to interpolate.
    pub fn advance(&mut self, elapsed: Duration) -> Tick {
        let elapsed = u64::try_from(elapsed.as_nanos()).unwrap_or(u64::MAX);
        self.pending_ns = self.pending_ns.saturating_add(elapsed);
        let due = self.pending_ns / self.step_ns;
        let steps = due.min(u64::from(self.max_steps));
        self.pending_ns -= steps * self.step_ns;
        let mut dropped = Duration::ZERO;
        if due > steps {
            // Keep the fraction of a step, drop the whole steps that did not fit.
            let keep = self.pending_ns % self.step_ns;
            dropped = Duration::from_nanos(self.pending_ns - keep);
            self.pending_ns = keep;
        }
        self.total_steps += steps;
        Tick {
            steps: steps as u32,
            alpha: self.pending_ns as f64 / self.step_ns as f64,
            dropped,
        }
    }

    /// Forgets the time not yet released (after a pause, so the game does not jump ahead).
    pub fn reset(&mut self) {
        self.pending_ns = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_equal_the_whole_steps_in_the_total_time() {
        let mut clock = FixedStep::new(0.01, 1000).unwrap();
        // A deterministic spread of frame times from 0.1 ms to 40 ms.
        let mut x: u64 = 12345;
        let mut total = 0u64;
        let mut steps = 0u64;
        for _ in 0..10_000 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let ns = 100_000 + (x >> 33) % 40_000_000;
            total += ns;
            let tick = clock.advance(Duration::from_nanos(ns));
            assert!((0.0..1.0).contains(&tick.alpha));
            assert_eq!(tick.dropped, Duration::ZERO);
            steps += u64::from(tick.steps);
            assert_eq!(steps, total / 10_000_000);
        }
        assert_eq!(clock.total_steps(), steps);
    }

    #[test]
    fn a_long_frame_runs_a_bounded_number_of_steps_and_drops_the_rest() {
        let mut clock = FixedStep::new(0.01, 5).unwrap();
        let tick = clock.advance(Duration::from_millis(2_003));
        assert_eq!(tick.steps, 5);
        assert_eq!(tick.dropped, Duration::from_millis(1_950));
        assert!((tick.alpha - 0.3).abs() < 1e-9);
        // The next ordinary frame is ordinary: nothing was carried over.
        assert_eq!(clock.advance(Duration::from_millis(8)).steps, 1);
    }

    #[test]
    fn impossible_steps_are_refused() {
        for s in [0.0, -0.01, f64::NAN, f64::INFINITY, 1e-9] {
            assert!(FixedStep::new(s, 4).is_err(), "{s}");
        }
    }
}
