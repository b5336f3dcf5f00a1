"""modnav for Python: habitat-lab's ``Env`` and ``Benchmark`` over modnav's simulator.

A habitat-lab agent (``reset()``, ``act(observations) -> {"action": id}``) runs unchanged::

    import modnav
    metrics = modnav.Benchmark("run.toml").evaluate(MyAgent(), num_episodes=10)

``config`` is a modnav run config (a TOML path, as ``modnav eval --config``), a dict of settings
(nested or dotted keys; modnav's names, or habitat-lab's where they map one to one, e.g.
``habitat.environment.max_episode_steps``), or ``None``; keyword arguments override it
(``out="runs/mine"``). docs/agents.md has the details.
"""

import json
import os
from collections import defaultdict

from ._modnav import PROTOCOL
from ._modnav import Env as _Env

__all__ = ["Env", "Benchmark", "PROTOCOL"]


def _literal(v):
    """A TOML literal for a setting's value."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, (str, os.PathLike)):
        return json.dumps(os.fspath(v))
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_literal(x) for x in v) + "]"
    raise TypeError(f"setting value {v!r}: expected a bool, number, string, path or list")


def _sets(settings, prefix=""):
    for k, v in settings.items():
        if isinstance(v, dict):
            yield from _sets(v, f"{prefix}{k}.")
        else:
            yield f"{prefix}{k}={_literal(v)}"


def _open(config, overrides):
    path, settings = None, {}
    if isinstance(config, dict):
        settings = dict(config)
    elif config is not None:
        path = os.fspath(config)
    settings.update(overrides)
    return _Env(path, list(_sets(settings)))


class Env:
    """habitat-lab's ``Env``: ``reset()``, ``step(action)``, ``episode_over``, ``get_metrics()``,
    ``current_episode``; observations as habitat-lab's ObjectNav sensors name and shape them
    (``rgb`` H×W×3 uint8, ``depth`` H×W×1 float32, ``objectgoal``, ``gps``, ``compass``)."""

    def __init__(self, config=None, **overrides):
        self._env = _open(config, overrides)

    def reset(self):
        return self._env.reset()

    def step(self, action):
        return self._env.step(action)

    @property
    def episode_over(self):
        return self._env.episode_over

    @property
    def number_of_episodes(self):
        return self._env.number_of_episodes

    @property
    def episodes_left(self):
        """Episodes not yet started."""
        return self._env.episodes_left

    @property
    def current_episode(self):
        return self._env.current_episode

    def get_metrics(self):
        return self._env.get_metrics()

    def close(self):
        """Writes results.jsonl, run.json, run.toml and the summaries; returns summary.md's text."""
        return self._env.close()

    @property
    def out(self):
        return self._env.out


class Benchmark:
    """habitat-lab's ``Benchmark``: ``evaluate(agent, num_episodes=None)`` runs habitat-lab's
    episode loop and returns the mean of each metric; the run's results.jsonl and summaries are
    written to the config's ``out`` (``self.summary`` holds summary.md's text)."""

    def __init__(self, config=None, **overrides):
        self._env = Env(config, **overrides)
        self.summary = None

    def evaluate(self, agent, num_episodes=None):
        total = self._env.number_of_episodes
        if num_episodes is None:
            num_episodes = total
        elif num_episodes > total:
            raise ValueError(f"num_episodes ({num_episodes}) exceeds the dataset's {total} episodes")
        sums = defaultdict(float)
        count = 0
        # Episodes that cannot start are recorded with their reason and skipped by reset().
        while count < num_episodes and self._env.episodes_left > 0:
            observations = self._env.reset()
            agent.reset()
            while not self._env.episode_over:
                observations = self._env.step(agent.act(observations))
            for k, v in self._env.get_metrics().items():
                sums[k] += v
            count += 1
        # Written only when the loop completes: an exception leaves no results as if complete.
        self.summary = self._env.close()
        return {k: v / count for k, v in sums.items()} if count else {}
