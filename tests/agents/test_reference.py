"""The one-file reference update gives Agent.update's numbers bit for bit (float64 and float32).

Both start from the same learning state: an ``improved`` agent that has played
randomly and learned for a while (so Adam's moments, the priorities and the
target network are not at their initial values), copied by
``ReferenceState.from_agent``. Then ``Agent.update`` runs on the agent and
``reference.update`` on the copy, and every number must be equal
(``np.array_equal``, and the same bytes): no tolerance. That holds because
the reference makes the same floating-point operations in the same order
and dtypes as the library (``x W + b``, ``dL/db = 1^T G`` rather than
``G.sum(0)``, the log-softmax's ``exp`` for the softmax, the float64 total
reward of eq. 20 in float32 agents, Adam's bias corrections folded into
scalars).
"""

import numpy as np
import pytest

from curiousq.agents import AgentConfig, make_agent, make_env, reference
from curiousq.agents.reference import AdamMoments, ReferenceState, check_config
from curiousq.envs import random_map
from curiousq.nn import Adam, Linear

UPDATES = 25
TARGET_EVERY = 10  # so the compared updates span at least two target copies


def _learned_agent(dtype, steps=300, **overrides):
    """An ``improved`` agent after ``steps`` random transitions (one update each after 64)."""
    env = make_env("improved", random_map(8, 0.2, seed=0))
    overrides = {"memory": 500, "target_replace_iter": TARGET_EVERY, **overrides}
    agent = make_agent("improved", env, seed=0, dtype=dtype, **overrides)
    rng = np.random.default_rng(0)
    obs, _ = env.reset(seed=0)
    for _ in range(steps):
        a = int(rng.integers(env.action_space.n))
        obs2, r, terminated, truncated, _ = env.step(a)
        agent.observe(obs, a, r, obs2, terminated)
        obs = obs2
        if terminated or truncated:
            obs, _ = env.reset()
    return agent


def _assert_same_state(agent, state):
    pairs = {
        "online": (agent.online.flat_params, state.q),
        "target": (agent.target.flat_params, state.q_target),
        "icm": (agent.icm.networks.flat_params, state.icm),
        "adam.m": (agent.optimizer.m, state.q_adam.m),
        "adam.v": (agent.optimizer.v, state.q_adam.v),
        "icm adam.m": (agent.icm.optimizer.m, state.icm_adam.m),
        "icm adam.v": (agent.icm.optimizer.v, state.icm_adam.v),
    }
    for name, (ours, theirs) in pairs.items():
        assert ours.dtype == theirs.dtype, name
        assert np.array_equal(ours, theirs), f"{name} differs by {np.max(np.abs(ours - theirs))}"
        assert ours.tobytes() == theirs.tobytes(), f"{name}: a zero of another sign"  # the bits
    assert agent.optimizer.t == state.q_adam.t and agent.icm.optimizer.t == state.icm_adam.t
    assert agent.learn_steps == state.learn_steps
    # the memory: priorities, max priority, beta's step count, the sampling generator's state
    ours, theirs = agent.replay.state_dict(), state.replay.state_dict()
    assert ours.keys() == theirs.keys()
    for key, value in ours.items():
        assert np.array_equal(value, theirs[key]), f"replay {key}"


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_the_reference_update_is_agent_update_bit_for_bit(dtype):
    agent = _learned_agent(dtype)
    state = ReferenceState.from_agent(agent)
    assert agent.learn_steps > 200 and state.q.dtype == np.dtype(dtype)
    _assert_same_state(agent, state)
    copies = 0
    for _ in range(UPDATES):
        ours, theirs = agent.update(), reference.update(state)
        assert ours == theirs  # td_loss, q_max, intrinsic, icm_forward, icm_inverse: exactly
        copies += agent.learn_steps % TARGET_EVERY == 0
        _assert_same_state(agent, state)
    assert copies >= 2
    assert not np.array_equal(state.q, ReferenceState.from_agent(_learned_agent(dtype)).q)


