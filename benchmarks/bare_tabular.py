"""A bare tabular Double Q loop: the reference the library's tabular training is timed against.

Not library code. :func:`bare_double_q` trains the ``double_q`` preset's
agent (eq. 2) on a map the way :func:`curiousq.agents.train` does (the
``improved`` world with the cell index as observation), but in plain
Python: the two tables are lists of lists, the world's deterministic model
is a precomputed transition table, and there are no argument checks, no
``info`` dicts, no log objects. It draws curiousq's random numbers in
curiousq's order (the agent's generator: the epsilon coin, the random action
or the tie-breaking keys, the Double-Q coin; the world's generator: the
random start) and does the same float operations, so it rebuilds the record
of a ``double_q`` reproduce unit bit for bit: episodes, steps, curves,
evaluations, path.

What the bare loop reuses from the library is set-up only: the preset's
settings and seeds (``make_env`` / ``make_agent``), the model it tabulates
(``env.transition``), the epsilon schedule (called once per episode) and
``path_length`` (once per evaluation).

Run it::

    python benchmarks/bare_tabular.py            # 20x20-1 and 20x20-4, full budget
    python benchmarks/bare_tabular.py --all      # all 12 committed double_q records

It checks the rebuilt records against ``docs/results/reproduce/records``
and prints the CPU microseconds per environment step of the bare loop and
of the library (``curiousq.experiments.run_unit``) measured in the same run,
as medians of ``--repeats`` runs, and their ratio.

API (for ``benchmarks/bench_reproduce.py``)::

    from bare_tabular import bare_double_q, record_differences, time_per_step
    result = bare_double_q("20x20-1", {"episodes": 10000, "eval_every": 100,
                                       "stop_after_optimal": 5}, seed=0)
    record_differences(result, record)   # [] when the record's keys agree
    time_per_step(unit)                   # (bare_us, library_us) for a Unit, one run each
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from curiousq.agents import make_agent, make_env
from curiousq.envs import load_map, path_length
from curiousq.experiments.units import Unit, optimum, run_unit

ROOT = Path(__file__).resolve().parents[1]
RECORDS = ROOT / "docs" / "results" / "reproduce" / "records" / "static"

COMPARED = (
    "episodes_run",
    "env_steps",
    "curve",
    "evals",
    "path",
    "length",
    "raw_length",
    "ratio",
    "reached",
    "collision_free",
)
"""The keys of a record :func:`bare_double_q` rebuilds."""


def _greedy(qa, qb, s0, step, cols, n_actions, n_cells, goal):
    """The greedy rollout of ``greedy_path``: cells, reached, collisions (first maximal action)."""
    cells = [divmod(s0, cols)]
    seen = set()
    s, collisions, reached = s0, 0, False
    for _ in range(n_cells):
        if s in seen:  # the observation is the index: a repeat is a loop
            break
        seen.add(s)
        q = [x + y for x, y in zip(qa[s], qb[s], strict=True)]
        a = q.index(max(q))  # the first maximal one, as np.argmax
        s2, _, terminated, collided = step[s][a]
        if collided:
            collisions += 1
        else:
            cells.append(divmod(s2, cols))
        s = s2
        if terminated:
            reached = s2 == goal
            break
    return cells, reached, collisions


def bare_double_q(map_name: str, settings: dict[str, Any], seed: int) -> dict[str, Any]:
    """Train and evaluate a ``double_q`` unit in plain Python; the record's :data:`COMPARED` keys.

    ``settings`` is the unit's budget: ``episodes``, ``eval_every`` and
    optionally ``stop_after_optimal``.
    """
    grid_map = load_map(map_name)
    env = make_env("double_q", grid_map)
    agent = make_agent("double_q", env, seed=seed)  # settings and seeds only
    cfg = agent.config
    alpha, gamma, e_scale, i_scale = agent.alpha, agent.gamma, cfg.e_scale, cfg.i_scale
    schedule = cfg.epsilon_schedule()
    rng = np.random.default_rng(agent.seed)
    env_rng = np.random.default_rng(agent.env_seed)

    rows, cols = grid_map.shape
    n_cells, n_actions = rows * cols, env.n_actions
    goal = grid_map.goal[0] * cols + grid_map.goal[1]
    start = grid_map.start[0] * cols + grid_map.start[1]
    # the model: step[s][a] = (next state, reward, terminated, collided); obstacle cells never occur
    step: list[list[tuple[int, float, bool, bool]] | None] = [None] * n_cells
    for r, c in grid_map.free_cells():
        step[r * cols + c] = [
            (nxt[0] * cols + nxt[1], reward, terminated, collided)
            for nxt, reward, terminated, collided in (
                env.transition((r, c), a) for a in range(n_actions)
            )
        ]
    # the cells a random start may pick, in the world's order (row by row; the goal reachable)
    start_cells = [
        r * cols + c
        for r in range(rows)
        for c in range(cols)
        if not grid_map.obstacles[r, c]
        and (r, c) != grid_map.goal
        and env.goal_distance((r, c)) >= 0
    ]
    optimal_length = float(env.goal_distance(grid_map.start))
    max_steps, random_start = env.max_steps, env.random_start

    qa = [[0.0] * n_actions for _ in range(n_cells)]
    qb = [[0.0] * n_actions for _ in range(n_cells)]
    episodes, eval_every = settings["episodes"], settings["eval_every"]
    k_optimal = settings.get("stop_after_optimal")
    curve = {"return": [], "extrinsic": [], "steps": [], "success": [], "collisions": []}
    evals = {"episode": [], "reached": [], "optimal": [], "length": []}
    env_steps = 0
    for episode in range(episodes):
        epsilon = schedule(episode, episodes)
        if random_start > 0.0 and env_rng.random() < random_start:
            s = start_cells[int(env_rng.integers(len(start_cells)))]
        else:
            s = start
        extrinsic, steps, collisions, terminated = 0.0, 0, 0, False
        while True:
            # act: epsilon-greedy on Q_A + Q_B, ties broken by random keys
            if rng.random() < epsilon:
                a = int(rng.integers(n_actions))
            else:
                q = [x + y for x, y in zip(qa[s], qb[s], strict=True)]
                keys = rng.random(n_actions).tolist()
                best = max(q)
                a, top = 0, -1.0
                for i in range(n_actions):
                    if q[i] == best and keys[i] > top:
                        a, top = i, keys[i]
            s2, reward, terminated, collided = step[s][a]
            steps += 1
            # learn: eq. 2 on the table a fair coin picks, the other one evaluates
            big_r = e_scale * reward + i_scale * 0.0
            first, second = (qa, qb) if rng.random() < 0.5 else (qb, qa)
            row2 = first[s2]
            evaluated = second[s2][row2.index(max(row2))]
            target = big_r + gamma * (0.0 if terminated else evaluated)
            old = first[s][a]
            first[s][a] = old + alpha * (target - old)
            extrinsic += reward
            collisions += collided
            s = s2
            if terminated or steps >= max_steps:
                break
        env_steps += steps
        curve["return"].append(round(e_scale * extrinsic + i_scale * 0.0, 4))
        curve["extrinsic"].append(round(extrinsic, 4))
        curve["steps"].append(steps)
        curve["success"].append(int(terminated and s == goal))
        curve["collisions"].append(collisions)
        done = episode + 1
        if done == episodes or done % eval_every == 0:
            cells, reached, n_coll = _greedy(qa, qb, start, step, cols, n_actions, n_cells, goal)
            length = path_length(cells)
            ok = reached and n_coll == 0
            evals["episode"].append(done)
            evals["reached"].append(ok)
            evals["optimal"].append(
                ok and math.isclose(length, optimal_length, rel_tol=0.0, abs_tol=1e-9)
            )
            evals["length"].append(float(length))
            if k_optimal and evals["episode"][-1] == done:
                recent = evals["optimal"][-k_optimal:]
                if len(recent) == k_optimal and all(recent):
                    break
    cells, reached, n_coll = _greedy(qa, qb, start, step, cols, n_actions, n_cells, goal)
    raw = path_length(cells) if cells else None
    valid = bool(reached and n_coll == 0 and raw is not None)
    length = raw if valid else None
    return {
        "episodes_run": len(curve["steps"]),
        "env_steps": env_steps,
        "curve": curve,
        "evals": evals,
        "path": [[float(r), float(c)] for r, c in cells],
        "length": length,
        "raw_length": raw,
        "ratio": length / optimum(grid_map, "4-connected") if length is not None else None,
        "reached": bool(reached),
        "collision_free": n_coll == 0,
    }


def record_differences(result: dict[str, Any], record: dict[str, Any]) -> list[str]:
    """The :data:`COMPARED` keys on which ``result`` and a committed ``record`` differ."""
    return [key for key in COMPARED if result[key] != record[key]]


def time_per_step(unit: Unit) -> tuple[float, float]:
    """CPU microseconds per environment step of the bare loop and of ``run_unit(unit)``.

    One run of each, one after the other, in this process; the two results
    are checked to agree.
    """
    t0 = time.process_time()
    bare = bare_double_q(unit.map, dict(unit.settings), unit.seed)
    t1 = time.process_time()
    library = run_unit(unit)
    t2 = time.process_time()
    wrong = record_differences(bare, library)
    if wrong:
        raise AssertionError(f"{unit.name}: the bare loop and the library differ in {wrong}")
    steps = bare["env_steps"]
    return 1e6 * (t1 - t0) / steps, 1e6 * (t2 - t1) / steps


def _committed(map_name: str) -> dict[str, Any]:
    return json.loads((RECORDS / map_name / "double_q__seed0.json").read_text())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--all", action="store_true", help="rebuild all 12 committed records")
    parser.add_argument("--time-map", default="20x20-1", help="map of the timing (default 20x20-1)")
    parser.add_argument(
        "--time-episodes",
        type=int,
        default=300,
        help="episodes of the timing (default 300; 0: the record's full budget)",
    )
    parser.add_argument("--repeats", type=int, default=3, help="timing repeats (median)")
    args = parser.parse_args(argv)

    names = sorted(p.name for p in RECORDS.iterdir() if (p / "double_q__seed0.json").exists())
    if not args.all:
        names = ["20x20-1", "20x20-4"]
    failed = 0
    for name in names:
        record = _committed(name)
        t0 = time.process_time()
        result = bare_double_q(name, record["settings"], record["seed"])
        cpu = time.process_time() - t0
        wrong = record_differences(result, record)
        failed += bool(wrong)
        status = "SAME" if not wrong else f"DIFFERENT in {wrong}"
        print(
            f"{name}: {result['episodes_run']} episodes, {result['env_steps']} steps, "
            f"{1e6 * cpu / result['env_steps']:.2f} us/step (bare): record {status}"
        )

    # the same run: the bare loop and the library on one (short) unit, medians of repeats
    record = _committed(args.time_map)
    settings = dict(record["settings"])
    if args.time_episodes:
        settings["episodes"] = args.time_episodes
        settings.pop("stop_after_optimal", None)
    unit = Unit("static", args.time_map, "double_q", record["seed"], settings)
    bare, library = zip(*(time_per_step(unit) for _ in range(args.repeats)), strict=True)
    b, lib = statistics.median(bare), statistics.median(library)
    # each repeat times the two back to back: the median of their ratios shrugs off a
    # machine whose load changes between repeats
    ratio = statistics.median(x / y for x, y in zip(library, bare, strict=True))
    budget = f"{args.time_episodes} episodes" if args.time_episodes else "the full budget"
    print(
        f"timing on {args.time_map}, {budget}, median of {args.repeats}: "
        f"bare {b:.2f} us/step, library {lib:.2f} us/step, ratio {ratio:.2f} "
        "(median of the repeats' ratios)"
    )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
