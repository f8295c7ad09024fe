"""Does the agent learn? The acceptance runs and the ablation, as resumable functions.

Every run trains one agent on one map with one seed and writes one JSON file
(atomically) into ``out_dir``; a run whose file exists is skipped, so an
interrupted experiment goes on where it stopped and can be split over
processes (``shard=(i, n)`` takes every n-th run). :func:`acceptance_table`
and :func:`ablation_table` turn the files into the Markdown tables of
``docs/guide/learning-results.md``.

Acceptance (the issue's criterion): for each map, the greedy path (rolled out
with loop detection, :func:`curiousq.agents.greedy_path`) is collision-free
and reaches the goal, and is *optimal* for its motion model (the BFS length
for 4-connected moves), where "optimal" means: in at least 3 of the last 5
greedy evaluations, for the median seed. Reaching is judged the same way.

Command line (results under ``docs/results/<experiment>/``)::

    python -m curiousq.experiments acceptance --shard 0/2
    python -m curiousq.experiments ablation --seeds 0 --maps 30x30-1 30x30-2
    python -m curiousq.experiments leave-one-out
    python -m curiousq.experiments sensitivity
    python -m curiousq.experiments paper
    python -m curiousq.experiments tables
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import time
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from curiousq.agents import make_agent, make_env, optimal_length, train
from curiousq.envs import GridMap, Rewards, list_maps
from curiousq.experiments.records import RecordLock, load_json, spec_hash
from curiousq.files import atomic_write
from curiousq.validate import positive_int

CHECKPOINT_EVERY = 100
"""Episodes between the checkpoints of a run in progress (``out_dir/.checkpoints/``)."""

STATIC_MAPS = tuple(name for name in list_maps() if "moving" not in name)
"""The 12 static shipped maps: ``20x20-1`` .. ``30x30-4``."""

ABLATION_MAPS = tuple(name for name in STATIC_MAPS if name.startswith("30x30"))

PAPER_TABLE2 = {
    "20x20-1": 26.3478,
    "20x20-2": 28.4268,
    "20x20-3": 28.0192,
    "20x20-4": 28.0932,
    "25x25-1": 34.8282,
    "25x25-2": 35.1193,
    "25x25-3": 34.9859,
    "25x25-4": 35.2752,
    "30x30-1": 43.6276,
    "30x30-2": 42.4656,
    "30x30-3": 43.7405,
    "30x30-4": 43.4581,
}
"""The paper's Table 2 path lengths of its improved algorithm (on the paper's own maps,
which are not published: ours are stand-ins of the same sizes)."""

SHAPING = Rewards(goal=1.0, collision=-0.1, step=-0.01, shaping=0.01, shaping_gamma=0.99)
"""The ``improved`` rewards plus the paper's path reward as potential-based shaping
(Ng et al. 1999): ``0.01 (0.99 Phi(s') - Phi(s))`` with ``Phi = -(BFS moves to the goal)``
and the agent's gamma 0.99, so the optimal policy is unchanged."""

ABLATION: dict[str, tuple[str, dict[str, Any], dict[str, Any]]] = {
    "dqn": ("dqn", {}, {}),
    "double_dqn": ("double_dqn", {}, {}),
    "dueling_double_dqn": ("dueling_double_dqn", {}, {}),
    "+PER": ("dueling_double_dqn", {"prioritized": True}, {}),
    "+PER +ICM (= improved)": ("improved", {}, {}),
    "+PER +count bonus": ("dueling_double_dqn", {"prioritized": True, "count_bonus": "sqrt"}, {}),
    "improved + shaping": ("improved", {}, {"rewards": SHAPING}),
}
"""Ablation variants: label -> (preset, config overrides, env overrides). Each of the
first five adds one component to the row above; "+PER +count bonus" puts the count
bonus of eq. 18 (1 / sqrt N, the pseudo-code's) where "+PER +ICM" has the ICM; the
last adds the paper's path reward as potential-based shaping to the full preset."""


@dataclass(frozen=True)
class RunSpec:
    """One training run: a preset (with overrides) on a map with a seed.

    ``map`` names a shipped map, or labels the map given as text in ``map_text``.
    """

    tag: str
    preset: str
    map: str
    seed: int
    episodes: int = 3000
    config: dict[str, Any] = field(default_factory=dict)
    env: dict[str, Any] = field(default_factory=dict)
    eval_every: int = 25
    map_text: str | None = None  # a map in GridMap's text format; ``map`` is then its label
    stop_after_optimal: int | None = None  # stop once this many evaluations in a row are optimal

    @property
    def filename(self) -> str:
        safe = re.sub(r"[^A-Za-z0-9-]+", "_", self.tag).strip("_")
        return f"{safe}__{self.map}__seed{self.seed}.json"


def leave_one_out_specs(
    maps: Iterable[str] = ("20x20-1",),
    seeds: Iterable[int] = (0,),
    episodes: int = 3000,
    eval_every: int = 25,
    stop_after_optimal: int | None = None,
) -> list[RunSpec]:
    """``improved`` with one of its :data:`~curiousq.agents.IMPROVEMENTS` turned back to the paper.

    One run per improvement (tag ``"without <name>"``), plus ``improved``
    itself: is each change needed? By default every run trains for all
    ``episodes``, so that the end of training shows whether the greedy path
    stays optimal; ``stop_after_optimal`` stops runs early instead.
    """
    from curiousq.agents import IMPROVEMENTS

    specs = []
    for m in maps:
        for s in seeds:
            specs.append(
                RunSpec(
                    "improved",
                    "improved",
                    m,
                    s,
                    episodes,
                    {},
                    {},
                    eval_every,
                    stop_after_optimal=stop_after_optimal,
                )
            )
            for imp in IMPROVEMENTS:
                config = {imp.field: imp.paper} if imp.where == "agent" else {}
                env = {imp.field: imp.paper} if imp.where == "env" else {}
                specs.append(
                    RunSpec(
                        f"without {imp.name}",
                        "improved",
                        m,
                        s,
                        episodes,
                        config,
                        env,
                        eval_every,
                        stop_after_optimal=stop_after_optimal,
                    )
                )
    return specs


SENSITIVITY: dict[str, dict[str, Any]] = {
    "default": {},
    "eta = 0 (ICM trained, no reward)": {"eta": 0.0},
    "eta = 0.1": {"eta": 0.1},
    "eta = 1": {"eta": 1.0},
    "per_alpha = 0 (uniform priorities)": {"per_alpha": 0.0},
    "per_alpha = 1": {"per_alpha": 1.0},
    "learning_starts = memory": {"learning_starts": 20_000},
    "huber = 1": {"huber": 1.0},
}
"""Variants of ``improved`` for the values the paper does not give: label -> config overrides."""


def sweep_specs(
    variants: dict[str, dict[str, Any]],
    maps: Iterable[str] = ("20x20-1",),
    seeds: Iterable[int] = (0,),
    episodes: int = 3000,
    *,
    preset: str = "improved",
    eval_every: int = 25,
    stop_after_optimal: int | None = 4,
) -> list[RunSpec]:
    """One run per variant (config overrides of ``preset``), map and seed."""
    return [
        RunSpec(
            label,
            preset,
            m,
            s,
            episodes,
            dict(overrides),
            {},
            eval_every,
            stop_after_optimal=stop_after_optimal,
        )
        for m in maps
        for s in seeds
        for label, overrides in variants.items()
    ]


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Write ``data`` as indented JSON to ``path`` atomically (a temporary file, then a rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path, "w") as f:
        json.dump(data, f, indent=1)
        f.write("\n")


def _clean(value: Any) -> Any:
    """JSON-able: numpy scalars to Python, NaN/inf to None."""
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _first(episodes: np.ndarray, flags: np.ndarray, steps: np.ndarray) -> dict[str, int] | None:
    hits = np.flatnonzero(flags)
    if hits.size == 0:
        return None
    i = hits[0]
    return {"episode": int(episodes[i]), "env_steps": int(steps[i])}


def stop_when_optimal(k: int):
    """A :func:`~curiousq.agents.train` callback: stop once the last ``k`` evaluations were optimal.

    It looks at the evaluations only on the episode that made a new one.
    """
    positive_int(k, "k")

    def callback(log, agent) -> bool:
        evals = log.evals
        if not evals["episode"] or evals["episode"][-1] != len(log):
            return False
        recent = evals["optimal"][-k:]
        return len(recent) == k and all(recent)

    return callback


def _same_run(saved: dict[str, Any], spec: RunSpec) -> bool:
    """Whether a saved run contains ``spec``'s run (same settings; any tag).

    It does when it was trained to the end, or, if ``spec`` stops after ``k``
    optimal evaluations in a row, when it stopped after ``k' >= k`` of them:
    both runs are the same until ``k`` in a row first happen.
    """
    mine = asdict(spec) | {"env": {k: repr(v) for k, v in spec.env.items()}}
    mine = json.loads(json.dumps(mine))  # as it would be saved: tuples become lists
    keys = ("preset", "map", "seed", "episodes", "config", "env", "eval_every", "map_text")
    theirs = saved.get("stop_after_optimal")
    k = spec.stop_after_optimal
    longer = theirs is None or (k is not None and theirs >= k)
    return longer and all(saved.get(key) == mine[key] for key in keys)


def truncate_at_stop(result: dict[str, Any], spec: RunSpec) -> dict[str, Any]:
    """A longer run's result cut where ``spec.stop_after_optimal`` would have stopped it.

    The evaluations, episodes and environment steps are exact (the run is the
    same up to the stop); the wall time is the full run's, scaled by the
    share of environment steps (marked ``"wall_time_estimated": true``); the
    final path and the per-100-episode summaries are those of the full run.
    """
    k = spec.stop_after_optimal
    ev = result["evals"]
    stop = None
    for i in range((k or 0) - 1, len(ev["optimal"]) if k else 0):
        if all(ev["optimal"][i - k + 1 : i + 1]):
            stop = i
            break
    out = json.loads(json.dumps(result))
    out["spec"] = asdict(spec) | {"env": {k_: repr(v) for k_, v in spec.env.items()}}
    out["derived_from"] = result["spec"]
    if stop is None:  # never stopped (or no early stop asked): the full run is the answer
        out["stopped_early"] = False
        return out
    n = stop + 1
    out["evals"] = {key: values[:n] for key, values in ev.items()}
    steps = out["evals"]["env_steps"][-1]
    out["episodes_run"] = out["evals"]["episode"][-1]
    out["stopped_early"] = out["episodes_run"] < spec.episodes
    out["wall_time"] = result["wall_time"] * steps / result["env_steps"]
    out["wall_time_estimated"] = True
    out["env_steps"] = steps
    out["last5_reached"] = int(sum(out["evals"]["reached"][-5:]))
    out["last5_optimal"] = int(sum(out["evals"]["optimal"][-5:]))
    return out


def _saved_spec(spec: RunSpec) -> dict[str, Any]:
    """``spec`` as a result file stores it (environment overrides as their repr)."""
    mine = asdict(spec) | {"env": {k: repr(v) for k, v in spec.env.items()}}
    return json.loads(json.dumps(mine))  # tuples become lists


def _valid(path: Path, spec: RunSpec) -> dict[str, Any] | None:
    """The result at ``path`` if it is this spec's run, else None (missing, damaged or stale).

    A result carries the hash of its spec; one written before results had a
    hash counts when its stored spec equals this one.
    """
    if not path.exists():
        return None
    try:
        saved = load_json(path)
    except ValueError:
        return None
    mine = _saved_spec(spec)
    if "hash" in saved:
        return saved if saved["hash"] == spec_hash(mine) else None
    return saved if saved.get("spec") == mine else None


def run_one(
    spec: RunSpec,
    out_dir: str | os.PathLike,
    reuse_from: str | os.PathLike | None = None,
    *,
    poll: float = 5.0,
) -> dict[str, Any]:
    """Train one run (or read it back if its JSON holds this very spec) and return its result.

    A result file whose spec differs (another budget, say) is not returned:
    the run is trained again and the file replaced. While it trains, a lock
    file beside the result keeps other processes from training it too (they
    wait for it); a checkpoint every :data:`CHECKPOINT_EVERY` episodes under
    ``out_dir/.checkpoints/`` lets a killed run resume where it was.

    The result holds the settings, the environment steps, learning steps and
    wall time, every greedy evaluation (episode, environment steps so far,
    reached, optimal, length), the first evaluation that reached the goal
    and the first that was optimal, the last greedy path, and per-100-episode
    summaries of the training log.

    ``reuse_from``: a folder of finished runs. If one of them is this run
    without early stopping (same preset, map, seed, settings and budget; any
    tag), this run is derived from it instead of trained again (see
    :func:`truncate_at_stop`): until the stop, both runs are the same; without
    early stopping it is a copy under this run's tag.
    """
    path = Path(out_dir) / spec.filename
    found = _valid(path, spec)
    if found is not None:
        return found
    path.parent.mkdir(parents=True, exist_ok=True)
    lock = RecordLock(path)
    while not lock.acquire():  # another process trains it: wait for its result (or its death)
        time.sleep(poll)
        found = _valid(path, spec)
        if found is not None:
            return found
    try:
        found = _valid(path, spec)
        return found if found is not None else _train_run(spec, path, reuse_from)
    finally:
        lock.release()


def _train_run(spec: RunSpec, path: Path, reuse_from: str | os.PathLike | None) -> dict[str, Any]:
    digest = spec_hash(_saved_spec(spec))
    if reuse_from is not None:
        for other in load_results(reuse_from):
            if _same_run(other["spec"], spec):
                result = _clean({**truncate_at_stop(other, spec), "hash": digest})
                write_json(path, result)
                return result
    grid = spec.map if spec.map_text is None else GridMap.from_text(spec.map_text, name=spec.map)
    env = make_env(spec.preset, grid, **spec.env)
    agent = make_agent(spec.preset, env, seed=spec.seed, **spec.config)
    callbacks = []
    if spec.stop_after_optimal is not None:
        callbacks.append(stop_when_optimal(spec.stop_after_optimal))
    checkpoint = path.parent / ".checkpoints" / f"{path.stem}.{digest[:16]}.npz"
    checkpoint.parent.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    log = train(
        agent,
        env,
        spec.episodes,
        eval_every=spec.eval_every,
        progress=False,
        callbacks=callbacks,
        checkpoint_every=CHECKPOINT_EVERY,
        checkpoint_path=checkpoint,
        resume=checkpoint.exists(),
    )
    wall = time.perf_counter() - start
    stopped = len(log) < spec.episodes
    if stopped and not (callbacks and callbacks[0](log, agent)):
        # train returns the log so far on Ctrl-C; an interrupted run is not a result
        raise KeyboardInterrupt(f"run {spec.filename} was interrupted after {len(log)} episodes")

    ev_episode = log.eval("episode").astype(int)
    cum_steps = log["env_steps"]
    ev_steps = cum_steps[ev_episode - 1]
    reached, optimal = log.eval("reached").astype(bool), log.eval("optimal").astype(bool)
    chunk = 100
    summary = {
        key: [float(np.nanmean(log[key][i : i + chunk])) for i in range(0, len(log), chunk)]
        for key in ("success", "length", "extrinsic", "intrinsic", "td_loss", "q_max", "epsilon")
    }
    result = {
        "spec": asdict(spec) | {"env": {k: repr(v) for k, v in spec.env.items()}},
        "config": agent.config.to_dict(),
        "env": repr(env),
        "episodes_run": len(log),
        "stopped_early": stopped,
        "env_steps": int(agent.env_steps),
        "learn_steps": int(agent.learn_steps),
        "wall_time": wall,
        "us_per_step": 1e6 * wall / max(agent.env_steps, 1),
        "optimal_length": optimal_length(env),
        "evals": {
            "episode": ev_episode.tolist(),
            "env_steps": ev_steps.tolist(),
            "reached": reached.tolist(),
            "optimal": optimal.tolist(),
            "length": log.eval("length").tolist(),
        },
        "first_reached": _first(ev_episode, reached, ev_steps),
        "first_optimal": _first(ev_episode, optimal, ev_steps),
        "last5_reached": int(reached[-5:].sum()),
        "last5_optimal": int(optimal[-5:].sum()),
        "final_path": {
            "cells": [list(c) for c in log.paths[-1]],
            "length": float(log.eval("length")[-1]),
            "reached": bool(reached[-1]),
            "collisions": int(log.eval("collisions")[-1]),
        },
        "per_100_episodes": summary,
    }
    result = _clean({**result, "hash": digest})
    write_json(path, result)
    checkpoint.unlink(missing_ok=True)
    return result


def run_many(
    specs: Sequence[RunSpec],
    out_dir: str | os.PathLike,
    *,
    shard: tuple[int, int] | None = None,
    progress: bool = True,
    desc: str = "runs",
    reuse_from: str | os.PathLike | None = None,
) -> list[dict[str, Any]]:
    """Run every spec (skipping those on disk); ``shard=(i, n)`` runs specs ``i, i+n, ...``.

    ``reuse_from``: see :func:`run_one`.
    """
    if shard is not None:
        i, n = shard
        if not (isinstance(n, int) and n >= 1 and isinstance(i, int) and 0 <= i < n):
            raise ValueError(f"shard must be (i, n) with 0 <= i < n, got {shard!r}")
        specs = list(specs)[i::n]
    results = []
    with tqdm(specs, desc=desc, disable=not progress) as bar:
        for spec in bar:
            bar.set_postfix_str(f"{spec.tag} {spec.map} seed {spec.seed}")
            results.append(run_one(spec, out_dir, reuse_from))
    return results


def acceptance_specs(
    maps: Iterable[str] = STATIC_MAPS,
    seeds: Iterable[int] = (0, 1, 2),
    episodes: int = 3000,
    *,
    preset: str = "improved",
    tag: str | None = None,
    config: dict[str, Any] | None = None,
    env: dict[str, Any] | None = None,
    eval_every: int = 25,
    stop_after_optimal: int | None = None,
) -> list[RunSpec]:
    """The runs of the acceptance experiment (maps x seeds, one preset).

    ``stop_after_optimal=k`` ends a run once ``k`` evaluations in a row were
    optimal (with ``k >= 3`` the acceptance test, at least 3 optimal of the
    last 5, then holds at the stop); a run that never gets there trains all
    ``episodes``. ``None`` trains every run to the end.
    """
    return [
        RunSpec(
            tag or preset,
            preset,
            m,
            s,
            episodes,
            dict(config or {}),
            dict(env or {}),
            eval_every,
            stop_after_optimal=stop_after_optimal,
        )
        for m in maps
        for s in seeds
    ]


def run_acceptance(
    maps: Iterable[str] = STATIC_MAPS,
    seeds: Iterable[int] = (0, 1, 2),
    episodes: int = 3000,
    out_dir: str | os.PathLike = "docs/results/acceptance",
    *,
    preset: str = "improved",
    config: dict[str, Any] | None = None,
    env: dict[str, Any] | None = None,
    eval_every: int = 25,
    stop_after_optimal: int | None = None,
    shard: tuple[int, int] | None = None,
    progress: bool = True,
) -> list[dict[str, Any]]:
    """Train ``preset`` on every map with every seed; one JSON per run in ``out_dir``.

    ``stop_after_optimal``: see :func:`acceptance_specs`.

    Returns the results of the runs of this shard (read from disk when done before).

    Examples
    --------
    >>> import tempfile
    >>> res = run_acceptance(["20x20-1"], seeds=[0], episodes=2, out_dir=tempfile.mkdtemp(),
    ...                      progress=False)
    >>> res[0]["spec"]["map"], len(res[0]["evals"]["episode"])
    ('20x20-1', 1)
    """
    specs = acceptance_specs(
        maps,
        seeds,
        episodes,
        preset=preset,
        config=config,
        env=env,
        eval_every=eval_every,
        stop_after_optimal=stop_after_optimal,
    )
    return run_many(specs, out_dir, shard=shard, progress=progress, desc="acceptance")


def ablation_specs(
    maps: Iterable[str] = ABLATION_MAPS,
    seeds: Iterable[int] = (0, 1, 2),
    episodes: int = 3000,
    variants: dict[str, tuple[str, dict[str, Any], dict[str, Any]]] | None = None,
    eval_every: int = 25,
    stop_after_optimal: int | None = 4,
) -> list[RunSpec]:
    """The runs of the ablation: every variant of :data:`ABLATION` on every map and seed.

    The ablation measures how long each variant takes until its greedy path
    first reaches the goal and first is optimal, so by default a run stops
    once 4 evaluations in a row were optimal (``stop_after_optimal``);
    ``None`` trains every run for all ``episodes``.
    """
    variants = ABLATION if variants is None else variants
    return [
        RunSpec(
            label,
            preset,
            m,
            s,
            episodes,
            dict(config),
            dict(env),
            eval_every,
            stop_after_optimal=stop_after_optimal,
        )
        for s in seeds
        for m in maps
        for label, (preset, config, env) in variants.items()
    ]


def run_ablation(
    maps: Iterable[str] = ABLATION_MAPS,
    seeds: Iterable[int] = (0, 1, 2),
    episodes: int = 3000,
    out_dir: str | os.PathLike = "docs/results/ablation",
    *,
    variants: dict[str, tuple[str, dict[str, Any], dict[str, Any]]] | None = None,
    eval_every: int = 25,
    stop_after_optimal: int | None = 4,
    shard: tuple[int, int] | None = None,
    progress: bool = True,
    reuse_from: str | os.PathLike | None = None,
) -> list[dict[str, Any]]:
    """Train every ablation variant on every map with every seed (one JSON per run).

    See :func:`ablation_specs` for ``stop_after_optimal`` and :func:`run_one`
    for ``reuse_from`` (the acceptance runs of ``improved`` give that row).
    """
    specs = ablation_specs(maps, seeds, episodes, variants, eval_every, stop_after_optimal)
    return run_many(
        specs, out_dir, shard=shard, progress=progress, desc="ablation", reuse_from=reuse_from
    )


def load_results(out_dir: str | os.PathLike) -> list[dict[str, Any]]:
    """Every run JSON in ``out_dir``, sorted by file name."""
    return [load_json(path) for path in sorted(Path(out_dir).glob("*.json"))]


# ----------------------------------------------------------------------- tables
def _median(values: list[float]) -> float:
    return float(np.median(values)) if values else math.nan


def _fmt(x: float | None, digits: int = 0) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:,.{digits}f}"


def acceptance_summary(results: Sequence[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per map: the acceptance verdicts (median seed over the last 5 evaluations) and medians."""
    by_map: dict[str, list[dict[str, Any]]] = {}
    for r in results:
        by_map.setdefault(r["spec"]["map"], []).append(r)
    summary = {}
    for name in sorted(by_map, key=lambda m: (len(m), m)):
        runs = sorted(by_map[name], key=lambda r: r["spec"]["seed"])
        reached = [r["last5_reached"] for r in runs]
        optimal = [r["last5_optimal"] for r in runs]
        med_run = runs[int(np.argsort([r["final_path"]["length"] for r in runs])[len(runs) // 2])]
        summary[name] = {
            "seeds": [r["spec"]["seed"] for r in runs],
            "last5_reached": reached,
            "last5_optimal": optimal,
            "reaches": _median(reached) >= 3,
            "optimal": _median(optimal) >= 3,
            "optimal_length": runs[0]["optimal_length"],
            "median_length": _median([r["final_path"]["length"] for r in runs]),
            "median_path": med_run["final_path"],
            "first_optimal_episode": _median(
                [r["first_optimal"]["episode"] if r["first_optimal"] else math.inf for r in runs]
            ),
            "first_optimal_steps": _median(
                [r["first_optimal"]["env_steps"] if r["first_optimal"] else math.inf for r in runs]
            ),
            "episodes_run": [r["episodes_run"] for r in runs],
            "env_steps": _median([r["env_steps"] for r in runs]),
            "wall_time": _median([r["wall_time"] for r in runs]),
            "us_per_step": _median([r["us_per_step"] for r in runs]),
            "paper": PAPER_TABLE2.get(name),
        }
    return summary


def acceptance_table(results: Sequence[dict[str, Any]]) -> str:
    """Markdown: one row per map (the paper's Table 2 number, ours, the optimum, verdicts)."""
    summary = acceptance_summary(results)
    lines = [
        "| map | paper (Table 2) | ours: greedy length (median seed) | optimum (BFS, 4-conn.) "
        "| reached, last 5 evals per seed | optimal, last 5 evals per seed | reaches | optimal "
        "| first optimal: episode (median) | first optimal: env steps (median) "
        "| episodes trained per seed | env steps trained (median) | wall time s (median) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, s in summary.items():
        lines.append(
            f"| {name} | {_fmt(s['paper'], 2)} | {_fmt(s['median_length'], 0)} "
            f"| {_fmt(s['optimal_length'], 0)} | {', '.join(map(str, s['last5_reached']))} "
            f"| {', '.join(map(str, s['last5_optimal']))} | {'yes' if s['reaches'] else 'no'} "
            f"| {'yes' if s['optimal'] else 'no'} | {_fmt(s['first_optimal_episode'])} "
            f"| {_fmt(s['first_optimal_steps'])} | {', '.join(map(str, s['episodes_run']))} "
            f"| {_fmt(s['env_steps'])} | {_fmt(s['wall_time'])} |"
        )
    n = len(summary)
    n_reach = sum(s["reaches"] for s in summary.values())
    n_opt = sum(s["optimal"] for s in summary.values())
    lines.append("")
    lines.append(
        f"Reaches the goal collision-free: **{n_reach}/{n}** maps; optimal: **{n_opt}/{n}** maps."
    )
    return "\n".join(lines)


def ablation_summary(results: Sequence[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per variant: medians over maps and seeds of the episodes / steps to first reach / optimal."""
    by_tag: dict[str, list[dict[str, Any]]] = {}
    for r in results:
        by_tag.setdefault(r["spec"]["tag"], []).append(r)
    order = [t for t in ABLATION if t in by_tag] + sorted(set(by_tag) - set(ABLATION))
    out = {}
    for tag in order:
        runs = by_tag[tag]

        def med(key: str, what: str, runs=runs) -> float:
            return _median([r[key][what] if r[key] else math.inf for r in runs])

        out[tag] = {
            "runs": len(runs),
            "reached_runs": sum(r["first_reached"] is not None for r in runs),
            "optimal_runs": sum(r["first_optimal"] is not None for r in runs),
            "final_optimal_runs": sum(r["last5_optimal"] >= 3 for r in runs),
            "stopped_early_runs": sum(bool(r.get("stopped_early")) for r in runs),
            "optimal_share": _median(
                [sum(r["evals"]["optimal"]) / max(len(r["evals"]["optimal"]), 1) for r in runs]
            ),
            "first_reached_episode": med("first_reached", "episode"),
            "first_reached_steps": med("first_reached", "env_steps"),
            "first_optimal_episode": med("first_optimal", "episode"),
            "first_optimal_steps": med("first_optimal", "env_steps"),
            "wall_time": _median([r["wall_time"] for r in runs]),
            "us_per_step": _median([r["us_per_step"] for r in runs]),
            "maps": sorted({r["spec"]["map"] for r in runs}),
            "seeds": sorted({r["spec"]["seed"] for r in runs}),
        }
    return out


def ablation_table(results: Sequence[dict[str, Any]]) -> str:
    """Markdown: one row per variant (medians over maps x seeds; "-" = not within the budget)."""
    summary = ablation_summary(results)
    lines = [
        "| variant | runs | greedy reached goal (runs) | greedy optimal (runs) "
        "| optimal in >= 3 of the last 5 evals (runs) | share of evals optimal (median) "
        "| episodes to first reach | env steps to first reach | episodes to first optimal "
        "| env steps to first optimal | wall time s | us / env step |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for tag, s in summary.items():
        lines.append(
            f"| {tag} | {s['runs']} | {s['reached_runs']} | {s['optimal_runs']} "
            f"| {s['final_optimal_runs']} | {_fmt(100 * s['optimal_share'])} % "
            f"| {_fmt(s['first_reached_episode'])} "
            f"| {_fmt(s['first_reached_steps'])} | {_fmt(s['first_optimal_episode'])} "
            f"| {_fmt(s['first_optimal_steps'])} | {_fmt(s['wall_time'])} "
            f"| {_fmt(s['us_per_step'])} |"
        )
    return "\n".join(lines)


# ---------------------------------------------------------------------- command line
def _shard(text: str) -> tuple[int, int]:
    i, n = text.split("/")
    return int(i), int(n)


PAPER_RUN = RunSpec("paper", "paper", "20x20-1", 0, 15_000, eval_every=100)
"""The literal ``paper`` preset on one 20x20 map for Table 1's 15,000 episodes."""


def main(argv: Sequence[str] | None = None) -> None:
    """Command line (see the module docstring); results go under ``--out`` (docs/results)."""
    parser = argparse.ArgumentParser(prog="python -m curiousq.experiments")
    parser.add_argument(
        "what",
        choices=["acceptance", "ablation", "leave-one-out", "sensitivity", "paper", "tables"],
    )
    parser.add_argument("--maps", nargs="*")
    parser.add_argument("--seeds", nargs="*", type=int)
    parser.add_argument("--episodes", type=int, default=3000)
    parser.add_argument("--out", default="docs/results")
    parser.add_argument("--shard", type=_shard, default=None, help="i/n: every n-th run from i")
    parser.add_argument("--variants", nargs="*", help="ablation labels to run (default all)")
    parser.add_argument(
        "--stop-after-optimal",
        type=int,
        default=None,
        metavar="K",
        help="stop a run once K evaluations in a row are optimal "
        "(default: acceptance trains every run to the end, the ablation stops after 4)",
    )
    args = parser.parse_args(argv)
    out = Path(args.out)
    seeds = args.seeds if args.seeds else [0, 1, 2]
    if args.what == "acceptance":
        run_acceptance(
            args.maps or STATIC_MAPS,
            seeds,
            args.episodes,
            out / "acceptance",
            stop_after_optimal=args.stop_after_optimal,
            shard=args.shard,
        )
    elif args.what == "ablation":
        variants = {k: ABLATION[k] for k in (args.variants or ABLATION)}
        run_ablation(
            args.maps or ABLATION_MAPS,
            seeds,
            args.episodes,
            out / "ablation",
            variants=variants,
            stop_after_optimal=4 if args.stop_after_optimal is None else args.stop_after_optimal,
            shard=args.shard,
            reuse_from=out / "acceptance",
        )
    elif args.what == "leave-one-out":
        specs = leave_one_out_specs(args.maps or ("20x20-1",), args.seeds or (0,), args.episodes)
        run_many(
            specs,
            out / "leave_one_out",
            shard=args.shard,
            desc="leave-one-out",
            reuse_from=out / "acceptance",
        )
    elif args.what == "sensitivity":
        specs = sweep_specs(
            SENSITIVITY, args.maps or ("20x20-1",), args.seeds or (0,), args.episodes
        )
        run_many(specs, out / "sensitivity", shard=args.shard, desc="sensitivity")
    elif args.what == "paper":
        run_many([PAPER_RUN], out / "paper", desc="paper")
    else:
        for name, table in (
            ("acceptance", acceptance_table),
            ("ablation", ablation_table),
            ("leave_one_out", ablation_table),
            ("sensitivity", ablation_table),
        ):
            results = load_results(out / name)
            if results:
                print(f"## {name}\n\n{table(results)}\n")


if __name__ == "__main__":
    main()
