"""A carsim recording read by the official MCAP readers that other tools use: the Python
`mcap` package (with `mcap-protobuf-support` for Foxglove's schemas) and the npm `@mcap/core`
reader that Foxglove itself uses. Every JSON message is validated against its channel's JSON
Schema, and Foxglove's messages are decoded with the protobuf schemas recorded in the file."""

import json
import os
import shutil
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


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    path = tmp_path_factory.mktemp("mcap") / "race.mcap"
    results = carsim.run_race("oval", laps=1, opponents=1, seed=3, record=str(path))
    return path, results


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


def test_foxgloves_own_reader_reads_it_through_its_indexes_and_as_a_stream(recording):
    path, results = recording
    modules = node_modules()
    out = subprocess.run(
        ["node", str(HERE / "js" / "read_mcap.cjs"), str(path)],
        env={**os.environ, "NODE_PATH": modules},
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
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
