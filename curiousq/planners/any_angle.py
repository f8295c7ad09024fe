"""The exact any-angle optimum: the shortest Euclidean path among square obstacles.

A robot that may drive in any direction (a polyline in continuous
coordinates) from the centre of the start cell to the centre of the goal cell,
never losing line of sight (:func:`curiousq.planners.geometry.line_of_sight`),
is shortest along a taut string. A taut string bends only at *convex corners*
of the obstacles: grid vertices where exactly one of the four cells around
them is blocked (off the map counts as blocked). Vertices with two diagonal
obstacles are pinches the path may not pass through; at vertices with two
adjacent, three or four obstacles a taut string cannot bend.

So the shortest path is a shortest path in the *visibility graph* whose
nodes are the start centre, the goal centre and the convex corners, with an
edge between every two nodes that see each other, of Euclidean length. It is
found here with A* (the straight-line distance to the goal is an admissible,
consistent heuristic, so the result is the same as Dijkstra's).

Two exact prunings keep 30x30 maps fast:

- An edge into a convex corner ``v`` is useful only when its line is
  *tangent* at ``v``: it does not pass into the blocked cell's quadrant. For a
  direction ``(dr, dc)`` and the blocked quadrant's signs ``(sr, sc)`` (the
  blocked cell lies at ``v + (sr, sc) / 2``) that is ``dr dc sr sc <= 0``. A
  taut path's bends satisfy it on both sides, so no shortest path is lost.
- Line of sight is tested only for edges that would improve a node's cost
  and keep ``g + h`` within an upper bound (the length of the smoothed
  8-connected A* path, itself a valid polyline), from each node once, when it
  is expanded, in one batched call.

Because every 4-connected path, every 8-connected path that obeys the corner
rule and every smoothed path is a polyline with line of sight, this length is
a lower bound for all of them, and for every planner and agent in curiousq.
"""

from __future__ import annotations

import heapq
import itertools
import math

import numpy as np

from curiousq.envs import GridMap, path_length
from curiousq.planners.geometry import line_of_sight_many
from curiousq.planners.grid_search import SearchResult, astar, check_endpoints
from curiousq.planners.smoothing import smooth


