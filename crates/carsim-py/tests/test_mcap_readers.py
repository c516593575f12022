"""A carsim recording read by the official MCAP readers that other tools use: the Python
`mcap` package (with `mcap-protobuf-support` for the protobuf channels) and the npm
`@mcap/core` and `@mcap/support` readers that Foxglove itself uses. Every JSON message is
validated against its channel's JSON Schema; carsim's protobuf states and inputs and Foxglove's
messages are decoded with the protobuf schemas recorded in the file, and the states read equal
the values carsim had, bit for bit."""

import json
import math
import os
import shutil
import struct
import subprocess
from pathlib import Path

import jsonschema
import pytest
from mcap.decoder import DecoderFactory as McapDecoderFactory
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

import carsim

HERE = Path(__file__).parent


class JsonDecoderFactory(McapDecoderFactory):
    """JSON messages as Python objects (the mcap package decodes no encoding by itself)."""

    def decoder_for(self, message_encoding, schema):
        return json.loads if message_encoding == "json" else None


@pytest.fixture(scope="module", params=["json", "protobuf"])
def recording(tmp_path_factory, request):
    path = tmp_path_factory.mktemp("mcap") / f"race-{request.param}.mcap"
    results = carsim.run_race(
        "oval", laps=1, opponents=1, seed=3, record=str(path), record_format=request.param
    )
    return path, results


#: The fields of a recorded state, as carsim's `car_state()` names them too.
STATE_FIELDS = (
    "step time x y z heading pitch roll speed acceleration rpm gear gear_label throttle brake "
    "steer wheel_angle grounded lateral_slip wheelspin lap gate distance position rubber_band "
    "yaw_rate side_slip front_slip_angle rear_slip_angle front_slip_ratio rear_slip_ratio "
    "front_load rear_load front_longitudinal_force rear_longitudinal_force front_lateral_force "
    "rear_lateral_force"
).split()
#: The fields a state may lack: the AI's rubber band, the tyre model's values.
OPTIONAL_FIELDS = set(STATE_FIELDS[STATE_FIELDS.index("rubber_band"):])
#: What `car_state()` gives for every car though a recording has it only for the tyre model's.
ALWAYS_IN_CAR_STATE = {"yaw_rate"}


def bits(value):
    """A value as what must match exactly: a double's bits (a negative zero is not zero)."""
    return struct.pack("<d", value) if isinstance(value, float) else value


@pytest.fixture(scope="module", params=["seed", "std"])
def stepped(tmp_path_factory, request):
    """A race recorded in protobuf while carsim's own state of each car is kept at every step:
    car 0 driven from here (its inputs recorded, steering a negative zero at first), car 1 by
    the AI; with either car model (the tyre model's states have its tyres' values too)."""
    path = tmp_path_factory.mktemp("mcap") / f"stepped-{request.param}.mcap"
    states = {0: [], 1: []}
    with carsim.Race(
        "oval", laps=1, opponents=1, seed=5, countdown=1.0, record=str(path), model=request.param
    ) as race:
        last = race.steps
        for k in range(1600):
            race.set_controls(throttle=0.7, steer=-0.0 if k < 800 else 0.05)
            race.step()
            # States are recorded for the steps that move the world (from GO).
            if race.steps > last:
                for car in states:
                    states[car].append(race.car_state(car))
            last = race.steps
    return path, states


def test_the_official_python_reader_decodes_every_protobuf_state_as_carsim_had_it(stepped):
    path, live = stepped
    read = {0: [], 1: []}
    inputs = []
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, _, decoded in reader.iter_decoded_messages(
            topics=["/car/0/state", "/car/1/state", "/car/0/inputs"]
        ):
            assert channel.message_encoding == "protobuf" and schema.encoding == "protobuf"
            if channel.topic.endswith("/inputs"):
                assert schema.name == "carsim.Inputs"
                assert decoded.throttle == 0.7
                inputs.append(decoded.steer)
                continue
            assert schema.name == "carsim.CarState"
            car = int(channel.topic.split("/")[2])
            read[car].append(decoded)
    for car, states in live.items():
        assert len(read[car]) == len(states) > 1000
        for decoded, state in zip(read[car], states):
            for field in STATE_FIELDS:
                if field in OPTIONAL_FIELDS and not decoded.HasField(field):
                    if field in ALWAYS_IN_CAR_STATE:
                        continue
                    value = None
                else:
                    value = getattr(decoded, field)
                assert bits(value) == bits(state[field]), (car, state["step"], field)
    # Car 0 is driven from here (no rubber band), car 1 by the AI.
    assert live[0][-1]["rubber_band"] is None and live[1][-1]["rubber_band"] is not None
    # The raw steering read back with its sign: a negative zero, then 0.05.
    assert len(inputs) == len(live[0])
    assert bits(inputs[0]) == bits(-0.0) != bits(0.0) and inputs[-1] == 0.05


def test_foxgloves_own_reader_decodes_every_protobuf_state_as_carsim_had_it(stepped):
    path, live = stepped
    every = read_with_node(path, "/car/1/state")["every"]
    assert len(every) == len(live[1])
    for decoded, state in zip(every, live[1]):
        for field in STATE_FIELDS:
            # JSON numbers carry no negative zero: compared as numbers, every digit kept.
            expected = state[field]
            got = decoded.get(field)
            if field in ALWAYS_IN_CAR_STATE and got is None:
                continue
            if isinstance(expected, float):
                assert got == expected or (math.isnan(expected) and math.isnan(got)), field
            else:
                assert got == expected, (state["step"], field)


