"""Batches of carsim runs (tracks x car variants x seeds) as Ray tasks, on a local Ray or
any cluster.

    from carsim.distributed import Run, grid, sweep, run_serially
    runs = grid(tracks=["oval", "hill"], cars={"base": {}, "heavy": {"body.mass": 1600.0}},
                seeds=range(8), mode="race", laps=3, opponents=3)
    rows = sweep(runs, address=None, num_cpus=2)   # a local Ray; or address="ray://host:10001"
    assert rows == run_serially(runs)               # the same, bit for bit

``rollouts(policy, seeds, env_kwargs)`` runs episodes of ``carsim.gym.RaceEnv`` driven by a
policy the same way, one row per episode.

Each run is a headless race or time trial (the player's car driven by the autopilot) whose
results come back as one row (a dict): the run's set-up, then the player's position, total
time, best lap, lap times and the state digest; with ``record_dir`` each run also writes
its MCAP recording there (the path in the row's ``recording``). Every run is deterministic,
so a sweep gives the same rows wherever and in whatever order its tasks run.

From the command line: ``python -m carsim.distributed sweep CONFIG.toml [--address A]
[--num-cpus N] [--serial] [--out rows.csv] [--record-dir DIR]``; ``CONFIG.toml`` holds
``mode``, ``laps``, ``opponents``, ``skill``, ``tracks``, ``seeds`` and ``[cars.NAME]``
tables of car parameter overrides (see ``examples/python/sweep_mass_drag.toml``).
"""

from __future__ import annotations

import argparse
import csv
import itertools
import os
import sys
import time
from dataclasses import asdict, dataclass, field

from . import _carsim

__all__ = ["Run", "grid", "run_one", "run_serially", "sweep", "rollout", "rollouts", "main"]


@dataclass(frozen=True)
class Run:
    """One run of a sweep."""

    track: str
    seed: int
    mode: str = "race"
    laps: int = 3
    opponents: int = 3
    skill: float = 0.8
    car_name: str = "base"
    car: dict = field(default_factory=dict)


def grid(tracks, cars, seeds, *, mode="race", laps=3, opponents=3, skill=0.8):
    """Every combination of ``tracks`` x ``cars`` (a dict name -> overrides) x ``seeds``."""
    return [
        Run(track=t, seed=int(s), mode=mode, laps=laps, opponents=opponents if mode == "race" else 0,
            skill=skill, car_name=name, car=dict(overrides))
        for t, (name, overrides), s in itertools.product(tracks, cars.items(), seeds)
    ]


def run_one(run: Run, record_dir=None) -> dict:
    """Runs one race or trial and returns its row."""
    record = None
    if record_dir is not None:
        os.makedirs(record_dir, exist_ok=True)
        name = f"{run.mode}-{os.path.basename(run.track)}-{run.car_name}-seed{run.seed}.mcap"
        record = os.path.join(record_dir, name)
    if run.mode == "race":
        results = _carsim.run_race(run.track, laps=run.laps, opponents=run.opponents, seed=run.seed,
                                   skill=run.skill, car=run.car, record=record)
    elif run.mode == "trial":
        results = _carsim.run_trial(run.track, laps=run.laps, seed=run.seed, skill=run.skill,
                                    car=run.car, record=record)
    else:
        raise ValueError(f"mode must be 'race' or 'trial', not {run.mode!r}")
    player = next(r for r in results["rows"] if r["driver"] == "Player")
    row = {k: v for k, v in asdict(run).items() if k != "car"}
    row.update({f"car.{k}": v for k, v in sorted(run.car.items())})
    row.update(
        position=player["position"],
        finished=player["finished"],
        total_time=player["total_time"],
        best_lap=player["best_lap"],
        lap_times=player["lap_times"],
        race_time=results["race_time"],
        steps=results["steps"],
        state_digest=results["state_digest"],
    )
    if record is not None:
        row["recording"] = record
    return row


def run_serially(runs, record_dir=None) -> list[dict]:
    """The same rows as ``sweep``, in one process."""
    return [run_one(r, record_dir) for r in runs]


def sweep(runs, *, address=None, num_cpus=None, record_dir=None) -> list[dict]:
    """Runs every run as a Ray task and returns the rows in the order of ``runs``.

    ``address``: a Ray cluster (``"auto"``, ``"ray://host:10001"``); ``None`` starts a local
    Ray with ``num_cpus`` CPUs (all by default) unless one is already initialised in this
    process, and shuts it down again afterwards.
    """
    return _on_ray(run_one, [(r, record_dir) for r in runs], address, num_cpus)


