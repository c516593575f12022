"""Sweeps on a real (local, 2-CPU) Ray equal the same runs done serially, bit for bit."""

import csv
import io
import os
import subprocess
import sys

import pytest

import carsim
from carsim.distributed import grid, load_config, run_serially, sweep

os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")


def test_a_ray_sweep_equals_the_serial_runs_bit_for_bit(tmp_path):
    runs = grid(["oval", "figure8"], {"base": {}, "heavy": {"body.mass": 1700.0}}, seeds=[1, 2],
                mode="race", laps=1, opponents=2)
    assert len(runs) == 8
    rows = sweep(runs, num_cpus=2, record_dir=str(tmp_path / "ray"))
    serial = run_serially(runs, record_dir=str(tmp_path / "serial"))
    strip = lambda rs: [{k: v for k, v in r.items() if k != "recording"} for r in rs]
    assert strip(rows) == strip(serial)
    # Floats compared above are Python floats: equal means equal bits. The digests say so too.
    assert [r["state_digest"] for r in rows] == [r["state_digest"] for r in serial]
    # The variants differ where they should: the seed draws the opponents, the mass the times.
    assert len({r["state_digest"] for r in rows}) == 8
    # Each run's recording verifies.
    for row in rows:
        assert carsim.verify(row["recording"])["status"] == "verified"


def test_the_command_line_sweep_writes_rows(tmp_path):
    config = tmp_path / "sweep.toml"
    config.write_text('mode = "trial"\nlaps = 1\ntracks = ["oval"]\nseeds = [1]\n'
                      '[cars.base]\n[cars.heavy]\n"body.mass" = 2000.0\n')
    out = subprocess.run([sys.executable, "-m", "carsim.distributed", "sweep", str(config), "--serial"],
                         capture_output=True, text=True, check=True)
    rows = list(csv.DictReader(io.StringIO(out.stdout)))
    assert [r["car_name"] for r in rows] == ["base", "heavy"]
    assert float(rows[1]["total_time"]) > float(rows[0]["total_time"])
    assert "2 runs" in out.stderr
    bad = tmp_path / "bad.toml"
    bad.write_text("tracks = [\n")
    out = subprocess.run([sys.executable, "-m", "carsim.distributed", "sweep", str(bad), "--serial"],
                         capture_output=True, text=True)
    assert out.returncode == 1 and "bad.toml" in out.stderr and "Traceback" not in out.stderr


def test_the_example_sweep_config_loads():
    here = os.path.dirname(__file__)
    runs = load_config(os.path.join(here, "..", "..", "..", "examples", "python", "sweep_mass_drag.toml"))
    assert len(runs) == 6 and {r.mode for r in runs} == {"trial"}


def test_environment_rollouts_on_ray_equal_serial_ones():
    from carsim.distributed import rollouts

    # Defined in the test, so Ray's pickler sends it by value (workers cannot import tests).
    def steady(obs):
        """Back to the centreline at 20 m/s."""
        import numpy as np

        steer = -0.2 * obs[3] - 2.0 * obs[4] + 6.0 * obs[6]
        throttle = 1.0 if obs[0] < 20.0 else 0.0
        return np.array([np.clip(steer, -1, 1), throttle, 0.0], dtype=np.float32)

    kwargs = {"track": "oval", "opponents": 2, "max_time": 20.0}
    on_ray = rollouts(steady, range(4), kwargs, num_cpus=2)
    serial = rollouts(steady, range(4), kwargs, serial=True)
    assert on_ray == serial
    assert all(r["steps"] == 1000 and not r["terminated"] for r in on_ray)  # 20 s of 0.02 s
    assert [r["seed"] for r in on_ray] == [0, 1, 2, 3]
