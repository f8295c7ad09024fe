"""Notebook 00 (the grid world): the exercises."""

from __future__ import annotations

import numpy as np

from curiousq.envs import GridMap, GridWorld, path_length
from curiousq.exercises.engine import Exercise


def _observe(cell, shape, goal):
    rows, cols = shape
    start = (0, 0) if tuple(goal) != (0, 0) else (rows - 1, cols - 1)
    grid_map = GridMap(np.zeros(shape, dtype=bool), start=start, goal=tuple(goal))
    return GridWorld(grid_map).observe(tuple(cell))


def _path_length(points):
    return path_length(points)


def _observe_case(rng):
    shape = (int(rng.integers(3, 12)), int(rng.integers(3, 12)))
    cell = (int(rng.integers(shape[0])), int(rng.integers(shape[1])))
    goal = (int(rng.integers(shape[0])), int(rng.integers(shape[1])))
    return {"cell": cell, "shape": shape, "goal": goal}


def _path_case(rng):
    n = int(rng.integers(0, 7))
    return {"points": [tuple(p) for p in rng.uniform(0, 10, size=(n, 2))]}


EXERCISES: list[Exercise] = [
    Exercise("observe", "00", "cell, shape, goal", _observe, _observe_case),
    Exercise("path_length", "00", "points", _path_length, _path_case),
]
