"""Benchmark: the improved agent's training step in two versions of curiousq, in one run.

A restructuring must not slow the learning step down. This script times the
same work in the working tree and in a baseline tree (any checkout of
curiousq, e.g. a git worktree of an older commit), alternating between the
two so that both see the same machine load, and prints medians and the ratio
new / baseline (< 1: the working tree is faster).

What is timed, each in a fresh subprocess per repeat with one BLAS thread, in
CPU time (``time.process_time``: with one thread it is the wall time of an
idle machine, and other processes on a shared machine disturb it less):

- ``update``: one :meth:`curiousq.agents.Agent.update` of the ``improved``
  preset (Double DQN, dueling max head, prioritized replay, ICM, batch 64),
  after 3 episodes of training filled part of the memory, in microseconds
  (the median of 10 blocks of updates in each process);
- ``train step``: :func:`curiousq.agents.train` for a few episodes on the
  20x20-1 map (acting, the environment step, storing, one update per step),
  in microseconds per environment step.

Run::

    git worktree add /tmp/baseline <commit>
    python benchmarks/bench_versions.py --baseline /tmp/baseline
    python benchmarks/bench_versions.py --baseline /tmp/baseline --quick
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent

CHILD = """
import json, time
import numpy as np
from curiousq.agents import make_agent, make_env, train

def agent_after(episodes, seed=0):
    env = make_env("improved", "20x20-1")
    agent = make_agent("improved", env, seed=seed)
    log = train(agent, env, episodes, eval_every=None, progress=False)
    return agent, env, log

agent, env, _ = agent_after(3)
for _ in range(20):
    agent.update()  # warm
blocks = []
for _ in range(10):  # the median of 10 blocks: one slow moment does not move it
    start = time.process_time()
    for _ in range({updates} // 10):
        agent.update()
    blocks.append((time.process_time() - start) / ({updates} // 10) * 1e6)
update_us = sorted(blocks)[5]

env = make_env("improved", "20x20-1")
agent = make_agent("improved", env, seed=1)
start = time.process_time()
log = train(agent, env, {episodes}, eval_every=None, progress=False)
elapsed = time.process_time() - start
steps = agent.env_steps
print(json.dumps({{"update_us": update_us, "step_us": elapsed / steps * 1e6, "steps": steps}}))
"""


def measure(tree: Path, updates: int, episodes: int) -> dict:
    """One repeat in a subprocess that imports curiousq from ``tree``."""
    env = dict(os.environ, PYTHONPATH=str(tree), OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    env["MKL_NUM_THREADS"] = "1"
    code = CHILD.format(updates=updates, episodes=episodes)
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, cwd=tree, capture_output=True, text=True, check=False
    )
    if out.returncode != 0:
        raise RuntimeError(f"the benchmark failed in {tree}:\n{out.stderr[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", type=Path, required=True, help="another curiousq checkout")
    parser.add_argument(
        "--new", type=Path, default=HERE, help="the version to compare (default: this tree)"
    )
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--updates", type=int, default=300)
    parser.add_argument("--episodes", type=int, default=6)
    parser.add_argument("--quick", action="store_true", help="3 repeats, fewer updates")
    args = parser.parse_args()
    for name in ("baseline", "new"):
        if not (getattr(args, name) / "curiousq" / "__init__.py").is_file():
            parser.error(f"--{name} {getattr(args, name)} holds no curiousq package")
    if args.quick:
        args.repeats, args.updates, args.episodes = 3, 100, 3
    trees = {"baseline": args.baseline.resolve(), "new": args.new.resolve()}
    results: dict[str, list[dict]] = {name: [] for name in trees}
    for r in range(args.repeats):
        order = list(trees) if r % 2 == 0 else list(reversed(trees))  # alternate who goes first
        for name in order:
            results[name].append(measure(trees[name], args.updates, args.episodes))
        print(f"repeat {r + 1}/{args.repeats} done", file=sys.stderr)

    print(f"baseline: {trees['baseline']}\nnew:      {trees['new']}")
    print(f"{args.repeats} repeats, medians; ratio = new / baseline (< 1: new is faster)\n")
    print(f"{'measure':<26}{'baseline':>12}{'new':>12}{'ratio':>8}")
    for key, label in (("update_us", "update (us)"), ("step_us", "train, us per env step")):
        old = statistics.median(m[key] for m in results["baseline"])
        new = statistics.median(m[key] for m in results["new"])
        print(f"{label:<26}{old:>12.1f}{new:>12.1f}{new / old:>8.3f}")
    same = {m["steps"] for m in results["baseline"]} == {m["steps"] for m in results["new"]}
    print(f"\nsame number of environment steps in both trees: {same}")


if __name__ == "__main__":
    main()
