"""Notebook 06's own exercise tests (what every exercise satisfies: test_every_exercise.py)."""

from __future__ import annotations

import numpy as np
import pytest
from exercise_checks import exercises_of

from curiousq import equations
from curiousq.agents import Agent, make_agent, make_env
from curiousq.envs import random_map
from curiousq.exercises import EXERCISES, check, nb06

NAMES = exercises_of("06")


def test_the_notebook_has_its_exercises():
    assert {"double_dqn_target", "terminal_mask_bug", "target_sync_bug"} <= set(NAMES)


def test_the_double_dqn_target_learns_and_the_buggy_one_learns_worse():
    _, good = nb06.learning_run(equations.double_q_target)
    _, bad = nb06.learning_run(nb06.buggy_double_dqn_target)
    assert good.eval("optimal").sum() > bad.eval("optimal").sum()
    ok, message = EXERCISES["double_dqn_target"].outcome(nb06.buggy_double_dqn_target)
    assert not ok and "evaluations" in message


def test_target_function_agent_is_the_agent_with_the_library_target():
    env = make_env("double_dqn", random_map(5, 0.2, seed=1))
    config = make_agent("double_dqn", env, seed=3).config
    obs_dim = env.observation_space.shape[0]
    mine = nb06.TargetFunctionAgent(equations.double_q_target, obs_dim, 4, config)
    theirs = Agent(obs_dim, 4, config)
    obs = np.array([env.observe(c) for c in env.grid_map.free_cells()[:5]])
    reward, done = np.linspace(-1, 1, 5), np.array([False, True, False, False, True])
    assert np.array_equal(mine.td_target(reward, obs, done), theirs.td_target(reward, obs, done))
    with pytest.raises(TypeError, match="target_fn"):
        nb06.TargetFunctionAgent(None, obs_dim, 4, config)
    bad = nb06.TargetFunctionAgent(lambda **kw: kw["reward"][:2], obs_dim, 4, config)
    with pytest.raises(ValueError, match="shape"):
        bad.td_target(reward, obs, done)


def _mask_test(impl):
    y = impl(
        reward=np.array([1.0, -0.1]),
        q_online_next=np.array([[0.0, 2.0, 1.0, 0.0], [0.0, 0.0, 3.0, 1.0]]),
        q_target_next=np.array([[5.0, 4.0, 3.0, 2.0], [1.0, 0.5, -1.0, 2.0]]),
        gamma=0.9,
        terminated=np.array([True, False]),
    )
    assert np.allclose(y, [1.0, -0.1 - 0.9])


def _only_shape_test(impl):  # passes on both: exposes nothing
    y = impl(
        reward=np.zeros(2),
        q_online_next=np.zeros((2, 4)),
        q_target_next=np.zeros((2, 4)),
        gamma=0.9,
        terminated=np.array([True, False]),
    )
    assert y.shape == (2,)


def _too_strict_test(impl):  # fails on both
    assert impl(
        reward=np.ones(1),
        q_online_next=np.zeros((1, 4)),
        q_target_next=np.ones((1, 4)),
        gamma=0.5,
        terminated=np.array([False]),
    )[0] == pytest.approx(1.0)


def test_terminal_mask_bug():
    assert check("terminal_mask_bug", _mask_test)
    with pytest.raises(AssertionError, match="passes on the buggy implementation too"):
        check("terminal_mask_bug", _only_shape_test)
    with pytest.raises(AssertionError, match="fails on the correct implementation"):
        check("terminal_mask_bug", _too_strict_test)


def _sync_run(impl, iterations=3):
    env = make_env("dqn", random_map(5, 0.2, seed=0))
    config = make_agent("dqn", env, seed=0).config.replace(
        learning_starts=4, batch_size=4, target_replace_iter=iterations
    )
    agent = impl.for_env(env, config)
    before = agent.target.flat_params.copy()
    draw = np.random.default_rng(0)
    obs, _ = env.reset(seed=0)
    while agent.learn_steps < iterations:
        action = int(draw.integers(4))
        nxt, reward, terminated, truncated, _ = env.step(action)
        agent.observe(obs, action, reward, nxt, terminated)
        obs = env.reset()[0] if terminated or truncated else nxt
    return agent, before


def _sync_test(impl):
    agent, before = _sync_run(impl)
    assert np.array_equal(agent.target.flat_params, agent.online.flat_params)
    assert not np.array_equal(agent.target.flat_params, before)


def _equal_only_test(impl):  # the naive test: the swapped copy also makes them equal
    agent, _ = _sync_run(impl)
    assert np.array_equal(agent.target.flat_params, agent.online.flat_params)


def test_target_sync_bug():
    assert check("target_sync_bug", _sync_test)
    with pytest.raises(AssertionError, match="passes on the buggy implementation too"):
        check("target_sync_bug", _equal_only_test)
    with pytest.raises(AssertionError, match="fails on the correct implementation"):
        check("target_sync_bug", _never_changes_test)


def _never_changes_test(impl):  # wrong the other way: the target must change at a copy
    agent, before = _sync_run(impl)
    assert np.array_equal(agent.target.flat_params, before)


def test_the_swapped_copy_agent_is_the_agent_until_the_copy():
    # everything but step 9 is the library's update: same losses before the first copy
    a, _ = _sync_run(Agent, iterations=50)
    b, _ = _sync_run(nb06.SwappedCopyAgent, iterations=50)
    assert not np.array_equal(a.online.flat_params, b.online.flat_params)
    env = make_env("dqn", random_map(5, 0.2, seed=0))
    config = make_agent("dqn", env, seed=0).config.replace(
        learning_starts=4, batch_size=4, target_replace_iter=1000
    )
    x, y = Agent.for_env(env, config), nb06.SwappedCopyAgent.for_env(env, config)
    draw = np.random.default_rng(1)
    obs, _ = env.reset(seed=0)
    for _ in range(30):
        action = int(draw.integers(4))
        nxt, reward, terminated, truncated, _ = env.step(action)
        out_x = x.observe(obs, action, reward, nxt, terminated)
        out_y = y.observe(obs, action, reward, nxt, terminated)
        assert out_x == out_y
        obs = env.reset()[0] if terminated or truncated else nxt
    assert np.array_equal(x.online.flat_params, y.online.flat_params)
