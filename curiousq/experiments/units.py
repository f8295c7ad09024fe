"""One unit of the reproduction: one method on one map with one seed, as a pure function.

:func:`run_unit` takes a :class:`Unit` and returns its record (a JSON-able
dict); it reads nothing but the unit, draws every random number from the
unit's seed, and writes nothing. So a unit gives the same record wherever it
runs (in this process, a process pool, a Dask cluster), apart from its wall
time, which is kept apart under ``"timing"``.

Every record states the path's **motion model** and the exact **optimum** of
that model on the map, so that no method is compared across models by
accident:

=================  ===============================================================
motion model       optimum
=================  ===============================================================
``4-connected``    breadth-first distance (N/E/S/W moves of 1 m)
``8-connected``    Dijkstra with sqrt(2) diagonals, no corner cutting
``any-angle``      the exact shortest polyline among the square obstacles
=================  ===============================================================

A path that collides, or that does not reach the goal, is not a path: its
``length`` is ``None`` (the polyline's own length is kept as
``raw_length``), so every length in a record is at least its optimum.

The methods (:data:`METHODS`) are the paper's and its baselines: A* and
Dijkstra (4- and 8-connected), the exact any-angle optimum, PSO / SSA / DBO as
waypoint planners in two settings (``pso``: the paper's, as far as it is
stated: the metaheuristic finds the route itself from a random population;
``pso-astar``: the best honest setting we found, a refiner started on the
smoothed A* path), tabular Double Q-learning (the paper's "traditional double
Q"), the literal ``paper`` agent and the ``improved`` agent. On the moving
obstacle maps: the ``improved`` agent and A* replanning.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from curiousq.envs import load_map, path_length

MOTION_MODELS = ("4-connected", "8-connected", "any-angle")


@dataclass(frozen=True)
class Method:
    """A method of the comparison: its label, family, motion model and whether seeds matter."""

    name: str
    label: str
    family: str  # "grid", "optimum", "metaheuristic", "tabular", "agent", "replanning"
    motion: str
    seeded: bool = True


METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method("astar-4", "A* (4-conn.)", "grid", "4-connected", seeded=False),
        Method("dijkstra-4", "Dijkstra (4-conn.)", "grid", "4-connected", seeded=False),
        Method("astar-8", "A* (8-conn.)", "grid", "8-connected", seeded=False),
        Method("dijkstra-8", "Dijkstra (8-conn.)", "grid", "8-connected", seeded=False),
        Method("any-angle", "any-angle optimum", "optimum", "any-angle", seeded=False),
        Method("ssa", "SSA (paper setting)", "metaheuristic", "any-angle"),
        Method("dbo", "DBO (paper setting)", "metaheuristic", "any-angle"),
        Method("pso", "PSO (paper setting)", "metaheuristic", "any-angle"),
        Method("ssa-astar", "SSA (A*-seeded)", "metaheuristic", "any-angle"),
        Method("dbo-astar", "DBO (A*-seeded)", "metaheuristic", "any-angle"),
        Method("pso-astar", "PSO (A*-seeded)", "metaheuristic", "any-angle"),
        Method("double_q", "tabular Double Q", "tabular", "4-connected"),
        Method("paper", "paper agent (Table 1)", "agent", "4-connected"),
        Method("improved", "improved agent", "agent", "4-connected"),
        Method("replan-astar", "A* replanning", "replanning", "4-connected", seeded=True),
    )
}
"""Every method by name."""

STATIC_METHODS = tuple(m for m in METHODS if m != "replan-astar")
MOVING_METHODS = ("improved", "replan-astar")


@dataclass(frozen=True)
class Unit:
    """One piece of work: ``method`` on ``map`` with ``seed``, with the budget's ``settings``.

    ``kind`` is ``"static"`` (the 12 static maps) or ``"moving"`` (a map whose
    ``M`` cell moves one random N/E/S/W step after every robot step).
    ``settings`` holds the method's budget (episodes, population, ...): part
    of the spec, so a record made with another budget is never reused.
    """

    kind: str
    map: str
    method: str
    seed: int
    settings: dict[str, Any] = field(default_factory=dict, hash=False)

    def spec(self) -> dict[str, Any]:
        """Everything that determines the record: what ``records.spec_hash`` hashes.

        For the agents this includes their preset's configuration and
        environment, so that a changed preset is never served an old record.
        """
        spec = {
            "kind": self.kind,
            "map": self.map,
            "method": self.method,
            "seed": self.seed,
            "settings": dict(self.settings),
        }
        if self.method in ("improved", "paper", "double_q"):
            from curiousq.agents import get_preset

            preset = get_preset(self.method)
            spec["preset"] = {
                "config": {k: repr(v) for k, v in sorted(preset.config.items())},
                "env": {k: repr(v) for k, v in sorted(preset.env.items())},
            }
        return spec

    @property
    def name(self) -> str:
        return f"{self.kind}/{self.map}/{self.method}/seed{self.seed}"

    @property
    def filename(self) -> str:
        return f"{self.kind}/{self.map}/{self.method}__seed{self.seed}.json"


# --- optima -------------------------------------------------------------------------


def optimum(grid_map: Any, motion: str) -> float:
    """The exact shortest length from start to goal on ``grid_map`` in a motion model."""
    from curiousq.planners import any_angle_shortest, bfs, dijkstra

    if motion == "4-connected":
        return float(bfs(grid_map, 4).length)
    if motion == "8-connected":
        return float(dijkstra(grid_map, 8).length)
    if motion == "any-angle":
        return float(any_angle_shortest(grid_map).length)
    raise ValueError(f"motion must be one of {MOTION_MODELS}, got {motion!r}")


def _points(path: Any) -> list[list[float]]:
    return [[float(r), float(c)] for r, c in path]


def _result(
    unit: Unit,
    grid_map: Any,
    path: Any,
    *,
    collision_free: bool,
    reached: bool,
    extra: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The common part of a static record: length (None unless a valid path), optimum, ratio."""
    motion = METHODS[unit.method].motion
    best = optimum(grid_map, motion)
    raw = path_length(path) if path else None
    valid = bool(reached and collision_free and raw is not None)
    length = raw if valid else None
    return {
        "motion_model": motion,
        "optimum": best,
        "length": length,
        "raw_length": raw,
        "ratio": (length / best) if length is not None else None,
        "collision_free": bool(collision_free),
        "reached": bool(reached),
        "path": _points(path) if path else [],
        **(extra or {}),
    }


