"""Presets: the paper's literal setting, the named improvements, overrides, the tabular baseline."""

import dataclasses

import numpy as np
import pytest

from curiousq.agents import (
    IMPROVEMENTS,
    PRESETS,
    Agent,
    AgentConfig,
    describe,
    greedy_path,
    make_agent,
    make_env,
    train,
)
from curiousq.envs import GridMap, Rewards
from curiousq.tabular import DoubleQLearning


def test_paper_preset_is_table_1_in_the_papers_environment():
    env = make_env("paper", "20x20-1")
    agent = make_agent("paper", env, seed=0)
    assert agent.config == AgentConfig(seed=0)  # every Table 1 default, every component on
    assert env.observation_space.shape == (3,)  # (x, y, angle)
    assert (env.rewards.goal, env.rewards.collision, env.rewards.step) == (500.0, -50.0, 0.0)
    assert env.random_start == 0.0 and env.collision == "end" and env.sensing is None
    assert env.max_steps == 4 * (20 + 20)
    assert repr(agent) == "Agent(3 -> 4: Double DQN + dueling(max) + PER + ICM, dtype=float64)"


def test_improved_differs_from_paper_by_the_named_improvements_only():
    paper_env, improved_env = make_env("paper", "25x25-1"), make_env("improved", "25x25-1")
    paper = make_agent("paper", paper_env).config
    improved = make_agent("improved", improved_env).config
    differing_config = {
        f.name
        for f in dataclasses.fields(AgentConfig)
        if getattr(paper, f.name) != getattr(improved, f.name)
    }
    assert differing_config == {i.field for i in IMPROVEMENTS if i.where == "agent"}
    env_fields = {"sensing", "rewards", "random_start", "collision"}
    assert {i.field for i in IMPROVEMENTS if i.where == "env"} == env_fields
    for imp in IMPROVEMENTS:
        source = improved if imp.where == "agent" else improved_env
        assert getattr(source, imp.field) == imp.ours
        assert getattr(paper if imp.where == "agent" else paper_env, imp.field) == imp.paper
        assert imp.why
    assert improved_env.observation_space.shape == (7,)  # + four blocked flags


def test_component_presets():
    env = make_env("improved", "20x20-1")
    dqn = make_agent("dqn", env).config
    assert (dqn.double, dqn.dueling, dqn.prioritized, dqn.icm, dqn.count_bonus) == (
        False,
        None,
        False,
        False,
        None,
    )
    ddqn = make_agent("double_dqn", env).config
    assert ddqn.double and ddqn.dueling is None
    dueling = make_agent("dueling_double_dqn", env).config
    assert dueling.double and dueling.dueling == "max" and not dueling.prioritized
    assert dqn.gamma == dueling.gamma == 0.99  # they share the improved setting
    assert isinstance(make_agent("dqn", env), Agent)


def test_overrides_of_agent_and_env():
    env = make_env(
        "improved",
        "20x20-1",
        random_start=0.0,
        rewards=Rewards(goal=2.0),
        max_steps=50,
        connectivity=8,
    )
    assert env.random_start == 0.0 and env.rewards.goal == 2.0 and env.max_steps == 50
    assert env.action_space.n == 8
    agent = make_agent("improved", env, seed=5, icm=False, gamma=0.9)
    assert agent.config.seed == 5 and not agent.config.icm and agent.config.gamma == 0.9
    assert agent.n_actions == 8
    with pytest.raises(TypeError, match="no field"):
        make_agent("improved", env, learning_rate=0.1)
    with pytest.raises(ValueError, match="unknown preset"):
        make_env("fancy", "20x20-1")
    with pytest.raises(TypeError, match="grid_map"):
        make_env("paper", 3)


def test_tabular_double_q_behind_the_same_interface():
    grid = GridMap.from_text("S...\n.#..\n...G\n")
    env = make_env("double_q", grid)
    agent = make_agent("double_q", env, seed=0, lr=0.5)
    assert isinstance(agent, DoubleQLearning) and agent.name == "double_q"
    log = train(agent, env, 150, eval_every=50, progress=False)
    assert agent.env_steps == log["length"].sum() == agent.learn_steps
    path = greedy_path(agent, env)
    assert path.optimal and path.length == 5.0
    assert np.isnan(log["td_loss"]).all()  # no loss to report for a table
    with pytest.raises(TypeError, match="discrete observations"):
        make_agent("double_q", make_env("improved", grid))
    with pytest.raises(ValueError, match="ICM"):
        make_agent("double_q", env, icm=True)


def test_every_preset_is_described_and_trains_an_episode():
    grid = GridMap.from_text("S..\n.#.\n..G\n")
    for name in PRESETS:
        assert describe(name).startswith(name)
        env = make_env(name, grid)
        log = train(make_agent(name, env, seed=1), env, 2, progress=False)
        assert len(log) == 2
