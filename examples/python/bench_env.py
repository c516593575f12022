"""Environment steps per second, measured side by side in one run:
python examples/python/bench_env.py [--seconds S]

* carsim.gym.RaceEnv (one env, state observations, through Gymnasium's API);
* carsim.Env (the same without the Python wrapper);
* RaceEnv with obs_type="pixels" (96 x 96, carsim-render: a GPU, or Mesa's lavapipe);
* carsim.gym.VectorRaceEnv with 64 envs (all stepped in Rust in one call, GIL released);
* Gymnasium's CarRacing-v3 if Box2D is installed (pip install "gymnasium[box2d]").
"""

import argparse
import os
import time

import numpy as np

import carsim
from carsim.gym import RaceEnv, VectorRaceEnv


def rate(step, seconds):
    """Steps per second of `step()` (which returns how many env steps it made)."""
    step()
    done, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        done += step()
    return done / (time.perf_counter() - start)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=3.0)
    args = parser.parse_args()
    action = np.array([0.02, 0.6, 0.0], dtype=np.float32)

    env = RaceEnv("oval")
    env.reset(seed=0)

    def gym_step():
        for _ in range(1000):
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        return 1000

    raw = carsim.Env("oval")
    raw.reset(0)

    def raw_step():
        for _ in range(1000):
            _, _, terminated, truncated, _ = raw.step(action)
            if terminated or truncated:
                raw.reset(0)
        return 1000

    vec = VectorRaceEnv(num_envs=64, track="oval")
    vec.reset(seed=0)
    actions = np.tile(action, (64, 1))

    def vec_step():
        for _ in range(20):
            vec.step(actions)
        return 20 * 64

    try:
        pix = RaceEnv("oval", obs_type="pixels")
        pix.reset(seed=0)

        def pix_step():
            for _ in range(50):
                _, _, terminated, truncated, _ = pix.step(action)
                if terminated or truncated:
                    pix.reset()
            return 50

    except carsim.CarsimError as e:
        pix_step = None
        print(f"pixel observations: not measured ({e})")

    print(f"cpus: {os.cpu_count()}, frame_skip 2 (two 0.01 s physics steps per env step)")
    print(f"RaceEnv (gymnasium API), 1 env:   {rate(gym_step, args.seconds):10.0f} steps/s")
    print(f"carsim.Env (no wrapper), 1 env:   {rate(raw_step, args.seconds):10.0f} steps/s")
    if pix_step is not None:
        print(f"RaceEnv, 96x96 pixels, 1 env:     {rate(pix_step, args.seconds):10.0f} steps/s")
    print(f"VectorRaceEnv, 64 envs:           {rate(vec_step, args.seconds):10.0f} steps/s in all")
    try:
        import gymnasium as gym

        car_racing = gym.make("CarRacing-v3")
        car_racing.reset(seed=0)

        def cr_step():
            for _ in range(50):
                _, _, terminated, truncated, _ = car_racing.step(np.array([0.0, 0.5, 0.0], np.float32))
                if terminated or truncated:
                    car_racing.reset()
            return 50

        print(f"CarRacing-v3, 1 env:              {rate(cr_step, args.seconds):10.0f} steps/s")
    except Exception as e:  # Box2D not installed
        print(f"CarRacing-v3: not measured ({type(e).__name__}: {e})")


if __name__ == "__main__":
    main()
