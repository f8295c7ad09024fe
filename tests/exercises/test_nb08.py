"""Notebook 08's own exercise tests (what every exercise satisfies: test_every_exercise.py)."""

from __future__ import annotations

import numpy as np
import pytest
from exercise_checks import exercises_of

from curiousq.agents import Agent, make_agent, make_env
from curiousq.envs import random_map
from curiousq.exercises import EXERCISES, check, nb08
from curiousq.replay import importance_weights

NAMES = exercises_of("08")


def test_the_notebook_has_its_exercises():
    assert {"total_reward", "improved_target", "per_td_step", "per_weights_bug"} <= set(NAMES)


def _agents(seed=0):
    env = make_env("double_dqn", random_map(5, 0.2, seed=2))
    config = make_agent("double_dqn", env, seed=seed, prioritized=True).config.replace(
        learning_starts=8, batch_size=8
    )
    obs_dim = env.observation_space.shape[0]
    return (
        env,
        nb08.TDStepAgent(EXERCISES["per_td_step"].reference, obs_dim, 4, config),
        Agent(obs_dim, 4, config),
    )


def test_td_step_agent_with_the_reference_is_the_agent_bit_for_bit():
    env, ours, theirs = _agents()
    draw = np.random.default_rng(0)
    obs, _ = env.reset(seed=0)
    for _ in range(40):
        action = int(draw.integers(4))
        nxt, reward, terminated, truncated, _ = env.step(action)
        assert ours.observe(obs, action, reward, nxt, terminated) == theirs.observe(
            obs, action, reward, nxt, terminated
        )
        obs = env.reset()[0] if terminated or truncated else nxt
    assert np.array_equal(ours.online.flat_params, theirs.online.flat_params)
    assert np.array_equal(ours.replay.tree.leaves, theirs.replay.tree.leaves)


def test_td_step_agent_refuses_bad_steps():
    env, ours, _ = _agents()
    obs = np.array([env.observe(c) for c in env.grid_map.free_cells()[:3]])
    ours.td_step = lambda q, actions, y, weights: (0.0, np.zeros(3), y)
    with pytest.raises(ValueError, match="grad_q of shape"):
        ours.td_backward(obs, np.array([0, 1, 2]), np.zeros(3), np.ones(3))
    ours.td_step = lambda q, actions, y, weights: (np.nan, np.zeros_like(q), y)
    with pytest.raises(ValueError, match="non-finite"):
        ours.td_backward(obs, np.array([0, 1, 2]), np.zeros(3), np.ones(3))
    with pytest.raises(TypeError, match="td_step"):
        nb08.TDStepAgent(None, 3, 4)


def test_the_outcome_fails_a_step_that_does_not_learn():
    def frozen(q, actions, y, weights):
        return 0.0, np.zeros_like(q), q[np.arange(len(y)), actions] - y

    ok, message = EXERCISES["per_td_step"].outcome(frozen)
    assert not ok and "evaluations" in message


def _max_test(impl):
    w = impl(probabilities=np.array([0.5, 0.1, 0.02]), size=200, beta=0.6)
    assert np.isclose(w.max(), 1.0)


def _ratio_test(impl):  # passes on both: the ratios of the buggy weights are right
    p = np.array([0.5, 0.1, 0.02])
    w = impl(probabilities=p, size=200, beta=0.6)
    assert np.isclose(w[0] / w[2], (p[0] / p[2]) ** -0.6)


def _sums_to_one_test(impl):  # weights are not probabilities
    w = impl(probabilities=np.array([0.5, 0.1, 0.02]), size=200, beta=0.6)
    assert np.isclose(w.sum(), 1.0)


def test_per_weights_bug():
    assert check("per_weights_bug", _max_test)
    with pytest.raises(AssertionError, match="passes on the buggy implementation too"):
        check("per_weights_bug", _ratio_test)
    with pytest.raises(AssertionError, match="fails on the correct implementation"):
        check("per_weights_bug", _sums_to_one_test)
    raw = nb08.buggy_importance_weights(np.array([0.5, 0.1]), 200, 0.6)
    assert np.allclose(raw / raw.max(), importance_weights([0.5, 0.1], 200, 0.6))
