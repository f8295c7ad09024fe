"""Shortest paths on the grid: A*, Dijkstra and breadth-first search.

All three search the graph of :mod:`curiousq.envs.moves`: 4-connected moves
cost 1; with 8-connectivity diagonal moves cost sqrt 2 and obey the corner rule
(a diagonal move needs both orthogonal cells it passes between free, so it
never cuts an obstacle's corner or squeezes between two diagonal obstacles).
A* and Dijkstra return a shortest path for that motion model; no planner that
moves in the same model can be shorter.

How the search is organised
---------------------------
Cells are numbered ``row * cols + col``. Before the search, the legal moves of
every cell are computed at once with NumPy (:func:`legal_moves`, tested cell by
cell against :func:`curiousq.envs.can_move`), and the heuristic of every cell
too; the loop itself then touches only Python lists. That is what makes it
faster than a generic graph library (``benchmarks/bench_planners.py``).

Tie-breaking (deterministic): the open list is a binary heap ordered by
``(f, h, index)`` with ``f = g + h``: among equal ``f`` the node nearer the
goal first, then the smaller cell index ``row * cols + col``. Breadth-first
search visits neighbours in action order N, E, S, W, NE, SE, SW, NW.

Unreachable goal: the search stops when the open list is empty and returns a
result with ``found=False``, an empty path and ``length = inf``; it never
loops. A start or goal on an obstacle raises ``ValueError``.
"""

from __future__ import annotations

import heapq
import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from curiousq.envs import GridMap, move_cost, moves, path_length
from curiousq.validate import is_int

_HEURISTICS = ("auto", "zero", "manhattan", "octile", "euclidean")


@dataclass(frozen=True)
class SearchResult:
    """What a planner returns.

    Attributes
    ----------
    found : bool
        Whether the goal was reached.
    path : list of tuple
        From start to goal: cells ``(row, col)`` for the grid searches,
        continuous ``(row, col)`` points for the any-angle planners; empty when
        not found.
    length : float
        Euclidean length of ``path`` (``inf`` when not found).
    expanded : int
        Number of nodes taken off the open list and expanded (the goal
        included).
    order : ndarray, shape (expanded, 2)
        The expanded nodes in the order of expansion (cells or points), for
        drawing how the search spreads.
    method : str
        E.g. ``"astar-8"``.
    """

    found: bool
    path: list[tuple]
    length: float
    expanded: int
    order: np.ndarray = field(repr=False)
    method: str = ""


def legal_moves(obstacles: np.ndarray, connectivity: int = 4) -> np.ndarray:
    """Legal-move table of a whole grid, vectorised.

    ``table[m, r, c]`` is ``can_move(obstacles, (r, c), moves(connectivity)[m])``
    for every cell (obstacle cells included): the target is on the map and
    free, and a diagonal move also needs both orthogonal cells it passes
    between free.

    Returns
    -------
    ndarray of bool, shape (len(moves(connectivity)), rows, cols)

    Examples
    --------
    >>> grid = np.array([[False, True], [False, False]])
    >>> legal_moves(grid, 8)[:, 0, 0].tolist()  # from (0, 0): S only (E blocked, SE cuts it)
    [False, False, True, False, False, False, False, False]
    """
    if not (isinstance(obstacles, np.ndarray) and obstacles.dtype == np.bool_):
        raise TypeError("obstacles must be a bool numpy array")
    rows, cols = obstacles.shape
    free = np.pad(~obstacles, 1, constant_values=False)  # off the map is not free

    def free_at(dr: int, dc: int) -> np.ndarray:  # free[r + dr, c + dc] for every (r, c)
        return free[1 + dr : 1 + dr + rows, 1 + dc : 1 + dc + cols]

    table = []
    for dr, dc in moves(connectivity):
        ok = free_at(dr, dc)
        if dr and dc:
            ok = ok & free_at(dr, 0) & free_at(0, dc)
        table.append(ok)
    return np.stack(table)


def _heuristic_array(shape: tuple[int, int], goal: tuple[int, int], kind: str) -> np.ndarray:
    """Heuristic of every cell to ``goal``: an admissible, consistent lower bound."""
    r, c = np.indices(shape)
    dr, dc = np.abs(r - goal[0]).astype(float), np.abs(c - goal[1]).astype(float)
    if kind == "zero":
        return np.zeros(shape)
    if kind == "manhattan":
        return dr + dc
    if kind == "octile":  # diagonal steps first, then straight
        return np.maximum(dr, dc) + (math.sqrt(2.0) - 1.0) * np.minimum(dr, dc)
    return np.hypot(dr, dc)


