"""carsim: a 3D driving simulator with real car physics, for Python.

The simulation is carsim's Rust crates; this package is their bindings:

* ``carsim.tracks()``, ``carsim.Track(name_or_path)``: the bundled tracks, or a track file,
  loaded once and shared by every race and environment made from it;
* ``carsim.run_race(...)``, ``carsim.run_trial(...)``: a headless race or time trial to its
  results (a dict: rows with position, driver, total time, best lap, gap, lap times; the
  state digest), optionally recorded to MCAP;
* ``carsim.Race(...)``: a race stepped from Python with external controls, its cars' states,
  standings, snapshots and restore, recording;
* ``carsim.verify(path)``, ``carsim.summary(path)``: a recording re-simulated bit for bit,
  and what it holds;
* ``carsim.gym``: the Gymnasium environments ``carsim/Race-v0`` and ``carsim/TimeTrial-v0``
  and ``VectorRaceEnv``, stepped in Rust;
* ``carsim.distributed``: batches of runs on Ray (``python -m carsim.distributed sweep``).

Errors: a setting out of range raises ``ValueError``; a file, track or recording that cannot
be used raises ``carsim.CarsimError`` naming it and the problem.
"""

from ._carsim import (
    OBS_FIELDS,
    PHYSICS_VERSION,
    CarsimError,
    Env,
    Race,
    Snapshot,
    Track,
    VecEnv,
    drift_params,
    drift_rhs,
    run_race,
    run_trial,
    summary,
    tracks,
    verify,
)

__all__ = [
    "OBS_FIELDS",
    "PHYSICS_VERSION",
    "CarsimError",
    "Env",
    "Race",
    "Snapshot",
    "Track",
    "VecEnv",
    "drift_params",
    "drift_rhs",
    "run_race",
    "run_trial",
    "summary",
    "tracks",
    "verify",
]
