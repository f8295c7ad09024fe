"""A*, Dijkstra and BFS: equal lengths on many maps, legal paths, unreachable goals, bad input."""

from __future__ import annotations

import hashlib
import itertools
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from planner_helpers import grid_map_from_seed, grid_maps

from curiousq.envs import (
    GridMap,
    bfs_steps,
    can_move,
    list_maps,
    load_map,
    moves,
    neighbours,
    path_length,
)
from curiousq.planners import astar, bfs, dijkstra, legal_moves
from curiousq.planners.grid_search import check_endpoints, grid_neighbours, heuristic_distance


def assert_legal(grid_map: GridMap, path, connectivity: int) -> None:
    assert path[0] == grid_map.start and path[-1] == grid_map.goal
    for a, b in itertools.pairwise(path):
        move = (b[0] - a[0], b[1] - a[1])
        assert move in moves(connectivity)
        assert can_move(grid_map.obstacles, a, move)  # incl. the corner rule
        if move[0] and move[1]:  # explicitly: never cuts a corner
            assert not grid_map.obstacles[a[0] + move[0], a[1]]
            assert not grid_map.obstacles[a[0], a[1] + move[1]]


@settings(max_examples=150, deadline=None)
@given(grid_maps())
def test_lengths_agree_on_random_maps(m):
    a4, d4, b4 = astar(m, 4), dijkstra(m, 4), bfs(m, 4)
    a8, d8 = astar(m, 8), dijkstra(m, 8)
    steps = bfs_steps(m.obstacles, m.start, 4)[m.goal]
    assert a4.found == d4.found == b4.found == a8.found == d8.found == (steps >= 0)
    if not a4.found:
        for r in (a4, d4, b4, a8, d8):
            assert r.path == [] and r.length == math.inf
        return
    assert a4.length == d4.length == b4.length == steps
    assert math.isclose(a8.length, d8.length, rel_tol=1e-12)
    assert a8.length <= a4.length + 1e-9
    for r, conn in ((a4, 4), (d4, 4), (b4, 4), (a8, 8), (d8, 8)):
        assert_legal(m, r.path, conn)
        assert math.isclose(r.length, path_length(r.path), rel_tol=1e-12)
        assert r.order[0].tolist() == list(m.start) and r.order[-1].tolist() == list(m.goal)
        assert r.expanded == len(r.order) == len({tuple(c) for c in r.order.tolist()})
    # a consistent heuristic never makes A* expand more than uniform-cost search
    # (up to ties at the goal's cost)
    assert a4.expanded <= d4.expanded
    assert a8.expanded <= d8.expanded


@pytest.mark.parametrize("name", ["20x20-1", "25x25-2", "30x30-3", "25x25-moving-4"])
def test_shipped_maps(name):
    m = load_map(name)
    a4, a8 = astar(m, 4), astar(m, 8)
    assert a4.length == dijkstra(m, 4).length == bfs(m, 4).length
    assert math.isclose(a8.length, dijkstra(m, 8).length, rel_tol=1e-12)
    assert_legal(m, a4.path, 4)
    assert_legal(m, a8.path, 8)


@pytest.mark.parametrize("connectivity", [4, 8])
@pytest.mark.parametrize("seed", range(4))
def test_legal_moves_equals_can_move_everywhere(connectivity, seed):
    m = grid_map_from_seed(seed, 7, 9, 0.4)
    table = legal_moves(m.obstacles, connectivity)
    assert table.shape == (connectivity, 7, 9)
    for k, move in enumerate(moves(connectivity)):
        for r in range(7):
            for c in range(9):
                assert table[k, r, c] == can_move(m.obstacles, (r, c), move)


@pytest.mark.parametrize("connectivity", [4, 8])
@pytest.mark.parametrize("seed", range(4))
def test_grid_neighbours_equal_the_motion_model_everywhere(connectivity, seed):
    m = grid_map_from_seed(seed, 7, 9, 0.4)
    free = (~m.obstacles).tolist()
    for r in range(7):
        for c in range(9):
            expected = list(neighbours(m.obstacles, (r, c), connectivity))
            assert grid_neighbours(free, (r, c), connectivity) == expected


def test_heuristics_are_the_documented_distances():
    rows, cols = np.indices((40, 50))
    dr, dc = np.abs(rows - 17).astype(float), np.abs(cols - 31).astype(float)
    expected = {
        "zero": np.zeros((40, 50)),
        "manhattan": dr + dc,
        "octile": np.maximum(dr, dc) + (math.sqrt(2.0) - 1.0) * np.minimum(dr, dc),
        "euclidean": np.hypot(dr, dc),
    }
    for kind, table in expected.items():
        got = [[heuristic_distance((r, c), (17, 31), kind) for c in range(50)] for r in range(40)]
        assert got == table.tolist(), kind  # bit for bit
    with pytest.raises(ValueError, match="kind"):
        heuristic_distance((0, 0), (1, 1), "auto")


