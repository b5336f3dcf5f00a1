"""`python3 serve.py CLASS`: the agent class CLASS of test_env.py (else of examples/agent.py)
behind modnav's agent protocol, for `modnav eval --agent exec:…` (examples/agent.py's loop)."""
import pathlib
import sys

here = pathlib.Path(__file__).resolve().parent
sys.path[:0] = [str(here.parents[1] / "examples"), str(here)]
import agent  # noqa: E402
import test_env  # noqa: E402

name = sys.argv[1]
agent.serve(getattr(test_env, name)() if hasattr(test_env, name) else getattr(agent, name)())
