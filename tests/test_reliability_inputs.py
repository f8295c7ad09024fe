"""Planners' endpoints, sizes checked before allocating, and messages that name the argument."""

import time

import numpy as np
import pytest

from curiousq.curiosity import ICM
from curiousq.envs import GridMap, GridWorld, bfs_steps, random_map
from curiousq.nn import Linear, mlp, soft_update, td_loss
from curiousq.planners import astar, bfs, dijkstra, pso, theta_star
from curiousq.replay import PrioritizedReplay, ReplayBuffer, SumTree
from curiousq.validate import MEMORY_LIMIT_ENV

M = GridMap.from_text("S...\n.#..\n...G\n")


# ---------------------------------------------------------------------- planners
@pytest.mark.parametrize("planner", [astar, dijkstra, bfs, theta_star])
@pytest.mark.parametrize(
    "cell", [(1.5, 0), (True, 0), (0, False), (0.0, 0), ("0", 0), (np.float64(1), 0)]
)
@pytest.mark.parametrize("which", ["start", "goal"])
def test_planners_refuse_non_integer_endpoints(planner, cell, which):
    with pytest.raises(TypeError, match=f"{which} must be a \\(row, col\\) pair of ints"):
        planner(M, **{which: cell})


@pytest.mark.parametrize("planner", [astar, dijkstra, bfs])
def test_planners_accept_numpy_int_endpoints(planner):
    a = planner(M, start=(np.int64(0), np.int32(0)))
    b = planner(M, start=(0, 0))
    assert a.found and a.path == b.path and a.length == b.length


# ---------------------------------------------------------------- sizes (memory)
@pytest.mark.parametrize(
    "make",
    [
        lambda: ReplayBuffer(10**12, 3),
        lambda: ReplayBuffer(10**6, (10**4, 10**3)),
        lambda: PrioritizedReplay(10**12, 3),
        lambda: SumTree(10**13),
        lambda: Linear(10**6, 10**6),
        lambda: mlp([3, 10**6, 10**6]),
        lambda: pso(lambda x: x.sum(axis=1), 0.0, 1.0, dim=2, pop_size=10**10),
        lambda: GridWorld(M, sensing="window", window_radius=10**6),
        lambda: random_map(10**7, 0.1, 0),
    ],
)
def test_impossible_sizes_are_refused_before_allocating(make):
    t = time.perf_counter()
    with pytest.raises(ValueError, match="more than the memory available"):
        make()
    assert time.perf_counter() - t < 5.0


def test_the_memory_cap_is_configurable(monkeypatch):
    monkeypatch.setenv(MEMORY_LIMIT_ENV, str(10**6))
    ReplayBuffer(1000, 3)
    with pytest.raises(ValueError, match=MEMORY_LIMIT_ENV):
        ReplayBuffer(100_000, 3)
    with pytest.raises(ValueError, match=r"SumTree\(capacity=1000000\)"):
        SumTree(10**6)


def test_random_map_has_no_loop_over_its_cells():
    """2000 x 2000 = 4 million cells: seconds, not minutes (a Python list would take long)."""
    t = time.perf_counter()
    m = random_map(2000, 0.1, 0)
    assert time.perf_counter() - t < 60.0
    assert m.shape == (2000, 2000) and m.obstacle_ratio >= 0.1
    assert not m.obstacles[m.start] and not m.obstacles[m.goal]


def _bfs_reference(obstacles, source, connectivity):
    """Breadth-first search cell by cell, with can_move's rules, for comparison."""
    from collections import deque

    from curiousq.envs import neighbours

    steps = np.full(obstacles.shape, -1, dtype=np.int64)
    if obstacles[source]:
        return steps
    steps[source] = 0
    queue = deque([source])
    while queue:
        cell = queue.popleft()
        for nxt, _ in neighbours(obstacles, cell, connectivity):
            if steps[nxt] < 0:
                steps[nxt] = steps[cell] + 1
                queue.append(nxt)
    return steps


def test_layered_bfs_equals_cell_by_cell_bfs():
    rng = np.random.default_rng(0)
    for _ in range(100):
        rows, cols = (int(n) for n in rng.integers(1, 15, 2))
        obstacles = rng.random((rows, cols)) < rng.random() * 0.6
        source = (int(rng.integers(rows)), int(rng.integers(cols)))
        for connectivity in (4, 8):
            np.testing.assert_array_equal(
                bfs_steps(obstacles, source, connectivity),
                _bfs_reference(obstacles, source, connectivity),
            )


# ------------------------------------------------------------- silently accepted
def test_nan_is_refused_by_forward_losses_and_the_icm():
    net = mlp([3, 4, 2], seed=0)
    with pytest.raises(ValueError, match="x must be finite"):
        net.forward(np.array([[0.0, np.nan, 1.0]]))
    with pytest.raises(ValueError, match="y must be finite"):
        td_loss(np.zeros(2), np.array([0.0, np.inf]))
    with pytest.raises(ValueError, match="q must be finite"):
        td_loss(np.array([np.nan, 0.0]), np.zeros(2))
    icm = ICM(3, 4, seed=0)
    s = np.zeros((2, 3))
    with pytest.raises(ValueError, match="next_obs must be finite"):
        icm.intrinsic_reward(s, np.array([0, 1]), np.full((2, 3), np.nan))
    with pytest.raises(TypeError, match="obs must hold real numbers"):
        icm.intrinsic_reward("abc", np.array([0]), s[:1])


