import numpy as np
import pytest

from curiousq.agents import greedy_path
from curiousq.envs import GridMap, GridWorld, Rewards, bfs_steps
from curiousq.tabular import transition_model, value_iteration

MAP_5X5 = """\
S....
.##..
...#.
.#...
...#G
"""


def make_env(text, **kwargs):
    kwargs.setdefault("rewards", Rewards(goal=1.0, collision=0.0))
    return GridWorld(GridMap.from_text(text), observation="index", **kwargs)


def test_corridor_by_hand():
    env = make_env("S.G\n")
    q = value_iteration(env, gamma=0.5)
    # from (0, 1): east reaches the goal, 1; a bump (N, S) stays, gamma * V(0, 1) = 0.5;
    # west goes back to the start, gamma * V(0, 0) = 0.5 * 0.5
    np.testing.assert_allclose(q[1], [0.5, 1.0, 0.5, 0.25])
    np.testing.assert_allclose(q[0], [0.25, 0.5, 0.25, 0.25])
    np.testing.assert_allclose(q[2], 0.0)  # the goal is terminal


def test_values_are_discounted_distances():
    # reward 1 at the goal only: V*(s) = gamma^(d(s) - 1), d = moves to the goal
    env = make_env(MAP_5X5)
    gamma = 0.8
    q = value_iteration(env, gamma=gamma)
    d = bfs_steps(env.grid_map.obstacles, env.grid_map.goal, 4)
    for cell in env.grid_map.free_cells():
        if cell != env.grid_map.goal:
            v = np.max(q[env.cell_index(cell)])
            assert v == pytest.approx(gamma ** (d[cell] - 1), rel=1e-9), cell
    assert np.all(np.isnan(q[env.grid_map.obstacles.ravel()]))


def test_q_star_satisfies_the_bellman_equation():
    env = make_env(MAP_5X5, rewards=Rewards(goal=500.0, collision=-50.0, step=-1.0))
    q = value_iteration(env, gamma=0.95, tol=1e-12)
    for cell in env.grid_map.free_cells():
        if cell == env.grid_map.goal:
            continue
        for a in range(env.n_actions):
            nxt, r, done, _ = env.transition(cell, a)
            target = r + (0.0 if done else 0.95 * np.max(q[env.cell_index(nxt)]))
            assert q[env.cell_index(cell), a] == pytest.approx(target, abs=1e-8)


def test_collision_end_makes_bumps_terminal():
    env = make_env("S.G\n", rewards=Rewards(goal=1.0, collision=-1.0), collision="end")
    q = value_iteration(env, gamma=0.9)
    np.testing.assert_allclose(q[0], [-1.0, 0.9, -1.0, -1.0])
    _, _, terminated, is_state = transition_model(env)
    assert terminated[0].tolist() == [True, False, True, True]
    assert is_state.tolist() == [True, True, False]


def test_greedy_path_of_q_star_is_shortest():
    for connectivity in (4, 8):
        env = make_env(MAP_5X5, connectivity=connectivity)
        path = greedy_path(value_iteration(env, gamma=0.9), env)
        d = bfs_steps(env.grid_map.obstacles, env.grid_map.start, connectivity)
        assert path.cells[0] == env.grid_map.start and path.cells[-1] == env.grid_map.goal
        assert path.reached and path.collisions == 0 and not path.loop
        assert len(path.cells) - 1 == path.steps == d[env.grid_map.goal]
        assert path.optimal


def test_greedy_path_stops_when_it_loops():
    env = make_env(MAP_5X5)
    q = np.zeros((env.n_cells, env.n_actions))  # always "north": a bump from the start
    bump = greedy_path(q, env)  # a collision adds no cell; the same cell again is a loop
    assert bump.cells == [(0, 0)] and bump.loop and bump.collisions == 1 and not bump.reached
    q[:, 2] = 1.0  # always south: down the first column, then bump at the bottom
    down = greedy_path(q, env)
    assert down.cells == [(0, 0), (1, 0), (2, 0), (3, 0), (4, 0)] and down.loop
    assert down.steps == 5 and down.collisions == 1
    with pytest.raises(ValueError, match="shape"):
        greedy_path(np.zeros((3, 4)), env)


def test_value_iteration_bad_inputs():
    env = make_env("S.G\n")
    with pytest.raises(ValueError, match="gamma"):
        value_iteration(env, gamma=1.5)
    with pytest.raises(ValueError, match="tol"):
        value_iteration(env, tol=0.0)
    # gamma = 1 with a positive step reward never converges
    loop = make_env("S.G\n", rewards=Rewards(goal=1.0, collision=1.0))
    with pytest.raises(RuntimeError, match="converge"):
        value_iteration(loop, gamma=1.0, max_iter=500)
