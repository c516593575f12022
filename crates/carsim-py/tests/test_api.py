"""The Python API over carsim's Rust types: tracks, races and trials to results, a race
stepped from Python, snapshots, recordings and their verification, errors."""

import math
import os
import stat
from pathlib import Path

import numpy as np
import pytest

import carsim


CIRCUITS = {  # official lengths, m (the TUM racetrack database's README)
    "monza": 5793, "hockenheim": 4574, "nuerburgring": 5148, "silverstone": 5891,
    "spielberg": 4318, "brandshatch": 3908, "zandvoort": 4307, "catalunya": 4655,
}


def test_the_bundled_tracks_load_and_measure_their_laps():
    names = carsim.tracks()
    assert names[:3] == ["oval", "hill", "figure8"]
    assert set(names[3:]) == set(CIRCUITS)
    for name, official in CIRCUITS.items():
        # Zandvoort's data is 0.22 % longer than its official length before any change.
        tolerance = 0.0035 if name == "zandvoort" else 0.002
        assert carsim.Track(name).length == pytest.approx(official, rel=tolerance), name
    oval = carsim.Track("oval")
    # Two 400 m straights and two 90 m-radius half circles.
    assert oval.length == pytest.approx(800 + 2 * math.pi * 90, rel=0.01)
    assert oval.gates > 3


def test_a_headless_race_gives_standings_and_is_the_same_for_the_same_seed():
    a = carsim.run_race("oval", laps=2, opponents=3, seed=4)
    b = carsim.run_race(carsim.Track("oval"), laps=2, opponents=3, seed=4)
    assert a == b
    rows = a["rows"]
    assert [r["position"] for r in rows] == [1, 2, 3, 4]
    assert sorted(r["driver"] for r in rows)[0:1] and "Player" in {r["driver"] for r in rows}
    winner = rows[0]
    assert winner["finished"] and len(winner["lap_times"]) == 2
    assert winner["total_time"] == pytest.approx(sum(winner["lap_times"]), abs=60)
    assert winner["best_lap"] == min(winner["lap_times"])
    other = carsim.run_race("oval", laps=2, opponents=3, seed=5)
    assert other["state_digest"] != a["state_digest"]


def test_a_heavier_car_is_slower_and_impossible_parameters_are_refused():
    base = carsim.run_trial("oval", laps=1)
    heavy = carsim.run_trial("oval", laps=1, car={"body.mass": 2400.0})
    assert heavy["rows"][0]["total_time"] > base["rows"][0]["total_time"]
    with pytest.raises(ValueError, match="mass"):
        carsim.run_trial("oval", laps=1, car={"body.mass": -5.0})
    with pytest.raises(ValueError, match="body.wings"):
        carsim.run_trial("oval", laps=1, car={"body.wings": 2.0})


def test_a_car_file_loads_and_a_broken_one_is_named(tmp_path):
    here = os.path.dirname(__file__)
    text = open(os.path.join(here, "..", "..", "..", "assets", "cars", "boxster-s.toml")).read()
    assert "mass = 1393.0" in text
    heavy = tmp_path / "heavy.toml"
    heavy.write_text(text.replace("mass = 1393.0", "mass = 2400.0"))
    same = carsim.run_trial("oval", laps=1, car={"body.mass": 2400.0})
    assert carsim.run_trial("oval", laps=1, car=str(heavy)) == same
    broken = tmp_path / "broken.toml"
    broken.write_text(text.replace("mass = 1393.0", "mass = \"heavy\""))
    with pytest.raises(carsim.CarsimError, match="broken.toml"):
        carsim.run_trial("oval", car=str(broken))
    with pytest.raises(carsim.CarsimError, match="missing.toml"):
        carsim.Env("oval", car=str(tmp_path / "missing.toml"))


