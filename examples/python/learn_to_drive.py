"""Learns to drive a lap of the oval from scratch, with no learning framework: the
cross-entropy method over a linear policy, in numpy, every candidate of a generation driven
at once in one carsim.gym.VectorRaceEnv.

    python examples/python/learn_to_drive.py [--generations 30] [--population 48] [--seed 0]

The policy sees the observation scaled to about -1..1 (plus a constant) and gives two
numbers through tanh: the steering, and a pedal (positive: throttle, negative: brake).
Each generation draws `population` weight vectors around the current mean, drives each for
one episode (a lap, at most 90 simulated seconds), and moves the mean to the best fifth.
It prints each generation's best return and, once a candidate finishes, its lap time.
"""

import argparse
import time

import numpy as np

from carsim.gym import VectorRaceEnv

# Scale of each observation field (see carsim.OBS_FIELDS), so the inputs are about -1..1.
SCALE = np.array([50, 8000, 6, 8, 1, 0.02, 0.02, 0.02, 0.02] + [50] * 7 + [1], dtype=np.float32)
FEATURES = len(SCALE) + 1
OUTPUTS = 2


def actions(weights, obs):
    """Steer, throttle, brake for each environment's observation and weight vector."""
    x = np.concatenate([obs / SCALE, np.ones((len(obs), 1), np.float32)], axis=1)
    w = weights.reshape(len(obs), FEATURES, OUTPUTS)
    out = np.tanh(np.einsum("nf,nfo->no", x, w))
    steer, pedal = out[:, 0], out[:, 1]
    return np.stack([steer, np.maximum(pedal, 0), np.maximum(-pedal, 0)], axis=1).astype(np.float32)


def evaluate(env, weights, seed):
    """One episode per candidate: the returns, and the lap time of those that finished."""
    obs, _ = env.reset(seed=seed)
    n = len(weights)
    returns = np.zeros(n)
    finish = np.full(n, np.nan)
    running = np.ones(n, dtype=bool)
    while running.any():
        obs, rewards, terminated, truncated, infos = env.step(actions(weights, obs))
        returns += np.where(running, rewards, 0.0)
        finish = np.where(running & terminated, infos["finish_time"], finish)
        running &= ~(terminated | truncated)
    return returns, finish


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--generations", type=int, default=30)
    parser.add_argument("--population", type=int, default=48)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    env = VectorRaceEnv(num_envs=args.population, track="oval", laps=1, max_time=90.0)
    mean = np.zeros(FEATURES * OUTPUTS)
    std = np.full(FEATURES * OUTPUTS, 0.5)
    elite = max(2, args.population // 5)
    start = time.perf_counter()
    best_lap = np.nan
    for generation in range(args.generations):
        weights = mean + std * rng.standard_normal((args.population, len(mean)))
        returns, finish = evaluate(env, weights, seed=generation)
        order = np.argsort(-returns)[:elite]
        mean = weights[order].mean(axis=0)
        std = weights[order].std(axis=0) + 0.02
        if np.isfinite(finish).any():
            best_lap = np.nanmin([best_lap, np.nanmin(finish)]) if np.isfinite(best_lap) else np.nanmin(finish)
        laps = np.isfinite(finish).sum()
        print(f"generation {generation:2d}: best return {returns.max():7.1f}, "
              f"{laps:2d}/{args.population} finished, best lap so far "
              f"{best_lap:.2f} s, {time.perf_counter() - start:5.1f} s" if np.isfinite(best_lap) else
              f"generation {generation:2d}: best return {returns.max():7.1f}, none finished yet, "
              f"{time.perf_counter() - start:5.1f} s", flush=True)
    # The mean policy, driven once more.
    returns, finish = evaluate(VectorRaceEnv(num_envs=1, track="oval", laps=1, max_time=90.0), mean[None, :], seed=0)
    print(f"learnt policy: return {returns[0]:.1f}, lap time "
          + (f"{finish[0]:.2f} s" if np.isfinite(finish[0]) else "(did not finish)")
          + f"; {time.perf_counter() - start:.1f} s in all")
    return 0 if np.isfinite(finish[0]) else 1


if __name__ == "__main__":
    raise SystemExit(main())
