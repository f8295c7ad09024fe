"""Agent: eq. 4 targets, the target copy, float64 gradient checks, no gradient through r_i."""

import numpy as np
import pytest

from curiousq.agents import Agent, AgentConfig, NonFiniteError, make_agent, make_env
from curiousq.envs import GridMap, GridWorld, Rewards
from curiousq.nn import numerical_gradient, relative_error, td_loss

ONE_HOT = np.eye(3)


def _linear_agent(**overrides):
    """Q(s) = s W + b with no hidden layer: with one-hot states, W holds a Q table."""
    cfg = AgentConfig(hidden=(), dueling=None, prioritized=False, icm=False, seed=0, **overrides)
    return Agent(3, 2, cfg)


def _set_table(net, table):
    net.parameters()["0.W"][...] = table
    net.parameters()["0.b"][...] = 0.0


def test_double_dqn_target_is_eq_4_on_a_hand_built_batch():
    agent = _linear_agent(gamma=0.5)
    _set_table(agent.online, [[0.0, 1.0], [5.0, 2.0], [3.0, 3.5]])  # selects
    _set_table(agent.target, [[10.0, 20.0], [30.0, 40.0], [50.0, 60.0]])  # evaluates
    next_obs = ONE_HOT[[0, 1, 2, 1]]
    reward = np.array([1.0, 1.0, 1.0, -2.0])
    terminated = np.array([False, False, False, True])
    y = agent.td_target(reward, next_obs, terminated)
    # online argmax: state 0 -> 1, state 1 -> 0, state 2 -> 1; the target network values it
    np.testing.assert_array_equal(y, [1 + 0.5 * 20, 1 + 0.5 * 30, 1 + 0.5 * 60, -2.0])
    assert np.all(y <= agent.config.replace(double=False).gamma * 0 + y)  # finite, shape (B,)


def test_dqn_target_takes_the_max_of_the_target_network():
    agent = _linear_agent(gamma=0.5, double=False)
    _set_table(agent.online, [[0.0, 1.0], [5.0, 2.0], [3.0, 3.5]])
    _set_table(agent.target, [[10.0, 20.0], [30.0, 40.0], [50.0, 60.0]])
    y = agent.td_target(np.zeros(3), ONE_HOT, np.array([False, False, True]))
    np.testing.assert_array_equal(y, [10.0, 20.0, 0.0])


def test_double_target_never_exceeds_the_dqn_target():
    env = make_env("improved", GridMap.from_text("S...\n.#..\n...G\n"))
    double = make_agent("dueling_double_dqn", env, seed=1)
    rng = np.random.default_rng(0)
    next_obs = np.array([env.observe(c) for c in env.grid_map.free_cells()])
    reward = rng.normal(size=len(next_obs))
    done = np.zeros(len(next_obs), dtype=bool)
    y_double = double.td_target(reward, next_obs, done)
    dqn = Agent(double.obs_dim, double.n_actions, double.config.replace(double=False))
    dqn.online.flat_params[...] = double.online.flat_params
    dqn.target.flat_params[...] = double.target.flat_params
    assert np.all(y_double <= dqn.td_target(reward, next_obs, done) + 1e-12)  # eq. 3-4


def _corridor(max_steps):
    return GridWorld(
        GridMap.from_text("S...G\n"),
        rewards=Rewards(goal=1.0, collision=-0.1, step=-0.01),
        sensing="flags",
        max_steps=max_steps,
    )


def test_truncation_is_not_termination():
    from curiousq.agents import train

    env = _corridor(max_steps=2)  # the goal is 4 moves away: every episode is truncated
    agent = Agent.for_env(env, AgentConfig(seed=0, learning_starts=64))
    train(agent, env, 10, eval_every=None, progress=False)
    assert len(agent.replay) == 20
    assert not agent.replay.state_dict()["terminated"].any()
    # ...while reaching the goal is
    env = _corridor(max_steps=50)
    agent = Agent.for_env(env, AgentConfig(seed=0, schedule="constant", epsilon=0.0))
    obs, _ = env.reset(seed=0)
    for _ in range(4):
        obs2, r, terminated, _, _ = env.step(1)  # east
        agent.observe(obs, 1, r, obs2, terminated)
        obs = obs2
    assert agent.replay.state_dict()["terminated"].tolist() == [False, False, False, True]


def test_target_network_changes_only_every_target_replace_iter_learning_steps():
    env = make_env("improved", GridMap.from_text("S...\n.#..\n...G\n"))
    agent = make_agent("improved", env, seed=0, target_replace_iter=5, learning_starts=64)
    rng = np.random.default_rng(0)
    cells = env.grid_map.free_cells()
    for _ in range(70):
        c = cells[rng.integers(len(cells))]
        agent.observe(env.observe(c), int(rng.integers(4)), -0.01, env.observe(c), False)
    assert agent.learn_steps == 7  # updates from the 64th stored transition on
    changes = []
    for _ in range(12):
        before = agent.target.flat_params.copy()
        agent.update()
        changed = not np.array_equal(before, agent.target.flat_params)
        changes.append(changed)
        if changed:
            assert np.array_equal(agent.target.flat_params, agent.online.flat_params)
    steps_with_a_copy = [7 + i + 1 for i, c in enumerate(changes) if c]
    assert steps_with_a_copy == [10, 15]


