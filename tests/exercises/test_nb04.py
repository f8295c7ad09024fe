"""Notebook 04's exercises (what every exercise satisfies is in test_every_exercise.py):
the UCB strategy build exercise and its coverage outcome."""

from __future__ import annotations

import numpy as np
from exercise_checks import exercises_of

from curiousq import equations
from curiousq.exercises import check, nb04
from curiousq.explore import UCB, EpsilonGreedy

NAMES = exercises_of("04")


def test_the_notebook_has_its_exercises():
    assert NAMES == [
        "boltzmann_probabilities",
        "hoeffding_probability",
        "hoeffding_uncertainty",
        "ucb_uncertainty",
        "greedy_action",
        "ucb_action",
        "count_bonus",
        "ucb_strategy",
    ]


def test_the_softmax_edge_case_overflows_without_the_max():
    mu = nb04.BOLTZMANN_EDGES[0]["mu"]
    assert not np.all(np.isfinite(nb04._naive_softmax(mu, 1.0)))
    assert np.all(np.isfinite(equations.boltzmann_probabilities(mu, 1.0)))


def test_the_written_out_ucb_is_the_librarys():
    assert check("ucb_strategy", nb04._Counts)


def test_coverage_rejects_a_strategy_that_does_not_explore():
    class AlwaysNorth:
        def __init__(self, n_actions, c=1.0):
            pass

        def select(self, q_values, rng, key=None):
            return 0

        def update(self, action, key=None):
            pass

        def begin_episode(self, episode, total):
            pass

    passed, message = nb04._strategy_outcome(AlwaysNorth)
    assert not passed and "free cells" in message
    assert nb04.coverage(AlwaysNorth(4)) < nb04.coverage(UCB(4, c=0.5))
    assert 0 < nb04.coverage(EpsilonGreedy(0.1)) <= 1
