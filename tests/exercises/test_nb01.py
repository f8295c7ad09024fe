"""Notebook 01's own exercise tests (what every exercise satisfies: test_every_exercise.py)."""

from __future__ import annotations

import numpy as np
import pytest
from exercise_checks import exercises_of

from curiousq.exercises import check, nb01

NAMES = exercises_of("01")


def test_the_notebook_has_its_exercises():
    assert NAMES == ["q_learning_update", "state_value", "q_learning_loop"]


def test_the_replay_reproduces_a_loop_whatever_its_draws():
    # two seeds: different transitions, but each table is eq. 1 on its own transitions
    for seed in (1, 2):
        rec = nb01.Recorder(nb01.loop_env())
        q = nb01.q_learning_loop(rec, 20, 0.5, 0.9, 0.3, np.random.default_rng(seed))
        assert np.allclose(q, nb01._replay(rec.transitions, q.shape, 0.5, 0.9))


def test_a_loop_that_never_resets_is_named():
    def no_reset(env, episodes, alpha, gamma, epsilon, rng):
        env.reset()
        return nb01.q_learning_loop(env, 0, alpha, gamma, epsilon, rng) + 1.0

    with pytest.raises(AssertionError, match=r"env\.reset"):
        check("q_learning_loop", no_reset)


def test_stepping_past_the_end_of_an_episode_is_named():
    def runs_on(env, episodes, alpha, gamma, epsilon, rng):
        env.reset()
        for _ in range(500):
            env.step(0)
        return np.zeros((env.observation_space.n, env.action_space.n))

    with pytest.raises(AssertionError, match=r"without calling env\.reset"):
        check("q_learning_loop", runs_on)


def test_a_table_of_the_wrong_shape_is_named():
    def transposed(env, episodes, alpha, gamma, epsilon, rng):
        return nb01.q_learning_loop(env, episodes, alpha, gamma, epsilon, rng).T

    with pytest.raises(AssertionError, match="shape"):
        check("q_learning_loop", transposed)
