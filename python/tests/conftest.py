"""Fixtures: the `modnav` binary (MODNAV_BIN, else the workspace's target/debug/modnav) and a
generated two-room apartment with its long-tail ObjectNav dataset."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def modnav_bin():
    return os.environ.get("MODNAV_BIN") or str(ROOT / "target" / "debug" / "modnav")


@pytest.fixture(scope="session")
def world(tmp_path_factory):
    d = tmp_path_factory.mktemp("world")
    run = lambda *a: subprocess.run([modnav_bin(), *a], check=True, capture_output=True)
    run("scene", "gen", "--seed", "34", "--rooms", "2", "--out", str(d / "scenes"))
    run("dataset", "build", "--rare", "--los", "raycast", "--seed", "4", "--scenes", str(d / "scenes"),
        "--out", str(d / "ds"), "--cache", str(d / "cache"))
    return d


@pytest.fixture
def config(world, tmp_path):
    """A small run: 3 episodes at 48×36, 12 steps at most, habitat-lab key names where they exist."""
    return {
        "dataset": str(world / "ds" / "val.json.gz"),
        "scenes": str(world / "scenes"),
        "cache": str(world / "cache"),
        "out": str(tmp_path / "python"),
        "limit": 3,
        "habitat": {
            "environment": {"max_episode_steps": 12},
            "simulator": {"agents": {"main_agent": {"sim_sensors": {"rgb_sensor": {"width": 48, "height": 36}}}}},
        },
    }


def modnav_eval(config, agent_cmd, out):
    """`modnav eval --agent exec:CMD` on the same settings; its results by episode key."""
    import json
    sets = [f"{k}={json.dumps(v)}" for k, v in
            [("dataset", config["dataset"]), ("scenes", config["scenes"]), ("cache", config["cache"]),
             ("out", str(out)), ("policy", "exec"), ("external.command", agent_cmd)]]
    sets += ["limit=3", "max_steps=12", "agent.width=48", "agent.image_height=36"]
    args = [modnav_bin(), "eval"]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True, capture_output=True)
    return results(out)


def results(out):
    import json
    rows = [json.loads(l) for l in (pathlib.Path(out) / "results.jsonl").read_text().splitlines()]
    return {r["key"]: r for r in rows}
