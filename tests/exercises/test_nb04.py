"""Notebook 04's exercises: references pass, named mistakes are caught, hints exist;
the UCB strategy build exercise and its coverage outcome."""

from __future__ import annotations

import numpy as np
import pytest
from course_checks import (
    assert_hint_ladder,
    assert_mistakes_named,
    assert_reference_passes,
    assert_stub_not_done,
    exercises_of,
)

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


@pytest.mark.parametrize("name", NAMES)
def test_reference_passes(name):
    assert_reference_passes(name)


@pytest.mark.parametrize("name", NAMES)
def test_named_mistakes_are_caught(name):
    assert_mistakes_named(name)


@pytest.mark.parametrize("name", NAMES)
def test_hint_ladder(name):
    assert_hint_ladder(name)


@pytest.mark.parametrize("name", NAMES[:-1])
def test_a_stub_is_not_done(name):
    def stub(*args, **kwargs):
        raise NotImplementedError

    assert_stub_not_done(name, stub)


def test_a_stub_class_is_not_done():
    class Stub:
        def __init__(self, n_actions, c=1.0):
            raise NotImplementedError

    assert_stub_not_done("ucb_strategy", Stub)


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
