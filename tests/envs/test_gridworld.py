"""Tests of curiousq.envs.gridworld: moves, rewards, episodes, observations, noise."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curiousq.envs import (
    IMPROVED_REWARDS,
    PAPER_REWARDS,
    GridMap,
    GridWorld,
    Rewards,
    WorldSettings,
    bfs_steps,
    compass_angle,
    load_map,
    moves,
    preset_max_steps,
)

SMALL = "S..#\n.#..\n...G\n"  # 3 x 4, one obstacle inside, one in the corner
OPEN = "...\n.S.\n..G\n"  # 3 x 3 open map, start in the middle


def small_env(**kwargs) -> GridWorld:
    return GridWorld(GridMap.from_text(SMALL), **kwargs)


# --------------------------------------------------------------------------- moves
@pytest.mark.parametrize("connectivity", [4, 8])
def test_every_move_from_the_centre(connectivity):
    env = GridWorld(GridMap.from_text(OPEN), connectivity=connectivity, observation="coords")
    for a, (dr, dc) in enumerate(moves(connectivity)):
        env.reset(seed=0)
        obs, reward, terminated, truncated, info = env.step(a)
        assert info["cell"] == (1 + dr, 1 + dc)
        assert not info["collided"]
        np.testing.assert_array_equal(obs, [1.0 + dr, 1.0 + dc])
        # Only the SE move lands on the goal (2, 2).
        assert terminated == ((dr, dc) == (1, 1))
        assert reward == (500.0 if terminated else 0.0)
        assert not truncated


def test_borders_stop_the_robot_with_the_penalty():
    env = small_env(connectivity=8)
    env.reset(seed=0)
    for a in (0, 3, 4, 6, 7):  # N, W, NE, SW, NW all leave the map from (0, 0)
        _obs, reward, terminated, truncated, info = env.step(a)
        assert info["cell"] == (0, 0)
        assert info["collided"]
        assert reward == -50.0
        assert not terminated and not truncated


def test_obstacle_collision_stay_and_end():
    for rule, ends in (("stay", False), ("end", True)):
        env = small_env(collision=rule)
        env.reset(seed=0, options={"start": (1, 0)})
        _obs, reward, terminated, truncated, info = env.step(1)  # east into (1, 1) = '#'
        assert info["cell"] == (1, 0)
        assert info["collided"]
        assert reward == -50.0
        assert terminated is ends
        assert not truncated


def test_corner_rule_blocks_diagonals_past_obstacles():
    env = small_env(connectivity=8)
    # From (0, 0) SE goes to (1, 1), an obstacle; from (0, 1) SE passes (1, 1) and (0, 2).
    assert env.transition((0, 0), 5)[3]
    assert env.transition((0, 1), 5)[3]
    # From (2, 0) NE passes (1, 0) and (2, 1): both free, target (1, 1) is an obstacle.
    assert env.transition((2, 0), 4)[3]
    # From (1, 2) SE to the goal (2, 3) passes (2, 2) and (1, 3): both free.
    nxt, reward, terminated, collided = env.transition((1, 2), 5)
    assert (nxt, reward, terminated, collided) == ((2, 3), 500.0, True, False)


def test_goal_terminates_and_further_steps_are_refused():
    env = small_env(observation="index")
    env.reset(seed=0, options={"start": (2, 2)})
    obs, reward, terminated, truncated, info = env.step(1)
    assert terminated and not truncated and reward == 500.0
    assert info["cell"] == (2, 3) and int(obs) == env.cell_index((2, 3)) == 11
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)


def test_step_before_reset_is_refused():
    with pytest.raises(RuntimeError, match="reset"):
        small_env().step(0)


def test_truncation_after_max_steps_is_not_termination():
    env = small_env(max_steps=3)
    env.reset(seed=0)
    flags = [env.step(0)[2:4] for _ in range(3)]  # bump north three times
    assert flags == [(False, False), (False, False), (False, True)]
    assert small_env().max_steps == 4 * 3 * 4


def test_step_cost_scales_with_move_length():
    env = small_env(connectivity=8, rewards=Rewards(step=-1.0))
    assert env.transition((2, 0), 1)[1] == -1.0
    assert env.transition((2, 2), 4)[1] == pytest.approx(-math.sqrt(2))  # NE to (1, 3)
    assert env.transition((0, 0), 0)[1] == -51.0


def test_step_uses_transition():
    env = small_env(connectivity=8)
    rng = np.random.default_rng(3)
    for _ in range(200):
        cell = env.grid_map.free_cells()[rng.integers(10)]
        if cell == env.grid_map.goal:
            continue
        a = int(rng.integers(8))
        env.reset(options={"start": cell})
        _, reward, terminated, _, info = env.step(a)
        assert (info["cell"], reward, terminated, info["collided"]) == env.transition(cell, a)


# ------------------------------------------------------------------------ rewards
def test_shaping_telescopes_to_the_start_distance():
    # With only the shaping term and gamma 1, any episode that ends at the goal
    # earns exactly shaping * d(start): potential-based shaping does not change
    # which paths are best.
    m = GridMap.from_text(SMALL)
    rw = Rewards(goal=0.0, collision=0.0, step=0.0, shaping=2.0, shaping_gamma=1.0)
    env = GridWorld(m, rewards=rw, max_steps=10_000)
    d_start = bfs_steps(m.obstacles, m.goal)[m.start]
    rng = np.random.default_rng(0)
    for episode in range(5):
        env.reset(seed=episode)
        total, done = 0.0, False
        while not done:
            _, r, terminated, truncated, _ = env.step(int(rng.integers(4)))
            total += r
            done = terminated or truncated
        assert terminated
        assert total == pytest.approx(2.0 * d_start)


def test_shaping_with_discount():
    env = small_env(rewards=Rewards(goal=0.0, collision=0.0, shaping=1.0, shaping_gamma=0.9))
    # (2, 0) is 3 moves from the goal, (2, 1) is 2: F = 0.9 * (-2) - (-3).
    assert env.transition((2, 0), 1)[1] == pytest.approx(1.2)
    # A collision keeps the cell: F = 0.9 * (-3) + 3.
    assert env.transition((2, 0), 3)[1] == pytest.approx(0.3)


def test_rewards_validation():
    with pytest.raises(TypeError, match="goal"):
        Rewards(goal="500")
    with pytest.raises(ValueError, match="step"):
        Rewards(step=float("nan"))
    with pytest.raises(ValueError, match="shaping_gamma"):
        Rewards(shaping_gamma=1.5)


# ------------------------------------------------------------------- observations
def test_paper_observation_scaling_and_goal_bearing():
    env = small_env()
    obs, _ = env.reset(seed=0)
    # (0, 0) on a 3 x 4 map: x = 2 * 0.5 / 4 - 1, y = 1 - 2 * 0.5 / 3.
    gr, gc = env.grid_map.goal
    bearing = math.atan2(gc - 0, -(gr - 0))  # east component, north component
    np.testing.assert_allclose(obs, [-0.75, 1 - 1 / 3, bearing / math.pi])
    # Goal due east of (2, 0): bearing +pi/2; due south of (0, 3)... (0, 3) is '#',
    # so use (1, 3): goal due south, bearing pi.
    assert env.observe((2, 0))[2] == pytest.approx(0.5)
    assert env.observe((1, 3))[2] == pytest.approx(1.0)
    assert env.observe((2, 3))[2] == 0.0  # at the goal


def test_heading_observation_follows_the_last_move():
    env = small_env(angle="heading")
    obs, _ = env.reset(seed=0)
    assert obs[2] == 0.0  # north after reset
    for a, expected in ((1, 0.5), (2, 1.0), (3, -0.5), (0, 0.0)):
        obs, *_ = env.step(a)
        assert obs[2] == pytest.approx(expected)
    assert env.observe((2, 2), heading=math.pi / 2)[2] == pytest.approx(0.5)


def test_compass_angle():
    assert compass_angle(-1, 1) == pytest.approx(math.pi / 4)  # NE
    assert compass_angle(1, -1) == pytest.approx(-3 * math.pi / 4)  # SW
    assert compass_angle(0, 0) == 0.0


def test_flags_and_window_sensing():
    env = small_env(observation="coords", sensing="flags", connectivity=8)
    obs, _ = env.reset(seed=0)
    # From (0, 0): N, W, NE, SW, NW leave the map; SE hits (1, 1); E and S free.
    np.testing.assert_array_equal(obs[2:], [1, 0, 0, 1, 1, 1, 1, 1])
    assert env.feature_names[2:4] == ["blocked_N", "blocked_E"]
    env = small_env(observation="coords", sensing="window", window_radius=1)
    obs, _ = env.reset(seed=0)
    expected = np.array([[1, 1, 1], [1, 0, 0], [1, 0, 1]], dtype=float)
    np.testing.assert_array_equal(obs[2:].reshape(3, 3), expected)
    assert env.observation_space.shape == (11,)


def test_sensing_sees_moving_obstacles():
    m = GridMap.from_text("SM.\n...\n..G\n")
    env = GridWorld(m, observation="coords", sensing="flags")
    obs, info = env.reset(seed=0)
    assert info["moving"] == ((0, 1),)
    np.testing.assert_array_equal(obs[2:], [1, 1, 0, 1])


ALL_OBSERVATIONS = [
    ("paper", None),
    ("paper", "flags"),
    ("paper", "window"),
    ("coords", None),
    ("coords", "flags"),
    ("coords", "window"),
    ("index", None),
]


@pytest.mark.parametrize(("observation", "sensing"), ALL_OBSERVATIONS)
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_spaces_contain_what_reset_and_step_return(observation, sensing, dtype):
    m = GridMap.from_text("S..#.\n.#..M\n...#.\n#...G\n")
    env = GridWorld(
        m,
        observation=observation,
        sensing=sensing,
        dtype=dtype,
        connectivity=8,
        slip=0.2,
        random_start=0.5,
    )
    env.action_space.seed(0)
    obs, _ = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    assert len(env.feature_names) == (1 if observation == "index" else obs.shape[0])
    for _ in range(300):
        action = env.action_space.sample()
        assert env.action_space.contains(action)
        obs, reward, terminated, truncated, _ = env.step(action)
        assert env.observation_space.contains(obs), obs
        assert isinstance(reward, float)
        if terminated or truncated:
            obs, _info = env.reset()
            assert env.observation_space.contains(obs)


def test_observations_are_fresh_arrays():
    env = small_env(sensing="flags")
    obs0, _ = env.reset(seed=0)
    keep = obs0.copy()
    obs1, *_ = env.step(0)  # bump: same cell, same values
    assert obs1 is not obs0 and not np.shares_memory(obs0, obs1)
    obs0[:] = 99.0
    np.testing.assert_array_equal(obs1, keep)
    np.testing.assert_array_equal(env.observe(env.cell), keep)
    assert env.observe(env.cell) is not env.observe(env.cell)


def test_index_round_trip():
    env = small_env(observation="index")
    for i in range(env.n_cells):
        assert env.cell_index(env.index_cell(i)) == i
    assert env.n_cells == 12 and env.observation_space.n == 12


# ------------------------------------------------------------------------- starts
def test_random_starts_are_reachable_free_cells():
    m = GridMap.from_text("S.#..\n..#..\n###..\n....G\n")  # left pocket cut off from G
    env = GridWorld(m, random_start=1.0)
    steps = bfs_steps(m.obstacles, m.goal)
    starts = set()
    for seed in range(200):
        _, info = env.reset(seed=seed)
        starts.add(info["cell"])
    assert starts == {c for c in m.free_cells() if steps[c] > 0}
    # Forced through options, both ways.
    env = GridWorld(m)
    assert env.reset(seed=0, options={"random_start": True})[1]["cell"] != m.start
    env = GridWorld(m, random_start=1.0)
    assert env.reset(seed=0, options={"random_start": False})[1]["cell"] == m.start
    assert env.reset(options={"start": (3, 0)})[1]["cell"] == (3, 0)


def test_random_start_probability():
    env = GridWorld(GridMap.from_text(OPEN), random_start=0.25)
    env.reset(seed=0)
    n = 4000
    moved = sum(env.reset()[1]["cell"] != (1, 1) for _ in range(n))
    # A random start is one of the 8 free cells other than the goal, 7 of them new.
    p = 0.25 * 7 / 8
    assert abs(moved / n - p) < 4 * math.sqrt(p * (1 - p) / n)


# ------------------------------------------------------------------ randomness
def rollout(env: GridWorld, seed: int, n: int = 400) -> list:
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    out = [(obs.tolist(), info["cell"], info["moving"])]
    for _ in range(n):
        obs, r, term, trunc, info = env.step(int(rng.integers(env.n_actions)))
        out.append((obs.tolist(), r, term, trunc, info["cell"], info["moving"], info["slipped"]))
        if term or trunc:
            obs, info = env.reset()
            out.append((obs.tolist(), info["cell"], info["moving"]))
    return out


def test_same_seed_same_trajectory():
    m = GridMap.from_text("S....\n.#.M.\n..#..\n.M...\n....G\n")
    kwargs = dict(slip=0.3, random_start=0.5, moving_obstacles=3, sensing="window")
    a = rollout(GridWorld(m, **kwargs), seed=7)
    b = rollout(GridWorld(m, **kwargs), seed=7)
    c = rollout(GridWorld(m, **kwargs), seed=8)
    assert a == b
    assert a != c


# --------------------------------------------------------------- moving obstacles
def test_moving_obstacles_keep_their_distance():
    m = GridMap.from_text("S.....\n.#.M..\n..M#..\n.M....\n#....G\n")
    env = GridWorld(m, moving_obstacles=5, max_steps=50)  # three from M, two random
    rng = np.random.default_rng(0)
    static = m.obstacles
    positions_seen = set()
    _, info = env.reset(seed=0)
    assert info["moving"][:3] == m.moving and len(info["moving"]) == 5
    for seed in range(50):  # the random ones never start on the robot, the goal or M cells
        _, info = GridWorld(m, moving_obstacles=5, random_start=0.5).reset(seed=seed)
        assert len(set(info["moving"])) == 5
        assert info["cell"] not in info["moving"] and m.goal not in info["moving"]
        assert not any(static[c] for c in info["moving"])
    _, info = env.reset(seed=0)
    for _ in range(3000):
        _, _, term, trunc, info = env.step(int(rng.integers(4)))
        cells = info["moving"]
        positions_seen.update(cells)
        assert len(set(cells)) == 5  # no two on one cell
        for r, c in cells:
            assert 0 <= r < 5 and 0 <= c < 6  # on the map
            assert not static[r, c]
            assert (r, c) != info["cell"]
            assert (r, c) != m.goal
        if term or trunc:
            _, info = env.reset()
    assert len(positions_seen) > 15  # they do move about


def test_moving_obstacles_move_every_m_steps_by_one_cell():
    m = GridMap.from_text("S....\n.....\n..M..\n.....\n....G\n")
    env = GridWorld(m, move_every=3)
    _, info = env.reset(seed=0)
    before = info["moving"][0]
    for t in range(1, 31):
        _, _, _, _, info = env.step(0)  # robot stays in its corner
        now = info["moving"][0]
        dist = abs(now[0] - before[0]) + abs(now[1] - before[1])
        assert dist == (1 if t % 3 == 0 else 0)
        before = now


def test_moving_obstacle_with_no_legal_move_stays():
    m = GridMap.from_text("S#..\n.#..\n#M#.\n.#.G\n")
    env = GridWorld(m)
    env.reset(seed=0)
    for _ in range(10):
        info = env.step(0)[4]
        assert info["moving"] == ((2, 1),)


def test_moving_obstacle_blocks_the_robot():
    m = GridMap.from_text("SM.\n...\n..G\n")
    env = GridWorld(m, move_every=1000)
    env.reset(seed=0)
    _, reward, _, _, info = env.step(1)
    assert info["collided"] and info["cell"] == (0, 0) and reward == -50.0
    # The static model knows nothing of it.
    assert env.transition((0, 0), 1) == ((0, 1), 0.0, False, False)
    assert GridWorld(m, moving_obstacles=0).reset(seed=0)[1]["moving"] == ()


# ------------------------------------------------------------------------- slip
@pytest.mark.parametrize("p", [0.0, 0.1, 0.5])
def test_slip_frequency_matches_p(p):
    env = GridWorld(GridMap.from_text(OPEN), slip=p, max_steps=10**6)
    env.reset(seed=11)
    n = 5000
    slipped = changed = 0
    for _ in range(n):
        info = env.step(0)[4]  # north from (1, 1), then bumping, never the goal
        slipped += info["slipped"]
        changed += info["action"] != 0
        if info["cell"] != (1, 1):
            env.reset(options={"start": (1, 1)})
    # Binomial counts within 4 standard deviations.
    for freq, q in ((slipped / n, p), (changed / n, p * 3 / 4)):
        assert abs(freq - q) <= 4 * math.sqrt(q * (1 - q) / n) + 1e-12


# ---------------------------------------------------------------- info, render
def test_info_visited_is_a_stable_snapshot():
    env = small_env()
    _, info0 = env.reset(seed=0)
    info1 = env.step(1)[4]
    info2 = env.step(1)[4]
    assert list(info0["visited"]) == [(0, 0)]
    assert list(info1["visited"]) == [(0, 0), (0, 1)]
    assert info2["visited"] == [(0, 0), (0, 1), (0, 2)]
    assert (0, 2) in info2["visited"] and (0, 2) not in info1["visited"]
    assert info2["visited"][-1] == (0, 2) and info2["visited"][1:] == ((0, 1), (0, 2))
    assert set(info2) >= {"cell", "collided", "visited", "moving", "action", "slipped"}


def test_render_rgb_array():
    m = GridMap.from_text(SMALL)
    assert GridWorld(m).render() is None
    env = GridWorld(m, render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.shape == (3 * 8, 4 * 8, 3) and img.dtype == np.uint8
    assert tuple(img[8 + 3, 8 + 3]) == (0, 0, 0)  # obstacle (1, 1)
    assert tuple(img[0, 0]) == (30, 60, 230)  # robot on the start
    assert tuple(img[2 * 8, 3 * 8]) == (220, 40, 40)  # goal


# -------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("kwargs", "error", "name"),
    [
        (dict(connectivity=6), ValueError, "connectivity"),
        (dict(connectivity=True), ValueError, "connectivity"),
        (dict(connectivity=4.0), ValueError, "connectivity"),
        (dict(observation="pixels"), ValueError, "observation"),
        (dict(angle="north"), ValueError, "angle"),
        (dict(sensing="lidar"), ValueError, "sensing"),
        (dict(observation="index", sensing="flags"), ValueError, "sensing"),
        (dict(window_radius=0), ValueError, "window_radius"),
        (dict(window_radius=1.5), TypeError, "window_radius"),
        (dict(rewards={"goal": 1}), TypeError, "rewards"),
        (dict(collision="bounce"), ValueError, "collision"),
        (dict(max_steps=0), ValueError, "max_steps"),
        (dict(max_steps=10.0), TypeError, "max_steps"),
        (dict(random_start=1.5), ValueError, "random_start"),
        (dict(random_start="yes"), TypeError, "random_start"),
        (dict(slip=-0.1), ValueError, "slip"),
        (dict(slip=True), TypeError, "slip"),
        (dict(move_every=0), ValueError, "move_every"),
        (dict(moving_obstacles=-1), ValueError, "moving_obstacles"),
        (dict(moving_obstacles=100), ValueError, "moving_obstacles"),
        (dict(moving_obstacles="M"), TypeError, "moving_obstacles"),
        (dict(moving_obstacles=[(1, 1)]), ValueError, "obstacle"),
        (dict(moving_obstacles=[(0, 0)]), ValueError, "start"),
        (dict(render_mode="human"), ValueError, "render_mode"),
        (dict(moving_obstacles=[(0, 1.5)]), TypeError, "moving_obstacles"),
        (dict(moving_obstacles=[3, 4]), TypeError, "moving_obstacles"),
        (dict(settings={"slip": 0.1}), TypeError, "settings"),
        (dict(speed=2), TypeError, "no field"),
        (dict(dtype=np.int32), ValueError, "dtype"),
    ],
)
def test_bad_constructor_arguments(kwargs, error, name):
    with pytest.raises(error, match=name):
        small_env(**kwargs)


def test_bad_grid_map():
    with pytest.raises(TypeError, match="grid_map"):
        GridWorld(SMALL)


@pytest.mark.parametrize(
    ("action", "error"),
    [
        (True, TypeError),
        (np.bool_(False), TypeError),
        (1.0, TypeError),
        (np.float64(1), TypeError),
        ("0", TypeError),
        (None, TypeError),
        (4, ValueError),
        (-1, ValueError),
        (np.int64(7), ValueError),
    ],
)
def test_bad_actions(action, error):
    env = small_env()
    env.reset(seed=0)
    with pytest.raises(error, match="action"):
        env.step(action)
    with pytest.raises(error, match="action"):
        env.transition((0, 0), action)


def test_numpy_integer_actions_are_fine():
    env = small_env(connectivity=8)
    env.reset(seed=0)
    for a in (np.int8(1), np.int64(2), np.uint16(5), np.array(1)):
        env.step(a)


def test_bad_reset_options_and_cells():
    env = small_env(rewards=Rewards(shaping=1.0))
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"begin": (0, 0)})
    with pytest.raises(ValueError, match="start"):
        env.reset(options={"start": (1, 1)})  # obstacle
    with pytest.raises(ValueError, match="start"):
        env.reset(options={"start": (2, 3)})  # goal
    with pytest.raises(ValueError, match="outside"):
        env.reset(options={"start": (5, 0)})
    with pytest.raises(TypeError, match="random_start"):
        env.reset(options={"random_start": 1})
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=-3)
    with pytest.raises(ValueError, match="static obstacle"):
        env.transition((1, 1), 0)
    with pytest.raises(TypeError, match="cell"):
        env.transition((0.0, 1.0), 0)
    with pytest.raises(ValueError, match="index"):
        env.index_cell(12)
    m = GridMap.from_text("S#.\n##.\n..G\n")
    with pytest.raises(ValueError, match="shaping"):
        GridWorld(m, rewards=Rewards(shaping=1.0))


# ------------------------------------------------------------------- settings
def test_keywords_and_settings_build_the_same_world():
    m = load_map("25x25-moving-1")
    kwargs = dict(connectivity=8, sensing="flags", slip=0.1, moving_obstacles=3, move_every=2)
    a = GridWorld(m, **kwargs)
    b = GridWorld(m, WorldSettings(**kwargs))
    c = GridWorld(
        m, WorldSettings(connectivity=8), **{k: v for k, v in kwargs.items() if k != "connectivity"}
    )
    assert a.settings == b.settings == c.settings
    assert a.settings.max_steps == a.max_steps == 4 * 25 * 25  # filled in from the map
    assert (a.connectivity, a.sensing, a.slip, a.move_every) == (8, "flags", 0.1, 2)
    runs = []
    for env in (a, b, c):
        env.reset(seed=3)
        runs.append([env.step(t % 8)[:2] for t in range(200)])
    for run in runs[1:]:
        for (o1, r1), (o2, r2) in zip(runs[0], run, strict=True):
            assert r1 == r2 and np.array_equal(o1, o2)


def test_settings_are_frozen_checked_and_normalised():
    s = WorldSettings(
        connectivity=np.int64(8), dtype="float32", random_start=1, slip=np.float32(0.5)
    )
    assert type(s.connectivity) is int and s.dtype == np.dtype(np.float32)
    assert type(s.random_start) is float and s.slip == 0.5
    assert WorldSettings(moving_obstacles=np.array([[1, 2], [3, 4]])).moving_obstacles == (
        (1, 2),
        (3, 4),
    )
    assert hash(s) == hash(
        WorldSettings(connectivity=8, dtype=np.float32, random_start=1.0, slip=0.5)
    )
    with pytest.raises(AttributeError):
        s.slip = 0.0
    assert s.replace() is s
    assert s.replace(slip=0.25).slip == 0.25 and s.slip == 0.5
    with pytest.raises(TypeError, match="no field"):
        s.replace(speed=1)
    with pytest.raises(ValueError, match="slip"):
        s.replace(slip=2.0)


def test_named_setups_match_the_agents_presets():
    from curiousq.agents import make_env

    for name in ("20x20-1", "25x25-moving-2"):
        m = load_map(name)
        assert GridWorld.paper(m).settings == make_env("paper", m).settings
        assert GridWorld.improved(m).settings == make_env("improved", m).settings
    m = load_map("20x20-1")
    paper = WorldSettings.paper()
    assert (paper.rewards, paper.collision, paper.sensing, paper.random_start) == (
        PAPER_REWARDS,
        "end",
        None,
        0.0,
    )
    improved = WorldSettings.improved(random_start=0.0)
    assert (improved.rewards, improved.collision, improved.sensing) == (
        IMPROVED_REWARDS,
        "stay",
        "flags",
    )
    assert improved.random_start == 0.0
    assert preset_max_steps(m) == GridWorld.paper(m).max_steps == 160
    assert GridWorld.improved(m, max_steps=30, connectivity=8).settings == WorldSettings.improved(
        max_steps=30, connectivity=8
    )
    with pytest.raises(TypeError, match="grid_map"):
        GridWorld.paper("20x20-1")


# ------------------------------------------------------------ step without info
@pytest.mark.parametrize(
    "changes",
    [
        {"observation": "index"},
        {"observation": "paper", "sensing": "flags", "slip": 0.3, "random_start": 0.5},
        {"observation": "coords", "moving_obstacles": 2, "collision": "end"},
        {"connectivity": 8, "rewards": Rewards(goal=1.0, collision=-0.5, step=-0.1, shaping=0.5)},
    ],
    ids=["index", "slip", "moving", "8-shaping"],
)
def test_step_no_info_is_step_without_the_info(changes):
    grid_map = load_map("20x20-1")
    a, b = GridWorld(grid_map, **changes), GridWorld(grid_map, **changes)
    rng = np.random.default_rng(0)
    obs_a, _ = a.reset(seed=3)
    obs_b, _ = b.reset(seed=3)
    for _ in range(1500):
        action = int(rng.integers(a.n_actions))
        before = a.cell
        obs_a, r, terminated, truncated, info = a.step(action)
        obs_b, r_b, terminated_b, truncated_b, collided = b.step_no_info(action)
        assert np.array_equal(obs_a, obs_b) and type(obs_a) is type(obs_b)
        assert (r, terminated, truncated, collided) == (
            r_b,
            terminated_b,
            truncated_b,
            info["collided"],
        )
        assert b.cell == info["cell"] and b.moving == info["moving"] and b.steps == info["steps"]
        if not a.moving and not info["slipped"]:
            # the remembered outcome of a move on the static map is the model's, bit for bit
            assert a.transition(before, action) == (info["cell"], r, terminated, collided)
        if terminated or truncated:
            a.reset()
            b.reset()
    assert a.np_random.bit_generator.state == b.np_random.bit_generator.state  # same draws


@pytest.mark.parametrize(
    "changes",
    [
        {"observation": "paper", "sensing": "flags"},
        {"observation": "paper", "sensing": "window", "angle": "heading"},
        {"observation": "coords", "sensing": "flags", "moving_obstacles": 3},
    ],
    ids=["goal-flags", "heading-window", "moving"],
)
def test_an_observation_remembered_per_cell_is_a_new_array_of_the_same_bits(changes):
    env = GridWorld(load_map("20x20-1"), **changes)
    rng = np.random.default_rng(1)
    obs, _ = env.reset(seed=0)
    for _ in range(600):
        obs[...] = -7.0  # a caller writing into an observation changes no later one
        obs, _, terminated, truncated, _ = env.step(int(rng.integers(env.n_actions)))
        # the observation made from scratch: the cell, the heading, the current obstacles
        np.testing.assert_array_equal(obs, env._make_observation(env.cell, None))
        if terminated or truncated:
            obs, _ = env.reset()