def _check_endpoints(
    grid_map: GridMap, start: Sequence[int] | None, goal: Sequence[int] | None
) -> tuple[tuple[int, int], tuple[int, int]]:
    if not isinstance(grid_map, GridMap):
        raise TypeError(f"grid_map must be a GridMap, got {type(grid_map).__name__}")
    cells = []
    for name, cell, default in (("start", start, grid_map.start), ("goal", goal, grid_map.goal)):
        cell = default if cell is None else cell
        try:
            r, c = cell  # type: ignore[misc]
        except (TypeError, ValueError):
            raise TypeError(f"{name} must be a (row, col) pair of ints, got {cell!r}") from None
        if not (is_int(r) and is_int(c)):  # 1.5 or True would silently become a cell
            raise TypeError(f"{name} must be a (row, col) pair of ints, got {cell!r}")
        r, c = int(r), int(c)
        if not (0 <= r < grid_map.shape[0] and 0 <= c < grid_map.shape[1]):
            raise ValueError(f"{name} {(r, c)} is outside the map of shape {grid_map.shape}")
        if grid_map.obstacles[r, c]:
            raise ValueError(f"{name} {(r, c)} is on an obstacle")
        cells.append((r, c))
    return cells[0], cells[1]


def _search(
    obstacles: np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    connectivity: int,
    heuristic: str,
    method: str,
) -> SearchResult:
    """A* on flat cell indices (Dijkstra when ``heuristic == "zero"``); start and goal free."""
    rows, cols = obstacles.shape
    s, t = start[0] * cols + start[1], goal[0] * cols + goal[1]
    # One (offset, cost, ok) per move; ok[u] (a bytes object: fast to index)
    # says whether the move is legal from cell u.
    table = legal_moves(obstacles, connectivity).reshape(-1, rows * cols)
    steps = [
        (dr * cols + dc, move_cost((dr, dc)), ok.tobytes())
        for (dr, dc), ok in zip(moves(connectivity), table, strict=True)
    ]
    h = _heuristic_array(obstacles.shape, goal, heuristic).ravel().tolist()
    g = [math.inf] * (rows * cols)
    parent = [-1] * (rows * cols)
    closed = bytearray(rows * cols)
    g[s] = 0.0
    heap = [(h[s], h[s], s)]  # (f, h, cell): ties go to the smaller h, then cell index
    order = []
    pop, push = heapq.heappop, heapq.heappush
    while heap:
        _, _, u = pop(heap)
        if closed[u]:  # a stale entry: u was reached more cheaply before
            continue
        closed[u] = 1
        order.append(u)
        if u == t:
            break
        gu = g[u]
        for offset, cost, ok in steps:
            if ok[u]:
                v = u + offset
                gv = gu + cost
                # With a consistent heuristic a closed cell already has its
                # optimal g, so this test also keeps closed cells closed.
                if gv < g[v]:
                    g[v] = gv
                    parent[v] = u
                    hv = h[v]
                    push(heap, (gv + hv, hv, v))
    return _result(order, parent, s, t, cols, closed[t] == 1, method)