def _on_ray(function, calls, address, num_cpus):
    """``function(*args)`` for every ``args`` in ``calls`` as Ray tasks of one CPU each, the
    results in order; starts (and afterwards stops) a Ray of its own unless this process
    already has one."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    import ray

    started = False
    if not ray.is_initialized():
        ray.init(address=address, num_cpus=num_cpus if address is None else None,
                 include_dashboard=False, log_to_driver=False)
        started = True
    try:
        task = ray.remote(num_cpus=1)(function)
        return ray.get([task.remote(*args) for args in calls])
    finally:
        if started:
            ray.shutdown()


def rollout(policy, seed, env_kwargs=None) -> dict:
    """One episode of ``carsim.gym.RaceEnv(**env_kwargs)`` from ``reset(seed=seed)``, driven
    by ``policy(obs) -> action``: its return, length, laps and finish time (None if it did
    not finish)."""
    from .gym import RaceEnv

    env = RaceEnv(**(env_kwargs or {}))
    obs, _ = env.reset(seed=int(seed))
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += reward
        steps += 1
        if terminated or truncated:
            break
    return {"seed": int(seed), "return": total, "steps": steps, "laps": info["laps"],
            "finish_time": info["finish_time"], "terminated": terminated}


def rollouts(policy, seeds, env_kwargs=None, *, address=None, num_cpus=None, serial=False) -> list[dict]:
    """``rollout`` for every seed, as Ray tasks (``policy`` must pickle: a module-level
    function or a callable object), in the order of ``seeds``; ``serial=True`` in this
    process."""
    if serial:
        return [rollout(policy, s, env_kwargs) for s in seeds]
    return _on_ray(rollout, [(policy, s, env_kwargs) for s in seeds], address, num_cpus)


def load_config(path):
    """A sweep's runs from a TOML file."""
    import tomllib

    try:
        with open(path, "rb") as f:
            config = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise _carsim.CarsimError(f"{path}: {e}") from None
    known = {"mode", "laps", "opponents", "skill", "tracks", "seeds", "cars"}
    unknown = set(config) - known
    if unknown:
        raise _carsim.CarsimError(f"{path}: unknown keys {sorted(unknown)} (expected {sorted(known)})")
    seeds = config.get("seeds", [1])
    if isinstance(seeds, dict):
        seeds = range(seeds.get("from", 1), seeds.get("from", 1) + seeds["count"])
    return grid(
        config.get("tracks", ["hill"]),
        config.get("cars", {"base": {}}),
        seeds,
        mode=config.get("mode", "race"),
        laps=config.get("laps", 3),
        opponents=config.get("opponents", 3),
        skill=config.get("skill", 0.8),
    )


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m carsim.distributed", description="Batches of carsim runs on Ray.")
    sub = parser.add_subparsers(dest="command", required=True)
    s = sub.add_parser("sweep", help="run every combination in CONFIG.toml")
    s.add_argument("config")
    s.add_argument("--address", help="a Ray cluster (default: start a local Ray)")
    s.add_argument("--num-cpus", type=int, help="CPUs of the local Ray")
    s.add_argument("--serial", action="store_true", help="run in this process, without Ray")
    s.add_argument("--out", help="write the rows as CSV here (default: stdout)")
    s.add_argument("--record-dir", help="record every run to MCAP in this folder")
    args = parser.parse_args(argv)
    try:
        runs = load_config(args.config)
        start = time.perf_counter()
        if args.serial:
            rows = run_serially(runs, args.record_dir)
        else:
            rows = sweep(runs, address=args.address, num_cpus=args.num_cpus, record_dir=args.record_dir)
        wall = time.perf_counter() - start
    except (_carsim.CarsimError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    columns = list(dict.fromkeys(k for row in rows for k in row))
    out = open(args.out, "w", newline="") if args.out else sys.stdout
    try:
        writer = csv.DictWriter(out, fieldnames=columns)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (" ".join(f"{t:.3f}" for t in v) if k == "lap_times" else v) for k, v in row.items()})
    except BrokenPipeError:
        return 0
    finally:
        if args.out:
            out.close()
    print(f"{len(rows)} runs in {wall:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