OTHER = {"hidden": (16, 8, 8), "icm_hidden": 8, "icm_lr": 3e-3, "lr": 1e-3, "gamma": 0.9}
OTHER |= {"eta": 0.1, "beta": 0.5, "e_scale": 1.0, "i_scale": 0.3, "batch_size": 32}


@pytest.mark.parametrize(
    ("dtype", "overrides"),
    [("float64", {**OTHER, "per_alpha": 0.5}), ("float32", {"hidden": ()})],  # (): no trunk
)
def test_it_follows_the_config_other_sizes_and_rates(dtype, overrides):
    agent = _learned_agent(dtype, steps=120, **overrides)
    state = ReferenceState.from_agent(agent)
    for _ in range(12):
        assert agent.update() == reference.update(state)
    _assert_same_state(agent, state)


def test_from_agent_copies_and_leaves_the_agent_alone():
    agent = _learned_agent("float64", steps=100)
    before = agent.online.flat_params.copy(), agent.replay.state_dict()["priorities"]
    state = ReferenceState.from_agent(agent)
    reference.update(state)
    assert np.array_equal(agent.online.flat_params, before[0])
    assert np.array_equal(agent.replay.state_dict()["priorities"], before[1])
    assert not np.array_equal(state.q, before[0])


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_adam_is_the_librarys_including_the_denormal_flush(dtype):
    layer = Linear(3, 2, seed=0, dtype=dtype)
    adam = Adam(layer, lr=1e-3)
    g = np.random.default_rng(0).normal(size=layer.flat_grads.size).astype(dtype)
    g[:2] = 0.0  # dead units: their moments stay tiny and are flushed at step 100
    tiny = np.finfo(dtype).tiny
    adam.m[...], adam.v[...], adam.t = 0.5 * g, g * g, 98
    adam.m[:2], adam.v[:2] = 10 * tiny, 100 * tiny
    theta = layer.flat_params.copy()
    mine = AdamMoments(adam.m.copy(), adam.v.copy(), adam.t)
    for _ in range(3):  # steps 99, 100 (the flush), 101
        layer.flat_grads[...] = g
        adam.step()
        reference._adam(theta, g, mine, 1e-3)
        assert np.array_equal(theta, layer.flat_params)
        assert np.array_equal(mine.m, adam.m) and np.array_equal(mine.v, adam.v)
    assert mine.t == 101 and not mine.m[:2].any() and not mine.v[:2].any()


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("double", False),
        ("dueling", "mean"),
        ("dueling", None),
        ("prioritized", False),
        ("icm", False),
        ("icm_encoder", (8,)),
        ("count_bonus", "sqrt"),
        ("huber", 1.0),
        ("grad_clip", 10.0),
    ],
)
def test_configs_with_other_components_are_refused_naming_the_field(field, value):
    config = AgentConfig(**{field: value})
    with pytest.raises(ValueError, match=rf"components only; this config has {field}="):
        check_config(config)
    agent = make_agent("improved", make_env("improved", random_map(5, 0.0, seed=0)))
    agent.config = config  # as if the agent had been built with it
    with pytest.raises(ValueError, match=field):
        ReferenceState.from_agent(agent)


def test_the_improved_preset_and_the_defaults_are_accepted():
    assert check_config(AgentConfig()) == AgentConfig()
    with pytest.raises(TypeError, match="AgentConfig"):
        check_config({"double": True})


def test_arrays_that_do_not_fit_the_config_are_refused():
    state = ReferenceState.from_agent(_learned_agent("float64", steps=70))
    kwargs = {k: getattr(state, k) for k in ("config", "obs_dim", "n_actions", "q_target")}
    kwargs |= {k: getattr(state, k) for k in ("q_adam", "icm", "icm_adam", "replay")}
    with pytest.raises(ValueError, match="does not fit"):
        ReferenceState(**kwargs, q=state.q[:-1])
    with pytest.raises(ValueError, match="dtype"):
        ReferenceState(**kwargs, q=state.q.astype(np.float32))
