"""carsim's single-track drift model (CommonRoad's STD) against CommonRoad's own implementation:
`vehicle_dynamics_std` of the `commonroad-vehicle-models` package (3.0.2, BSD), with the same
parameters (its set 2, a BMW 320i, and its tyre set), on 10,000 random states within the
model's range, the low-speed blend into the kinematic model included.

carsim follows the package's current `vehicle_dynamics_std`. The package's own
`unit_tests/test_derivatives.py` still expects, for `test_std`, the values of
`vehicle_dynamics_std_old` (11.3401 against the current function's 11.3592 in the fourth
derivative), so that test is not the reference."""

import math
import random

# Installed by test.sh (commonroad-vehicle-models); a missing reference fails, never skips.
from vehiclemodels.parameters_vehicle2 import parameters_vehicle2
from vehiclemodels.vehicle_dynamics_std import vehicle_dynamics_std

import carsim

#: carsim's names for CommonRoad's parameters.
NAMES = {"a": "a", "b": "b", "m": "m", "i_z": "I_z", "h_s": "h_s", "r_w": "R_w",
         "i_y_w": "I_y_w", "t_sb": "T_sb", "t_se": "T_se"}


def test_carsim_uses_commonroads_parameter_set_2_and_its_tyres():
    ours = carsim.drift_params()
    theirs = parameters_vehicle2()
    for name, their_name in NAMES.items():
        assert ours[name] == getattr(theirs, their_name), name
    for name in ("min", "max", "v_min", "v_max"):
        assert ours["steering"][name] == getattr(theirs.steering, name), name
    for name in ("v_min", "v_max", "v_switch", "a_max"):
        assert ours["longitudinal"][name] == getattr(theirs.longitudinal, name), name
    for name, value in ours["tyre"].items():
        assert value == getattr(theirs.tire, name), name


def close(ours, theirs):
    """Equal to 1e-12 relative (1e-12 absolute near zero: a derivative that cancels to ~0)."""
    return abs(ours - theirs) <= 1e-12 * max(abs(theirs), 1.0)


def random_state(rng):
    """A state within the model's range: speeds from standstill (the kinematic blend) to
    45 m/s, slip and yaw rate of a car sliding, wheels from locked to spinning."""
    speed = rng.choice([rng.uniform(0.0, 0.4), rng.uniform(0.0, 45.0)])
    r_w = 0.344
    return [
        rng.uniform(-500, 500),
        rng.uniform(-500, 500),
        rng.uniform(-1.0, 1.0),
        speed,
        rng.uniform(-math.pi, math.pi),
        rng.uniform(-2.0, 2.0),
        rng.uniform(-0.5, 0.5),
        max(0.0, speed / r_w * rng.uniform(0.0, 1.6)),
        max(0.0, speed / r_w * rng.uniform(0.0, 1.6)),
    ]


def test_the_right_hand_side_matches_commonroads_vehicle_dynamics_std():
    p = parameters_vehicle2()
    rng = random.Random(20201023)
    worst = 0.0
    blended = 0
    for _ in range(10_000):
        x = random_state(rng)
        u = [rng.uniform(-0.5, 0.5), rng.uniform(-12.0, 12.0)]
        theirs = vehicle_dynamics_std(list(x), list(u), p)
        ours = carsim.drift_rhs(x, u)
        blended += x[3] < 0.4
        for k, (a, b) in enumerate(zip(ours, theirs)):
            assert close(a, b), (k, x, u, a, b)
            worst = max(worst, abs(a - b) / max(abs(b), 1.0))
    # The low-speed blend was exercised, and the comparison is not trivially exact everywhere.
    assert blended > 2000
    print(f"worst relative difference {worst:.2e}")
