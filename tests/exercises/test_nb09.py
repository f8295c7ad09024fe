"""Notebook 09's own exercise tests (what every exercise satisfies: test_every_exercise.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from exercise_checks import exercises_of

from curiousq.envs import GridMap, random_map
from curiousq.exercises import EXERCISES, check
from curiousq.planners import astar

NAMES = exercises_of("09")


def test_the_notebook_has_its_exercises():
    assert {"bfs_steps", "dijkstra_length", "astar"} <= set(NAMES)
    assert EXERCISES["astar"].kind == "build"


def test_the_edge_cases_exercise_ties_and_an_unreachable_goal():
    edges = EXERCISES["astar"].edge_cases
    lengths = [
        astar(GridMap(e["obstacles"], start=e["start"], goal=e["goal"]), e["connectivity"]).length
        for e in edges
    ]
    assert math.inf in lengths
    assert any(not e["obstacles"].any() for e in edges)  # an empty map: f ties everywhere


def _wrong_expansions(obstacles, start, goal, connectivity):
    r = astar(GridMap(obstacles, start=start, goal=goal), connectivity)
    return r.length, r.expanded + 1


def test_a_wrong_count_fails_and_the_outcome_names_the_map():
    with pytest.raises(AssertionError, match="differs from curiousq"):
        check("astar", _wrong_expansions)
    ok, message = EXERCISES["astar"].outcome(_wrong_expansions)
    assert not ok and "20x20-1" in message and "4-connected" in message


def test_random_cases_mix_both_motion_models():
    ex = EXERCISES["astar"]
    models = {ex.cases(np.random.default_rng([0, i]))["connectivity"] for i in range(20)}
    assert models == {4, 8}
    case = ex.cases(np.random.default_rng(3))
    grid = random_map(5, 0.2, seed=0)
    assert case["obstacles"].dtype == bool and grid.obstacles.dtype == bool
