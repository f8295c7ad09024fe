"""Notebook 09 (the classical planners): the exercises.

Besides breadth-first search and Dijkstra's length, one "build it":

``astar`` (build it)
    The student's A* returns ``(length, expanded)``; it must equal
    :func:`curiousq.planners.astar` on edge cases (ties everywhere on an empty
    map, an unreachable goal, a diagonal that would cut a corner) and random
    maps, and, as the outcome, on the shipped maps in both motion models.
    Equal expansions need the same tie rule: among equal ``f`` the smaller
    ``h``, then the smaller ``(row, col)``.
"""

from __future__ import annotations

import heapq
import math

import numpy as np

from curiousq.envs import GridMap, bfs_steps, load_map, neighbours, random_map
from curiousq.exercises.engine import Exercise
from curiousq.planners import astar, dijkstra

SQRT2 = math.sqrt(2.0)


def _dijkstra_length(obstacles, start, goal):
    grid_map = GridMap(obstacles, start=start, goal=goal)
    return dijkstra(grid_map, 8).length


def _bfs_case(rng):
    grid_map = random_map(int(rng.integers(4, 10)), 0.3, seed=rng)
    return {"obstacles": grid_map.obstacles.copy(), "source": grid_map.start}


def _dijkstra_case(rng):
    grid_map = random_map(int(rng.integers(4, 10)), 0.25, seed=rng)
    return {"obstacles": grid_map.obstacles.copy(), "start": grid_map.start, "goal": grid_map.goal}


# ------------------------------------------------------------------ breadth-first search


def _bfs_8(obstacles, source):  # counts 8-connected moves
    return bfs_steps(obstacles, source, 8)


def _bfs_zero_unreachable(obstacles, source):  # 0 instead of -1 where nothing reaches
    steps = bfs_steps(obstacles, source)
    return np.where(steps < 0, 0, steps)


def _bfs_no_obstacles(obstacles, source):  # walks through obstacles
    return bfs_steps(np.zeros_like(obstacles), source)


_BFS_EDGE = {  # a walled-off pocket (unreachable) and a diagonal gap
    "obstacles": np.array(
        [
            [False, False, True, False],
            [False, True, False, False],
            [False, False, True, True],
            [True, False, True, False],
        ]
    ),
    "source": (0, 0),
}

# ------------------------------------------------------------------ Dijkstra, 8-connected


def _search(
    obstacles,
    start,
    goal,
    connectivity,
    *,
    heuristic="auto",
    tie_on_h=True,
    closed_check=True,
    goal_on_push=False,
    corner_rule=True,
):
    """A* with switches: the right one with the defaults, a named mistake with one switched."""
    rows, cols = obstacles.shape
    if heuristic == "auto":
        heuristic = "manhattan" if connectivity == 4 else "octile"

    def h(cell):
        dr, dc = abs(cell[0] - goal[0]), abs(cell[1] - goal[1])
        if heuristic == "zero":
            return 0.0
        if heuristic == "manhattan":
            return float(dr + dc)
        return max(dr, dc) + (SQRT2 - 1.0) * min(dr, dc)

    def moves(cell):
        if corner_rule:
            yield from neighbours(obstacles, cell, connectivity)
            return
        r, c = cell
        steps = [(-1, 0), (0, 1), (1, 0), (0, -1)]
        if connectivity == 8:
            steps += [(-1, 1), (1, 1), (1, -1), (-1, -1)]
        for dr, dc in steps:
            nr, nc = r + dr, c + dc
            if 0 <= nr < rows and 0 <= nc < cols and not obstacles[nr, nc]:
                yield (nr, nc), (SQRT2 if dr and dc else 1.0)

    def entry(f, hv, cell):
        return (f, hv, cell) if tie_on_h else (f, 0.0, cell)

    g, closed, expanded = {start: 0.0}, set(), 0
    heap = [entry(h(start), h(start), start)]
    if goal_on_push and start == goal:
        return 0.0, 0
    while heap:
        _, _, cell = heapq.heappop(heap)
        if closed_check and cell in closed:
            continue
        closed.add(cell)
        expanded += 1
        if cell == goal:
            return g[cell], expanded
        for nxt, cost in moves(cell):
            g_nxt = g[cell] + cost
            if g_nxt < g.get(nxt, math.inf):
                g[nxt] = g_nxt
                if goal_on_push and nxt == goal:
                    return g_nxt, expanded
                heapq.heappush(heap, entry(g_nxt + h(nxt), h(nxt), nxt))
    return math.inf, expanded


