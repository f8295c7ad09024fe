"""Notebook 00 (the grid world): the exercises.

- ``observe`` and ``path_length`` (write it);
- ``distance_map`` (build it): breadth-first search over the environment's own
  model ``env.transition``; the environment then judges it, a robot that walks
  downhill on the student's map must drive from the start to the goal in the
  fewest moves, without a collision.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from curiousq.envs import GridMap, GridWorld, bfs_steps, load_map, path_length, random_map
from curiousq.exercises.engine import Exercise

# ------------------------------------------------------------------ observe


def _observe(cell, shape, goal):
    rows, cols = shape
    start = (0, 0) if tuple(goal) != (0, 0) else (rows - 1, cols - 1)
    grid_map = GridMap(np.zeros(shape, dtype=bool), start=start, goal=tuple(goal))
    return GridWorld(grid_map).observe(tuple(cell))


def _observe_case(rng):
    shape = (int(rng.integers(3, 12)), int(rng.integers(3, 12)))
    cell = (int(rng.integers(shape[0])), int(rng.integers(shape[1])))
    goal = (int(rng.integers(shape[0])), int(rng.integers(shape[1])))
    return {"cell": cell, "shape": shape, "goal": goal}


def _observe_wrong(x_of, y_of, angle_of):
    def observe(cell, shape, goal):
        (r, c), (rows, cols), (gr, gc) = cell, shape, goal
        return np.array([x_of(c, cols), y_of(r, rows), angle_of(r, c, gr, gc)])

    return observe


def _x(c, cols):
    return 2 * (c + 0.5) / cols - 1


def _y(r, rows):
    return 1 - 2 * (r + 0.5) / rows


def _compass(r, c, gr, gc):
    return math.atan2(gc - c, r - gr) / math.pi


OBSERVE_MISTAKES = {
    "y without the flip (row 0 is the north edge, so y must be +1 there)": _observe_wrong(
        _x, lambda r, rows: 2 * (r + 0.5) / rows - 1, _compass
    ),
    "the cell's corner instead of its centre (the + 0.5 is missing)": _observe_wrong(
        lambda c, cols: 2 * c / cols - 1, lambda r, rows: 1 - 2 * r / rows, _compass
    ),
    "the angle in radians (divide by pi to scale it to [-1, 1])": _observe_wrong(
        _x, _y, lambda r, c, gr, gc: math.atan2(gc - c, r - gr)
    ),
    "the mathematical angle from east (atan2(dy, dx)) instead of the compass bearing from north": (
        _observe_wrong(_x, _y, lambda r, c, gr, gc: math.atan2(r - gr, gc - c) / math.pi)
    ),
}

OBSERVE_EDGES = [
    {"cell": (2, 2), "shape": (5, 5), "goal": (2, 2)},  # at the goal: atan2(0, 0) = 0
    {"cell": (0, 3), "shape": (4, 6), "goal": (3, 3)},  # goal due south: angle +1
    {"cell": (3, 0), "shape": (4, 6), "goal": (3, 5)},  # goal due east: angle 1/2
]

# ------------------------------------------------------------------ path length


def _path_length(points):
    return path_length(points)


def _path_case(rng):
    n = int(rng.integers(0, 7))
    return {"points": [tuple(p) for p in rng.uniform(0, 10, size=(n, 2))]}


def _manhattan(points):
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    return float(np.abs(np.diff(p, axis=0)).sum())


def _straight(points):
    if len(points) < 2:
        return 0.0
    return float(np.hypot(*np.subtract(points[-1], points[0])))


def _segments(points):
    return float(max(len(points) - 1, 0))


PATH_MISTAKES = {
    "the Manhattan length |dr| + |dc| instead of the Euclidean one": _manhattan,
    "the straight line from the first to the last point (the points in between ignored)": (
        _straight
    ),
    "the number of segments instead of their length": _segments,
}

PATH_EDGES = [
    {"points": []},
    {"points": [(3.0, 4.0)]},
    {"points": [(0, 0), (3, 4), (3, 4), (0, 0)]},  # a repeated point, and back
]

# ------------------------------------------------------------------ distance map (build it)


def distance_map(env: GridWorld) -> np.ndarray:
    """Moves from every cell to the goal by breadth-first search over ``env.transition``.

    Returns an int array of the map's shape, ``-1`` on obstacles and on cells
    from which the goal cannot be reached. The reference answer of the
    ``distance_map`` exercise (the library's own :func:`bfs_steps` gives the
    same numbers).
    """
    grid_map = env.grid_map
    dist = np.full(grid_map.shape, -1, dtype=np.int64)
    dist[grid_map.goal] = 0
    # moves are reversible on a static map: search outwards from the goal
    queue = deque([grid_map.goal])
    while queue:
        cell = queue.popleft()
        for action in range(env.n_actions):
            nxt = env.transition(cell, action)[0]
            if dist[nxt] == -1 and not grid_map.obstacles[nxt]:
                dist[nxt] = dist[cell] + 1
                queue.append(nxt)
    return dist


def _from_start(env):
    # the right search, from the wrong source
    grid_map = env.grid_map
    return bfs_steps(grid_map.obstacles, grid_map.start, env.connectivity)


def _unreachable_zero(env):
    dist = distance_map(env)
    dist[dist == -1] = 0
    return dist


def _depth_first(env):
    # a stack instead of a queue: every cell is reached, but not by a shortest route
    grid_map = env.grid_map
    dist = np.full(grid_map.shape, -1, dtype=np.int64)
    dist[grid_map.goal] = 0
    stack = [grid_map.goal]
    while stack:
        cell = stack.pop()
        for action in range(env.n_actions):
            nxt = env.transition(cell, action)[0]
            if dist[nxt] == -1 and not grid_map.obstacles[nxt]:
                dist[nxt] = dist[cell] + 1
                stack.append(nxt)
    return dist


DISTANCE_MISTAKES = {
    "distances from the start instead of to the goal": _from_start,
    "unreachable cells and obstacles left at 0 (they must be -1)": _unreachable_zero,
    "a depth-first search (a stack): cells are reached, but not by a shortest route": (
        _depth_first
    ),
}


def _distance_case(rng):
    size = int(rng.integers(5, 10))
    grid_map = random_map(size, 0.25, seed=rng)
    return {"env": GridWorld(grid_map, connectivity=int(rng.choice([4, 8])))}


_POCKET = GridMap.from_text("S..#.\n.#.#.\n...##\n##...\n.#..G\n")  # (4, 0) is cut off

DISTANCE_EDGES = [
    {"env": GridWorld(_POCKET)},
    {"env": GridWorld(_POCKET, connectivity=8)},
]


def _walk_downhill(dist, env):
    """Drive ``env`` from its start, each step to a neighbour whose distance is one less."""
    env.reset(seed=0)
    moves, collisions = 0, 0
    for _ in range(env.grid_map.obstacles.size):
        cell = env.cell
        here = dist[cell]
        if here <= 0:
            return moves, collisions, cell == env.grid_map.goal
        for action in range(env.n_actions):
            nxt, _, _, collided = env.transition(cell, action)
            if not collided and dist[nxt] == here - 1:
                break
        else:
            return moves, collisions, False  # no neighbour is one move closer
        _, _, terminated, _, info = env.step(action)
        moves += 1
        collisions += info["collided"]
        if terminated:
            return moves, collisions, True
    return moves, collisions, False


def _distance_outcome(answer):
    reports = []
    for name, connectivity in (("20x20-1", 4), ("20x20-2", 8)):
        env = GridWorld(load_map(name), connectivity=connectivity)
        dist = np.asarray(answer(env))
        if dist.shape != env.grid_map.shape:
            return False, f"on {name} the map has shape {dist.shape}, expected {env.grid_map.shape}"
        shortest = bfs_steps(env.grid_map.obstacles, env.grid_map.start, connectivity)[
            env.grid_map.goal
        ]
        moves, collisions, reached = _walk_downhill(dist, env)
        if not reached or collisions:
            return False, (
                f"on {name} ({connectivity}-connected) walking downhill on your map from the "
                f"start does not reach the goal without a collision ({moves} moves)"
            )
        if moves != shortest:
            return (
                False,
                f"on {name} the downhill walk takes {moves} moves, the shortest {shortest}",
            )
        reports.append(f"{name}: {moves} moves, the shortest")
    return True, "the environment drove downhill on your map to the goal: " + "; ".join(reports)


EXERCISES: list[Exercise] = [
    Exercise(
        "observe",
        "00",
        "cell, shape, goal",
        _observe,
        _observe_case,
        edge_cases=OBSERVE_EDGES,
        mistakes=OBSERVE_MISTAKES,
        hints=(
            "Three numbers, each scaled to [-1, 1]: the column's centre (x, east positive), "
            "the row's centre (y, north positive: row 0 is the top) and the compass bearing "
            "to the goal divided by pi.",
            "cell = (row, col), shape = (rows, cols), goal = (row, col); return a float array "
            "of shape (3,). The centre of cell (r, c) is (r + 0.5, c + 0.5).",
            "x = 2 (col + 0.5) / cols - 1, y = 1 - 2 (row + 0.5) / rows; the bearing is "
            "math.atan2(east offset, north offset) with north offset = row - goal_row.",
        ),
    ),
    Exercise(
        "path_length",
        "00",
        "points",
        _path_length,
        _path_case,
        edge_cases=PATH_EDGES,
        mistakes=PATH_MISTAKES,
        hints=(
            "A polyline's length is the sum of the lengths of its segments, each between two "
            "consecutive points.",
            "points is a list of n (row, col) pairs; there are n - 1 segments (none for n < 2). "
            "np.diff of an (n, 2) array gives the (n - 1, 2) steps.",
            "the length of one step (dr, dc) is sqrt(dr**2 + dc**2) (np.hypot); add them up.",
        ),
    ),
    Exercise(
        "distance_map",
        "00",
        "def my_distance_map(env) -> int array of env.grid_map.shape (-1: no way to the goal)",
        distance_map,
        _distance_case,
        kind="build",
        edge_cases=DISTANCE_EDGES,
        mistakes=DISTANCE_MISTAKES,
        outcome=_distance_outcome,
        hints=(
            "Breadth-first search visits cells in order of distance: start at the goal "
            "(distance 0), then every cell one move from it (1), then two, ... A queue "
            "(collections.deque) keeps that order; moves are reversible, so searching out "
            "from the goal gives the moves *to* the goal.",
            "The neighbours of a cell are env.transition(cell, a)[0] for a in "
            "range(env.n_actions) (a blocked move returns the cell itself). Start from "
            "np.full(env.grid_map.shape, -1) and set a cell's distance when it is first reached.",
            "for each neighbour nxt of the cell popped from the front of the queue: if "
            "dist[nxt] == -1 and it is not an obstacle, dist[nxt] = dist[cell] + 1 and "
            "append nxt to the queue.",
        ),
    ),
]