def _result(
    order: list[int], parent: list[int], s: int, t: int, cols: int, found: bool, method: str
) -> SearchResult:
    order_cells = np.array(order, dtype=np.int64)
    order_cells = np.stack([order_cells // cols, order_cells % cols], axis=1)
    if not found:
        return SearchResult(False, [], math.inf, len(order), order_cells, method)
    path = [t]
    while path[-1] != s:
        path.append(parent[path[-1]])
    cells = [divmod(u, cols) for u in reversed(path)]
    return SearchResult(True, cells, path_length(cells), len(order), order_cells, method)


def astar(
    grid_map: GridMap,
    connectivity: int = 4,
    *,
    heuristic: str = "auto",
    start: Sequence[int] | None = None,
    goal: Sequence[int] | None = None,
) -> SearchResult:
    """A* search: a shortest cell path for the 4- or 8-connected motion model.

    Expands nodes in order of ``f(n) = g(n) + h(n)``, ``g`` the cost from the
    start, ``h`` an admissible and consistent estimate of the cost to the goal,
    so each node is expanded at most once and the path returned is optimal.

    Parameters
    ----------
    grid_map : GridMap
    connectivity : {4, 8}
        Motion model (:func:`curiousq.envs.moves`); diagonal moves cost sqrt 2
        and may not cut an obstacle's corner.
    heuristic : {"auto", "zero", "manhattan", "octile", "euclidean"}
        ``"auto"``: Manhattan ``|dr| + |dc|`` for 4-connectivity, octile
        ``max(|dr|, |dc|) + (sqrt 2 - 1) min(|dr|, |dc|)`` for 8 -- the exact
        obstacle-free distances, so the tightest admissible choice.
        ``"zero"`` turns A* into Dijkstra. (Manhattan is not admissible for 8.)
    start, goal : (row, col), optional
        Override the map's start and goal (e.g. for replanning).

    Returns
    -------
    SearchResult
        ``found=False`` (empty path, ``length = inf``) when the goal cannot be
        reached; see the module docstring for the tie-breaking.

    Raises
    ------
    ValueError
        Bad ``connectivity`` or ``heuristic``; start or goal off the map or on
        an obstacle.

    Examples
    --------
    >>> from curiousq.envs import GridMap
    >>> m = GridMap.from_text("S..\\n.#.\\n..G\\n")
    >>> r = astar(m, 4)
    >>> r.length, r.path[0], r.path[-1]
    (4.0, (0, 0), (2, 2))
    >>> round(astar(m, 8).length, 3)  # the corner rule forbids cutting past (1, 1)
    4.0
    """
    moves(connectivity)  # validates
    if heuristic not in _HEURISTICS:
        raise ValueError(f"heuristic must be one of {_HEURISTICS}, got {heuristic!r}")
    if heuristic == "manhattan" and connectivity == 8:
        raise ValueError("heuristic 'manhattan' is not admissible for 8-connectivity")
    if heuristic == "auto":
        heuristic = "manhattan" if connectivity == 4 else "octile"
    s, t = _check_endpoints(grid_map, start, goal)
    name = "dijkstra" if heuristic == "zero" else "astar"
    return _search(grid_map.obstacles, s, t, connectivity, heuristic, f"{name}-{connectivity}")


def dijkstra(
    grid_map: GridMap,
    connectivity: int = 4,
    *,
    start: Sequence[int] | None = None,
    goal: Sequence[int] | None = None,
) -> SearchResult:
    """Dijkstra's algorithm: A* with the zero heuristic (uniform-cost search).

    Expands nodes in order of their cost from the start ``g``; stops when the
    goal is taken off the open list. Same path length as :func:`astar`, more
    expanded nodes.

    Examples
    --------
    >>> from curiousq.envs import GridMap
    >>> m = GridMap.from_text("S..\\n.#.\\n..G\\n")
    >>> dijkstra(m, 4).length
    4.0
    """
    return astar(grid_map, connectivity, heuristic="zero", start=start, goal=goal)


def bfs(
    grid_map: GridMap,
    connectivity: int = 4,
    *,
    start: Sequence[int] | None = None,
    goal: Sequence[int] | None = None,
) -> SearchResult:
    """Breadth-first search: a path with the fewest moves.

    With 4-connectivity every move costs 1, so this is also a shortest path
    (the same length as A* and Dijkstra). With 8-connectivity it minimises the
    number of moves, not the length. The moves are those of
    :func:`legal_moves` (the rule of :func:`curiousq.envs.can_move`).

    Examples
    --------
    >>> from curiousq.envs import GridMap
    >>> m = GridMap.from_text("S..\\n.#.\\n..G\\n")
    >>> bfs(m, 4).length
    4.0
    """
    moves(connectivity)
    s, t = _check_endpoints(grid_map, start, goal)
    obstacles = grid_map.obstacles
    rows, cols = obstacles.shape
    table = legal_moves(obstacles, connectivity).reshape(-1, rows * cols)
    steps = [
        (dr * cols + dc, ok.tobytes())
        for (dr, dc), ok in zip(moves(connectivity), table, strict=True)
    ]
    start_i, goal_i = s[0] * cols + s[1], t[0] * cols + t[1]
    parent = [-1] * (rows * cols)
    seen = bytearray(rows * cols)
    seen[start_i] = 1
    queue = deque([start_i])
    order = []
    while queue:
        u = queue.popleft()
        order.append(u)
        if u == goal_i:
            break
        for offset, ok in steps:
            if ok[u] and not seen[u + offset]:
                seen[u + offset] = 1
                parent[u + offset] = u
                queue.append(u + offset)
    found = bool(order) and order[-1] == goal_i
    return _result(order, parent, start_i, goal_i, cols, found, f"bfs-{connectivity}")
