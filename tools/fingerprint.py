"""Fingerprint of curiousq's numbers: named SHA-256 digests that pin its bits.

A refactor that claims "same bits" is checked by computing the fingerprint
before and after and comparing. Every entry trains or samples something
small from a fixed seed, through public APIs only (so internal refactors do
not break the tool), and hashes what came out:

``agents/<preset>/<aggregation>/<part>``
    Every preset of ``curiousq.agents.PRESETS`` built with ``make_env`` and
    ``make_agent`` on the shipped map 20x20-1 with seed 0 and trained by
    ``curiousq.agents.train`` (6 episodes; 120 for ``paper``, whose episodes
    end at the first collision, so that it reaches its first updates). The
    presets with a dueling head also run with ``dueling="mean"``; the
    aggregation is ``max``, ``mean`` or ``none``. Parts (from the agent's
    public ``state_dict``): ``params`` (online, target and ICM parameters),
    ``adam`` (the optimisers' moments and step counts), ``memory`` (replay
    memory, generator states, counters, epsilon, count bonus) and ``log``
    (every column of the training log but ``wall_time``, the greedy
    evaluations and their paths). The tabular ``double_q`` preset has
    ``tables`` (Q_A, Q_B, Q, visit counts) instead of the first three.
``tabular/<algorithm>/<map>/seed<s>``
    ``curiousq.tabular`` Q-learning, Double Q-learning and Double Q with a
    count bonus on two shipped maps, 300 episodes per seed: the Q tables, the
    visit counts, the log and the greedy path; ``tabular/value_iteration/<map>``
    hashes Q*.
``reproduce/<kind>/<map>/<method>``
    One unit of every method of ``curiousq.experiments.units.METHODS`` (the
    static methods on all 12 static maps, the agents on two of them, the
    moving-obstacle methods on one moving map) under a tiny budget, computed
    with ``run_unit``; the record is hashed as canonical JSON (sorted keys)
    without ``timing`` and without any stored ``hash``, commit, host or
    wall-time field.
``wide_sumtree/<n>``, ``sumtree/<n>``, ``per/<n>``
    Seeded sampling (stratified and not) and prefix-sum queries of the two
    sum trees with n = 10, 1000, 100003 leaves, and ``PrioritizedReplay``
    (batch-normalised and buffer-normalised weights): indices, weights and
    batches.

BLAS is pinned to one thread, so results do not depend on the thread count.

Usage (from the root of a curiousq tree; the tree that holds this file is
imported unless ``--tree`` names another)::

    python tools/fingerprint.py --out fp.json           # write the fingerprint
    python tools/fingerprint.py --compare fp.json       # SAME (exit 0) or the differences (exit 1)
    python tools/fingerprint.py --compare fp.json --only tabular --only reproduce
    python tools/fingerprint.py --tree /tmp/old-tree --out old.json

Without ``--out`` or ``--compare`` the JSON is printed. Progress goes to
stderr. The whole fingerprint (197 entries) takes about a minute of CPU (75-90 s
wall on a busy 2-core machine).
"""

from __future__ import annotations

import os

# one BLAS thread, before NumPy is imported (threadpoolctl below as well)
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import hashlib  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable, Iterator  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

AGENT_MAP = "20x20-1"
AGENT_EPISODES = {"paper": 120}  # default 6: the paper agent's episodes are 1-3 steps long
DEFAULT_AGENT_EPISODES = 6
TABULAR_MAPS = ("20x20-1", "25x25-1")
TABULAR_SEEDS = (0, 1)
TABULAR_EPISODES = 300
TREE_SIZES = (10, 1000, 100003)
REPRODUCE_AGENT_MAPS = ("20x20-1", "25x25-1")
REPRODUCE_MOVING_MAPS = ("25x25-moving-1",)

# fields of a record that differ between runs of the same computation, or that
# another engineer may change without changing any computed number
VOLATILE_RECORD_KEYS = frozenset({"timing", "hash", "commit", "host", "hostname", "created"})
VOLATILE_NESTED_KEYS = frozenset({"wall_time", "wall", "elapsed"})


