"""carsim as Gymnasium environments.

Importing this module registers ``carsim/Race-v0`` and ``carsim/TimeTrial-v0``
(``gymnasium.make("carsim/Race-v0")``; or, without importing first,
``gymnasium.make("carsim.gym:carsim/Race-v0")``).

Action: ``Box([-1, 0, 0], [1, 1, 1], float32)``: steer (positive to the LEFT, carsim's
convention), throttle, brake. ``shaping="analog"`` (the default) applies the pedals as given
and lets the steering follow at the core's speed-dependent rate, as a gamepad does;
``shaping="keys"`` applies the core's whole keyboard weighting (ramped pedals too).

Observation: ``Box(float32, (17,))``, field by field (``carsim.OBS_FIELDS``):

==  =====================================================================
 0  speed, m/s (negative in reverse)
 1  engine rpm
 2  gear (-1 reverse, 0 neutral, 1-6)
 3  lateral offset from the centreline, m, positive to the left
 4  heading error to the centreline's direction, rad, positive to the left
 5  curvature of the centreline 10 m ahead, 1/m, positive turning left
 6  ... 30 m ahead
 7  ... 60 m ahead
 8  ... 100 m ahead
 9  distance to a wall 90 deg right, m (cast by the world; ``ray_range`` where none)
10  ... 45 deg right
11  ... 15 deg right
12  ... straight ahead
13  ... 15 deg left
14  ... 45 deg left
15  ... 90 deg left
16  race progress, 0 at the start to 1 at the finish of the last lap
==  =====================================================================

Reward per step: ``0.1`` per metre gained along the track, ``-1`` per simulated second
(so a faster lap is worth more), ``-0.1`` per m/s of impact speed of each wall hit, ``-10`` per reset onto the road, ``+100`` at the finish (``reward={...}``
changes the weights). ``terminated`` at the finish of the last lap, ``truncated`` at
``max_time`` simulated seconds (default: the laps at 10 m/s plus a minute). A step is
``frame_skip`` physics steps of 0.01 s (default 2: 50 decisions per simulated second).
Opponents: ``opponents=N`` AI cars (0-7), with rubber-banding unless ``rubber_band=False``.
The same seed and actions give the same observations bit for bit.

``info`` per step: ``time`` (simulated s), ``laps`` completed, ``position`` in the race
(1-based), ``metres_gained`` along the track this step (what the progress reward counts),
``wall_hits`` and ``impact_speed`` (m/s) this step, ``resets`` this step, and ``finish_time``
(s, ``None`` until the finish).
"""

from __future__ import annotations

import warnings

import numpy as np
import gymnasium as gym
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _carsim

ACTION_LOW = np.array([-1.0, 0.0, 0.0], dtype=np.float32)
ACTION_HIGH = np.array([1.0, 1.0, 1.0], dtype=np.float32)
PHYSICS_DT = 0.01

__all__ = ["RaceEnv", "TimeTrialEnv", "VectorRaceEnv", "OBS_FIELDS"]
OBS_FIELDS = _carsim.OBS_FIELDS


def _spaces(env: _carsim.Env):
    observation = spaces.Box(env.obs_low, env.obs_high, dtype=np.float32)
    action = spaces.Box(ACTION_LOW, ACTION_HIGH, dtype=np.float32)
    return observation, action


def _max_time(max_time, max_episode_steps, frame_skip):
    if max_episode_steps is not None:
        steps_time = max_episode_steps * frame_skip * PHYSICS_DT
        return steps_time if max_time is None else min(max_time, steps_time)
    return max_time


