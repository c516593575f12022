//! Many environments stepped at once, on rayon's thread pool (`RAYON_NUM_THREADS` sets its
//! size), sharing one track's static data.

use rayon::prelude::*;

use crate::config::{EnvConfig, EnvError};
use crate::env::{Env, StepInfo};
use crate::observe::OBS_LEN;

/// One environment of the vector and what its last step gave.
struct Slot {
    env: Env,
    /// The episode ended in the last step: the next step resets instead (Gymnasium's
    /// "next step" autoreset).
    pending_reset: bool,
    seed: u64,
    reward: f64,
    terminated: bool,
    truncated: bool,
    info: StepInfo,
}

/// SplitMix64's output function: the next episode's seed from the last one.
fn next_seed(seed: u64) -> u64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// `n` environments of one set-up. Environment `i` of [`VecEnv::reset`]`(seed)` starts with
/// seed `seed + i`; an environment whose episode ended is reset by the following
/// [`VecEnv::step`] (which ignores its action and rewards 0) with a seed drawn from its
/// last, so a run is the same whatever the thread count.
pub struct VecEnv {
    slots: Vec<Slot>,
}

impl std::fmt::Debug for VecEnv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VecEnv")
            .field("envs", &self.slots.len())
            .finish()
    }
}

/// The most environments one [`VecEnv`] holds. Each is a whole race (its cars, drivers, timers
/// and observation buffers): about 30 KB once reset (29.9 KB on the oval with no opponents,
/// 28.9 KB on the hill with three, measured from the process's resident memory), so 65,536 of
/// them take about 2 GB; far more would exhaust a typical machine's memory before the first
/// step, and a mistaken `10**12` is refused at once instead of aborting the interpreter.
pub const MAX_ENVS: usize = 65_536;

impl VecEnv {
    /// `n` environments (at least one) of `config`.
    ///
    /// # Errors
    /// As [`Env::new`]; [`EnvError::Setting`] for `n` = 0.
    pub fn new(config: &EnvConfig, n: usize) -> Result<Self, EnvError> {
        if !(1..=MAX_ENVS).contains(&n) {
            return Err(EnvError::Setting {
                name: "num_envs",
                value: n as f64,
                expected: "1 to 65536",
            });
        }
        let slots = (0..n)
            .map(|i| {
                Ok(Slot {
                    env: Env::new(config.clone())?,
                    pending_reset: false,
                    seed: i as u64,
                    reward: 0.0,
                    terminated: false,
                    truncated: false,
                    info: StepInfo::default(),
                })
            })
            .collect::<Result<_, EnvError>>()?;
        Ok(VecEnv { slots })
    }

    /// The number of environments.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Never: a vector holds at least one environment.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// The environments.
    pub fn envs(&self) -> impl Iterator<Item = &Env> {
        self.slots.iter().map(|s| &s.env)
    }

    /// Resets every environment, the i-th with `seed + i`, and writes the observations
    /// (`len() × OBS_LEN`, row by row) into `obs`.
    ///
    /// # Errors
    /// [`EnvError::Shape`] when `obs` has the wrong length.
    pub fn reset(&mut self, seed: u64, obs: &mut [f32]) -> Result<(), EnvError> {
        self.check(obs.len(), OBS_LEN)?;
        let results: Vec<Result<(), EnvError>> = self
            .slots
            .par_iter_mut()
            .enumerate()
            .map(|(i, slot)| {
                slot.seed = seed.wrapping_add(i as u64);
                slot.env.reset(slot.seed)?;
                slot.pending_reset = false;
                slot.info = StepInfo::default();
                Ok(())
            })
            .collect();
        results.into_iter().collect::<Result<(), EnvError>>()?;
        for (slot, out) in self.slots.iter().zip(obs.chunks_exact_mut(OBS_LEN)) {
            out.copy_from_slice(slot.env.obs());
        }
        Ok(())
    }

    fn check(&self, got: usize, per_env: usize) -> Result<(), EnvError> {
        let expected = self.slots.len() * per_env;
        if got == expected {
            Ok(())
        } else {
            Err(EnvError::Shape {
                expected,
                envs: self.slots.len(),
                per_env,
                got,
            })
        }
    }

    /// One step of every environment: `actions` holds `len() × 3` values (steer, throttle,
    /// brake per environment); the observations, rewards and episode ends are written into the
    /// other slices (`len() × OBS_LEN`, and `len()` each).
    ///
    /// # Errors
    /// [`EnvError::Shape`] when a slice has the wrong length.
    pub fn step(
        &mut self,
        actions: &[f32],
        obs: &mut [f32],
        rewards: &mut [f64],
        terminated: &mut [bool],
        truncated: &mut [bool],
    ) -> Result<(), EnvError> {
        self.check(actions.len(), 3)?;
        self.check(obs.len(), OBS_LEN)?;
        for len in [rewards.len(), terminated.len(), truncated.len()] {
            self.check(len, 1)?;
        }
        self.slots
            .par_iter_mut()
            .zip(actions.par_chunks_exact(3))
            .for_each(|(slot, action)| {
                if slot.pending_reset {
                    slot.seed = next_seed(slot.seed);
                    // The set-up was accepted when the vector was made: a reset cannot fail.
                    let _ = slot.env.reset(slot.seed);
                    slot.pending_reset = false;
                    slot.reward = 0.0;
                    slot.terminated = false;
                    slot.truncated = false;
                    slot.info = StepInfo::default();
                    return;
                }
                let step = slot.env.step([action[0], action[1], action[2]]);
                slot.reward = step.reward;
                slot.terminated = step.terminated;
                slot.truncated = step.truncated;
                slot.info = step.info;
                slot.pending_reset = step.terminated || step.truncated;
            });
        for (k, slot) in self.slots.iter().enumerate() {
            obs[k * OBS_LEN..(k + 1) * OBS_LEN].copy_from_slice(slot.env.obs());
            rewards[k] = slot.reward;
            terminated[k] = slot.terminated;
            truncated[k] = slot.truncated;
        }
        Ok(())
    }

    /// The seed of each environment's current episode.
    pub fn seeds(&self) -> impl Iterator<Item = u64> + '_ {
        self.slots.iter().map(|s| s.seed)
    }

    /// What the last step of each environment gave.
    pub fn infos(&self) -> impl Iterator<Item = &StepInfo> {
        self.slots.iter().map(|s| &s.info)
    }
}
