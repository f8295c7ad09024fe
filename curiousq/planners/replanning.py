"""A* with replanning among moving obstacles.

The robot knows the static map and, at every step, where the moving obstacles
are *now* (not where they will be). It follows an A* plan that avoids the
obstacles' current cells and replans when an obstacle now stands on the rest
of its plan (which includes the next cell). This is the simple, honest
baseline for the paper's moving-obstacle maps (figures 16-17).

One step ``t -> t + 1``, with ``O_t`` the moving obstacles' cells at step ``t``:

1. If the remaining plan meets ``O_t`` (or there is no plan), plan again with
   A* from the current cell, ``O_t`` blocked. No path: wait in place.
2. Move to the plan's next cell (legal on the static map, not in ``O_t``).
3. The obstacles move to ``O_{t+1}``. A *collision* is counted when the robot's
   cell is in ``O_{t+1}``: an obstacle stepped onto the robot, or onto the cell
   the robot just entered. (The robot never enters a cell in ``O_t``, so it
   cannot swap cells with an obstacle.)

The moving obstacles come from a callable ``obstacles_at(t)`` or a sequence
(entry ``t``; the last entry holds after the end). :func:`replan_in_world`
drives a :class:`curiousq.envs.GridWorld` instead, whose obstacles move at
random and whose own collision rule counts.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from curiousq.envs import GridMap, moves, path_length
from curiousq.planners.grid_search import astar
from curiousq.validate import positive_int

ObstacleSchedule = Callable[[int], Iterable[Sequence[int]]] | Sequence[Iterable[Sequence[int]]]


@dataclass(frozen=True)
class ReplanResult:
    """What :func:`replan_astar` and :func:`replan_in_world` return.

    Attributes
    ----------
    reached : bool
        Whether the robot stood on the goal at the end.
    trajectory : list of (row, col)
        Every cell the robot occupied, start first, one per step (a wait
        repeats a cell).
    collisions : int
        Steps on which the robot collided with a moving obstacle.
    replans : int
        A* calls after the first plan.
    steps : int
        Steps taken (``len(trajectory) - 1``).
    length : float
        Euclidean length of the trajectory (waits add nothing).
    plans : list of list of (row, col)
        Every plan made, in order (for drawing).
    """

    reached: bool
    trajectory: list[tuple[int, int]]
    collisions: int
    replans: int
    steps: int
    length: float
    plans: list[list[tuple[int, int]]] = field(repr=False)


def _result(
    trajectory: list[tuple[int, int]],
    goal: tuple[int, int],
    collisions: int,
    replans: int,
    plans: list[list[tuple[int, int]]],
) -> ReplanResult:
    return ReplanResult(
        reached=trajectory[-1] == goal,
        trajectory=trajectory,
        collisions=collisions,
        replans=replans,
        steps=len(trajectory) - 1,
        length=path_length(trajectory),
        plans=plans,
    )


def _schedule(obstacles_at: ObstacleSchedule) -> Callable[[int], set[tuple[int, int]]]:
    if callable(obstacles_at):
        return lambda t: {(int(r), int(c)) for r, c in obstacles_at(t)}
    if isinstance(obstacles_at, Sequence) and not isinstance(obstacles_at, str):
        if len(obstacles_at) == 0:
            raise ValueError("obstacles_at must hold at least one entry (the obstacles at step 0)")
        frames = [{(int(r), int(c)) for r, c in frame} for frame in obstacles_at]
        return lambda t: frames[min(t, len(frames) - 1)]
    raise TypeError(
        "obstacles_at must be a callable t -> cells or a sequence of cell collections, "
        f"got {type(obstacles_at).__name__}"
    )


def _plan(
    obstacles: np.ndarray,
    cell: tuple[int, int],
    goal: tuple[int, int],
    blocked: set[tuple[int, int]],
    connectivity: int,
) -> list[tuple[int, int]]:
    """A* from ``cell`` with ``blocked`` cells added; [] when there is no path."""
    grid = obstacles.copy()
    for r, c in blocked:
        if 0 <= r < grid.shape[0] and 0 <= c < grid.shape[1]:
            grid[r, c] = True
    grid[cell] = False  # the robot's own cell (an obstacle on it is a collision, not a wall)
    if grid[goal]:
        return []
    return astar(GridMap(grid, cell, goal), connectivity).path


def replan_astar(
    grid_map: GridMap,
    obstacles_at: ObstacleSchedule,
    *,
    connectivity: int = 4,
    max_steps: int | None = None,
) -> ReplanResult:
    """Drive from start to goal with A*, replanning around moving obstacles.

    Parameters
    ----------
    grid_map : GridMap
        The static map, start and goal.
    obstacles_at : callable or sequence
        ``obstacles_at(t)`` (or ``obstacles_at[t]``, the last entry repeating)
        gives the moving obstacles' cells at step ``t``; step 0 is the start.
    connectivity : {4, 8}
    max_steps : int, optional
        Give up after this many steps (default ``4 * rows * cols``), so a goal
        that stays blocked ends the run instead of looping forever.

    Returns
    -------
    ReplanResult

    Examples
    --------
    >>> from curiousq.envs import GridMap
    >>> m = GridMap.from_text("S...G\\n.....\\n")
    >>> # an obstacle waits on (0, 2) from step 1 on: the robot replans around it
    >>> r = replan_astar(m, [[], [(0, 2)]])
    >>> r.reached, r.collisions, r.replans, r.trajectory[-1]
    (True, 0, 1, (0, 4))
    """
    if not isinstance(grid_map, GridMap):
        raise TypeError(f"grid_map must be a GridMap, got {type(grid_map).__name__}")
    moves(connectivity)
    if max_steps is None:
        max_steps = 4 * grid_map.shape[0] * grid_map.shape[1]
    max_steps = positive_int(max_steps, "max_steps")
    at = _schedule(obstacles_at)
    obstacles, goal = grid_map.obstacles, grid_map.goal
    cell = grid_map.start
    trajectory, plans = [cell], []
    collisions = replans = 0
    plan: list[tuple[int, int]] = []
    now = at(0)
    for t in range(max_steps):
        if cell == goal:
            break
        if not plan or any(c in now for c in plan[1:]):
            if plans:
                replans += 1
            plan = _plan(obstacles, cell, goal, now, connectivity)
            plans.append(plan)
        nxt = plan[1] if plan else cell  # no path right now: wait
        plan = plan[1:] if plan else []
        after = at(t + 1)
        if nxt in after:
            collisions += 1
        cell, now = nxt, after
        trajectory.append(cell)
    return _result(trajectory, goal, collisions, replans, plans)


def replan_in_world(
    env: Any,
    *,
    seed: int | None = None,
    max_steps: int | None = None,
) -> ReplanResult:
    """Drive a :class:`curiousq.envs.GridWorld` (with its moving obstacles) by A* replanning.

    Each step reads the obstacles' current cells from ``env.moving``, replans
    when they meet the remaining plan, and takes the action of the plan's next
    move with ``env.step``. Collisions are those the environment reports
    (``info["collided"]``). The motion model is the environment's
    (``env.connectivity``).

    Parameters
    ----------
    env : GridWorld
    seed : int, optional
        Passed to ``env.reset`` (the obstacles' random moves).
    max_steps : int, optional
        Default ``4 * rows * cols``.

    Returns
    -------
    ReplanResult

    Examples
    --------
    >>> from curiousq.envs import GridWorld, load_map
    >>> env = GridWorld(load_map("25x25-moving-1"), moving_obstacles=3)
    >>> r = replan_in_world(env, seed=0)
    >>> r.reached, r.collisions, r.trajectory[0], r.trajectory[-1]
    (True, 0, (0, 0), (24, 24))
    """
    for attr in ("reset", "step", "grid_map", "connectivity"):
        if not hasattr(env, attr):
            raise TypeError(f"env must be a GridWorld-like environment (missing .{attr})")
    grid_map = env.grid_map
    connectivity = int(env.connectivity)
    offsets = moves(connectivity)
    if max_steps is None:
        max_steps = 4 * grid_map.shape[0] * grid_map.shape[1]
    max_steps = positive_int(max_steps, "max_steps")
    env.reset(seed=seed)
    cell = tuple(env.cell)
    trajectory, plans = [cell], []
    collisions = replans = 0
    plan: list[tuple[int, int]] = []
    for _ in range(max_steps):
        if cell == grid_map.goal:
            break
        now = {tuple(c) for c in env.moving}
        if not plan or plan[0] != cell or any(c in now for c in plan[1:]):
            if plans:
                replans += 1
            plan = _plan(grid_map.obstacles, cell, grid_map.goal, now, connectivity)
            plans.append(plan)
        if not plan:  # no path now; GridWorld has no wait action, so stop here
            break
        move = (plan[1][0] - cell[0], plan[1][1] - cell[1])
        _, _, terminated, truncated, info = env.step(offsets.index(move))
        collisions += int(bool(info.get("collided", False)))
        cell = tuple(env.cell)
        trajectory.append(cell)
        plan = plan[1:] if plan[1] == cell else []
        if terminated or truncated:
            break
    return _result(trajectory, grid_map.goal, collisions, replans, plans)