class RaceEnv(gym.Env):
    """One carsim race whose player's car the agent drives (see the module's documentation).

    ``obs_type="pixels"`` observes instead what the chase camera sees, ``pixel_size``
    (width, height, default CarRacing's 96 x 96) uint8 RGB rendered by carsim-render (any GPU,
    or Mesa's lavapipe without one); the state vector is then in ``info["state"]``.
    ``render_mode="rgb_array"`` gives the renderer's top view of the whole track and the cars
    (``render_size`` pixels square) as an RGB array; where no graphics adapter exists, a plain
    drawing of the road and the cars (with a warning, once).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(
        self,
        track="oval",
        *,
        mode="race",
        laps=1,
        opponents=0,
        rubber_band=True,
        frame_skip=2,
        max_time=None,
        max_episode_steps=None,
        shaping="analog",
        ray_range=100.0,
        reward=None,
        car=None,
        model=None,
        obs_type="state",
        pixel_size=(96, 96),
        render_mode=None,
        render_size=256,
    ):
        if obs_type not in ("state", "pixels"):
            raise ValueError(f"obs_type must be 'state' or 'pixels', not {obs_type!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, not {render_mode!r}")
        self.render_mode = render_mode
        self.render_size = int(render_size)
        self._render_with_renderer = True
        self._env = _carsim.Env(
            track,
            mode=mode,
            laps=laps,
            opponents=opponents,
            rubber_band=rubber_band,
            frame_skip=frame_skip,
            max_time=_max_time(max_time, max_episode_steps, frame_skip),
            shaping=shaping,
            ray_range=ray_range,
            reward=reward,
            car=car,
            model=model,
        )
        self.observation_space, self.action_space = _spaces(self._env)
        self.obs_type = obs_type
        if obs_type == "pixels":
            width, height = (int(v) for v in pixel_size)
            self._pixel_size = (width, height)
            # Opens the graphics device now, so a machine without one says so at once.
            self._env.pixels(width, height)
            self.observation_space = spaces.Box(0, 255, (height, width, 3), dtype=np.uint8)
        self.metadata = dict(self.metadata, render_fps=int(round(1.0 / (frame_skip * PHYSICS_DT))))

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        obs = self._env.reset(int(self.np_random.integers(0, 2**63)))
        if self.obs_type == "pixels":
            return self._env.pixels(*self._pixel_size), {"state": obs}
        return obs, {}

    def step(self, action):
        obs, reward, terminated, truncated, info = self._env.step(action)
        if self.obs_type == "pixels":
            info["state"] = obs
            obs = self._env.pixels(*self._pixel_size)
        return obs, reward, terminated, truncated, info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._render_with_renderer:
            try:
                return self._env.pixels(self.render_size, self.render_size, camera="top")
            except AttributeError:
                # A build without the renderer (carsim-py's "pixels" feature off).
                self._render_with_renderer = False
            except _carsim.CarsimError as e:
                if not str(e).startswith("no graphics adapter"):
                    raise
                self._render_with_renderer = False
                warnings.warn(
                    f"render(): {e}; drawing a plain top view instead",
                    RuntimeWarning,
                    stacklevel=2,
                )
        return self._env.top_view(self.render_size)


class TimeTrialEnv(RaceEnv):
    """A time trial: the player's car alone (``RaceEnv`` with ``mode="trial"``)."""

    def __init__(self, track="oval", **kwargs):
        kwargs.pop("opponents", None)
        kwargs.pop("mode", None)
        super().__init__(track, mode="trial", **kwargs)


class VectorRaceEnv(VectorEnv):
    """``num_envs`` carsim environments stepped at once in Rust (on a thread pool, with the
    GIL released), sharing the track's static data. Same arguments as ``RaceEnv``.

    Autoreset is Gymnasium's "next step" mode: after an environment's episode ends, the next
    ``step`` resets it (its action is ignored, its reward is 0) and returns its first
    observation. ``reset(seed=s)`` seeds environment i with ``s + i``.
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs=8, track="oval", *, max_episode_steps=None, frame_skip=2, max_time=None, **kwargs):
        self._envs = _carsim.VecEnv(
            int(num_envs),
            track,
            frame_skip=frame_skip,
            max_time=_max_time(max_time, max_episode_steps, frame_skip),
            **kwargs,
        )
        self.num_envs = int(num_envs)
        probe = _carsim.Env(track, ray_range=kwargs.get("ray_range", 100.0))
        self.single_observation_space, self.single_action_space = _spaces(probe)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = None

    def reset(self, *, seed=None, options=None):
        if isinstance(seed, (list, tuple)):
            seed = seed[0] if seed else None
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(0, 2**62))
        return self._envs.reset(int(seed)), {}

    @property
    def episode_seeds(self):
        """The seed of each environment's current episode."""
        return self._envs.seeds

    def step(self, actions):
        actions = np.ascontiguousarray(actions, dtype=np.float32).reshape(self.num_envs, 3)
        obs, rewards, terminated, truncated, infos = self._envs.step(actions)
        every = np.ones(self.num_envs, dtype=bool)
        for key in list(infos):
            infos["_" + key] = every
        return obs, rewards, terminated, truncated, infos


gym.register(
    id="carsim/Race-v0",
    entry_point="carsim.gym:RaceEnv",
    vector_entry_point="carsim.gym:VectorRaceEnv",
)
gym.register(
    id="carsim/TimeTrial-v0",
    entry_point="carsim.gym:TimeTrialEnv",
    vector_entry_point="carsim.gym:VectorRaceEnv",
    kwargs={"mode": "trial"},
)