# --- the methods ----------------------------------------------------------------------


def _grid(unit: Unit, grid_map: Any) -> dict[str, Any]:
    from curiousq.planners import astar, dijkstra

    search, connectivity = unit.method.split("-")
    plan = astar if search == "astar" else dijkstra
    found = plan(grid_map, int(connectivity))
    return _result(
        unit,
        grid_map,
        found.path if found.found else [],
        collision_free=True,
        reached=found.found,
        extra={"expanded": int(found.expanded)},
    )


def _any_angle(unit: Unit, grid_map: Any) -> dict[str, Any]:
    from curiousq.planners import any_angle_shortest

    found = any_angle_shortest(grid_map)
    return _result(unit, grid_map, found.path, collision_free=True, reached=found.found)


def _metaheuristic(unit: Unit, grid_map: Any) -> dict[str, Any]:
    from curiousq.planners import plan_path

    s = unit.settings
    method, _, seeded = unit.method.partition("-")
    result = plan_path(
        grid_map,
        method,
        waypoints=s["waypoints"],
        pop_size=s["pop_size"],
        iterations=s["iterations"],
        seed=unit.seed,
        init="astar" if seeded else "random",
    )
    return _result(
        unit,
        grid_map,
        result.path,
        collision_free=result.collision_free,
        reached=True,  # the polyline always ends at the goal; collision_free says if it is a path
        extra={
            "blocked_length": result.blocked_length,
            "cost": result.cost,
            "curve": {"best_cost": [round(float(c), 4) for c in result.history]},
        },
    )