def test_results_on_the_shipped_maps_are_pinned():
    """Paths, lengths (bits), expansion counts and order of the 96 searches on the shipped maps.

    Stored results depend on them, the tie-breaking included; the digest was
    computed with the earlier (flat-index, byte-table) implementation.
    """
    digest = hashlib.sha256()
    for name in list_maps():
        m = load_map(name)
        for conn in (4, 8):
            for r in (astar(m, conn), dijkstra(m, conn), bfs(m, conn)):
                record = [r.method, r.path, r.length.hex(), r.expanded, r.order.tolist()]
                digest.update(json.dumps(record).encode())
    assert digest.hexdigest()[:16] == "2a687205e6d25437"


def test_check_endpoints():
    m = GridMap.from_text("S.\n#G\n")
    assert check_endpoints(m) == ((0, 0), (1, 1))
    assert check_endpoints(m, start=(np.int64(0), 1), goal=(0, 0)) == ((0, 1), (0, 0))
    with pytest.raises(ValueError, match=r"goal \(1, 0\) is on an obstacle"):
        check_endpoints(m, goal=(1, 0))
    with pytest.raises(TypeError, match=r"start must be a \(row, col\) pair of ints"):
        check_endpoints(m, start=(0, 1.0))


def test_unreachable_goal_is_a_result_not_a_loop():
    m = GridMap.from_text("S.#.\n..#G\n")
    for r in (astar(m, 4), dijkstra(m, 8), bfs(m, 4)):
        assert not r.found and r.path == [] and r.length == math.inf
        assert r.expanded == 4  # exactly the start's component was searched


def test_tie_breaking_is_deterministic_and_as_documented():
    m = GridMap(np.zeros((3, 3), dtype=bool), (0, 0), (2, 2))
    r = astar(m, 4)
    # (f, h, index): east (index 1) before south (index 3), then nearer the goal
    assert r.path == [(0, 0), (0, 1), (0, 2), (1, 2), (2, 2)]
    assert r.expanded == 5
    assert astar(m, 4).order.tolist() == r.order.tolist()
    # BFS and Dijkstra spread in rings, neighbours in action order N, E, S, W
    assert bfs(m, 4).order.tolist()[:3] == [[0, 0], [0, 1], [1, 0]]
    assert dijkstra(m, 4).expanded == 9


def test_eight_connected_respects_the_corner_rule():
    m = GridMap.from_text("S#\n.G\n")
    # the diagonal (0,0) -> (1,1) would cut the corner of (0,1)
    assert astar(m, 8).path == [(0, 0), (1, 0), (1, 1)]
    # two diagonal obstacles: no squeezing between them either
    m = GridMap.from_text("S#\n#G\n")
    assert not astar(m, 8).found


def test_heuristics_and_overrides():
    m = load_map("20x20-1")
    base = astar(m, 8).length
    for h in ("zero", "octile", "euclidean"):
        assert math.isclose(astar(m, 8, heuristic=h).length, base, rel_tol=1e-12)
    assert astar(m, 4, heuristic="euclidean").length == astar(m, 4).length
    goal = m.free_cells()[len(m.free_cells()) // 2]
    r = astar(m, 4, goal=goal)
    assert r.path[-1] == goal and r.length == bfs_steps(m.obstacles, m.start, 4)[goal]


def test_bad_inputs():
    m = GridMap.from_text("S#\n.G\n")
    with pytest.raises(ValueError, match="connectivity"):
        astar(m, 6)
    with pytest.raises(ValueError, match="heuristic"):
        astar(m, 4, heuristic="chebyshev")
    with pytest.raises(ValueError, match="not admissible"):
        astar(m, 8, heuristic="manhattan")
    with pytest.raises(ValueError, match=r"start .* is on an obstacle"):
        astar(m, 4, start=(0, 1))
    with pytest.raises(ValueError, match=r"goal .* is on an obstacle"):
        dijkstra(m, 4, goal=(0, 1))
    with pytest.raises(ValueError, match=r"goal .* is on an obstacle"):
        bfs(m, 4, goal=(0, 1))
    with pytest.raises(ValueError, match="outside the map"):
        bfs(m, 4, start=(5, 0))
    with pytest.raises(TypeError, match="start must be"):
        astar(m, 4, start="a")
    with pytest.raises(TypeError, match="GridMap"):
        astar(m.obstacles, 4)
    with pytest.raises(TypeError, match="bool"):
        legal_moves(np.zeros((2, 2)), 4)
