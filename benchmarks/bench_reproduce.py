"""Benchmark: where the CPU time of ``curiousq reproduce`` goes, against bare references.

What is measured, all in CPU time (``time.process_time``, one BLAS thread):

1. **CPU seconds per unit kind**: ``run_unit`` on the units of a ``reproduce``
   plan (``--budget``, ``--maps``, one seed), grouped as planners (A*,
   Dijkstra, the any-angle optimum, replanning A*), metaheuristics (PSO, SSA,
   DBO and their seeded variants), tabular ``double_q``, ``improved`` and
   ``paper`` on the static maps, and ``moving`` (the improved agent on the
   moving-obstacle maps); at most ``--per-kind`` units of each kind. With
   ``--budget full`` it also prints what the full three-seed plan comes to
   at these per-unit costs.
2. **Per environment step, against the bare references**, on ``--map``:

   - tabular Double Q against ``benchmarks/bare_tabular.py``, a plain-Python
     loop that rebuilds the unit's record bit for bit (checked first);
   - the deep update (``improved`` preset) against
     :func:`curiousq.agents.reference.update`, the same update in one file,
     checked first to give the library's bits (``bench_agent.py``);
   - for the ``improved`` and ``paper`` presets, what ``train`` spends per
     environment step around the update (``act``, ``env.step`` and
     ``observe`` without the update: the loop glue) and per episode outside
     the steps (reset, the exploration schedule, the log row, the curiosity
     of the episode for the log, the divergence guard's scan, the loop's own
     lines), found by timing ``act``, ``env.step``, ``observe`` and
     ``update`` inside a training run (their unchecked forms, which ``train``
     calls on a GridWorld).

Ratios are library / reference (1.00: no overhead); the update's is the
median of paired ratios (see :func:`update_ratio`). Medians of ``--repeats``.
"rest" is what ``train`` spends outside ``act``, ``env.step`` and
``observe``: per episode for the paper agent (about 2 steps an episode),
per step for the improved agent (where the loop's own lines of each step
dominate it).

Run::

    python benchmarks/bench_reproduce.py                  # quick budget, 20x20-1
    python benchmarks/bench_reproduce.py --budget full --per-kind 1
    python benchmarks/bench_reproduce.py --parts reference train   # per step only

Another tree's numbers: ``PYTHONPATH=/path/to/old python benchmarks/bench_reproduce.py
--parts train`` (the benchmark's code from here, curiousq from there); for
old/new ratios of the update and the training step use ``bench_versions.py``.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bare_tabular import time_per_step
from bench_agent import (
    check_reference_numbers,
    filled_agent,
    reference_update_factory,
    time_calls,
)

from curiousq.agents import make_agent, make_env, train
from curiousq.experiments.reproduce import all_units, plan
from curiousq.experiments.units import METHODS, Unit, run_unit

KINDS = ("planners", "metaheuristics", "double_q", "improved", "paper", "moving")
PARTS = ("units", "reference", "train")


def kind_of(unit: Unit) -> str:
    """The row of the table a unit is counted in (one of :data:`KINDS`)."""
    if unit.kind == "moving":
        return "moving" if unit.method == "improved" else "planners"
    family = METHODS[unit.method].family
    if family in ("grid", "optimum", "replanning"):
        return "planners"
    if family == "metaheuristic":
        return "metaheuristics"
    return unit.method  # double_q, improved, paper


def unit_costs(budget: str, maps: list[str] | None, per_kind: int) -> dict[str, list[tuple]]:
    """``kind -> [(CPU seconds, env steps or None), ...]`` of ``run_unit`` on the plan's units."""
    units = all_units(plan(budget, maps=maps, seeds=1))
    taken: dict[str, list[Unit]] = defaultdict(list)
    for unit in units:
        if len(taken[kind_of(unit)]) < per_kind:
            taken[kind_of(unit)].append(unit)
    costs: dict[str, list[tuple]] = defaultdict(list)
    for kind in KINDS:
        for unit in taken.get(kind, []):
            start = time.process_time()
            record = run_unit(unit)
            costs[kind].append((time.process_time() - start, record.get("env_steps")))
            print(f"  {unit.name}: {costs[kind][-1][0]:.2f} CPU s", file=sys.stderr)
    return costs


