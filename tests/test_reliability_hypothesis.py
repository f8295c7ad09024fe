"""Random junk into the public API: every call succeeds with a valid result or raises
ValueError/TypeError, quickly.

Hypothesis draws the arguments (wrong types, wrong shapes, NaN and inf, huge and
negative sizes) for the constructors and public methods of the environments,
replay memories, networks, tabular agents, planners and deep agents. Any other
exception type (IndexError, MemoryError, ZeroDivisionError, a NumPy error, ...)
or a call slower than the deadline fails the test. Allocations are capped at
64 MiB (``CURIOUSQ_MEMORY_LIMIT``) so that a size that would merely be slow to
allocate is refused at once.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from curiousq.agents import Agent, AgentConfig, NonFiniteError, make_agent, make_env
from curiousq.envs import GridMap, GridWorld, random_map
from curiousq.nn import Adam, Linear, mlp, soft_update, td_loss
from curiousq.planners import astar, bfs, dijkstra, pso
from curiousq.replay import Batch, PrioritizedReplay, ReplayBuffer, SumTree, WideSumTree
from curiousq.tabular import DoubleQLearning, QLearning
from curiousq.validate import MEMORY_LIMIT_ENV

MAP = GridMap.from_text("S...\n.#..\n...G\n")

# --------------------------------------------------------------------- the junk
_sizes = st.one_of(
    st.integers(-5, 40),
    st.sampled_from([0, -1, 10**6, 10**9, 10**12, 2**63 - 1, -(2**63)]),
)
_numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e308, -1e308, 5e-324, math.nan, math.inf]),
)
_arrays = hnp.arrays(
    dtype=st.sampled_from([np.float64, np.float32, np.int64, np.bool_, np.uint8]),
    shape=hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=5),
    elements=None,
)
_cells = st.tuples(st.one_of(st.integers(-3, 6), _numbers, st.booleans()), st.integers(-3, 6))
JUNK = st.one_of(
    st.none(),
    st.booleans(),
    _sizes,
    _numbers,
    st.text(max_size=4),
    st.lists(st.integers(-3, 5), max_size=4),
    st.tuples(st.integers(-3, 5), st.integers(-3, 5)),
    _cells,
    _arrays,
    st.sampled_from([np.int64(2), np.float32(0.5), np.bool_(True), 1j, object(), np.nan]),
)


# ---------------------------------------------------------------- the targets
def _env(**kw):
    return GridWorld(MAP, **kw)


def _buffer(prioritized=False):
    if prioritized:
        buf = PrioritizedReplay(8, 3, seed=0)
    else:
        buf = ReplayBuffer(8, 3, seed=0)
    for t in range(4):
        buf.add(np.full(3, t, float), t % 2, 1.0, np.full(3, t + 1, float), False)
    return buf


def _deep():
    env = make_env("improved", MAP)
    cfg = {"hidden": (8,), "memory": 64, "icm_hidden": 8, "learning_starts": 64}
    return make_agent("improved", env, seed=0, **cfg)


def _is_int_in(value, low, high):
    return isinstance(value, int) and not isinstance(value, bool) and low <= value < high


def _check_step(out):
    obs, reward, _, _, info = out
    assert np.all(np.isfinite(obs)) and math.isfinite(reward) and isinstance(info, dict)


def _check_env(env):
    obs, _ = env.reset(seed=0)
    return np.shape(obs) == env.observation_space.shape


def _check_batch(batch):
    if isinstance(batch, tuple) and not isinstance(batch, Batch):
        batch = batch[0]
    assert isinstance(batch, Batch) and np.all(np.isfinite(batch.obs))


def _check_net(out):
    assert isinstance(out, np.ndarray) and np.all(np.isfinite(out))


def _check_plan(result):
    assert result.found in (True, False)
    if result.found:
        assert math.isfinite(result.length)


def _check_pso(result):
    assert np.all(np.isfinite(result.x)) and math.isfinite(result.cost)


def _none(result):
    assert result is None


def _anything(result):
    pass


def _stepped(env, action):
    env.reset(seed=0)
    return env.step(action)


S3 = np.array([0.0, 1.0, 0.5])
OBS = np.zeros(7)

# name: (good arguments, call, check of a result). Each argument is drawn as either
# its good value or junk, so most examples test one or two bad arguments at a time.
TARGETS = {
    # envs
    "GridWorld(connectivity, observation)": (
        (4, "paper"),
        lambda a, b: _env(connectivity=a, observation=b),
        _check_env,
    ),
    "GridWorld(window_radius, max_steps)": (
        (2, 50),
        lambda a, b: _env(sensing="window", window_radius=a, max_steps=b),
        _check_env,
    ),
    "GridWorld(random_start, slip, move_every)": (
        (0.5, 0.1, 1),
        lambda a, b, c: _env(random_start=a, slip=b, move_every=c),
        _check_env,
    ),
    "GridWorld.step(action)": ((1,), lambda a: _stepped(_env(), a), _check_step),
    "GridWorld.reset(seed)": ((0,), lambda a: _env().reset(seed=a), _anything),
    "GridWorld.observe(cell)": (((0, 0),), lambda a: _env().observe(a), _check_net),
    "GridWorld.transition(cell, action)": (
        ((0, 0), 1),
        lambda a, b: _env().transition(a, b),
        _anything,
    ),
    "random_map(size, ratio, seed)": (
        (8, 0.2, 0),
        lambda a, b, c: random_map(a, b, c, max_tries=3),
        lambda m: isinstance(m, GridMap),
    ),
    "GridMap.from_text(text)": (("S.\n.G\n",), GridMap.from_text, lambda m: isinstance(m, GridMap)),
    # replay
    "ReplayBuffer(capacity, obs_shape)": ((8, 3), ReplayBuffer, lambda b: len(b) == 0),
    "ReplayBuffer.add(...)": (
        (S3, 1, 0.5, S3, False),
        lambda *a: _buffer().add(*a),
        lambda i: 0 <= i < 8,
    ),
    "ReplayBuffer.sample(batch_size)": ((4,), lambda a: _buffer().sample(a), _check_batch),
    "ReplayBuffer.gather(indices)": (([0, 3],), lambda a: _buffer().gather(a), _check_batch),
    "SumTree(capacity)": ((10,), SumTree, _anything),
    "WideSumTree(capacity, fanout)": ((10, 4), lambda a, b: WideSumTree(a, fanout=b), _anything),
    "SumTree.update(indices, priorities)": (
        ([0, 1], [0.5, 1.0]),
        lambda a, b: SumTree(4).update(a, b),
        _anything,
    ),
    "PrioritizedReplay(capacity, obs_shape, alpha)": (
        (8, 3, 0.6),
        lambda a, b, c: PrioritizedReplay(a, b, alpha=c),
        lambda b: len(b) == 0,
    ),
    "PrioritizedReplay.sample(batch_size)": (
        (4,),
        lambda a: _buffer(True).sample(a),
        _check_batch,
    ),
    # nn
    "Linear(n_in, n_out)": ((3, 2), Linear, lambda layer: layer.num_parameters > 0),
    "mlp(sizes)": (([3, 4, 2],), lambda a: mlp(a, seed=0), lambda net: net.num_parameters >= 0),
    "Module.forward(x)": (
        (np.zeros((2, 3)),),
        lambda a: mlp([3, 4, 2], seed=0).forward(a),
        _check_net,
    ),
    "Adam(net, lr, eps)": (
        (1e-3, 1e-8),
        lambda a, b: Adam(mlp([2, 2], seed=0), lr=a, eps=b),
        _anything,
    ),
    "soft_update(tau)": (
        (0.5,),
        lambda a: soft_update(mlp([2, 2], seed=0), mlp([2, 2], seed=1), a),
        _none,
    ),
    "td_loss(q, y)": ((np.zeros(2), np.ones(2)), td_loss, lambda out: math.isfinite(out[0])),
    # tabular
    "QLearning(n_states, n_actions)": ((3, 2), QLearning, lambda a: a.q.shape[0] >= 1),
    "DoubleQLearning(alpha, gamma, initial_q)": (
        (0.5, 0.9, 0.0),
        lambda a, b, c: DoubleQLearning(3, 2, alpha=a, gamma=b, initial_q=c),
        lambda a: np.all(np.isfinite(a.q)),
    ),
    "QLearning.learn(...)": (
        (0, 1, 1.0, 2, False),
        lambda *a: QLearning(3, 2, seed=0).learn(*a),
        _none,
    ),
    "DoubleQLearning.act(state)": (
        (1,),
        lambda a: DoubleQLearning(3, 2, seed=0).act(a),
        lambda a: _is_int_in(a, 0, 2),
    ),
    # planners
    "astar(start, goal)": (((0, 0), (2, 3)), lambda a, b: astar(MAP, start=a, goal=b), _check_plan),
    "dijkstra(connectivity)": ((8,), lambda a: dijkstra(MAP, a), _check_plan),
    "bfs(start)": (((0, 1),), lambda a: bfs(MAP, start=a), _check_plan),
    "pso(lower, upper, dim, pop_size)": (
        (-1.0, 1.0, 2, 10),
        lambda a, b, c, d: pso(_sphere, a, b, dim=c, pop_size=d, iterations=2, seed=0),
        _check_pso,
    ),
    # agents
    "Agent(obs_dim, n_actions)": (
        (3, 4),
        lambda a, b: Agent(a, b, AgentConfig(hidden=(4,), memory=64, learning_starts=64)),
        lambda agent: agent.q_values(np.zeros(agent.obs_dim)).shape == (1, agent.n_actions),
    ),
    "AgentConfig(lr, gamma, memory)": (
        (1e-3, 0.9, 100),
        lambda a, b, c: AgentConfig(lr=a, gamma=b, memory=c),
        _anything,
    ),
    "Agent.act(obs, explore)": (
        (OBS, True),
        lambda a, b: _deep().act(a, b),
        lambda a: _is_int_in(a, 0, 4),
    ),
    "Agent.observe(...)": ((OBS, 1, 0.5, OBS, False), lambda *a: _deep().observe(*a), _none),
    "make_agent(preset, env)": (
        ("improved",),
        lambda a: make_agent(a, make_env("improved", MAP)),
        _anything,
    ),
    "DoubleQLearning.observe(...)": (
        (0, 1, 0.5, 1, False),
        lambda *a: _tabular().observe(*a),
        _none,
    ),
}


def _sphere(x):
    return (x**2).sum(axis=1)


def _tabular():
    env = make_env("double_q", MAP)
    return make_agent("double_q", env, seed=0)


# Documented exceptions besides ValueError and TypeError.
ALSO_ALLOWED = {  # a NaN or inf reward
    "Agent.observe(...)": (NonFiniteError,),
    "DoubleQLearning.observe(...)": (NonFiniteError,),
}


def _good_or_junk(good):
    """The good value or junk, half and half (``st.one_of`` would flatten JUNK's options)."""
    return st.booleans().flatmap(lambda keep: st.just(good) if keep else JUNK)


@pytest.fixture(autouse=True)
def _small_memory_cap(monkeypatch):
    monkeypatch.setenv(MEMORY_LIMIT_ENV, str(64 * 2**20))


@pytest.mark.parametrize("name", list(TARGETS))
def test_junk_is_accepted_validly_or_refused_with_value_or_type_error(name):
    good, call, check = TARGETS[name]
    allowed = (ValueError, TypeError, *ALSO_ALLOWED.get(name, ()))

    @settings(
        max_examples=60,
        deadline=3000,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
    )
    @given(st.tuples(*[_good_or_junk(g) for g in good]))
    def run(args):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # overflow warnings of valid-but-extreme values
            try:
                result = call(*args)
            except allowed:
                return
        ok = check(result)  # None (nothing to check) or a truth value
        assert ok is None or bool(ok), f"{name}{args!r} returned an invalid {result!r}"

    run()
