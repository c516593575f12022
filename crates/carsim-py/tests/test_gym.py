"""The Gymnasium environments: Gymnasium's own checker, determinism, the vector env against
the same environments stepped one by one, and an episode driven to the finish."""

import math
import os
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import carsim
import carsim.gym
from carsim.gym import RaceEnv, VectorRaceEnv


def driver(obs):
    """Back to the centreline at a speed the curvature ahead allows (v^2 k <= 5 m/s^2, a margin for braking late)."""
    speed, lateral, heading, curvature = obs[0], obs[3], obs[4], obs[6]
    steer = -0.2 * lateral - 2.0 * heading + 6.0 * curvature
    sharpest = np.abs(obs[5:9]).max()
    target = math.sqrt(5.0 / sharpest) if sharpest > 1e-4 else 80.0
    throttle, brake = (1.0, 0.0) if speed < target else (0.0, 0.5)
    return np.array([np.clip(steer, -1, 1), throttle, brake], dtype=np.float32)


@pytest.mark.parametrize("env_id", ["carsim/Race-v0", "carsim/TimeTrial-v0"])
def test_gymnasiums_checker_passes(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)


def test_rgb_array_is_the_renderers_top_view_of_the_whole_track():
    env = gym.make("carsim/Race-v0", render_mode="rgb_array")
    env.reset(seed=1)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        frame = env.unwrapped.render()
    if caught:
        if os.environ.get("CARSIM_REQUIRE_GPU") == "1":
            pytest.fail(f"render() fell back to the drawing: {caught[0].message}")
        pytest.skip(f"no graphics adapter: {caught[0].message}")
    assert frame.shape == (256, 256, 3) and frame.dtype == np.uint8
    assert np.array_equal(frame, env.unwrapped._env.pixels(256, 256, camera="top"))
    pixels = frame.astype(int)
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    road = (r < 90) & (g < 90) & (b < 100) & (np.abs(r - g) < 15)
    grass = (g > r + 20) & (g > b + 20)
    red = (r > 120) & (g < 60) & (b < 60)
    # The oval (980 m by 200 m) spans the square frame: its ends lie in the outer tenths.
    assert road[:, :25].sum() > 40 and road[:, -25:].sum() > 40
    assert grass.mean() > 0.5 and red.sum() > 4


def test_without_a_renderer_rgb_array_is_a_plain_drawing_of_the_road_and_the_cars():
    env = RaceEnv("oval", render_mode="rgb_array")
    env.reset(seed=1)
    frame = env._env.top_view(256)
    assert frame.shape == (256, 256, 3) and frame.dtype == np.uint8
    # The road (grey) and the player's car (red) are in the picture.
    grey = (np.abs(frame.astype(int) - [92, 92, 96]).sum(axis=2) < 6).mean()
    red = (np.abs(frame.astype(int) - [230, 40, 30]).sum(axis=2) < 6).sum()
    assert 0.05 < grey < 0.6 and red > 4