def _train_agent(unit: Unit, grid_map: Any) -> tuple[Any, Any, Any]:
    """Train the unit's agent (preset = method) on ``grid_map``; returns (agent, env, log)."""
    from curiousq.agents import make_agent, make_env, train
    from curiousq.experiments.learning import stop_when_optimal

    s = unit.settings
    env = make_env(unit.method, grid_map)
    agent = make_agent(unit.method, env, seed=unit.seed)
    callbacks = []
    if s.get("stop_after_optimal"):
        callbacks.append(stop_when_optimal(s["stop_after_optimal"]))
    log = train(
        agent,
        env,
        s["episodes"],
        eval_every=s["eval_every"],
        progress=False,
        callbacks=callbacks,
    )
    stopped = len(log) < s["episodes"]
    if stopped and not (callbacks and callbacks[0](log, agent)):
        # train returns the log so far on Ctrl-C: an interrupted run is not a record
        raise KeyboardInterrupt(f"unit {unit.name} was interrupted after {len(log)} episodes")
    return agent, env, log


def _curve(log: Any) -> dict[str, list]:
    """Per-episode training curves of a log, rounded to keep records small."""
    return {
        "return": [round(float(x), 4) for x in log["return"]],
        "extrinsic": [round(float(x), 4) for x in log["extrinsic"]],
        "steps": [int(x) for x in log["length"]],
        "success": [int(bool(x)) for x in log["success"]],
        "collisions": [int(x) for x in log["collisions"]],
    }


def _evals(log: Any) -> dict[str, list]:
    return {
        "episode": [int(x) for x in log.eval("episode")],
        "reached": [bool(x) for x in log.eval("reached")],
        "optimal": [bool(x) for x in log.eval("optimal")],
        "length": [float(x) for x in log.eval("length")],
    }


def _agent(unit: Unit, grid_map: Any) -> dict[str, Any]:
    from curiousq.agents import greedy_path

    agent, env, log = _train_agent(unit, grid_map)
    greedy = greedy_path(agent, env)
    return _result(
        unit,
        grid_map,
        greedy.cells,
        collision_free=greedy.collisions == 0,
        reached=greedy.reached,
        extra={
            "episodes_run": len(log),
            "env_steps": int(agent.env_steps),
            "rewards": {
                "goal": env.rewards.goal,
                "collision": env.rewards.collision,
                "step": env.rewards.step,
            },
            "curve": _curve(log),
            "evals": _evals(log),
        },
    )


def _moving_env(grid_map: Any) -> Any:
    """The environment of a moving-obstacle evaluation: the map's start, the obstacle moving."""
    from curiousq.agents import make_env

    return make_env("improved", grid_map, random_start=0.0)


def _rollout(agent: Any, env: Any, seed: int) -> dict[str, Any]:
    """One greedy episode in the real (moving) environment from ``env.reset(seed=seed)``."""
    obs, _ = env.reset(seed=seed)
    cells = [tuple(env.cell)]
    collisions, reached = 0, False
    while True:
        obs, _, terminated, truncated, info = env.step(agent.act(obs, explore=False))
        collisions += int(bool(info.get("collided", False)))
        cells.append(tuple(env.cell))
        if terminated or truncated:
            reached = tuple(env.cell) == tuple(env.grid_map.goal)
            break
    return {"reached": reached, "collisions": collisions, "cells": cells}


def _moving_episodes(unit: Unit, grid_map: Any, policy: Any) -> dict[str, Any]:
    """Evaluate ``policy(env, seed)`` on the unit's evaluation seeds; the summary and episodes."""
    s = unit.settings
    env = _moving_env(grid_map)
    seeds = [s["eval_seed0"] + i for i in range(s["eval_episodes"])]
    episodes = [policy(env, seed) for seed in seeds]
    best = optimum(grid_map, "4-connected")  # the moving obstacle can only make paths longer
    rows = []
    for seed, ep in zip(seeds, episodes, strict=True):
        cells = [tuple(map(int, c)) for c in ep["cells"]]
        rows.append(
            {
                "seed": seed,
                "reached": bool(ep["reached"]),
                "collisions": int(ep["collisions"]),
                "length": float(len(cells) - 1),
                "cells": [list(c) for c in cells],
            }
        )
    ok = [r for r in rows if r["reached"] and r["collisions"] == 0]
    lengths = [r["length"] for r in ok]
    first = next((r for r in rows if r["reached"]), rows[0])
    return {
        "motion_model": "4-connected",
        "optimum": best,
        "success_rate": len(ok) / len(rows),
        "reached_rate": float(np.mean([r["reached"] for r in rows])),
        "collision_rate": float(np.mean([r["collisions"] > 0 for r in rows])),
        "length": float(np.mean(lengths)) if lengths else None,
        "ratio": float(np.mean(lengths)) / best if lengths else None,
        "episodes": [{k: v for k, v in r.items() if k != "cells"} for r in rows],
        "path": [list(map(float, c)) for c in first["cells"]],
        "path_seed": first["seed"],
    }


