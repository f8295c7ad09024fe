"""Greedy evaluation: the greedy path on a grid world, one greedy episode elsewhere.

- :func:`greedy_path` rolls the greedy policy (an agent's
  ``act(obs, explore=False)``, or the arg-max of a Q table) out on a grid
  world's deterministic model from the map's start, with loop detection;
  :class:`GreedyPath` is what it returns.
- :func:`optimal_length`: the shortest length from the start, the yardstick.
- :func:`evaluate`: the row of :data:`~curiousq.agents.EVAL_KEYS` that
  :func:`~curiousq.agents.train` logs.
- :func:`reached_goal`: whether an episode succeeded.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from curiousq.envs import compass_angle, moves, path_length


def reached_goal(env: Any, terminated: bool, info: dict) -> bool:
    """Whether an episode that ended with ``terminated`` and ``info`` succeeded.

    ``info["success"]`` or ``info["is_success"]`` when the environment gives
    one; for a :class:`~curiousq.envs.GridWorld`, standing on the goal;
    otherwise ``terminated``.
    """
    for key in ("success", "is_success"):
        if key in info:
            return bool(info[key])
    grid_map = getattr(env, "grid_map", None)
    if grid_map is not None and "cell" in info:
        return bool(terminated) and tuple(info["cell"]) == tuple(grid_map.goal)
    return bool(terminated)


@dataclass(frozen=True)
class GreedyPath:
    """The greedy policy's rollout on a grid world (see :func:`greedy_path`).

    Attributes
    ----------
    cells : list of (row, col)
        From the start; a collision (robot stays) adds no cell.
    length : float
        Euclidean length of ``cells`` (1 per orthogonal move, sqrt 2 per diagonal).
    reached : bool
        The rollout ended on the goal.
    collisions : int
    loop : bool
        Stopped because an observation repeated: the deterministic greedy
        policy would cycle forever.
    steps : int
        Actions taken.
    optimal_length : float
        Shortest length from the start in the env's motion model (inf if unreachable).
    """

    cells: list[tuple[int, int]]
    length: float
    reached: bool
    collisions: int
    loop: bool
    steps: int
    optimal_length: float

    @property
    def optimal(self) -> bool:
        """Reached the goal without a collision along a shortest path."""
        return (
            self.reached
            and self.collisions == 0
            and math.isclose(self.length, self.optimal_length, rel_tol=0.0, abs_tol=1e-9)
        )


def optimal_length(env: Any, start: Sequence[int] | None = None) -> float:
    """Shortest length from ``start`` (default the map's) to the goal in the env's motion model.

    4-connected: the breadth-first distance (every move has length 1);
    8-connected: Dijkstra with sqrt 2 diagonals (``curiousq.planners``).
    """
    start = tuple(env.grid_map.start if start is None else start)
    if env.connectivity == 4:
        d = env.goal_distance(start)
        return float(d) if d >= 0 else math.inf
    from curiousq.planners import dijkstra

    return float(dijkstra(env.grid_map, env.connectivity, start=start).length)


def greedy_path(
    agent: Any, env: Any, *, start: Sequence[int] | None = None, max_steps: int | None = None
) -> GreedyPath:
    """Roll out the greedy policy on a grid world's static map, from the map's start.

    ``agent`` is an agent (anything with ``act(obs, explore=False)``) or a Q
    table of shape ``(env.n_cells, env.n_actions)`` indexed by
    ``env.cell_index`` (e.g. Q* of :func:`curiousq.tabular.value_iteration`),
    whose greedy action is the first maximal one.

    Each step observes the cell as the environment would (``env.observe``,
    with the heading of the last move for ``angle="heading"``), takes
    the greedy action and moves with ``env.transition`` (the
    deterministic model: no slip, no moving obstacles). The environment
    itself is not stepped or reset. Stops at a terminal step (the goal, or a
    collision with ``collision="end"``), when an observation repeats (a loop:
    the policy is deterministic, so it would cycle forever), or after
    ``max_steps`` (default ``env.n_cells``).

    Returns
    -------
    GreedyPath

    Examples
    --------
    >>> from curiousq.agents import make_agent, make_env
    >>> from curiousq.envs import GridMap
    >>> env = make_env("improved", GridMap.from_text("S.G\\n"))
    >>> path = greedy_path(make_agent("improved", env, seed=0), env)
    >>> path.cells[0], path.optimal_length
    ((0, 0), 2.0)
    """
    for attr in ("transition", "observe", "grid_map"):
        if not hasattr(env, attr):
            raise TypeError(f"greedy_path needs a GridWorld-like env with .{attr}, got {env!r}")
    if isinstance(agent, np.ndarray):
        q = agent
        if q.shape != (env.n_cells, env.n_actions):
            raise ValueError(f"q must have shape {(env.n_cells, env.n_actions)}, got {q.shape}")
    cell = tuple(env.grid_map.start if start is None else start)
    max_steps = env.n_cells if max_steps is None else int(max_steps)
    offsets = moves(env.connectivity)
    heading = 0.0
    cells, seen = [cell], set()
    collisions, steps, reached, loop = 0, 0, False, False
    for _ in range(max_steps):
        obs = env.observe(cell, heading=heading)
        key = np.asarray(obs).tobytes()
        if key in seen:
            loop = True
            break
        seen.add(key)
        if isinstance(agent, np.ndarray):
            action = int(np.argmax(q[env.cell_index(cell)]))
        else:
            action = agent.act(obs, explore=False)
        nxt, _, terminated, collided = env.transition(cell, action)
        heading = compass_angle(*offsets[action])
        steps += 1
        if collided:
            collisions += 1
        else:
            cells.append(nxt)
        cell = nxt
        if terminated:
            reached = nxt == tuple(env.grid_map.goal)
            break
    return GreedyPath(
        cells=cells,
        length=path_length(cells),
        reached=reached,
        collisions=collisions,
        loop=loop,
        steps=steps,
        optimal_length=optimal_length(env, cells[0]),
    )


def _is_grid(env: Any) -> bool:
    return all(hasattr(env, a) for a in ("transition", "observe", "grid_map"))


def evaluate(agent: Any, env: Any, max_steps: int | None = None) -> tuple[dict[str, Any], list]:
    """One greedy evaluation: a :func:`greedy_path` on a grid world, else one greedy episode.

    Returns the row of :data:`EVAL_KEYS` (without ``"episode"``) and the cells.
    A non-grid environment is reset and stepped (its random state moves on).
    """
    if _is_grid(env):
        path = greedy_path(agent, env, max_steps=max_steps)
        row = {
            "reached": path.reached and path.collisions == 0,
            "length": path.length,
            "optimal_length": path.optimal_length,
            "optimal": path.optimal,
            "collisions": path.collisions,
            "steps": path.steps,
            "return": math.nan,
        }
        return row, path.cells
    obs, info = env.reset()
    total, steps, collisions, terminated = 0.0, 0, 0, False
    while True:
        obs, reward, terminated, truncated, info = env.step(agent.act(obs, explore=False))
        total += float(reward)
        steps += 1
        collisions += bool(info.get("collided", False))
        if terminated or truncated or (max_steps is not None and steps >= max_steps):
            break
    success = reached_goal(env, terminated, info)
    row = {
        "reached": success,
        "length": float(steps),
        "optimal_length": math.nan,
        "optimal": False,
        "collisions": collisions,
        "steps": steps,
        "return": total,
    }
    return row, []
