"""Theta*: A* on the 8-connected grid whose paths may cut across cells.

Basic Theta* (Nash, Daniel, Koenig & Felner, AAAI 2007) runs A* over cell
centres with the 8-connected moves, but when it relaxes a neighbour ``v`` of
the expanded cell ``u`` it first tries to connect ``v`` straight to ``u``'s
parent ``p``::

    if line_of_sight(p, v):  g(v) = g(p) + |p v|,  parent(v) = p   (path 2)
    else:                    g(v) = g(u) + |u v|,  parent(v) = u   (path 1)

(each only when it lowers ``g(v)``). Its paths bend only where line of sight
ends, so they are usually close to, but not always equal to, the any-angle
optimum of :func:`curiousq.planners.any_angle_shortest` (which is exact).
Line of sight is the exact test of :mod:`curiousq.planners.geometry`, called
once per expanded cell for all its neighbours together.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence

import numpy as np

from curiousq.envs import GridMap, moves
from curiousq.planners.geometry import line_of_sight_many
from curiousq.planners.grid_search import SearchResult, check_endpoints, legal_moves


def theta_star(
    grid_map: GridMap,
    *,
    start: Sequence[int] | None = None,
    goal: Sequence[int] | None = None,
) -> SearchResult:
    """Basic Theta* from the start cell's centre to the goal cell's centre.

    Parameters
    ----------
    grid_map : GridMap
    start, goal : (row, col), optional
        Override the map's start and goal.

    Returns
    -------
    SearchResult
        ``path`` is a list of continuous ``(row, col)`` points (cell centres);
        ``found=False`` and ``length = inf`` when the goal is unreachable.

    Examples
    --------
    >>> from curiousq.envs import GridMap
    >>> m = GridMap.from_text("S....\\n.....\\n....G\\n")
    >>> theta_star(m).path  # no obstacle: the straight segment
    [(0.5, 0.5), (2.5, 4.5)]
    """
    s, t = check_endpoints(grid_map, start, goal)
    obstacles = grid_map.obstacles
    rows, cols = obstacles.shape
    offsets = np.array(moves(8))
    table = legal_moves(obstacles, 8)  # (8, rows, cols)
    g = np.full((rows, cols), np.inf)
    parent = np.full((rows, cols, 2), -1, dtype=np.int64)
    closed = np.zeros((rows, cols), dtype=bool)
    g[s] = 0.0
    parent[s] = s
    heap = [(math.dist(s, t), s)]
    order = []
    while heap:
        _, u = heapq.heappop(heap)
        if closed[u]:
            continue
        closed[u] = True
        order.append(u)
        if u == t:
            break
        nbrs = np.array(u) + offsets[table[:, u[0], u[1]]]
        nbrs = nbrs[~closed[nbrs[:, 0], nbrs[:, 1]]]
        if len(nbrs) == 0:
            continue
        p = tuple(parent[u])
        sees_parent = line_of_sight_many(obstacles, np.add(p, 0.5), nbrs + 0.5)
        for (vr, vc), see in zip(nbrs.tolist(), sees_parent.tolist(), strict=True):
            v = (vr, vc)
            via = p if see else u  # path 2 when the parent is visible, else path 1
            gv = g[via] + math.dist(via, v)
            if gv < g[v]:
                g[v] = gv
                parent[v] = via
                heapq.heappush(heap, (gv + math.dist(v, t), v))
    order_cells = np.array(order, dtype=np.int64).reshape(-1, 2)
    if not closed[t]:
        return SearchResult(False, [], math.inf, len(order), order_cells, "theta-star")
    chain = [t]
    while chain[-1] != s:
        chain.append(tuple(int(x) for x in parent[chain[-1]]))
    path = [(r + 0.5, c + 0.5) for r, c in reversed(chain)]
    return SearchResult(True, path, float(g[t]), len(order), order_cells, "theta-star")
