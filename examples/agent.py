#!/usr/bin/env python3
"""A modnav agent in Python: a habitat-lab-style agent (reset/act) behind modnav's agent protocol.

    modnav eval --agent "exec:python3 examples/agent.py" --dataset … --scenes … --out …

The protocol (docs/agents.md): JSON lines on stdin, one answer line per observation on stdout.
"""
import json
import sys

import numpy as np


class ReactiveAgent:
    """habitat.Agent's shape: reset(), act(observations) -> {"action": id}."""

    def reset(self):
        self.steps = 0

    def act(self, observations):
        self.steps += 1
        if self.steps > 100:
            return {"action": 0}  # stop
        depth = observations["depth"]  # H×W×1 float32, normalised over [min_depth, max_depth]
        h, w, _ = depth.shape
        ahead = depth[h // 3 : 2 * h // 3, w // 3 : 2 * w // 3]
        return {"action": 1 if ahead.min() > 0.1 else 2}  # move_forward, else turn_left


def serve(agent):
    for line in sys.stdin:
        msg = json.loads(line)
        if msg["type"] == "hello":
            print(json.dumps({"type": "hello", "protocol": "modnav-agent/1"}), flush=True)
        elif msg["type"] == "reset":
            agent.reset()
        elif msg["type"] == "observation":
            obs = {k: np.array(msg[k]) for k in ("gps", "compass", "objectgoal")}
            obs.update({k: np.load(msg[k]) for k in ("rgb", "depth", "semantic") if k in msg})
            print(json.dumps(agent.act(obs)), flush=True)
        elif msg["type"] == "bye":
            return


if __name__ == "__main__":
    serve(ReactiveAgent())