def test_the_python_mcap_reader_reads_every_message_and_each_matches_its_schema(recording):
    path, results = recording
    counts = {}
    validators = {}
    kinds = set()
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory(), JsonDecoderFactory()])
        summary = reader.get_summary()
        # Two cars' states, the events, Foxglove's scene, transforms and log, a line per car
        # (the autopilot that drives the player, like the AI, needs no recorded inputs).
        assert summary.statistics.channel_count == 2 + 1 + 3 + 2
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.message_encoding == "json":
                assert schema.encoding == "jsonschema"
                if schema.id not in validators:
                    document = json.loads(schema.data)
                    jsonschema.Draft202012Validator.check_schema(document)
                    validators[schema.id] = jsonschema.Draft202012Validator(document)
                # Raises, naming the field, if the message breaks its schema.
                validators[schema.id].validate(decoded)
                if channel.topic == "/events":
                    kinds.add(decoded["kind"])
                if channel.topic.endswith("/state"):
                    assert isinstance(decoded["gear"], int)
                    assert decoded["gear_label"] in {"R", "N", "1", "2", "3", "4", "5", "6"}
            else:
                assert channel.message_encoding == "protobuf"
                if channel.topic.startswith("/car/") and not channel.topic.endswith("/line"):
                    assert schema.name.startswith("carsim.")
                    if channel.topic.endswith("/state"):
                        assert isinstance(decoded.gear, int)
                        assert decoded.gear_label in {"R", "N", "1", "2", "3", "4", "5", "6"}
                    continue
                assert schema.name.startswith("foxglove.")
                if channel.topic == "/scene":
                    track, *cars = decoded.entities
                    assert track.frame_id == "world" and len(track.triangles) == 3
                    assert [c.frame_id for c in cars] == ["car/0", "car/1"]
                elif channel.topic == "/tf":
                    assert decoded.parent_frame_id == "world"
                    assert decoded.child_frame_id in {"car/0", "car/1"}
                elif channel.topic == "/log":
                    assert decoded.name == "carsim" and decoded.message
        assert sum(counts.values()) == summary.statistics.message_count
    steps = results["steps"]
    # Steps counted by the race include the countdown; states are recorded from GO.
    assert counts["/car/0/state"] == counts["/car/1/state"] > 0.9 * steps
    assert counts["/log"] == counts["/events"]
    assert counts["/scene"] == 1
    assert {"countdown", "go", "lap_completed", "finished", "race_finished"} <= kinds


def node_modules():
    """Where test.sh installed @mcap/core and @mcap/support (CARSIM_NODE_MODULES)."""
    where = os.environ.get("CARSIM_NODE_MODULES")
    found = where and Path(where, "@mcap", "core").is_dir() and shutil.which("node")
    if not found:
        # Where CI installed them (CARSIM_REQUIRE_NODE=1) this is a failure: the reader
        # Foxglove uses must have been run.
        if os.environ.get("CARSIM_REQUIRE_NODE") == "1":
            pytest.fail(f"CARSIM_REQUIRE_NODE=1 but node or @mcap/core is missing (CARSIM_NODE_MODULES={where!r})")
        pytest.skip("node or @mcap/core is not installed (test.sh installs them)")
    return where


def read_with_node(path, every_topic=None):
    """What js/read_mcap.cjs, with Foxglove's readers, reports of the recording at `path`
    (every message of `every_topic` as well, when given)."""
    topic = [every_topic] if every_topic else []
    out = subprocess.run(
        ["node", str(HERE / "js" / "read_mcap.cjs"), str(path), *topic],
        env={**os.environ, "NODE_PATH": node_modules()},
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_foxgloves_own_reader_reads_it_through_its_indexes_and_as_a_stream(recording):
    path, results = recording
    report = read_with_node(path)
    topics = report["topics"]
    # Through the summary and the chunk and message indexes, and front to back with CRCs.
    assert report["ordered"] and report["footer"] and report["done"]
    assert report["streamed"] == report["messageCount"] == sum(t["count"] for t in topics.values())
    assert topics["/car/0/state"]["schema"] == "carsim.CarState"
    last = topics["/car/0/state"]["last"]
    assert isinstance(last["gear"], int) and last["lap"] >= 1
    assert topics["/events"]["last"]["kind"] == "race_finished"
    assert topics["/events"]["last"]["results"]["laps"] == 1
    scene = topics["/scene"]["first"]
    assert scene["entities"][0]["id"] == "track"
    assert all(t["points"] > 0 for t in scene["entities"][0]["triangles"])
    assert {e["frame_id"] for e in scene["entities"][1:]} == {"car/0", "car/1"}
    assert topics["/tf"]["schema"] == "foxglove.FrameTransform"
    assert topics["/log"]["last"]["message"].startswith("race over: P1 ")
    assert topics["/car/0/line"]["schema"] == "foxglove.PosesInFrame"
    assert len(topics["/car/0/line"]["first"]["poses"]) > 10