# ----------------------------------------------------------------- hashing
class Digest:
    """A SHA-256 over named arrays and JSON values, in the order they are added."""

    def __init__(self) -> None:
        self._h = hashlib.sha256()

    def _raw(self, tag: str, payload: bytes) -> None:
        head = f"{tag}:{len(payload)}:".encode()
        self._h.update(head)
        self._h.update(payload)

    def array(self, name: str, value: Any) -> None:
        a = np.ascontiguousarray(np.asarray(value))
        if a.dtype == object:
            self.json(name, a.tolist())
            return
        self._raw("name", name.encode())
        self._raw("meta", f"{a.dtype.str}{a.shape}".encode())
        self._raw("data", a.tobytes())

    def arrays(self, values: dict[str, Any]) -> None:
        for key in sorted(values):
            self.array(key, values[key])

    def json(self, name: str, value: Any) -> None:
        self._raw("name", name.encode())
        self._raw("json", canonical(value).encode())

    def hexdigest(self) -> str:
        return self._h.hexdigest()


def _plain(value: Any) -> Any:
    """JSON-able form of NumPy scalars and arrays; floats keep every bit (repr round-trips)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return _plain(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)  # "nan", "inf", "-inf"
    return value


def canonical(value: Any) -> str:
    """Sorted-key, whitespace-free JSON."""
    return json.dumps(_plain(value), sort_keys=True, separators=(",", ":"), allow_nan=False)


def log_digest(d: Digest, log: Any) -> None:
    """Every number of a TrainLog but its wall times: episode and evaluation columns, paths."""
    for key, values in sorted(log.to_arrays().items()):
        if key.endswith("wall_time"):
            continue
        d.array(f"log.{key}", values)


def path_digest(d: Digest, name: str, path: Any) -> None:
    d.json(
        name,
        {
            "cells": [list(map(int, c)) for c in path.cells],
            "length": float(path.length),
            "reached": bool(path.reached),
            "collisions": int(path.collisions),
            "loop": bool(path.loop),
            "steps": int(path.steps),
            "optimal_length": float(path.optimal_length),
        },
    )


# ----------------------------------------------------------------- entries
Entries = Iterator[tuple[str, Callable[[], dict[str, str]]]]


def _aggregations(preset: Any) -> list[str | None]:
    dueling = preset.config.get("dueling", "max")  # AgentConfig's default is the max head
    if preset.tabular or dueling is None:
        return [None]
    return ["max", "mean"]


def agent_entries() -> Entries:
    """``agents/<preset>/<aggregation>``: a few training episodes of every preset."""
    from curiousq.agents import PRESETS

    for name, preset in PRESETS.items():
        for aggregation in _aggregations(preset):
            label = f"agents/{name}/{aggregation or 'none'}"
            yield label, (lambda n=name, a=aggregation, lb=label: _agent(n, a, lb))


def _agent(name: str, aggregation: str | None, label: str) -> dict[str, str]:
    from curiousq.agents import PRESETS, greedy_path, make_agent, make_env, train

    preset = PRESETS[name]
    env = make_env(name, AGENT_MAP)
    overrides = {} if preset.tabular or aggregation is None else {"dueling": aggregation}
    agent = make_agent(name, env, seed=0, **overrides)
    episodes = AGENT_EPISODES.get(name, DEFAULT_AGENT_EPISODES)
    log = train(agent, env, episodes, eval_every=max(1, episodes // 2), progress=False)

    out: dict[str, str] = {}
    if preset.tabular:
        d = Digest()
        d.arrays(
            {
                "q": agent.q,
                "q_a": agent.q_a,
                "q_b": agent.q_b,
                "state_visits": agent.state_visits,
                "counters": [agent.episode, agent.env_steps, agent.learn_steps],
            }
        )
        out[f"{label}/tables"] = d.hexdigest()
    else:
        state = agent.state_dict()
        parts: dict[str, dict[str, Any]] = {"params": {}, "adam": {}, "memory": {}}
        for key, value in state.items():
            if key == "config":  # the settings, not a result (a new field would change it)
                continue
            if key.startswith("adam.") or key.startswith("icm.adam."):
                parts["adam"][key] = value
            elif key.startswith(("online.", "target.", "icm.")):
                parts["params"][key] = value
            else:
                parts["memory"][key] = value
        for part, values in parts.items():
            d = Digest()
            d.arrays(values)
            out[f"{label}/{part}"] = d.hexdigest()
    d = Digest()
    log_digest(d, log)
    path_digest(d, "greedy_path", greedy_path(agent, env))
    out[f"{label}/log"] = d.hexdigest()
    return out


def tabular_entries() -> Entries:
    """``tabular/<algorithm>/<map>/seed<s>``: tabular agents trained for a few hundred episodes."""
    for algorithm in ("q_learning", "double_q", "double_q_bonus"):
        for map_name in TABULAR_MAPS:
            for seed in TABULAR_SEEDS:
                label = f"tabular/{algorithm}/{map_name}/seed{seed}"
                yield (
                    label,
                    (lambda a=algorithm, m=map_name, s=seed, lb=label: _tabular(a, m, s, lb)),
                )
    for map_name in TABULAR_MAPS:
        label = f"tabular/value_iteration/{map_name}"
        yield label, (lambda m=map_name, lb=label: _value_iteration(m, lb))


def _tabular(algorithm: str, map_name: str, seed: int, label: str) -> dict[str, str]:
    from curiousq.agents import greedy_path, make_env, train
    from curiousq.explore import CountBonus, EpsilonGreedy, paper_schedule
    from curiousq.tabular import DoubleQLearning, QLearning

    env = make_env("double_q", map_name)  # cell-index observations, improved rewards and starts
    cls = QLearning if algorithm == "q_learning" else DoubleQLearning
    bonus = CountBonus("sqrt", scale=0.1) if algorithm.endswith("bonus") else None
    agent = cls.for_env(
        env,
        alpha=0.1,
        gamma=0.99,
        strategy=EpsilonGreedy(paper_schedule()),
        bonus=bonus,
        seed=seed,
    )
    log = train(agent, env, TABULAR_EPISODES, eval_every=50, progress=False)
    d = Digest()
    tables = {"q": agent.q, "state_visits": agent.state_visits}
    for name in ("q_a", "q_b"):
        if hasattr(agent, name):
            tables[name] = getattr(agent, name)
    tables["counters"] = [agent.episode, agent.env_steps, agent.learn_steps]
    d.arrays(tables)
    log_digest(d, log)
    path_digest(d, "greedy_path", greedy_path(agent, env))
    return {label: d.hexdigest()}


def _value_iteration(map_name: str, label: str) -> dict[str, str]:
    from curiousq.agents import greedy_path, make_env
    from curiousq.tabular import value_iteration

    env = make_env("double_q", map_name)
    q_star = value_iteration(env, gamma=0.99)
    d = Digest()
    d.array("q_star", q_star)
    path_digest(d, "greedy_path", greedy_path(q_star, env))
    return {label: d.hexdigest()}


def _tiny_budget() -> Any:
    from curiousq.experiments.reproduce import Budget

    # tests/experiments/reproduce_tiny.py's TINY, with a paper agent that gets to learn
    return Budget(
        name="fingerprint",
        seeds=1,
        improved={"episodes": 4, "eval_every": 2},
        paper={"episodes": 60, "eval_every": 30},
        double_q={"episodes": 30, "eval_every": 10},
        metaheuristic={"waypoints": 2, "pop_size": 6, "iterations": 3},
        seeded_metaheuristic={"waypoints": 4, "pop_size": 4, "iterations": 2},
        moving_train={"episodes": 3, "eval_every": 3},
        moving_eval={"eval_episodes": 2, "eval_seed0": 0},
        agent_maps=REPRODUCE_AGENT_MAPS,
        moving_maps=REPRODUCE_MOVING_MAPS,
        note="fingerprint (tools/fingerprint.py)",
    )


def reproduce_entries() -> Entries:
    """``reproduce/<kind>/<map>/<method>``: one record of every unit of a tiny plan."""
    from curiousq.experiments.reproduce import all_units, plan

    units = all_units(plan(_tiny_budget()))
    for unit in units:
        label = f"reproduce/{unit.kind}/{unit.map}/{unit.method}"
        if unit.seed != 0:
            label += f"/seed{unit.seed}"
        yield label, (lambda u=unit, lb=label: _record(u, lb))


def strip_volatile(record: Any, top: bool = True) -> Any:
    """The record without its wall times and any stored hash, commit or host."""
    if isinstance(record, dict):
        drop = VOLATILE_NESTED_KEYS | (VOLATILE_RECORD_KEYS if top else frozenset())
        return {k: strip_volatile(v, top=False) for k, v in record.items() if k not in drop}
    if isinstance(record, list | tuple):
        return [strip_volatile(v, top=False) for v in record]
    return record


def _record(unit: Any, label: str) -> dict[str, str]:
    from curiousq.experiments.units import run_unit

    d = Digest()
    d.json("record", strip_volatile(run_unit(unit)))
    return {label: d.hexdigest()}


def tree_entries() -> Entries:
    """``wide_sumtree/<n>``, ``sumtree/<n>``, ``per/<n>``: seeded sampling at a few sizes."""
    for n in TREE_SIZES:
        yield f"wide_sumtree/{n}", (lambda n=n: {f"wide_sumtree/{n}": _tree("wide", n)})
        yield f"sumtree/{n}", (lambda n=n: {f"sumtree/{n}": _tree("binary", n)})
        yield f"per/{n}", (lambda n=n: {f"per/{n}": _per(n)})


def _priorities(rng: np.random.Generator, n: int) -> np.ndarray:
    p = rng.random(n) ** 3  # a skewed spread of sizes ...
    p[rng.random(n) < 0.2] = 0.0  # ... and empty leaves, which must never be drawn
    p[0] = 1.0  # at least one positive leaf
    return p


def _tree(kind: str, n: int) -> str:
    from curiousq.replay import SumTree, WideSumTree

    rng = np.random.default_rng(12345 + n)
    tree = WideSumTree(n, track_min=True) if kind == "wide" else SumTree(n, track_min=True)
    d = Digest()
    tree.update(np.arange(n), _priorities(rng, n))
    for rnd in range(3):
        for stratified in (True, False):
            for batch in (1, 7, 64):
                d.array(f"sample.{rnd}.{stratified}.{batch}", tree.sample(batch, rng, stratified))
        queries = np.sort(rng.random(50)) * tree.total
        d.array(f"find.{rnd}", tree.find(np.concatenate([queries, [0.0, tree.total]])))
        d.array(f"totals.{rnd}", [tree.total, tree.min])
        # change a random subset of the priorities, some to zero
        idx = rng.choice(n, size=min(n, 37), replace=False)
        values = rng.random(idx.size)
        values[::5] = 0.0
        tree.update(idx, values)
    return d.hexdigest()


def _per(n: int) -> str:
    from curiousq.replay import PrioritizedReplay

    d = Digest()
    for normalize in ("batch", "buffer"):
        rng = np.random.default_rng(777 + n)
        per = PrioritizedReplay(n, obs_shape=3, beta_steps=50, normalize=normalize, seed=n)
        filled = max(1, (3 * n) // 4)
        obs = rng.normal(size=(filled, 3))
        per.add_batch(
            obs,
            rng.integers(0, 4, filled),
            rng.normal(size=filled),
            obs + 1.0,
            rng.random(filled) < 0.1,
        )
        for step in range(5):
            batch, indices, weights = per.sample(32)
            d.array(f"{normalize}.{step}.indices", indices)
            d.array(f"{normalize}.{step}.weights", weights)
            d.arrays({f"{normalize}.{step}.batch.{k}": v for k, v in batch._asdict().items()})
            per.update_priorities(indices, rng.normal(size=indices.size))
        _, indices, weights = per.sample(16, rng=rng)  # an outside generator
        d.array(f"{normalize}.outside.indices", indices)
        d.array(f"{normalize}.outside.weights", weights)
    return d.hexdigest()


GROUPS: tuple[Callable[[], Entries], ...] = (
    tree_entries,
    tabular_entries,
    reproduce_entries,
    agent_entries,
)
GROUP_PREFIXES = ("wide_sumtree", "sumtree", "per"), ("tabular",), ("reproduce",), ("agents",)


# ----------------------------------------------------------------- driver
def _selected(name: str, only: list[str]) -> bool:
    return not only or any(name.startswith(p) for p in only)


def compute(only: list[str]) -> dict[str, str]:
    """Every entry whose name starts with one of ``only`` (all if empty), name -> digest."""
    from threadpoolctl import threadpool_limits

    results: dict[str, str] = {}
    start = time.perf_counter()
    with threadpool_limits(1):
        for group, prefixes in zip(GROUPS, GROUP_PREFIXES, strict=True):
            # skip a whole group (and its imports and planning) when no prefix can match it
            if only and not any(p.startswith(g) or g.startswith(p) for p in only for g in prefixes):
                continue
            for label, fn in group():
                if not _selected(label, only) and not any(p.startswith(label) for p in only):
                    continue
                t = time.process_time()
                got = {k: v for k, v in fn().items() if _selected(k, only)}
                results.update(got)
                print(
                    f"[{time.perf_counter() - start:6.1f}s] {label} "
                    f"({time.process_time() - t:.2f}s cpu, {len(got)} entr"
                    f"{'y' if len(got) == 1 else 'ies'})",
                    file=sys.stderr,
                    flush=True,
                )
    return dict(sorted(results.items()))


def compare(mine: dict[str, str], path: str, only: list[str]) -> int:
    """Print SAME (return 0) or every entry that differs or is missing here (return 1).

    Entries computed here but absent from the file (added to the tool since) are
    listed as NEW and do not count as a difference.
    """
    saved = json.loads(Path(path).read_text())
    saved = {k: v for k, v in saved.items() if _selected(k, only)}
    problems, new = [], []
    for key in sorted(set(saved) | set(mine)):
        if key not in mine:
            problems.append(f"MISSING {key} (in {path}, not computed here)")
        elif key not in saved:
            new.append(f"NEW {key} (not in {path}; not compared)")
        elif saved[key] != mine[key]:
            problems.append(f"DIFFERS {key}")
    if new:
        print("\n".join(new))
    if problems:
        print("\n".join(problems))
        print(f"{len(problems)} of {len(saved)} entries differ or are missing")
        return 1
    print("SAME")
    return 0


def _use_tree(tree: Path) -> None:
    """Import curiousq from ``tree`` (before anything imports it), and make sure it did."""
    tree = tree.resolve()
    if not (tree / "curiousq" / "__init__.py").is_file():
        raise SystemExit(f"--tree {tree}: no curiousq/__init__.py there")
    sys.path.insert(0, str(tree))
    import curiousq

    where = Path(curiousq.__file__).resolve()
    if tree not in where.parents:
        raise SystemExit(f"curiousq was imported from {where}, not from the tree {tree}")
    print(f"curiousq from {where.parent}", file=sys.stderr, flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="SHA-256 fingerprint of curiousq's numerical behaviour (see the docstring)."
    )
    parser.add_argument("--out", help="write the fingerprint (JSON) to this file")
    parser.add_argument(
        "--compare", help="compare with a fingerprint file: SAME or the differences"
    )
    parser.add_argument(
        "--only",
        action="append",
        default=[],
        metavar="PREFIX",
        help="only entries whose name starts with PREFIX (repeatable), e.g. tabular, agents, "
        "reproduce, wide_sumtree, agents/improved",
    )
    parser.add_argument(
        "--tree",
        type=Path,
        default=Path(__file__).resolve().parents[1],
        help="the curiousq source tree to import (default: the one that holds this file)",
    )
    args = parser.parse_args(argv)
    _use_tree(args.tree)
    start = time.perf_counter()
    results = compute(args.only)
    print(
        f"{len(results)} entries in {time.perf_counter() - start:.1f}s wall, "
        f"{time.process_time():.1f}s cpu",
        file=sys.stderr,
    )
    if not results:
        print(f"no entry matches --only {args.only}", file=sys.stderr)
        return 2
    text = json.dumps(results, indent=1, sort_keys=True) + "\n"
    if args.out:
        from curiousq.files import atomic_write

        with atomic_write(args.out, "w", encoding="utf-8") as f:
            f.write(text)
        print(f"wrote {args.out}", file=sys.stderr)
    if args.compare:
        return compare(results, args.compare, args.only)
    if not args.out:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