def _moving_agent(unit: Unit, grid_map: Any) -> dict[str, Any]:
    agent, _, log = _train_agent(unit, grid_map)

    def policy(env: Any, seed: int) -> dict[str, Any]:
        return _rollout(agent, env, seed)

    out = _moving_episodes(unit, grid_map, policy)
    out.update(
        {
            "episodes_run": len(log),
            "env_steps": int(agent.env_steps),
            "curve": _curve(log),
            "evals": _evals(log),
        }
    )
    return out


def _moving_replan(unit: Unit, grid_map: Any) -> dict[str, Any]:
    from curiousq.planners import replan_in_world

    def policy(env: Any, seed: int) -> dict[str, Any]:
        r = replan_in_world(env, seed=seed)
        return {"reached": r.reached, "collisions": r.collisions, "cells": r.trajectory}

    return _moving_episodes(unit, grid_map, policy)


def run_unit(unit: Unit) -> dict[str, Any]:
    """Compute one unit's record (no file is read or written; see the module docstring).

    Returns
    -------
    dict
        The unit's spec, the method's result (``length``, ``motion_model``,
        ``optimum``, ``ratio``, ``collision_free``, ``reached``, ``path`` and
        per-method extras such as convergence curves), and ``timing``
        (``{"wall_time": seconds}``, the only part that differs between runs).
    """
    if not isinstance(unit, Unit):
        raise TypeError(f"unit must be a Unit, got {type(unit).__name__}")
    if unit.method not in METHODS:
        raise ValueError(f"unknown method {unit.method!r}; known: {', '.join(METHODS)}")
    grid_map = load_map(unit.map)
    family = METHODS[unit.method].family
    start = time.perf_counter()
    if unit.kind == "moving":
        if unit.method not in MOVING_METHODS:
            raise ValueError(f"method {unit.method!r} does not run on moving maps")
        result = (_moving_agent if unit.method == "improved" else _moving_replan)(unit, grid_map)
    elif unit.kind == "static":
        if family == "replanning":
            raise ValueError(f"method {unit.method!r} runs on moving maps only")
        compute = {
            "grid": _grid,
            "optimum": _any_angle,
            "metaheuristic": _metaheuristic,
            "tabular": _agent,
            "agent": _agent,
        }[family]
        result = compute(unit, grid_map)
    else:
        raise ValueError(f"unit kind must be 'static' or 'moving', got {unit.kind!r}")
    wall = time.perf_counter() - start
    if result.get("length") is not None and result["length"] < result["optimum"] - 1e-9:
        raise RuntimeError(f"{unit.name}: length {result['length']} below the optimum")
    return {**unit.spec(), **result, "timing": {"wall_time": wall}}


# --- checking a record read from disk -------------------------------------------------

LENGTH_TOLERANCE = 1e-9
"""How far below the optimum a stored length may be (float rounding only)."""


@functools.lru_cache(maxsize=64)
def _map_optimum(map_name: str, motion: str) -> float:
    return optimum(load_map(map_name), motion)


def _is_number(value: Any) -> bool:
    return (
        isinstance(value, int | float)
        and not isinstance(value, bool)
        and math.isfinite(float(value))
    )


def _number_list(value: Any) -> bool:
    return isinstance(value, list) and all(_is_number(v) for v in value)


def record_problem(record: dict[str, Any]) -> str | None:
    """What is wrong with a record read from disk, in one line; None if it is sound.

    Checks the fields the report and the figures read: their presence and
    types, the motion model of the method, the stored optimum against the
    map's own, and every length at least that optimum (within
    :data:`LENGTH_TOLERANCE`). A record that passes cannot crash the report
    nor put a number in it that no method computed.
    """
    try:
        return _problem(record)
    except (KeyError, TypeError, ValueError, AttributeError, IndexError) as err:
        return f"a field is malformed ({type(err).__name__}: {err})"