def test_gymnasium_makes_the_env_by_module_and_id_without_importing_carsim_first():
    code = (
        "import gymnasium, sys\n"
        "assert 'carsim' not in sys.modules\n"
        "env = gymnasium.make('carsim.gym:carsim/Race-v0', opponents=1)\n"
        "obs, _ = env.reset(seed=1)\n"
        "print(len(obs), type(env.unwrapped).__name__)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == [str(len(carsim.OBS_FIELDS)), "RaceEnv"]


def test_the_observation_is_what_the_docs_say():
    env = RaceEnv("oval")
    obs, _ = env.reset(seed=1)
    assert obs.dtype == np.float32 and obs.shape == (len(carsim.OBS_FIELDS),) == (17,)
    assert env.observation_space.contains(obs)
    # On the grid, on the oval's 16 m straight: 8 m to each wall, less the lateral offset.
    lateral, right, left = obs[3], obs[9], obs[15]
    assert left == pytest.approx(8.0 - lateral, abs=0.1)
    assert right == pytest.approx(8.0 + lateral, abs=0.1)
    assert obs[2] == 1.0 and obs[0] == 0.0


def run(env, seed, steps):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        action = driver(obs) + rng.normal(0, 0.1, 3).astype(np.float32)
        obs, reward, terminated, truncated, _ = env.step(np.clip(action, env.action_space.low, env.action_space.high))
        out.append(obs)
        out.append(np.array([reward], dtype=np.float32))
        if terminated or truncated:
            break
    return np.concatenate(out)


def test_a_real_circuit_is_a_track_name_like_any_other():
    env = gym.make("carsim/Race-v0", track="monza", opponents=1, max_time=20.0)
    obs, _ = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    for _ in range(600):
        obs, _, terminated, truncated, info = env.step(driver(obs))
        assert not terminated
    # 12 s of driving from GO down Monza's main straight, clear of its first chicane.
    assert obs[0] > 20.0 and info["metres_gained"] > 0.0


def test_the_same_seed_and_actions_give_the_same_observations_bit_for_bit():
    a = run(RaceEnv("hill", opponents=3), 9, 800)
    b = run(RaceEnv("hill", opponents=3), 9, 800)
    assert a.tobytes() == b.tobytes()


def test_an_episode_runs_to_the_finish_with_the_rewards_documented():
    env = RaceEnv("oval")
    obs, _ = env.reset(seed=0)
    total, progress = 0.0, 0.0
    for _ in range(10_000):
        obs, reward, terminated, truncated, info = env.step(driver(obs))
        total += reward
        progress += info["metres_gained"]
        if terminated or truncated:
            break
    assert terminated and not truncated
    assert info["laps"] == 1 and 30 < info["finish_time"] < 60
    # The race time at the last step ends at the finish, within the step (0.02 s).
    assert total == pytest.approx(0.1 * progress - info["finish_time"] + 100.0, abs=0.021)
    assert obs[16] == pytest.approx(1.0, abs=0.01)


def test_the_vector_env_equals_the_same_envs_stepped_one_by_one():
    n, steps = 4, 300
    vector = VectorRaceEnv(num_envs=n, track="oval", opponents=1, max_time=2.0)
    singles = [carsim.Env("oval", opponents=1, max_time=2.0) for _ in range(n)]
    obs, _ = vector.reset(seed=50)
    assert obs.shape == (n, 17) and vector.observation_space.contains(obs)
    for i, env in enumerate(singles):
        np.testing.assert_array_equal(obs[i], env.reset(50 + i))
    pending = [False] * n
    rng = np.random.default_rng(0)
    for _ in range(steps):
        actions = vector.action_space.sample() if rng.random() < 0.5 else np.tile([0.05, 1.0, 0.0], (n, 1)).astype(np.float32)
        obs, rewards, terminated, truncated, infos = vector.step(actions)
        assert rewards.shape == (n,) and terminated.dtype == bool and "_time" in infos
        for i, env in enumerate(singles):
            if pending[i]:
                # Reset by the vector in this step: reward 0, a fresh first observation.
                assert rewards[i] == 0.0 and not terminated[i] and not truncated[i]
                assert infos["time"][i] == 0.0
                np.testing.assert_array_equal(obs[i], env.reset(vector.episode_seeds[i]))
                pending[i] = False
                continue
            o, r, te, tr, _ = env.step(actions[i])
            np.testing.assert_array_equal(obs[i], o)
            assert rewards[i] == r and terminated[i] == te and truncated[i] == tr
            pending[i] = te or tr
    with pytest.raises(ValueError):
        vector.step(np.zeros((n + 1, 3), np.float32))


def test_gymnasium_makes_the_vector_env():
    envs = gym.make_vec("carsim/Race-v0", num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(envs.unwrapped, VectorRaceEnv)
    obs, _ = envs.reset(seed=1)
    obs, *_ = envs.step(envs.action_space.sample())
    assert obs.shape == (3, 17)


def test_bad_settings_are_value_errors():
    with pytest.raises(ValueError, match="frame_skip"):
        RaceEnv(frame_skip=0)
    with pytest.raises(ValueError, match="shaping"):
        RaceEnv(shaping="telepathy")
    with pytest.raises(ValueError, match="reward"):
        RaceEnv(reward={"style": 1.0})
    with pytest.raises(carsim.CarsimError, match="nowhere"):
        RaceEnv("nowhere")


def pixel_env(**kwargs):
    """A pixel environment, or a skip where no graphics adapter exists (a failure in CI,
    where CARSIM_REQUIRE_GPU=1 and Mesa's lavapipe is installed)."""
    import os

    try:
        return RaceEnv("oval", obs_type="pixels", **kwargs)
    except carsim.CarsimError as e:
        if os.environ.get("CARSIM_REQUIRE_GPU") == "1" or "adapter" not in str(e):
            raise
        pytest.skip(f"no graphics adapter: {e}")


def test_pixel_observations_show_the_road_and_the_sky_and_pass_the_checker():
    env = pixel_env()
    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=0)
    assert obs.shape == (96, 96, 3) and obs.dtype == np.uint8
    assert env.observation_space.contains(obs) and info["state"].shape == (17,)
    pixels = obs.astype(int)
    sky = (pixels[:12, :, 2] > pixels[:12, :, 0] + 30).mean()
    lo, hi = pixels.min(axis=2), pixels.max(axis=2)
    asphalt = ((hi - lo < 14) & (lo >= 30) & (lo < 110))[60:, 20:76].mean()
    assert sky > 0.5, f"the sky at the top: {sky:.2f}"
    assert asphalt > 0.3, f"the road in the lower middle: {asphalt:.2f}"
    # Driving changes the picture; the same seed and actions give the same pixels.
    frames = [env.step(np.array([0.0, 1.0, 0.0], np.float32))[0] for _ in range(100)]
    assert not np.array_equal(frames[0], frames[-1])
    again = pixel_env()
    again.reset(seed=0)
    replay = [again.step(np.array([0.0, 1.0, 0.0], np.float32))[0] for _ in range(100)]
    assert np.array_equal(np.stack(frames), np.stack(replay))
    with pytest.raises(ValueError, match="8 to 4096"):
        RaceEnv("oval", obs_type="pixels", pixel_size=(4, 4))


def test_the_env_drives_the_tyre_model_too():
    # The same simple driver finishes a lap of the oval in either model; the tyre model's
    # car is a different car (its states differ from the seed's from the first throttle).
    laps = {}
    for model in ("seed", "std"):
        env = RaceEnv("oval", model=model)
        obs, _ = env.reset(seed=0)
        for _ in range(10_000):
            obs, reward, terminated, truncated, info = env.step(driver(obs))
            if terminated or truncated:
                break
        assert terminated and not truncated, model
        laps[model] = info["finish_time"]
    assert laps["seed"] != laps["std"] and all(30 < t < 70 for t in laps.values()), laps
    with pytest.raises(ValueError, match="seed and std"):
        RaceEnv("oval", model="arcade")
