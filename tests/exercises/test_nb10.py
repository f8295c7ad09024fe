"""Notebook 10's own exercise tests (what every exercise satisfies: test_every_exercise.py)."""

from __future__ import annotations

import numpy as np
import pytest
from exercise_checks import exercises_of

from curiousq.exercises import EXERCISES, check, nb10
from curiousq.planners.dbo import role_sizes

NAMES = exercises_of("10")


def test_the_notebook_has_its_exercises():
    assert {"pso_move", "role_sizes", "pso"} <= set(NAMES)
    assert EXERCISES["pso"].kind == "build"


def test_role_sizes_has_a_rounding_tie_among_its_edge_cases():
    ties = [
        e["pop_size"] for e in EXERCISES["role_sizes"].edge_cases if (e["pop_size"] * 7) % 30 == 15
    ]
    assert ties and role_sizes(ties[0])[2] == round(ties[0] * 7 / 30)


def test_the_plateau_edge_case_ties_everywhere():
    edge = EXERCISES["pso"].edge_cases[2]
    draw = np.random.default_rng(0)
    x = edge["lower"] + draw.random((50, 2)) * (edge["upper"] - edge["lower"])
    assert np.all(edge["f"](x) == 0.0)


def _stalls(f, lower, upper, pop_size, iterations, seed):
    return np.asarray(lower, dtype=float).copy(), float(f(np.asarray(lower, float)[None])[0])


def test_the_outcome_judges_the_sphere_and_the_path():
    ok, message = EXERCISES["pso"].outcome(_stalls)
    assert not ok and "sphere" in message
    ok, message = EXERCISES["pso"].outcome(EXERCISES["pso"].reference)
    assert ok and "collision-free" in message
    with pytest.raises(AssertionError, match="differs from curiousq"):
        check("pso", _stalls)


def test_the_easy_map_needs_a_detour():
    grid = nb10.EASY_MAP
    assert grid.obstacles.sum() == 3 and grid.obstacles[1, 1:4].all()