@pytest.mark.parametrize(
    "overrides",
    [
        {"dueling": "max"},
        {"dueling": "mean", "huber": 0.5},
        {"dueling": None, "hidden": (5, 4)},
    ],
)
def test_gradient_check_of_the_agent_td_loss(overrides):
    cfg = AgentConfig(**{"hidden": (6, 5), "seed": 3, **overrides})
    agent = Agent(4, 3, cfg)
    rng = np.random.default_rng(1)
    obs = rng.uniform(-1, 1, (7, 4))
    actions = rng.integers(0, 3, 7)
    y = rng.normal(size=7)
    weights = rng.uniform(0.2, 1.0, 7)
    agent.td_backward(obs, actions, y, weights)
    analytic = agent.online.gradients()

    def loss():
        return td_loss(
            agent.online.forward(obs), y, actions=actions, weights=weights, huber_delta=cfg.huber
        )[0]

    errors = {
        name: relative_error(analytic[name], numerical_gradient(loss, p))
        for name, p in agent.online.parameters().items()
    }
    assert max(errors.values()) < 1e-6, errors


def _filled_agent(preset="improved", **overrides):
    env = make_env(preset, GridMap.from_text("S...\n.#..\n...G\n"))
    agent = make_agent(preset, env, seed=0, **overrides)
    rng = np.random.default_rng(0)
    cells = env.grid_map.free_cells()
    for _ in range(63):
        c, c2 = cells[rng.integers(len(cells))], cells[rng.integers(len(cells))]
        agent.observe(
            env.observe(c), int(rng.integers(4)), float(rng.normal()), env.observe(c2), False
        )
    return agent, env


def test_the_curiosity_reward_does_not_change_q_gradients():
    agent, _ = _filled_agent(count_bonus="sqrt")
    replay_state = agent.replay.rng.bit_generator.state
    batch, indices, weights = agent.sample()
    agent.replay.rng.bit_generator.state = replay_state  # update() will draw the same batch
    icm_twin = type(agent.icm)(
        agent.obs_dim,
        agent.n_actions,
        eta=agent.icm.eta,
        beta=agent.icm.beta,
        lr=agent.icm.optimizer.lr,
        seed=0,
    )
    icm_twin.load_state_dict(agent.icm.state_dict())
    r_int = icm_twin.intrinsic_reward(batch.obs, batch.action, batch.next_obs)
    r_int = r_int + agent.bonus[indices]
    cfg = agent.config
    reward = cfg.e_scale * batch.reward + cfg.i_scale * r_int  # eq. 20 by hand
    y = agent.td_target(reward, batch.next_obs, batch.terminated)
    q_before = agent.online.flat_params.copy()
    agent.update()
    # The Q gradient is that of the TD loss with r_i a constant inside y ...
    agent_q_grad = agent.online.flat_grads.copy()
    agent.online.flat_params[...] = q_before
    agent.td_backward(batch.obs, batch.action, y, weights)
    np.testing.assert_allclose(agent_q_grad, agent.online.flat_grads, rtol=1e-12, atol=1e-15)
    # ... and the ICM learned from its own loss only, exactly as on its own.
    icm_twin.update(batch.obs, batch.action, batch.next_obs)
    assert np.array_equal(icm_twin.networks.flat_params, agent.icm.networks.flat_params)


def test_td_backward_leaves_the_icm_alone():
    agent, _ = _filled_agent()
    agent.icm.networks.flat_grads[...] = 0.0
    params = agent.icm.networks.flat_params.copy()
    batch, _, weights = agent.sample()
    agent.td_backward(batch.obs, batch.action, np.zeros(len(batch.action)), weights)
    assert np.all(agent.icm.networks.flat_grads == 0.0)
    assert np.array_equal(agent.icm.networks.flat_params, params)


def test_count_bonus_is_eq_18_of_the_state_reached():
    env = _corridor(50)
    agent = Agent.for_env(env, AgentConfig(count_bonus="inverse", icm=False, seed=0))
    obs = env.observe((0, 0))
    nxt = env.observe((0, 1))
    for _ in range(3):
        agent.observe(obs, 1, 0.0, nxt, False)
    np.testing.assert_allclose(agent.bonus[:3], [1.0, 1 / 2, 1 / 3])
    agent2 = Agent.for_env(env, AgentConfig(count_bonus="sqrt", icm=False, seed=0))
    for _ in range(4):
        agent2.observe(obs, 1, 0.0, nxt, False)
    np.testing.assert_allclose(agent2.bonus[:4], 1 / np.sqrt([1, 2, 3, 4]))