def _dl_4(obstacles, start, goal):
    return _search(obstacles, start, goal, 4, heuristic="zero")[0]


def _dl_corner(obstacles, start, goal):
    return _search(obstacles, start, goal, 8, heuristic="zero", corner_rule=False)[0]


def _dl_diagonal_one(obstacles, start, goal):  # every move costs 1
    free = ~obstacles
    steps = bfs_steps(obstacles, start, 8)
    return math.inf if steps[goal] < 0 or not free[goal] else float(steps[goal])


_CORNER = np.array(  # the diagonal from (0, 0) to (1, 1) would cut the obstacle at (0, 1)
    [
        [False, True, False, False],
        [False, False, False, True],
        [True, False, False, False],
        [False, False, True, False],
    ]
)

# ------------------------------------------------------------------ A*, built


def _astar_reference(obstacles, start, goal, connectivity):
    r = astar(GridMap(obstacles, start=start, goal=goal), connectivity)
    return r.length, r.expanded


def _astar_case(rng):
    size = (int(rng.integers(4, 13)), int(rng.integers(4, 13)))
    grid_map = random_map(size, float(rng.uniform(0.1, 0.35)), seed=rng)
    return {
        "obstacles": grid_map.obstacles.copy(),
        "start": grid_map.start,
        "goal": grid_map.goal,
        "connectivity": int(rng.choice([4, 8])),
    }


_WALL = np.zeros((5, 6), dtype=bool)
_WALL[:, 3] = True  # the goal's half is cut off
_ASTAR_EDGES = (
    {  # an empty map: f ties everywhere, only the tie rule decides the expansions
        "obstacles": np.zeros((6, 6), dtype=bool),
        "start": (0, 0),
        "goal": (2, 5),
        "connectivity": 4,
    },
    {
        "obstacles": np.zeros((6, 6), dtype=bool),
        "start": (0, 5),
        "goal": (5, 0),
        "connectivity": 8,
    },
    {"obstacles": _CORNER, "start": (0, 0), "goal": (3, 3), "connectivity": 8},
    {"obstacles": _WALL, "start": (0, 0), "goal": (4, 5), "connectivity": 4},
    {  # a detour: reached first by a longer path, improved later (stale heap entries)
        "obstacles": load_map("20x20-1").obstacles.copy(),
        "start": load_map("20x20-1").start,
        "goal": load_map("20x20-1").goal,
        "connectivity": 8,
    },
)


def _mistake(**switches):
    def wrong(obstacles, start, goal, connectivity):
        return _search(obstacles, start, goal, connectivity, **switches)

    return wrong


OUTCOME_MAPS = ("20x20-1", "25x25-1", "30x30-1")


def _same_on_maps(my_astar) -> tuple[bool, str]:
    checked = 0
    for name in OUTCOME_MAPS:
        grid_map = load_map(name)
        for connectivity in (4, 8):
            args = (grid_map.obstacles.copy(), grid_map.start, grid_map.goal, connectivity)
            expected, got = _astar_reference(*args), my_astar(*args)
            if not (
                isinstance(got, tuple | list)
                and len(got) == 2
                and math.isclose(got[0], expected[0], rel_tol=1e-9)
                and int(got[1]) == expected[1]
            ):
                return False, (
                    f"on map {name}, {connectivity}-connected, curiousq's A* gives (length, "
                    f"expanded) = ({expected[0]:.4f}, {expected[1]}), yours {got!r}"
                )
            checked += 1
    return True, (
        f"equal to curiousq's A* (length and expanded cells) on {', '.join(OUTCOME_MAPS)}, "
        "4- and 8-connected"
    )