def update_ratio(repeats: int, updates: int) -> tuple[float, float, float]:
    """Median us of ``Agent.update`` and of the reference update, and the median of their ratios.

    Each repeat times a block of each on its own copy of one filled agent,
    the two blocks back to back (who goes first alternates), so that both
    see the same machine load; the ratio of each pair is steadier than the
    ratio of the medians on a shared machine.
    """
    check_reference_numbers()
    library, reference, ratios = [], [], []
    for repeat in range(repeats):
        agent, _ = filled_agent("float64", seed=repeat)
        twin, _ = filled_agent("float64", seed=repeat)
        calls = {"library": agent.update, "reference": reference_update_factory(twin)}
        order = list(calls) if repeat % 2 == 0 else list(reversed(calls))
        us = {}
        for name in order:
            time_calls(calls[name], 20, time.process_time)  # warm-up
            us[name] = time_calls(calls[name], updates, time.process_time)
        library.append(us["library"])
        reference.append(us["reference"])
        ratios.append(us["library"] / us["reference"])
    return statistics.median(library), statistics.median(reference), statistics.median(ratios)


def training_costs(preset: str, map_name: str, episodes: int, seed: int) -> dict[str, float]:
    """Where ``train`` spends its CPU time for ``preset``: per update, per step, per episode.

    What ``train`` calls on a GridWorld it checked once, ``act_unchecked``,
    ``env.step_no_info``, ``observe_unchecked`` and ``update``, is timed
    inside one run (their wrappers cost well under a microsecond a call); the
    per-episode overhead is everything else but the greedy evaluation after
    the last episode, divided by the episodes.
    """
    env = make_env(preset, map_name)
    agent = make_agent(preset, env, seed=seed)
    warm = 1
    while agent.learn_steps == 0:  # start once the updates have begun
        warm += 1
        train(agent, env, warm, eval_every=None, progress=False)
    spent: dict[str, float] = defaultdict(float)

    def timed(f, key):
        def call(*args, **kwargs):
            start = time.process_time()
            try:
                return f(*args, **kwargs)
            finally:
                spent[key] += time.process_time() - start

        return call

    # train calls act_unchecked and observe_unchecked on a GridWorld it checked once
    # (replacing those on the instance keeps that path; replacing act would not)
    agent.act_unchecked = timed(agent.act_unchecked, "act")
    agent.observe_unchecked = timed(agent.observe_unchecked, "observe")
    # and steps a GridWorld with step_no_info (a replaced step would be called instead)
    agent.update, env.step_no_info = timed(agent.update, "update"), timed(env.step_no_info, "step")
    loop = sys.modules[train.__module__]  # the greedy evaluation after the last episode:
    evaluate, loop.evaluate = loop.evaluate, timed(loop.evaluate, "evaluate")  # not counted
    steps0, updates0 = agent.env_steps, agent.learn_steps
    try:
        start = time.process_time()
        train(agent, env, warm + episodes, eval_every=None, progress=False)
        total = time.process_time() - start - spent["evaluate"]
    finally:
        loop.evaluate = evaluate
    steps, updates = agent.env_steps - steps0, agent.learn_steps - updates0
    inside = spent["act"] + spent["step"] + spent["observe"]  # observe includes update
    return {
        "steps_per_episode": steps / episodes,
        "update_us": 1e6 * spent["update"] / max(updates, 1),
        "glue_us": 1e6 * (inside - spent["update"]) / steps,
        "act_us": 1e6 * spent["act"] / steps,
        "env_us": 1e6 * spent["step"] / steps,
        "store_us": 1e6 * (spent["observe"] - spent["update"]) / steps,
        "episode_us": 1e6 * (total - inside) / episodes,
        "rest_us": 1e6 * (total - inside) / steps,  # the same, per step
        "step_us": 1e6 * total / steps,
    }