@pytest.mark.parametrize(
    ("tau", "error"), [("abc", TypeError), (None, TypeError), (2.0, ValueError)]
)
def test_soft_update_names_tau(tau, error):
    with pytest.raises(error, match="tau"):
        soft_update(mlp([3, 4], seed=0), mlp([3, 4], seed=1), tau)


def test_pso_names_a_cost_function_that_returns_strings():
    with pytest.raises(TypeError, match="f must return real numbers"):
        pso(lambda x: np.array(["a"] * len(x)), 0.0, 1.0, dim=2, iterations=2, seed=0)
    with pytest.raises(ValueError, match=r"f must return an array of shape \(30,\)"):
        pso(lambda x: None, 0.0, 1.0, dim=2, iterations=2, seed=0)


# ------------------------------------------------ hostile calls that used to crash
def test_random_map_refuses_a_huge_size_before_allocating():
    from curiousq.envs.generate import MAX_CELLS

    t = time.perf_counter()
    with pytest.raises(ValueError, match=r"\(20000, 20000\) has 400,000,000 cells, more than"):
        random_map(20_000, 0.1, 0)
    assert time.perf_counter() - t < 1.0
    assert MAX_CELLS == 10**8


def test_bfs_path_on_an_integer_grid_follows_its_obstacles():
    from curiousq.envs import bfs_path

    # the shortest path ignoring the wall goes straight down: it must go round it
    grid = np.array([[0, 0, 0], [1, 1, 0], [0, 0, 0]])
    path = bfs_path(grid, (0, 0), (2, 0))
    assert path == bfs_path(grid.astype(bool), (0, 0), (2, 0))
    assert path == [(0, 0), (0, 1), (0, 2), (1, 2), (2, 2), (2, 1), (2, 0)]
    with pytest.raises(ValueError, match="0/1 integers, got integers from 0 to 2"):
        bfs_path(grid * 2, (0, 0), (2, 0))
    with pytest.raises(TypeError, match=r"boolean grid .* got dtype float64"):
        bfs_path(grid.astype(float), (0, 0), (2, 0))
    with pytest.raises(ValueError, match="2-D grid"):
        bfs_path(np.zeros(4, bool), (0, 0), (2, 0))
    with pytest.raises(ValueError, match=r"start \(5, 0\) is outside the map"):
        bfs_path(grid, (5, 0), (2, 0))


def _tampered_checkpoint(tmp_path, preset, change):
    """A real checkpoint after a few episodes, with ``change(arrays)`` applied to its arrays."""
    from curiousq.agents import make_agent, make_env, train
    from curiousq.agents.checkpoint import save_checkpoint

    env = make_env(preset, "20x20-1")
    agent = make_agent(preset, env, seed=0)
    log = train(agent, env, 3, progress=False)
    path = save_checkpoint(tmp_path / "run.npz", agent, env, log)
    with np.load(path, allow_pickle=False) as f:
        arrays = dict(f)
    change(arrays)
    np.savez(path, **arrays)
    fresh_env = make_env(preset, "20x20-1")
    return path, make_agent(preset, fresh_env, seed=0), fresh_env


def _set(key, value):
    def change(arrays):
        arrays[key] = arrays[key].copy()
        arrays[key].flat[0] = value

    return change


@pytest.mark.parametrize(
    ("preset", "key", "value", "message"),
    [
        ("improved", "agent.replay.action", -1, r"replay.action holds actions from -1"),
        ("improved", "agent.replay.action", 4, r"the environment's are 0 .. 3"),
        ("double_q", "agent.state_visits", -5, "state_visits holds negative counts"),
        ("improved", "agent.counters", -1, "counters holds negative counts"),
        ("improved", "log.episode.return", np.nan, "log's episode.return holds NaN"),
        ("double_q", "log.episode.extrinsic", np.nan, "log's episode.extrinsic holds NaN"),
        ("improved", "log.episode.length", -3, "log's episode.length holds negative"),
    ],
)
def test_load_checkpoint_refuses_impossible_contents(tmp_path, preset, key, value, message):
    from curiousq.agents.checkpoint import load_checkpoint

    path, agent, env = _tampered_checkpoint(tmp_path, preset, _set(key, value))
    before = agent.state_dict()
    with pytest.raises(ValueError, match=message):
        load_checkpoint(path, agent, env)
    after = agent.state_dict()  # all or nothing: the agent is unchanged
    assert before.keys() == after.keys()
    assert all(np.array_equal(before[k], after[k]) for k in before)


def test_load_checkpoint_still_takes_nan_losses_of_episodes_without_updates(tmp_path):
    from curiousq.agents.checkpoint import load_checkpoint

    path, agent, env = _tampered_checkpoint(
        tmp_path, "improved", _set("log.episode.td_loss", np.nan)
    )
    log = load_checkpoint(path, agent, env)
    assert len(log) == 3 and np.isnan(log["td_loss"][0])