def test_act_greedy_and_exploring():
    agent = _linear_agent(schedule="constant", epsilon=0.0)
    _set_table(agent.online, [[0.0, 1.0], [5.0, 2.0], [3.0, 3.5]])
    assert [agent.act(ONE_HOT[s]) for s in range(3)] == [1, 0, 1]
    agent.epsilon = 1.0
    actions = [agent.act(ONE_HOT[1]) for _ in range(400)]
    assert 150 < sum(actions) < 250  # uniform over the two actions
    assert agent.act(ONE_HOT[1], explore=False) == 0
    np.testing.assert_array_equal(agent.q_values(ONE_HOT), [[0, 1], [5, 2], [3, 3.5]])


def test_state_dict_round_trip_without_pickle(tmp_path):
    agent, env = _filled_agent(count_bonus="sqrt")
    for _ in range(3):
        agent.update()
    state = agent.state_dict()
    np.savez(tmp_path / "a.npz", **state)
    with np.load(tmp_path / "a.npz", allow_pickle=False) as data:
        loaded = {k: data[k] for k in data.files}
    other = make_agent("improved", env, seed=0, count_bonus="sqrt")
    other.load_state_dict(loaded)
    for key in ("online", "target"):
        assert np.array_equal(getattr(other, key).flat_params, getattr(agent, key).flat_params)
    assert other.visit_counts == agent.visit_counts
    assert (other.env_steps, other.learn_steps) == (agent.env_steps, agent.learn_steps)
    a, b = agent.update(), other.update()
    assert a == b
    with pytest.raises(ValueError, match="gamma"):
        make_agent("improved", env, seed=0, count_bonus="sqrt", gamma=0.5).load_state_dict(state)


def test_non_finite_values_are_caught():
    agent, _ = _filled_agent()
    with pytest.raises(NonFiniteError, match="reward"):
        agent.observe(np.zeros(7), 0, float("nan"), np.zeros(7), False)
    agent.online.flat_params[0] = np.nan
    with pytest.raises(NonFiniteError, match="non-finite"):
        agent.q_values(np.zeros(7))
    with pytest.raises(NonFiniteError):
        agent.update()


def test_bad_arguments():
    with pytest.raises(TypeError, match="config"):
        Agent(3, 2, config={"gamma": 0.9})
    with pytest.raises(ValueError, match="obs_dim"):
        Agent(0, 2)
    with pytest.raises(TypeError, match="vector observation"):
        Agent.for_env(GridWorld(GridMap.from_text("S.G\n"), observation="index"))
    agent = _linear_agent()
    with pytest.raises(ValueError, match="observations must have shape"):
        agent.q_values(np.zeros(4))


def test_float32_agent_trains_and_stays_float32():
    agent, _ = _filled_agent(dtype="float32")
    out = agent.update()
    assert agent.online.flat_params.dtype == np.float32
    assert agent.icm.networks.flat_params.dtype == np.float32
    assert np.isfinite(out["td_loss"])


def test_cartpole_from_gymnasium_directly():
    gym = pytest.importorskip("gymnasium")
    from curiousq.agents import train

    env = gym.make("CartPole-v1")
    agent = make_agent("dueling_double_dqn", env, seed=0, learning_starts=64)
    log = train(agent, env, 5, eval_every=5, progress=False)
    assert agent.obs_dim == 4 and agent.n_actions == 2
    assert len(log) == 5 and agent.env_steps == int(log["length"].sum())
    assert log.eval("return")[0] >= 8  # a greedy episode ran
    env.close()


def test_the_public_steps_check_their_states_the_update_does_not_need_to():
    # update feeds the replay memory's batch (checked when stored) to the networks
    # unchecked; td_target, td_backward and curiosity, called with a user's arrays, check.
    env = make_env("improved", GridMap.from_text("S..\n...\n..G\n"))
    agent = make_agent("improved", env, seed=0)
    good = np.zeros((2, agent.obs_dim))
    for bad, error, match in (
        (np.full((2, agent.obs_dim), np.nan), ValueError, "finite"),
        (np.zeros((2, agent.obs_dim + 1)), ValueError, "features"),
        (np.zeros((2, agent.obs_dim), dtype=np.float32), TypeError, "dtype"),
    ):
        with pytest.raises(error, match=match):
            agent.td_target(np.zeros(2), bad, np.zeros(2, dtype=bool))
        with pytest.raises(error, match=match):
            agent.td_backward(bad, np.zeros(2, dtype=np.int64), np.zeros(2))
    with pytest.raises(ValueError, match="next_obs must be finite"):
        agent.curiosity(good, [0, 1], np.full((2, agent.obs_dim), np.inf))
    with pytest.raises(TypeError, match="actions must be integers"):
        agent.curiosity(good, [0.5, 1.0], good)
    # the same numbers through the checked and the unchecked path
    y = agent.td_target(np.ones(2), good, np.array([False, True]))
    unchecked = agent.td_target_unchecked(np.ones(2), good, np.array([False, True]))
    np.testing.assert_array_equal(y, unchecked)
