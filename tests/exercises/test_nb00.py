"""Notebook 00's own exercise tests (what every exercise satisfies: test_every_exercise.py)."""

from __future__ import annotations

import numpy as np
import pytest
from exercise_checks import exercises_of

from curiousq.envs import GridWorld, bfs_steps, load_map
from curiousq.exercises import check, nb00

NAMES = exercises_of("00")


def test_the_notebook_has_its_exercises():
    assert NAMES == ["observe", "path_length", "distance_map"]


def test_the_reference_distance_map_is_the_librarys_bfs():
    for name, connectivity in (("20x20-1", 4), ("25x25-1", 8)):
        env = GridWorld(load_map(name), connectivity=connectivity)
        expected = bfs_steps(env.grid_map.obstacles, env.grid_map.goal, connectivity)
        assert np.array_equal(nb00.distance_map(env), expected)


def test_edge_cases_separate_the_mistakes_from_the_reference():
    # every named mistake differs from the reference on at least one edge case
    from curiousq.exercises import EXERCISES
    from curiousq.exercises.engine import same

    for name in NAMES:
        ex = EXERCISES[name]
        for label, wrong in ex.mistakes.items():
            assert any(
                not same(ex.run(ex.reference, case), ex.run(wrong, case), ex.rtol, ex.atol)
                for case in ex.edge_cases
            ), f"{name}: no edge case separates {label!r}"


def test_a_map_of_the_wrong_shape_is_named():
    with pytest.raises(AssertionError, match="shape"):
        check("distance_map", lambda env: nb00.distance_map(env)[:-1])
