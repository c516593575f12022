"""Type stubs for carsim's native module (built from crates/carsim-py). The documented
entry points are re-exported by ``carsim``; see docs/python.md."""

from typing import Any, Literal

from typing_extensions import TypedDict, Unpack

import numpy as np
import numpy.typing as npt

#: The observation vector's fields, in order.
OBS_FIELDS: list[str]
#: The physics version this build simulates (recordings name theirs).
PHYSICS_VERSION: int

class CarsimError(Exception):
    """A file, track or recording that cannot be used; the message names it and the problem."""


class Track:
    """A track loaded once (a bundled name or a TOML file's path) and shared by races and envs."""

    def __init__(self, name_or_path: str) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def length(self) -> float:
        """The lap's length, m."""
    @property
    def gates(self) -> int: ...

class Snapshot:
    """A race's whole state, for `Race.restore`."""

class Race:
    """A race (or trial) stepped from Python; `with` closes its recording."""

    def __init__(
        self,
        track: Track | str | None = None,
        *,
        laps: int = 3,
        opponents: int = 3,
        seed: int = 1,
        rubber_band: bool = True,
        mode: Literal["race", "trial"] = "race",
        player: Literal["external", "autopilot"] = "external",
        skill: float = 0.8,
        countdown: float | None = None,
        car: str | dict[str, float] | None = None,
        model: Literal["seed", "std"] | None = None,
        record: str | None = None,
        force: bool = False,
        record_format: Literal["protobuf", "json"] = "protobuf",
    ) -> None: ...
    def set_controls(
        self, steer: float = 0.0, throttle: float = 0.0, brake: float = 0.0, *, analog: bool = False
    ) -> None: ...
    def request_reset(self) -> None: ...
    def step(self, n: int = 1) -> list[dict[str, Any]]:
        """Advances `n` steps of 0.01 s; the events, as flat dicts with a `kind`."""
    def run(self) -> dict[str, Any]: ...
    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def phase(self) -> Literal["countdown", "running", "finished"]: ...
    @property
    def finished(self) -> bool: ...
    @property
    def drivers(self) -> list[str]: ...
    def car_state(self, car: int = 0) -> dict[str, Any]:
        """A recording's state fields (x, y, z, speed, gear, gear_label, lap, position…)."""
    def standings(self) -> list[dict[str, Any]]: ...
    def results(self) -> dict[str, Any]: ...
    def snapshot(self) -> Snapshot: ...
    def restore(self, snapshot: Snapshot) -> None: ...
    def close(self) -> str | None:
        """Finishes the recording, if any; its path."""
    def __enter__(self) -> Race: ...
    def __exit__(self, *_args: object) -> bool: ...

class EnvOptions(TypedDict, total=False):
    """The keyword arguments of `Env` and `VecEnv`; each left out takes its default."""

    mode: Literal["race", "trial"]  # "race"
    laps: int  # 1
    opponents: int  # 0
    rubber_band: bool  # True
    frame_skip: int  # 2 physics steps an action
    max_time: float | None  # None: the race's own time limit
    shaping: Literal["analog", "keys"]  # "analog"
    ray_range: float  # 100.0 m
    reward: dict[str, float] | None  # None: the default weights
    car: str | dict[str, float] | None  # None: the Boxster S
    model: Literal["seed", "std"] | None  # None: the car file's (the Boxster's: "seed")

class Env:
    """One learning environment (`carsim.gym.RaceEnv` wraps it for Gymnasium)."""

    def __init__(
        self,
        track: Track | str | None = None,
        **options: Unpack[EnvOptions],
    ) -> None: ...
    def reset(self, seed: int) -> npt.NDArray[np.float32]: ...
    def step(
        self, action: npt.ArrayLike
    ) -> tuple[npt.NDArray[np.float32], float, bool, bool, dict[str, Any]]: ...
    @property
    def obs_low(self) -> npt.NDArray[np.float32]: ...
    @property
    def obs_high(self) -> npt.NDArray[np.float32]: ...
    def pose(self) -> tuple[float, float, float, float, float]:
        """The player's x, y, z (m), heading (rad) and speed (m/s)."""
    @property
    def time_limit(self) -> float: ...
    def pixels(
        self, width: int, height: int, camera: Literal["chase", "bumper", "top"] = "chase"
    ) -> npt.NDArray[np.uint8]: ...
    def top_view(self, size: int) -> npt.NDArray[np.uint8]: ...

class VecEnv:
    """`num_envs` environments stepped together in Rust, with automatic resets."""

    def __init__(
        self,
        num_envs: int,
        track: Track | str | None = None,
        **options: Unpack[EnvOptions],
    ) -> None: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def seeds(self) -> list[int]: ...
    def reset(self, seed: int) -> npt.NDArray[np.float32]: ...
    def step(
        self, actions: npt.ArrayLike
    ) -> tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        dict[str, Any],
    ]: ...

def run_race(
    track: Track | str | None = None,
    *,
    laps: int = 3,
    opponents: int = 3,
    seed: int = 1,
    rubber_band: bool = True,
    skill: float = 0.8,
    car: str | dict[str, float] | None = None,
    model: Literal["seed", "std"] | None = None,
    record: str | None = None,
    force: bool = False,
    record_format: Literal["protobuf", "json"] = "protobuf",
) -> dict[str, Any]: ...
def run_trial(
    track: Track | str | None = None,
    *,
    laps: int = 3,
    seed: int = 1,
    skill: float = 0.8,
    car: str | dict[str, float] | None = None,
    model: Literal["seed", "std"] | None = None,
    record: str | None = None,
    force: bool = False,
    record_format: Literal["protobuf", "json"] = "protobuf",
) -> dict[str, Any]: ...
def verify(path: str) -> dict[str, Any]:
    """`{"status": "verified" | "mismatch" | "other_physics_version", …, "cut_off": …}`."""
def summary(path: str) -> dict[str, Any]: ...
def drift_rhs(x: list[float], u: list[float]) -> list[float]:
    """The single-track drift model's derivative (CommonRoad's STD, parameter set 2)."""
def drift_params() -> dict[str, Any]: ...
def tracks() -> list[str]: ...
