"""A* replanning among moving obstacles: replans, collisions, waits, bounded runs, GridWorld."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from curiousq.envs import GridMap, GridWorld, can_move, load_map, moves
from curiousq.planners import astar, replan_astar, replan_in_world


def assert_moves_legal(m: GridMap, trajectory, connectivity: int) -> None:
    for a, b in itertools.pairwise(trajectory):
        move = (b[0] - a[0], b[1] - a[1])
        assert move == (0, 0) or (move in moves(connectivity) and can_move(m.obstacles, a, move))


def test_no_moving_obstacles_follows_astar():
    m = load_map("25x25-2")
    for conn in (4, 8):
        r = replan_astar(m, [[]], connectivity=conn)
        assert r.reached and r.collisions == 0 and r.replans == 0
        assert r.trajectory == astar(m, conn).path
        assert r.steps == len(r.trajectory) - 1 and r.length == astar(m, conn).length


def test_replans_around_an_obstacle_that_steps_onto_the_plan():
    m = GridMap.from_text("S...G\n.....\n")
    r = replan_astar(m, [[], [(0, 2)]])  # from step 1 on, (0, 2) is taken
    assert r.reached and r.collisions == 0 and r.replans == 1
    assert (0, 2) not in r.trajectory[1:]
    assert r.plans[0] == astar(m, 4).path and len(r.plans) == 2
    assert_moves_legal(m, r.trajectory, 4)


def test_callable_and_sequence_schedules_agree():
    m = load_map("25x25-moving-3")

    def patrol(t: int):  # the moving obstacle walks 3 cells east and back
        r, c = m.moving[0]
        return [(r, c + [0, 1, 2, 3, 2, 1][t % 6])]

    a = replan_astar(m, patrol)
    b = replan_astar(m, [patrol(t) for t in range(400)])
    assert a == b
    assert a.reached and a.collisions == 0


def test_blocked_goal_waits_and_gives_up():
    m = GridMap.from_text("S.G\n")
    r = replan_astar(m, [[(0, 2)]], max_steps=7)  # the goal stays occupied
    assert not r.reached
    assert r.trajectory == [(0, 0)] * 8  # no path: the robot waits every step
    assert r.steps == 7 and r.length == 0.0
    assert r.collisions == 0


def test_collisions_are_counted():
    m = GridMap.from_text("S.G\n")
    # The robot enters (0, 1) at step 1 just as an obstacle steps onto it.
    r = replan_astar(m, [[], [(0, 1)]])
    assert r.trajectory == [(0, 0), (0, 1), (0, 2)]
    assert r.collisions == 1 and r.reached
    # The goal is taken, the robot waits, and an obstacle steps onto it.
    r = replan_astar(m, [[(0, 2)], [(0, 0)], [(0, 2)]], max_steps=5)
    assert r.trajectory == [(0, 0), (0, 0), (0, 1), (0, 1), (0, 1), (0, 1)]
    assert r.collisions == 1 and not r.reached


def test_bad_inputs():
    m = GridMap.from_text("S.G\n")
    with pytest.raises(ValueError, match="max_steps"):
        replan_astar(m, [[]], max_steps=0)
    with pytest.raises(TypeError, match="max_steps"):
        replan_astar(m, [[]], max_steps=2.0)
    with pytest.raises(ValueError, match="at least one entry"):
        replan_astar(m, [])
    with pytest.raises(TypeError, match="obstacles_at"):
        replan_astar(m, 5)
    with pytest.raises(TypeError, match="GridMap"):
        replan_astar(m.obstacles, [[]])
    with pytest.raises(ValueError, match="connectivity"):
        replan_astar(m, [[]], connectivity=6)
    with pytest.raises(TypeError, match="GridWorld"):
        replan_in_world(object())
    env = GridWorld(load_map("25x25-moving-1"), moving_obstacles=1)
    with pytest.raises(ValueError, match="max_steps"):
        replan_in_world(env, max_steps=0)


@pytest.mark.parametrize("connectivity", [4, 8])
@pytest.mark.parametrize("name", ["25x25-moving-1", "25x25-moving-2"])
def test_drives_gridworld(name, connectivity):
    m = load_map(name)
    env = GridWorld(m, connectivity=connectivity, moving_obstacles=4)
    r = replan_in_world(env, seed=3)
    assert r.reached and r.collisions == 0
    assert r.trajectory[0] == m.start and r.trajectory[-1] == m.goal
    assert_moves_legal(m, r.trajectory, connectivity)
    assert r.length >= astar(m, connectivity).length - 1e-9
    again = replan_in_world(GridWorld(m, connectivity=connectivity, moving_obstacles=4), seed=3)
    assert again == r
    assert np.all([len(p) >= 2 for p in r.plans])
