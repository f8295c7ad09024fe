"""Notebook 02's exercises (what every exercise satisfies is in test_every_exercise.py):
the Example 6.7 environment and the band the build exercise is judged by."""

from __future__ import annotations

import numpy as np
import pytest
from exercise_checks import assert_stub_not_done, exercises_of

from curiousq.exercises import nb02
from curiousq.tabular import DoubleQLearning, QLearning

NAMES = exercises_of("02")


def test_the_notebook_has_its_exercises():
    assert NAMES == ["double_q_update", "double_q_target", "double_q_learner"]


def test_a_stub_class_is_not_done():
    class Stub(DoubleQLearning):
        def update(self, state, action, reward, next_state, terminated):
            raise NotImplementedError

    assert_stub_not_done("double_q_learner", Stub)


def test_example_6_7_moves_and_rewards():
    env = nb02.MaximizationBiasMDP(seed=0)
    assert env.reset() == (0, {})
    assert env.step(3)[:3] == (2, 0.0, True)  # any action but 0 goes right: the end
    env.reset()
    assert env.step(0)[:3] == (1, 0.0, False)  # left: to B
    _, reward, terminated, truncated, _ = env.step(7)
    assert terminated and not truncated and reward != 0.0
    rewards = []
    for _ in range(2000):
        env.reset()
        env.step(0)
        rewards.append(env.step(0)[1])
    assert abs(np.mean(rewards) + 0.1) < 0.1 and abs(np.std(rewards) - 1.0) < 0.1


def test_the_band_separates_double_q_from_q_learning():
    lo, hi = nb02.BAND
    assert not lo <= nb02.left_share(QLearning).mean() <= hi
    for kwargs in ({}, {"alternate": True}):
        assert lo <= nb02.left_share(DoubleQLearning, **kwargs).mean() <= hi


def test_alternate_takes_turns_without_a_coin():
    agent = DoubleQLearning(3, 2, alpha=1.0, gamma=0.9, seed=0, alternate=True)
    state = agent.rng.bit_generator.state
    for _ in range(4):
        agent.learn(0, 0, 1.0, 1, True)
    assert agent.rng.bit_generator.state == state  # no coin drawn
    assert agent.q_a[0, 0] == 1.0 and agent.q_b[0, 0] == 1.0 and agent.turn == 4
    restored = DoubleQLearning(3, 2, alpha=1.0, gamma=0.9, seed=0, alternate=True)
    restored.load_state_dict(agent.state_dict())
    assert restored.turn == 4
    with pytest.raises(ValueError, match="turn"):
        DoubleQLearning(3, 2, alpha=1.0, gamma=0.9, seed=0, alternate=True).load_state_dict(
            DoubleQLearning(3, 2, alpha=1.0, gamma=0.9, seed=0).state_dict()
        )
    with pytest.raises(TypeError, match="alternate"):
        DoubleQLearning(3, 2, alternate=1)


def test_the_default_coin_is_unchanged_by_the_option():
    a = DoubleQLearning(4, 2, alpha=0.5, seed=3)
    b = DoubleQLearning(4, 2, alpha=0.5, seed=3, alternate=False)
    for s in range(20):
        a.learn(s % 4, s % 2, 1.0, (s + 1) % 4, False)
        b.learn(s % 4, s % 2, 1.0, (s + 1) % 4, False)
    assert np.array_equal(a.q_a, b.q_a) and np.array_equal(a.q_b, b.q_b)
    assert "alternate" not in str(a.state_dict()["settings"])


def test_a_learner_outside_the_band_fails_the_outcome():
    passed, message = nb02._learner_outcome(nb02._SingleTable)  # two Q-learners: biased
    assert not passed and "band" in message