def convex_corners(obstacles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Grid vertices with exactly one blocked cell among the four around them.

    Parameters
    ----------
    obstacles : ndarray of bool, shape (rows, cols)

    Returns
    -------
    points : ndarray of int, shape (n, 2)
        Vertices ``(row, col)``, row by row. Vertices on the map's border never
        qualify (two of their four cells are off the map).
    quadrant : ndarray of int, shape (n, 2)
        ``(sr, sc)`` in {-1, +1}: the blocked cell is the one at
        ``(row + (sr - 1) / 2, col + (sc - 1) / 2)``.

    Examples
    --------
    >>> obstacles = np.zeros((3, 3), dtype=bool)
    >>> obstacles[1, 1] = True
    >>> convex_corners(obstacles)[0].tolist()
    [[1, 1], [1, 2], [2, 1], [2, 2]]
    """
    # The four cells around interior vertex (i, j), i = 1..rows-1, j = 1..cols-1.
    nw, ne = obstacles[:-1, :-1], obstacles[:-1, 1:]
    sw, se = obstacles[1:, :-1], obstacles[1:, 1:]
    one = (nw.astype(int) + ne + sw + se) == 1
    i, j = np.nonzero(one)
    sr = np.where(sw[i, j] | se[i, j], 1, -1)
    sc = np.where(ne[i, j] | se[i, j], 1, -1)
    return np.stack([i + 1, j + 1], axis=1), np.stack([sr, sc], axis=1)


def any_angle_shortest(grid_map: GridMap) -> SearchResult:
    """The exact Euclidean shortest path from the start centre to the goal centre.

    Parameters
    ----------
    grid_map : GridMap

    Returns
    -------
    SearchResult
        ``path`` is a list of continuous ``(row, col)`` points: the start
        centre, the convex corners it bends at, the goal centre (just the two
        centres when they see each other). ``expanded`` and ``order`` refer to
        the visibility-graph nodes. ``found=False``, ``length = inf`` when the
        goal cannot be reached.

    Examples
    --------
    >>> from curiousq.envs import GridMap
    >>> m = GridMap.from_text("S..\\n.#.\\n..G\\n")
    >>> r = any_angle_shortest(m)
    >>> r.path
    [(0.5, 0.5), (1.0, 2.0), (2.5, 2.5)]
    >>> round(r.length, 4)  # 2 * sqrt(0.5**2 + 1.5**2)
    3.1623
    """
    start, goal = check_endpoints(grid_map)
    obstacles = grid_map.obstacles
    # An upper bound: the smoothed 8-connected A* path is a valid polyline. No
    # node whose f = g + h exceeds it can be on a shortest path. (If A* finds
    # nothing, nothing can: every region the polyline can cross, 4-connected
    # moves can cross too.)
    grid_path = astar(grid_map, 8)
    if not grid_path.found:
        return SearchResult(False, [], math.inf, 0, np.zeros((0, 2)), "any-angle")
    bound = path_length(smooth(grid_path.path, grid_map)) * (1 + 1e-12) + 1e-9
    corners, quadrant = convex_corners(obstacles)
    # Node 0 = start centre, 1 = goal centre, then the corners.
    pts = np.concatenate(
        [np.array([start, goal], dtype=float) + 0.5, corners.astype(float)], axis=0
    )
    # sr * sc of each corner (0 for start and goal: no tangency condition).
    sign = np.concatenate([[0, 0], quadrant[:, 0] * quadrant[:, 1]])
    n = len(pts)
    h = np.hypot(pts[:, 0] - pts[1, 0], pts[:, 1] - pts[1, 1])
    g = np.full(n, np.inf)
    g[0] = 0.0
    parent = np.full(n, -1)
    closed = np.zeros(n, dtype=bool)
    heap = [(h[0], 0)]
    order = []
    while heap:
        _, u = heapq.heappop(heap)
        if closed[u]:
            continue
        closed[u] = True
        order.append(u)
        if u == 1:
            break
        d = pts - pts[u]
        dist = np.hypot(d[:, 0], d[:, 1])
        slope = np.sign(d[:, 0] * d[:, 1])
        tangent = (slope * sign[u] <= 0) & (slope * sign <= 0)
        improves = (g[u] + dist < g) & (g[u] + dist + h <= bound)
        cand = np.flatnonzero(~closed & tangent & improves)
        if len(cand) == 0:
            continue
        seen = cand[line_of_sight_many(obstacles, pts[u], pts[cand])]
        for v in seen.tolist():
            gv = g[u] + dist[v]
            if gv < g[v]:
                g[v] = gv
                parent[v] = u
                heapq.heappush(heap, (gv + h[v], v))
    order_pts = pts[np.array(order, dtype=np.int64)]
    if not closed[1]:
        return SearchResult(False, [], math.inf, len(order), order_pts, "any-angle")
    chain = [1]
    while chain[-1] != 0:
        chain.append(int(parent[chain[-1]]))
    path = _drop_straight_bends([(float(pts[v, 0]), float(pts[v, 1])) for v in reversed(chain)])
    return SearchResult(True, path, path_length(path), len(order), order_pts, "any-angle")


def _drop_straight_bends(path: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Remove points where the path goes straight on (a corner it only grazes).

    Such a point ties with the straight edge up to rounding; the coordinates
    are multiples of 1/2, so the cross product test is exact.
    """
    out = [path[0]]
    for here, nxt in itertools.pairwise(path[1:]):
        prev = out[-1]
        d1 = (here[0] - prev[0], here[1] - prev[1])
        d2 = (nxt[0] - here[0], nxt[1] - here[1])
        if d1[0] * d2[1] - d1[1] * d2[0] != 0 or d1[0] * d2[0] + d1[1] * d2[1] < 0:
            out.append(here)
    out.append(path[-1])
    return out
