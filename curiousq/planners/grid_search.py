"""Shortest paths on the grid: A*, Dijkstra and breadth-first search.

The graph is the grid of a :class:`curiousq.envs.GridMap`: a node per free cell
``(row, col)``, an edge per legal move of :mod:`curiousq.envs.moves`. An
orthogonal move (N, E, S, W) costs 1. With 8-connectivity a diagonal move
costs sqrt 2 and obeys the corner rule: from ``(r, c)`` to ``(r + dr, c + dc)``
both cells it passes between, ``(r + dr, c)`` and ``(r, c + dc)``, must be
free, so it never cuts an obstacle's corner.

A* expands cells in order of

    f(n) = g(n) + h(n),

``g`` the cost of the best path found so far from the start and ``h`` an
admissible, consistent estimate of the cost to the goal. Dijkstra is A* with
``h = 0``; breadth-first search counts moves instead of length. A* and
Dijkstra return a shortest path of the motion model: no planner that moves in
the same model can be shorter.

The search::

    open set  = priority queue of (f, h, cell), holding the start
    while the open set is not empty:
        pop the entry of smallest (f, h, cell)
        skip it if the cell is closed already; else close it
        if the cell is the goal: follow came_from back to the start
        for each neighbour (a legal move):
            if g[cell] + cost < g[neighbour]:
                g[neighbour] = g[cell] + cost, came_from[neighbour] = cell
                push (g[neighbour] + h(neighbour), h(neighbour), neighbour)

Ties are broken deterministically: among equal ``f`` the cell nearer the goal
(smaller ``h``) first, then the smaller ``(row, col)``. Neighbours come in
action order N, E, S, W, NE, SE, SW, NW.

Shapes: ``SearchResult.path`` is a list of ``(row, col)``,
``SearchResult.order`` an int array of shape ``(expanded, 2)``. An unreachable
goal ends the search when the open set is empty (``found=False``, empty path,
``length = inf``); a start or goal on an obstacle raises ``ValueError``.
"""

from __future__ import annotations

import heapq
import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from curiousq.envs import Cell, GridMap, moves, path_length
from curiousq.envs.moves import SQRT2
from curiousq.validate import is_int, one_of

HEURISTICS = ("auto", "zero", "manhattan", "octile", "euclidean")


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


def check_endpoints(
    grid_map: GridMap, start: Sequence[int] | None = None, goal: Sequence[int] | None = None
) -> tuple[Cell, Cell]:
    """The start and goal of a search: the map's own, or the cells given instead.

    Every planner that takes ``start=`` and ``goal=`` checks them here.

    Raises
    ------
    TypeError
        ``grid_map`` is not a GridMap, or a cell is not a pair of ints (floats
        and bools refused).
    ValueError
        A cell is off the map or on an obstacle.

    Examples
    --------
    >>> from curiousq.envs import GridMap
    >>> m = GridMap.from_text("S.\\n#G\\n")
    >>> check_endpoints(m), check_endpoints(m, goal=(0, 1))
    (((0, 0), (1, 1)), ((0, 0), (0, 1)))
    """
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


def heuristic_distance(cell: Cell, goal: Cell, kind: str) -> float:
    """The estimate ``h`` of the cost from ``cell`` to ``goal``: a lower bound.

    With ``dr = |row - goal row|`` and ``dc = |col - goal col|``: ``"manhattan"``
    ``dr + dc`` and ``"octile"`` ``max(dr, dc) + (sqrt 2 - 1) min(dr, dc)`` are
    the obstacle-free distances of the 4- and the 8-connected model,
    ``"euclidean"`` is the straight line ``hypot(dr, dc)``, ``"zero"`` is 0.

    Examples
    --------
    >>> heuristic_distance((0, 0), (3, 4), "manhattan")
    7.0
    >>> round(heuristic_distance((0, 0), (3, 4), "octile"), 4)  # 3 diagonal steps, 1 straight
    5.2426

    Raises
    ------
    ValueError
        Another ``kind`` (``astar`` resolves ``"auto"`` before calling this).
    """
    dr, dc = abs(cell[0] - goal[0]), abs(cell[1] - goal[1])
    if kind == "zero":
        return 0.0
    if kind == "manhattan":
        return float(dr + dc)
    if kind == "octile":
        return max(dr, dc) + (SQRT2 - 1.0) * min(dr, dc)
    if kind == "euclidean":
        # NumPy's hypot, not math.hypot: the two differ in the last bit for
        # some (dr, dc), and results computed with this one are stored.
        return float(np.hypot(dr, dc))
    raise ValueError(f"kind must be 'zero', 'manhattan', 'octile' or 'euclidean', got {kind!r}")


