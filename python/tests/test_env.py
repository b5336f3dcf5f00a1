"""modnav's Python package: habitat-lab's Env/Benchmark loop, observations as habitat-lab's
ObjectNav sensors give them, metrics equal to `modnav eval`'s for the same actions (the same agent
run through the agent protocol), and an agent written against habitat-lab's own `habitat.Agent`
base class evaluated unchanged."""

import math
import os
import pathlib
import sys

import numpy as np
import pytest

import modnav
from conftest import ROOT, modnav_eval, results

sys.path.insert(0, str(ROOT / "examples"))
import agent as example  # noqa: E402  (examples/agent.py: ReactiveAgent and the protocol loop)

SCRIPT = [1, 1, 2, 1, 3, 1, 1, 2, 2, 1, 0]


class ScriptedAgent:
    """The same fixed actions every episode (ids; the last is STOP)."""

    def reset(self):
        self.k = 0

    def act(self, observations):
        a = SCRIPT[min(self.k, len(SCRIPT) - 1)]
        self.k += 1
        return {"action": a}


def through_protocol(cls):
    """The same agent class behind the agent protocol (serve.py), as `modnav eval` runs it."""
    return f"{sys.executable} {pathlib.Path(__file__).parent / 'serve.py'} {cls}"


COMPARED = ("agent_error", "success", "spl", "soft_spl", "distance_to_goal", "steps", "actions", "final_position", "stop_called")


@pytest.mark.parametrize("cls", ["ScriptedAgent", "ReactiveAgent"])
def test_metrics_equal_modnav_eval_for_the_same_actions(config, tmp_path, cls):
    agent = ScriptedAgent() if cls == "ScriptedAgent" else example.ReactiveAgent()
    bench = modnav.Benchmark(config)
    means = bench.evaluate(agent)
    assert set(means) == {"success", "spl", "soft_spl", "distance_to_goal"}
    mine = results(config["out"])
    assert len(mine) == 3 and "episodes" in bench.summary
    theirs = modnav_eval(config, through_protocol(cls), tmp_path / "eval")
    assert mine.keys() == theirs.keys()
    for key in mine:
        for field in COMPARED:
            a, b = mine[key].get(field), theirs[key].get(field)
            if isinstance(a, float) and isinstance(b, float):
                # `modnav eval` re-reads its results.jsonl once (serde_json's default float
                # parsing may land one ulp off); the values are the same f32 measures.
                assert a == pytest.approx(b, rel=1e-12, abs=1e-15), (key, field)
            else:
                assert a == b, (key, field, theirs[key].get("agent_error"))
    # The returned means are habitat-lab's: the mean of each metric over the episodes.
    for m in ("success", "spl", "soft_spl", "distance_to_goal"):
        vals = [float(r[m]) for r in mine.values()]
        assert means[m] == pytest.approx(sum(vals) / len(vals), rel=1e-6)
    if cls == "ScriptedAgent":
        assert all(r["actions"] == "FFLFRFFLLFS"[: r["steps"]] for r in mine.values())


def test_observations_are_habitat_labs(config):
    env = modnav.Env(config)
    obs = env.reset()
    assert obs["rgb"].shape == (36, 48, 3) and obs["rgb"].dtype == np.uint8
    assert obs["depth"].shape == (36, 48, 1) and obs["depth"].dtype == np.float32
    assert 0.0 <= obs["depth"].min() and obs["depth"].max() <= 1.0 and obs["depth"].max() > 0
    assert obs["gps"].shape == (2,) and obs["compass"].shape == (1,) and obs["objectgoal"].shape == (1,)
    assert obs["objectgoal"].dtype == np.int64 and obs["objectgoal"][0] == env.current_episode["objectgoal"] >= 0
    assert np.allclose(obs["gps"], 0) and np.allclose(obs["compass"], 0)
    for _ in range(3):
        obs = env.step("turn_left")
    # habitat-lab's EpisodicCompassSensor: counter-clockwise positive; three 30° turns = π/2.
    assert obs["compass"][0] == pytest.approx(math.pi / 2, abs=1e-3)
    assert not env.episode_over
    env.step({"action": 0})
    assert env.episode_over and env.get_metrics()["success"] in (0.0, 1.0)
    with pytest.raises(RuntimeError, match="episode is over"):
        env.step(1)
    with pytest.raises(ValueError, match="unknown action"):
        modnav.Env(dict(config, out=config["out"] + "2")).step("jump")


def test_unknown_habitat_keys_are_errors(config):
    bad = dict(config, habitat={"simulator": {"habitat_sim_v0": {"gpu_device_id": 0}}})
    with pytest.raises(RuntimeError, match="gpu_device_id"):
        modnav.Env(bad)


def test_a_habitat_lab_agent_runs_unchanged(config):
    # habitat-lab from its PyPI wheel, without habitat-sim: `import habitat` imports habitat-sim's
    # compiled modules (habitat_sim, magnum, corrade) at import time only, so stand-ins for those
    # three are installed first (python/tests/stand_ins.py); nothing of them runs below.
    import stand_ins  # noqa: F401

    if os.environ.get("MODNAV_REQUIRE_TOOLS"):
        import habitat  # scripts/test.sh installs habitat-lab: its absence is a failure there
    else:
        habitat = pytest.importorskip("habitat")

    class ForwardThenStop(habitat.Agent):  # written against habitat-lab's own base class
        def reset(self):
            self.steps = 0

        def act(self, observations):
            self.steps += 1
            assert observations["depth"].shape[-1] == 1 and observations["rgb"].shape[-1] == 3
            return {"action": 0 if self.steps > 4 else 1}

    assert issubclass(ForwardThenStop, habitat.core.agent.Agent)
    means = modnav.Benchmark(config).evaluate(ForwardThenStop(), num_episodes=2)
    rows = results(config["out"])
    assert len(rows) == 2 and all(r["actions"] == "FFFFS" for r in rows.values())
    assert means["success"] == pytest.approx(sum(float(r["success"]) for r in rows.values()) / 2)