def test_full_throttle_from_rest_is_bounded_by_grip_and_snapshots_go_back():
    race = carsim.Race("oval", laps=1, opponents=0, countdown=0.0)
    assert race.phase == "running" and race.drivers == ["Player"]
    race.set_controls(throttle=1.0, analog=True)
    race.step(100)
    speed = race.car_state()["speed"]
    # No car accelerates faster than its tyres' grip allows: v <= mu_s g t = 1.0 * 9.81 * 1 s.
    assert 3.0 < speed <= 9.81
    assert race.time == pytest.approx(1.0)
    saved = race.snapshot()
    race.step(200)
    later = race.car_state()
    race.restore(saved)
    assert race.car_state()["speed"] == speed
    race.step(200)
    assert race.car_state() == later


def test_events_and_standings_while_stepping():
    race = carsim.Race("oval", laps=1, opponents=2, seed=3)
    events = race.step(400)
    assert race.phase == "running"
    kinds = {e["kind"] for e in events}
    assert "go" in kinds
    standings = race.standings()
    assert [s["position"] for s in standings] == [1, 2, 3]
    assert {s["driver"] for s in standings} >= {"Player"}


def test_a_recorded_race_verifies_and_a_damaged_one_is_named(tmp_path):
    path = tmp_path / "race.mcap"
    results = carsim.run_race("oval", laps=1, opponents=1, seed=2, record=str(path))
    assert results["recording"] == str(path)
    assert carsim.verify(path) == {
        "status": "verified",
        "steps": results["steps"],
        "cars": 2,
        "laps": 2,
        "finished": True,
        "cut_off": None,
    }
    info = carsim.summary(path)
    assert info["cars"] == 2 and info["meta"]["track"] == "oval"
    assert info["record_format"] == "protobuf"
    # The same race in JSON: the same verdict, read the same way.
    text = tmp_path / "race-json.mcap"
    carsim.run_race("oval", laps=1, opponents=1, seed=2, record=str(text), record_format="json")
    assert carsim.summary(text)["record_format"] == "json"
    assert carsim.verify(text) == carsim.verify(path)
    with pytest.raises(ValueError, match="record_format"):
        carsim.run_race("oval", laps=1, record=str(tmp_path / "x.mcap"), record_format="cbor")
    # A session stopped half way verifies up to there.
    stopped = tmp_path / "stopped.mcap"
    with carsim.Race("oval", laps=1, opponents=1, record=str(stopped)) as race:
        race.set_controls(throttle=1.0, steer=0.02)
        race.step(700)
        with pytest.raises(ValueError, match="snapshot"):
            race.restore(race.snapshot())
    verdict = carsim.verify(stopped)
    assert verdict["status"] == "verified" and not verdict["finished"]
    assert verdict["steps"] == 700 - 300  # the states after the 3 s countdown
    # A truncated file: an error that names it, not a crash.
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(path.read_bytes()[:5000])
    with pytest.raises(carsim.CarsimError, match="cut.mcap"):
        carsim.verify(cut)
    # One cut off by a crash after its first chunks verifies up to the cut, and says so.
    killed = tmp_path / "killed.mcap"
    whole = path.read_bytes()
    killed.write_bytes(whole[: len(whole) * 2 // 3])
    verdict = carsim.verify(killed)
    assert verdict["status"] == "verified" and not verdict["finished"], verdict
    assert 0 < verdict["steps"] < results["steps"]
    assert "cut off" in verdict["cut_off"]


def test_bad_input_is_an_error_naming_it(tmp_path):
    with pytest.raises(carsim.CarsimError, match="nowhere.toml"):
        carsim.Track(str(tmp_path / "nowhere.toml"))
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 3\n[[[")
    with pytest.raises(carsim.CarsimError, match="bad.toml"):
        carsim.Race(str(bad))
    with pytest.raises(ValueError, match="laps"):
        carsim.Race("oval", laps=0)
    with pytest.raises(ValueError, match="player"):
        carsim.Race("oval", player="ghost")
    # As in the CLI, a recording's missing folder is made.
    nested = tmp_path / "no" / "such" / "dir.mcap"
    with carsim.Race("oval", laps=1, opponents=0, record=str(nested)) as race:
        race.step(10)
    assert nested.read_bytes().startswith(b"\x89MCAP0\r\n")


def test_a_recording_replaces_no_input_no_other_kind_and_no_recording_without_force(tmp_path):
    """The CLI's rule for outputs, in Python: an input, a file of another kind, a device or a
    FIFO is never replaced; an existing recording only with force=True; two races of one
    program never record to one file."""
    track = tmp_path / "t.toml"
    track.write_text((Path(__file__).parents[3] / "assets" / "tracks" / "oval.toml").read_text())
    before = track.read_bytes()
    with pytest.raises(carsim.CarsimError, match="t.toml"):
        carsim.run_race(str(track), laps=1, opponents=0, record=str(track))
    assert track.read_bytes() == before
    notes = tmp_path / "notes.mcap"
    notes.write_text("my notes")
    for force in (False, True):
        with pytest.raises(carsim.CarsimError, match="not a carsim recording"):
            carsim.run_race("oval", laps=1, opponents=0, record=str(notes), force=force)
    assert notes.read_text() == "my notes"
    fifo = tmp_path / "pipe.mcap"
    os.mkfifo(fifo)
    with pytest.raises(carsim.CarsimError, match="FIFO"):
        carsim.run_race("oval", laps=1, opponents=0, record=str(fifo))
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    path = tmp_path / "race.mcap"
    carsim.run_race("oval", laps=1, opponents=0, record=str(path))
    first = path.read_bytes()
    with pytest.raises(carsim.CarsimError, match="force=True"):
        carsim.run_race("oval", laps=1, opponents=0, seed=2, record=str(path))
    assert path.read_bytes() == first
    carsim.run_race("oval", laps=1, opponents=0, seed=2, record=str(path), force=True)
    assert path.read_bytes() != first
    shared = tmp_path / "shared.mcap"
    with carsim.Race("oval", laps=1, opponents=0, record=str(shared)):
        with pytest.raises(carsim.CarsimError, match="another carsim.Race"):
            carsim.Race("oval", laps=1, opponents=0, record=str(shared))


def test_controls_and_actions_out_of_range_are_refused_naming_the_field():
    race = carsim.Race("oval", opponents=0)
    for kwargs, field in [({"steer": math.nan}, "steer"), ({"throttle": math.inf}, "throttle"),
                          ({"brake": -5.0}, "brake"), ({"steer": 1.5}, "steer")]:
        with pytest.raises(ValueError, match=field):
            race.set_controls(**kwargs)
    env = carsim.Env("oval")
    env.reset(1)
    with pytest.raises(ValueError, match="steer"):
        env.step([math.nan] * 3)
    vec = carsim.VecEnv(4, "oval")
    vec.reset(1)
    with pytest.raises(ValueError, match=r"\(4, 3\)"):
        vec.step(np.zeros((3, 4), dtype=np.float32))
    with pytest.raises(ValueError, match="throttle"):
        vec.step(np.array([[0, 2, 0]] * 4, dtype=np.float32))


def test_sizes_and_settings_out_of_range_say_so_in_python_words():
    for n in (0, -1, 10**6, 10**12, 2**63):
        with pytest.raises((ValueError, OverflowError), match="num_envs|int"):
            carsim.VecEnv(n, "oval")
    with pytest.raises(ValueError, match="max_time") as e:
        carsim.Env("oval", max_time=1e300)
    assert "time_limit" not in str(e.value)
    with pytest.raises(ValueError, match="frame_skip"):
        carsim.Env("oval", frame_skip=-1)


def test_env_and_vecenv_take_their_keywords_as_a_python_function_does():
    for make, name in [(lambda **kw: carsim.Env("oval", **kw), "Env"),
                       (lambda **kw: carsim.VecEnv(2, "oval", **kw), "VecEnv")]:
        with pytest.raises(TypeError, match=rf"{name}\(\) got an unexpected keyword argument 'lapz'"):
            make(lapz=2)
        with pytest.raises(TypeError, match=rf"{name}\(\) argument 'laps'"):
            make(laps="two")
        with pytest.raises(OverflowError, match="'opponents'"):
            make(opponents=-1)
        with pytest.raises(ValueError, match="mode must be"):
            make(mode="drift")
    with pytest.raises(TypeError):
        carsim.Env("oval", "race")  # the options are keywords only
    # One set of options, two kinds of environment: the same first observation.
    options = dict(mode="trial", laps=2, frame_skip=3, ray_range=50.0, reward={"time": 0.5})
    one = carsim.Env("oval", **options).reset(7)
    many = carsim.VecEnv(2, "oval", **options).reset(7)
    assert np.array_equal(many[0], one)


def test_a_snapshot_of_a_race_with_another_car_is_refused():
    heavy = carsim.Race("oval", opponents=0, car={"body.mass": 1500})
    light = carsim.Race("oval", opponents=0)
    with pytest.raises(carsim.CarsimError, match="car parameters"):
        light.restore(heavy.snapshot())


def _hostile_paths(tmp_path, ext, device_numbers):
    """(what, path) for a FIFO, a private device node (where mknod is allowed), a folder."""
    cases = []
    fifo = tmp_path / f"fifo.{ext}"
    os.mkfifo(fifo)
    cases.append(("a FIFO", fifo))
    device = tmp_path / f"device.{ext}"
    try:
        os.mknod(device, 0o600 | stat.S_IFCHR, os.makedev(*device_numbers))
        cases.append(("a device node", device))
    except PermissionError:
        assert os.environ.get("CARSIM_REQUIRE_MKNOD") != "1", "mknod refused"
    folder = tmp_path / f"folder.{ext}"
    folder.mkdir()
    (folder / "inside.txt").write_text("kept")
    cases.append(("a folder", folder))
    return cases


def _seen(path):
    st = os.lstat(path)
    if stat.S_ISREG(st.st_mode):
        return ("file", path.read_bytes())
    if stat.S_ISDIR(st.st_mode):
        return ("folder", sorted(os.listdir(path)))
    return (stat.S_IFMT(st.st_mode), st.st_rdev)


class _Hang(Exception):
    pass


def _within(seconds, call):
    """Runs call(), failing if it has not returned in `seconds` (a read of a FIFO hangs)."""
    import signal

    def alarm(*_):
        raise _Hang()

    old = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(seconds)
    try:
        return call()
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def test_every_entry_point_reads_only_regular_files(tmp_path):
    """Each Python entry point that reads a file, pointed at a FIFO, a /dev/zero-like device
    and a folder: an error naming the path, at once, and the path unchanged."""
    readers = [
        ("Track", lambda p: carsim.Track(p)),
        ("Race(track)", lambda p: carsim.Race(p)),
        ("Race(car=)", lambda p: carsim.Race("oval", car=p)),
        ("run_trial(track)", lambda p: carsim.run_trial(p, laps=1)),
        ("Env(track)", lambda p: carsim.Env(p)),
        ("VecEnv(track)", lambda p: carsim.VecEnv(2, p)),
        ("verify", lambda p: carsim.verify(p)),
        ("summary", lambda p: carsim.summary(p)),
    ]
    cases = _hostile_paths(tmp_path, "toml", (1, 5))
    for name, read in readers:
        for what, path in cases:
            before = _seen(path)
            with pytest.raises((carsim.CarsimError, ValueError)) as refused:
                _within(20, lambda: read(str(path)))
            assert path.name in str(refused.value), (name, what, refused.value)
            assert _seen(path) == before, (name, what)
    # Memory stays bounded: a read of the /dev/zero-like node until memory runs out would
    # push this process's peak far past it (ru_maxrss is in KiB on Linux).
    import resource

    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss << 10
    assert peak < 2 << 30, f"{peak >> 20} MiB"


def test_every_entry_point_that_records_replaces_nothing_it_should_not(tmp_path):
    """record= of Race, run_race and run_trial against a FIFO, a device node like /dev/null,
    a folder, a file of another kind and the call's own track file."""
    track = tmp_path / "own.toml"
    track.write_text((Path(__file__).parents[3] / "assets" / "tracks" / "oval.toml").read_text())
    notes = tmp_path / "notes.mcap"
    notes.write_text("my notes")
    cases = _hostile_paths(tmp_path, "mcap", (1, 3))
    cases += [("a file of another kind", notes), ("its own track", track)]
    writers = [
        ("Race", lambda p, f: carsim.Race(str(track), laps=1, opponents=0, record=p, force=f)),
        (
            "run_race",
            lambda p, f: carsim.run_race(str(track), laps=1, opponents=0, record=p, force=f),
        ),
        ("run_trial", lambda p, f: carsim.run_trial(str(track), laps=1, record=p, force=f)),
    ]
    for name, write in writers:
        for what, path in cases:
            before = _seen(path)
            # force=True replaces only a recording, none of these.
            for force in (False, True):
                with pytest.raises(carsim.CarsimError) as refused:
                    _within(60, lambda: write(str(path), force))
                assert path.name in str(refused.value), (name, what, force, refused.value)
            assert _seen(path) == before, (name, what)
    leftovers = [n for n in os.listdir(tmp_path) if ".tmp-" in n or n.endswith(".lock")]
    assert not leftovers, leftovers


def test_states_and_events_have_the_recordings_plain_shapes(tmp_path):
    """car_state() and step()'s events use a recording's field names and flat dicts: gear a
    number with its label, events a dict with a snake_case kind."""
    path = tmp_path / "r.mcap"
    with carsim.Race("oval", laps=1, opponents=1, seed=4, record=str(path)) as race:
        events = []
        while race.phase == "countdown":
            events += race.step()
        race.set_controls(throttle=1.0)
        events += race.step(400)
        state = race.car_state()
        assert state["gear"] in (1, 2) and state["gear_label"] == str(state["gear"])
        assert isinstance(state["x"], float) and isinstance(state["y"], float)
        assert state["position"] in (1, 2) and state["speed"] > 10
        assert abs(state["lateral"]) < 10 and state["driven"] > 0
    assert all(isinstance(e, dict) and isinstance(e["kind"], str) for e in events)
    kinds = [e["kind"] for e in events]
    assert kinds[:4] == ["countdown", "countdown", "countdown", "go"], kinds[:5]
    assert events[0] == {"kind": "countdown", "count": 3}
    assert "shift" in kinds
    # The same shapes as the recording's events.
    recorded = carsim.summary(str(path))["events"]
    assert recorded[: len(kinds)][:4] == events[:4]


def test_the_tyre_model_is_chosen_by_model_and_its_tyres_are_in_every_state(tmp_path):
    path = tmp_path / "std.mcap"
    results = carsim.run_race("oval", laps=1, opponents=1, model="std", record=str(path))
    assert all(row["finished"] and row["resets"] == 0 for row in results["rows"])
    assert carsim.verify(str(path))["status"] == "verified"
    with carsim.Race("oval", laps=1, opponents=1, model="std", countdown=0.0) as race:
        race.set_controls(throttle=1.0)
        race.step(200)
        state = race.car_state(0)
        # A full-throttle start spins the rear tyres: negative slip, forward force, a load.
        assert state["rear_slip_ratio"] < 0 and state["rear_longitudinal_force"] > 1000
        assert state["rear_load"] > state["front_load"] > 0
        assert state["side_slip"] is not None and state["yaw_rate"] is not None
    with carsim.Race("oval", laps=1, opponents=0) as race:
        race.step(10)
        # The seed's model has no tyres to report.
        assert race.car_state(0)["rear_slip_ratio"] is None
    with pytest.raises(ValueError, match="seed and std"):
        carsim.run_race("oval", laps=1, model="tyres")
    # A car file without a chassis cannot take the tyre model, and says so.
    with pytest.raises(ValueError, match=r"needs a \[chassis\] section"):
        text = (Path(__file__).parents[3] / "assets" / "cars" / "boxster-s.toml").read_text()
        mine = tmp_path / "no-chassis.toml"
        mine.write_text(text.split("\n[chassis]\n")[0])
        carsim.run_race("oval", laps=1, car=str(mine), model="std")