EXERCISES: list[Exercise] = [
    Exercise(
        "bfs_steps",
        "09",
        "obstacles, source",
        bfs_steps,
        _bfs_case,
        edge_cases=[_BFS_EDGE],
        mistakes={
            "8-connected moves counted (the exercise asks for 4-connected ones)": _bfs_8,
            "0 instead of -1 where no path reaches": _bfs_zero_unreachable,
            "the obstacles ignored": _bfs_no_obstacles,
        },
        hints=(
            "Breadth-first search visits cells in order of their number of moves: a queue, "
            "first in, first out; a cell's count is final the first time it is reached.",
            "Start from an int array of -1 with obstacles' shape, set source to 0, and pop "
            "cells from a collections.deque; curiousq.envs.neighbours(obstacles, cell, 4) "
            "gives the legal moves.",
            "steps[next] = steps[cell] + 1 for each neighbour still at -1, then append it.",
        ),
    ),
    Exercise(
        "dijkstra_length",
        "09",
        "obstacles, start, goal",
        _dijkstra_length,
        _dijkstra_case,
        edge_cases=[{"obstacles": _CORNER, "start": (0, 0), "goal": (3, 3)}],
        mistakes={
            "a diagonal allowed to cut an obstacle's corner": _dl_corner,
            "4-connected moves only": _dl_4,
            "every move counted as 1 (a diagonal costs sqrt 2)": _dl_diagonal_one,
        },
        hints=(
            "Dijkstra settles cells in order of their cost from the start, with a priority "
            "queue; the first time the goal is taken off the queue its cost is the answer.",
            "heapq holds (cost, cell) pairs; keep the best cost found so far per cell in a "
            "dict and skip a popped cell that is already settled.",
            "for next_cell, cost in neighbours(obstacles, cell, 8): if g + cost < best[next]: "
            "update and push.",
        ),
    ),
    Exercise(
        "astar",
        "09",
        "obstacles, start, goal, connectivity -> (length, expanded)",
        _astar_reference,
        _astar_case,
        kind="build",
        edge_cases=_ASTAR_EDGES,
        mistakes={
            "ties of f broken by the cell alone (the rule is: smaller h first)": _mistake(
                tie_on_h=False
            ),
            "the goal tested when it is pushed, not when it is taken off the open list": (
                _mistake(goal_on_push=True)
            ),
            "a cell expanded again from a stale open-list entry (no closed-set check)": (
                _mistake(closed_check=False)
            ),
            "a diagonal allowed to cut an obstacle's corner": _mistake(corner_rule=False),
            "h = 0 (that is Dijkstra: same length, more expansions)": _mistake(heuristic="zero"),
            "the Manhattan distance as h for 8-connected moves (not admissible)": _mistake(
                heuristic="manhattan"
            ),
        },
        hints=(
            "A* is Dijkstra ordered by f = g + h instead of g, with h a lower bound of the "
            "cost to the goal; a cell is expanded when it comes off the open list, at most "
            "once, and the search stops when the goal comes off.",
            "Push (f, h, cell) tuples on a heapq: the tuple order is the tie rule. Count a "
            "cell as expanded when you pop it and it is not closed yet (the goal included); "
            "an unreachable goal gives (math.inf, the number expanded).",
            "h = manhattan for 4-connected moves, max(dr, dc) + (math.sqrt(2) - 1) * "
            "min(dr, dc) for 8; neighbours(obstacles, cell, connectivity) gives (cell, cost).",
        ),
        outcome=_same_on_maps,
    ),
]