def median_costs(runs: list[dict[str, float]]) -> dict[str, float]:
    return {k: statistics.median(r[k] for r in runs) for k in runs[0]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", default="quick", choices=("quick", "full"))
    parser.add_argument(
        "--maps", nargs="*", default=None, help="maps of the units (default: --map)"
    )
    parser.add_argument("--map", default="20x20-1", help="map of the per-step measurements")
    parser.add_argument("--per-kind", type=int, default=2, help="units timed per kind")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--updates", type=int, default=200, help="timed updates per repeat")
    parser.add_argument("--episodes", type=int, default=300, help="paper episodes timed")
    parser.add_argument(
        "--parts",
        nargs="*",
        default=list(PARTS),
        choices=PARTS,
        help="what to measure (default: all)",
    )
    args = parser.parse_args()
    maps = [args.map] if args.maps is None else args.maps
    print(f"budget {args.budget}, maps {' '.join(maps)}; per-step measurements on {args.map}")
    print(f"OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}, load {os.getloadavg()}")

    if "units" in args.parts:
        costs = unit_costs(args.budget, maps, args.per_kind)
        print(
            f"\n{'unit kind':<16}{'units':>6}{'CPU s / unit':>14}{'env steps':>11}{'us / step':>11}"
        )
        per_unit = {}
        for kind in KINDS:
            if not costs.get(kind):
                continue
            seconds = statistics.median(c for c, _ in costs[kind])
            steps = [s for _, s in costs[kind] if s]
            per_unit[kind] = seconds
            us = 1e6 * sum(c for c, s in costs[kind] if s) / sum(steps) if steps else None
            print(
                f"{kind:<16}{len(costs[kind]):>6}{seconds:>14.2f}"
                + (f"{statistics.median(steps):>11.0f}{us:>11.1f}" if steps else "")
            )
        if args.budget == "full":
            units = all_units(plan("full"))
            counts = defaultdict(int)
            for unit in units:
                counts[kind_of(unit)] += 1
            total = sum(counts[k] * per_unit.get(k, 0.0) for k in counts)
            parts = ", ".join(f"{k} {counts[k]} x {per_unit.get(k, 0):.1f} s" for k in KINDS)
            print(f"full three-seed plan at these costs: {total:,.0f} CPU s ({parts})")

    if "reference" in args.parts:
        _print_references(args)
    if "train" in args.parts:
        _print_training(args)


def _print_references(args: argparse.Namespace) -> None:
    print(f"\n{'per environment step':<44}{'library':>10}{'reference':>11}{'ratio':>7}")
    tabular = [time_per_step(_tabular_unit(args.budget, args.map)) for _ in range(args.repeats)]
    bare = statistics.median(b for b, _ in tabular)
    lib = statistics.median(u for _, u in tabular)
    print(
        f"{'tabular double_q vs bare_tabular.py (us)':<44}"
        f"{lib:>10.1f}{bare:>11.1f}{lib / bare:>7.2f}"
    )
    lib, ref, ratio = update_ratio(3 * args.repeats, args.updates)
    print(
        f"{'deep update, improved vs reference.py (us)':<44}{lib:>10.1f}{ref:>11.1f}{ratio:>7.2f}"
    )


def _print_training(args: argparse.Namespace) -> None:
    print(
        f"\n{'train, per preset':<20}{'steps/ep':>9}{'update us':>11}{'glue us/step':>14}"
        f"{'rest us/episode':>16}{'= us/step':>10}{'all us/step':>12}"
    )
    glue = []
    for preset, episodes in (("improved", max(args.episodes // 30, 5)), ("paper", args.episodes)):
        c = median_costs(
            [training_costs(preset, args.map, episodes, seed) for seed in range(args.repeats)]
        )
        print(
            f"{preset:<20}{c['steps_per_episode']:>9.1f}{c['update_us']:>11.1f}"
            f"{c['glue_us']:>14.1f}{c['episode_us']:>16.1f}{c['rest_us']:>10.1f}"
            f"{c['step_us']:>12.1f}"
        )
        glue.append(
            f"{preset}: act {c['act_us']:.1f}, env.step {c['env_us']:.1f}, "
            f"observe without the update {c['store_us']:.1f} us per step"
        )
    print("the glue: " + "; ".join(glue))


def _tabular_unit(budget: str, map_name: str) -> Unit:
    """The ``double_q`` unit of ``map_name`` under ``budget``, seed 0."""
    units = plan(budget, maps=[map_name], methods=["double_q"], seeds=1)
    return next(u for us in units.values() for u in us)


if __name__ == "__main__":
    main()
