"""`fonav eval --record`: the MCAP file of one S3 episode, read back with the PyPI `mcap` reader.

Checks the topics, their schemas and encodings, the message counts against the run's
records.jsonl, a few values against the scenario file and the record, and that the same seed
gives the same bytes. tools/test.sh runs it with FONAV_BIN=target/debug/fonav; the episode uses
DWA (it returns plans) with the constant-velocity predictor (ellipses in every slot): a
30-tick episode that a debug build runs in a few seconds.
"""

import json
import math
import subprocess
import tomllib
from pathlib import Path

import pytest
from mcap.reader import make_reader
from _common import ROOT, fonav_bin

SCENARIO = ROOT / "sim" / "scenarios" / "s3.toml"
TICK_NS = 200_000_000  # timing.tick_s = 0.2 in s3's preset


def record(tmp: Path, name: str) -> tuple[Path, dict]:
    """Runs one S3 episode with --record; returns the file and the run's record line."""
    out = tmp / name
    cmd = [
        str(fonav_bin()), "eval", "--scenario", "s3", "--controller", "dwa",
        "--predictor", "cvm", "--runs", "1", "--seed", "1", "--threads", "1",
        "--out", str(out / "runs"), "--record", str(out / "rec"), "--json",
    ]
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert res.returncode == 0, res.stderr
    run_dir = Path(json.loads(res.stdout)["run_dir"])
    line = (run_dir / "records.jsonl").read_text().splitlines()[0]
    return out / "rec" / "s3-run0.mcap", json.loads(line)


@pytest.fixture(scope="module")
def episode(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("mcap")
    path, rec = record(tmp, "a")
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        messages = [
            (channel.topic, schema.name, msg.log_time, json.loads(msg.data))
            for schema, channel, msg in reader.iter_messages(log_time_order=True)
        ]
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    return {"tmp": tmp, "path": path, "record": rec, "summary": summary,
            "messages": messages, "metadata": metadata}


def by_topic(ep, topic):
    return [(t, m) for top, _, t, m in ep["messages"] if top == topic]


def entity(update, eid):
    found = [e for e in update["entities"] if e["id"] == eid]
    assert len(found) == 1, eid
    return found[0]


def test_topics_schemas_and_encodings(episode):
    s = episode["summary"]
    topics = {c.topic: (s.schemas[c.schema_id].name, s.schemas[c.schema_id].encoding,
                        c.message_encoding) for c in s.channels.values()}
    assert topics == {
        "/map": ("foxglove.SceneUpdate", "jsonschema", "json"),
        "/scene": ("foxglove.SceneUpdate", "jsonschema", "json"),
        "/robot_0/cmd": ("fonav.Command", "jsonschema", "json"),
        "/robot_1/cmd": ("fonav.Command", "jsonschema", "json"),
    }
    for schema in s.schemas.values():
        assert json.loads(schema.data)["title"] == schema.name


def test_message_counts_match_the_record(episode):
    rec, s = episode["record"], episode["summary"]
    counts = {s.channels[c].topic: n for c, n in s.statistics.channel_message_counts.items()}
    assert rec["ticks"] > 20
    assert counts == {
        "/map": 1,
        "/scene": rec["ticks"] + 1,  # ticks 0..=ticks
        "/robot_0/cmd": len(rec["robots"][0]["commands"]),
        "/robot_1/cmd": len(rec["robots"][1]["commands"]),
    }
    assert episode["metadata"]["fonav.episode"]["ticks"] == str(rec["ticks"])


def test_log_time_is_simulated_time(episode):
    scene = by_topic(episode, "/scene")
    for k, (t, m) in enumerate(scene):
        assert t == k * TICK_NS
        for e in m["entities"]:
            assert e["frame_id"] == "map"
            assert e["timestamp"]["sec"] * 10**9 + e["timestamp"]["nsec"] == t
    for k, (t, m) in enumerate(by_topic(episode, "/robot_0/cmd")):
        assert t == k * TICK_NS
        assert m["timestamp"] == {"sec": t // 10**9, "nsec": t % 10**9}


def test_first_poses_and_people_match_the_scenario(episode):
    scenario = tomllib.loads(SCENARIO.read_text())
    t0, first = by_topic(episode, "/scene")[0]
    assert t0 == 0
    for i, robot in enumerate(scenario["robots"]):
        e = entity(first, f"robot/{i}")
        pos = e["cylinders"][0]["pose"]["position"]
        assert (pos["x"], pos["y"]) == pytest.approx(tuple(robot["start"]), abs=1e-12)
        q = e["arrows"][0]["pose"]["orientation"]
        heading = 2 * math.atan2(q["z"], q["w"])
        assert heading == pytest.approx(math.radians(robot["heading_deg"]), abs=1e-9)
    people0 = episode["record"]["people"][0]
    for j, person in enumerate(scenario["people"]):
        pos = entity(first, f"person/{j}")["cylinders"][0]["pose"]["position"]
        assert (pos["x"], pos["y"]) == (people0[j][0], people0[j][1])
        assert (pos["x"], pos["y"]) == pytest.approx(tuple(person["start"]), abs=1e-12)


def test_values_follow_the_record(episode):
    rec = episode["record"]
    scene = by_topic(episode, "/scene")
    _, last = scene[-1]
    for i, robot in enumerate(rec["robots"]):
        pos = entity(last, f"robot/{i}")["cylinders"][0]["pose"]["position"]
        end = robot["poses"][-1]
        assert (pos["x"], pos["y"]) == (end["x"], end["y"])
        cmds = [m for _, m in by_topic(episode, f"/robot_{i}/cmd")]
        assert [(c["v"], c["omega"]) for c in cmds] == [
            (c["v"], c["omega"]) for c in robot["commands"]]
    # The controllers' first tick: a plan per robot and the constant-velocity forecast.
    _, first = scene[0]
    assert len(entity(first, "plan/0")["lines"][0]["points"]) > 1
    forecast = entity(first, "forecast")
    assert len(forecast["cylinders"]) > len(rec["people"][0])
    # The map: the boundary and every obstacle as closed outlines, once.
    (_, m), = by_topic(episode, "/map")
    assert all(line["type"] == 1 for line in entity(m, "map")["lines"])


def test_the_same_seed_gives_the_same_bytes(episode):
    again, _ = record(episode["tmp"], "b")
    assert again.read_bytes() == episode["path"].read_bytes()