def grid_neighbours(
    free: list[list[bool]], cell: Cell, connectivity: int
) -> list[tuple[Cell, float]]:
    """The cells one legal move from ``cell``, with the moves' costs, in action order.

    ``free[r][c]`` is True for a free cell: ``(~obstacles).tolist()`` (a list
    of lists is faster to index than an array). The rule is that of
    :func:`curiousq.envs.can_move`: the target is on the map and free, and a
    diagonal move also needs both cells it passes between free.

    Examples
    --------
    >>> free = [[True, False], [True, True]]  # (0, 1) is an obstacle
    >>> grid_neighbours(free, (0, 0), 8)  # E is blocked, SE would cut its corner
    [((1, 0), 1.0)]
    """
    r, c = cell
    rows, cols = len(free), len(free[0])
    out = []
    for dr, dc in moves(connectivity):
        nr, nc = r + dr, c + dc
        if 0 <= nr < rows and 0 <= nc < cols and free[nr][nc]:  # on the map and free
            if not (dr and dc):
                out.append(((nr, nc), 1.0))
            elif free[nr][c] and free[r][nc]:  # the corner rule
                out.append(((nr, nc), SQRT2))
    return out


def reconstruct_path(came_from: dict[Cell, Cell], start: Cell, goal: Cell) -> list[Cell]:
    """Follow ``came_from`` (cell -> the cell it was reached from) back from ``goal`` to ``start``.

    >>> reconstruct_path({(0, 1): (0, 0), (1, 1): (0, 1)}, (0, 0), (1, 1))
    [(0, 0), (0, 1), (1, 1)]
    """
    path = [goal]
    while path[-1] != start:
        path.append(came_from[path[-1]])
    return path[::-1]


def _result(method: str, order: list[Cell], path: list[Cell] | None) -> SearchResult:
    """The SearchResult of a search that expanded ``order``; ``path=None``: not found."""
    order_cells = np.array(order, dtype=np.int64).reshape(-1, 2)
    if path is None:
        return SearchResult(False, [], math.inf, len(order), order_cells, method)
    return SearchResult(True, path, path_length(path), len(order), order_cells, method)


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
        See :func:`heuristic_distance`.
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
    one_of(heuristic, "heuristic", HEURISTICS)
    if heuristic == "manhattan" and connectivity == 8:
        raise ValueError("heuristic 'manhattan' is not admissible for 8-connectivity")
    if heuristic == "auto":
        heuristic = "manhattan" if connectivity == 4 else "octile"
    start, goal = check_endpoints(grid_map, start, goal)
    method = f"{'dijkstra' if heuristic == 'zero' else 'astar'}-{connectivity}"
    free = (~grid_map.obstacles).tolist()

    g = {start: 0.0}  # cost of the best path found so far
    came_from: dict[Cell, Cell] = {}  # cell -> the cell before it on that path
    closed: set[Cell] = set()  # expanded cells: their g is final
    order: list[Cell] = []  # the closed cells in order of expansion
    h_start = heuristic_distance(start, goal, heuristic)
    open_set = [(h_start, h_start, start)]  # a heap of (f, h, cell)
    while open_set:
        _, _, cell = heapq.heappop(open_set)
        if cell in closed:  # a stale entry: the cell was reached more cheaply later
            continue
        closed.add(cell)
        order.append(cell)
        if cell == goal:
            return _result(method, order, reconstruct_path(came_from, start, goal))
        for nxt, cost in grid_neighbours(free, cell, connectivity):
            g_nxt = g[cell] + cost
            # With a consistent heuristic a closed cell already has its optimal g,
            # so this test also keeps closed cells closed.
            if g_nxt < g.get(nxt, math.inf):
                g[nxt] = g_nxt
                came_from[nxt] = cell
                h_nxt = heuristic_distance(nxt, goal, heuristic)
                heapq.heappush(open_set, (g_nxt + h_nxt, h_nxt, nxt))
    return _result(method, order, None)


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
    :func:`curiousq.envs.neighbours` (the rule of :func:`curiousq.envs.can_move`).

    Examples
    --------
    >>> from curiousq.envs import GridMap
    >>> m = GridMap.from_text("S..\\n.#.\\n..G\\n")
    >>> bfs(m, 4).length
    4.0
    """
    moves(connectivity)  # validates
    start, goal = check_endpoints(grid_map, start, goal)
    method = f"bfs-{connectivity}"
    free = (~grid_map.obstacles).tolist()
    came_from: dict[Cell, Cell] = {}
    seen = {start}  # cells put in the queue once: their move count is final
    queue = deque([start])  # first in, first out
    order: list[Cell] = []
    while queue:
        cell = queue.popleft()
        order.append(cell)
        if cell == goal:
            return _result(method, order, reconstruct_path(came_from, start, goal))
        for nxt, _ in grid_neighbours(free, cell, connectivity):
            if nxt not in seen:
                seen.add(nxt)
                came_from[nxt] = cell
                queue.append(nxt)
    return _result(method, order, None)