def _problem(r: dict[str, Any]) -> str | None:
    need = {
        "kind": str,
        "map": str,
        "method": str,
        "seed": int,
        "settings": dict,
        "timing": dict,
        "motion_model": str,
        "path": list,
    }
    for key, kind in need.items():
        if key not in r:
            return f"the field {key!r} is missing"
        if not isinstance(r[key], kind) or isinstance(r[key], bool):
            return f"the field {key!r} is {type(r[key]).__name__}, not {kind.__name__}"
    if r["method"] not in METHODS:
        return f"unknown method {r['method']!r}"
    if not _is_number(r["timing"].get("wall_time")) or r["timing"]["wall_time"] < 0:
        return f"timing.wall_time is {r['timing'].get('wall_time')!r}, not a number >= 0"
    motion = METHODS[r["method"]].motion
    if r["motion_model"] != motion:
        return f"motion_model is {r['motion_model']!r}; {r['method']} moves {motion}"
    for key in ("optimum", "length", "ratio"):
        if key not in r:
            return f"the field {key!r} is missing"
    if not _is_number(r["optimum"]):
        return f"optimum is {r['optimum']!r}, not a number"
    try:
        best = _map_optimum(r["map"], motion)
    except ValueError as err:
        return str(err)
    if abs(r["optimum"] - best) > LENGTH_TOLERANCE * max(1.0, best):
        return f"optimum is {r['optimum']}, but the {motion} optimum of {r['map']} is {best:.6g}"
    length, ratio = r["length"], r["ratio"]
    if length is not None:
        if not _is_number(length):
            return f"length is {length!r}, not a number or null"
        if length < best - LENGTH_TOLERANCE:
            return f"length {length} is below the {motion} optimum {best:.6g} of {r['map']}"
        if not _is_number(ratio) or abs(ratio - length / best) > 1e-9:
            return f"ratio is {ratio!r}, not length / optimum = {length / best:.6g}"
    elif ratio is not None:
        return f"ratio is {ratio!r} but length is null"
    if not all(isinstance(p, list) and len(p) == 2 and _number_list(p) for p in r["path"]):
        return "path is not a list of [row, col] pairs"
    if r["kind"] == "static":
        for key in ("collision_free", "reached"):
            if not isinstance(r.get(key), bool):
                return f"{key} is {r.get(key)!r}, not true or false"
        if length is not None and not (r["collision_free"] and r["reached"]):
            return "it has a length but its path collides or misses the goal"
    elif r["kind"] == "moving":
        for key in ("success_rate", "reached_rate", "collision_rate"):
            value = r.get(key)
            if not _is_number(value) or not 0 <= value <= 1:
                return f"{key} is {value!r}, not a number in [0, 1]"
        episodes = r.get("episodes")
        if not isinstance(episodes, list) or not episodes:
            return "episodes is not a non-empty list"
        for e in episodes:
            if not isinstance(e.get("reached"), bool) or not isinstance(e.get("collisions"), int):
                return "an episode has no boolean reached or integer collisions"
            if not _is_number(e.get("length")):
                return "an episode has no numeric length"
            if e["reached"] and e["length"] < best - LENGTH_TOLERANCE:
                return f"an episode's length {e['length']} is below the optimum {best:.6g}"
        if not _is_number(r.get("path_seed")):
            return "path_seed is missing"
    else:
        return f"kind is {r['kind']!r}, not 'static' or 'moving'"
    family = METHODS[r["method"]].family
    curve = r.get("curve")
    if family == "metaheuristic" and not (
        isinstance(curve, dict) and _number_list(curve.get("best_cost"))
    ):
        return "curve.best_cost is missing or not a list of numbers"
    if family in ("agent", "tabular") or (r["kind"] == "moving" and r["method"] == "improved"):
        if not isinstance(curve, dict):
            return "curve is missing"
        for key in ("return", "extrinsic", "steps", "success", "collisions"):
            if not _number_list(curve.get(key)):
                return f"curve.{key} is missing or not a list of numbers"
        if not isinstance(r.get("evals"), dict) or not _is_number(r.get("episodes_run")):
            return "evals or episodes_run is missing"
    return None
