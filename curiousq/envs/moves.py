"""The motion models on a grid: 4- and 8-connected moves, and reachability.

Every part of curiousq that moves on a grid (the environment, A*, Dijkstra,
value iteration, breadth-first search) uses these definitions, so that "a move"
means the same thing everywhere.

Conventions
-----------
Cells are addressed ``(row, col)``; row 0 is the northern edge, so moving north
decreases the row. The moves are numbered as actions::

    0 N (-1, 0)   1 E (0, +1)   2 S (+1, 0)   3 W (0, -1)
    4 NE (-1, +1) 5 SE (+1, +1) 6 SW (+1, -1) 7 NW (-1, -1)

An orthogonal move costs 1, a diagonal move costs sqrt(2).

Corner rule (8-connectivity): a diagonal move from ``(r, c)`` to
``(r + dr, c + dc)`` is allowed only when both cells it passes between,
``(r + dr, c)`` and ``(r, c + dc)``, are free. So a diagonal move never cuts an
obstacle's corner and never squeezes between two diagonally touching obstacles.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

MOVES_4: tuple[tuple[int, int], ...] = ((-1, 0), (0, 1), (1, 0), (0, -1))
MOVES_8: tuple[tuple[int, int], ...] = (*MOVES_4, (-1, 1), (1, 1), (1, -1), (-1, -1))
MOVE_NAMES: tuple[str, ...] = ("N", "E", "S", "W", "NE", "SE", "SW", "NW")
SQRT2 = math.sqrt(2.0)


def moves(connectivity: int) -> tuple[tuple[int, int], ...]:
    """Return the ``(d_row, d_col)`` offsets of a motion model, in action order.

    Parameters
    ----------
    connectivity : {4, 8}
        4 = N, E, S, W; 8 adds NE, SE, SW, NW.
    """
    if connectivity == 4:
        return MOVES_4
    if connectivity == 8:
        return MOVES_8
    raise ValueError(f"connectivity must be 4 or 8, got {connectivity!r}")


def move_cost(move: tuple[int, int]) -> float:
    """Length of one move: 1 for an orthogonal move, sqrt(2) for a diagonal one."""
    return SQRT2 if move[0] != 0 and move[1] != 0 else 1.0


def in_bounds(shape: tuple[int, int], cell: tuple[int, int]) -> bool:
    """True when ``cell`` lies on a grid of the given ``(rows, cols)`` shape."""
    return 0 <= cell[0] < shape[0] and 0 <= cell[1] < shape[1]


def can_move(obstacles: np.ndarray, cell: tuple[int, int], move: tuple[int, int]) -> bool:
    """Whether ``move`` from ``cell`` is legal on the boolean ``obstacles`` grid.

    Legal means: the target is on the map and free and, for a diagonal move,
    both orthogonal cells it passes between are free (the corner rule in the
    module docstring).
    """
    r, c = cell[0] + move[0], cell[1] + move[1]
    if not in_bounds(obstacles.shape, (r, c)) or obstacles[r, c]:
        return False
    if move[0] != 0 and move[1] != 0:
        return not (obstacles[cell[0] + move[0], cell[1]] or obstacles[cell[0], cell[1] + move[1]])
    return True


def neighbours(
    obstacles: np.ndarray, cell: tuple[int, int], connectivity: int = 4
) -> Iterator[tuple[tuple[int, int], float]]:
    """Yield ``(next_cell, cost)`` for every legal move from ``cell``, in action order."""
    for move in moves(connectivity):
        if can_move(obstacles, cell, move):
            yield (cell[0] + move[0], cell[1] + move[1]), move_cost(move)


def reachable_mask(
    obstacles: np.ndarray, source: tuple[int, int], connectivity: int = 4
) -> np.ndarray:
    """Boolean array of the cells reachable from ``source`` (breadth-first search).

    Reachability is symmetric for both motion models, so this is also the set
    of cells from which ``source`` can be reached.
    """
    return bfs_steps(obstacles, source, connectivity) >= 0


def obstacle_grid(obstacles: object) -> np.ndarray:
    """``obstacles`` as a 2-D boolean array (True = obstacle); 0/1 integers are accepted.

    Raises ``TypeError`` for another dtype and ``ValueError`` for another
    number of dimensions or integers other than 0 and 1, naming what was given.
    """
    grid = np.asarray(obstacles)
    if grid.ndim != 2:
        raise ValueError(f"obstacles must be a 2-D grid, got an array of shape {grid.shape}")
    if grid.dtype == bool:
        return grid
    if grid.dtype.kind in "iu":
        if grid.size and not np.isin(grid, (0, 1)).all():
            raise ValueError(
                "obstacles must be boolean (True = obstacle) or 0/1 integers, got integers "
                f"from {grid.min()} to {grid.max()}"
            )
        return grid.astype(bool)
    raise TypeError(f"obstacles must be a boolean grid (True = obstacle), got dtype {grid.dtype}")


def bfs_steps(obstacles: np.ndarray, source: tuple[int, int], connectivity: int = 4) -> np.ndarray:
    """Number of moves from ``source`` to every cell (-1 where unreachable).

    ``obstacles`` is a 2-D boolean grid (0/1 integers are accepted: :func:`obstacle_grid`).

    With 4-connectivity this is also the shortest path length; with 8 it counts
    moves, not length (use Dijkstra for length).

    Breadth-first search one layer at a time, each layer as array operations
    on flat cell indices (no Python loop over cells, so a map of 10^8 cells
    takes seconds): the cells at distance ``k + 1`` are the legal moves
    (:func:`can_move`) out of the cells at distance ``k`` not reached before.
    """
    obstacles = obstacle_grid(obstacles)
    rows, cols = obstacles.shape
    if not (0 <= source[0] < rows and 0 <= source[1] < cols):
        raise ValueError(f"source {tuple(source)} is outside the map of shape {(rows, cols)}")
    width = cols + 2  # a frame of obstacles around the map: no bounds checks needed
    free = np.zeros((rows + 2, width), dtype=bool)
    free[1:-1, 1:-1] = ~obstacles
    free = free.ravel()
    steps = np.full(free.shape, -1, dtype=np.int64)
    start = (source[0] + 1) * width + source[1] + 1
    if free[start]:
        steps[start] = 0
        frontier = np.array([start], dtype=np.int64)
        k = 0
        while frontier.size:
            k += 1
            found = []
            for dr, dc in moves(connectivity):
                nxt = frontier + (dr * width + dc)
                ok = free[nxt] & (steps[nxt] < 0)
                if dr and dc:  # the corner rule: both cells passed between are free
                    ok &= free[frontier + dr * width] & free[frontier + dc]
                nxt = nxt[ok]  # distinct cells (one offset from distinct cells)
                steps[nxt] = k  # marked now, so the next moves do not find them again
                found.append(nxt)
            frontier = np.concatenate(found)
    return steps.reshape(rows + 2, width)[1:-1, 1:-1].copy()


def bfs_path(
    obstacles: np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    connectivity: int = 4,
) -> list[tuple[int, int]] | None:
    """One path with the fewest moves from ``start`` to ``goal``, or ``None``.

    Walks from ``start`` down the breadth-first distances to ``goal``, taking
    at each cell the first neighbour in action order that is one move
    closer, so the result is deterministic. With 4-connectivity it is a
    shortest path (length = number of moves); with 8 it has the fewest moves,
    which need not be the shortest length (use Dijkstra for that).

    Examples
    --------
    >>> grid = np.array([[False, True], [False, False]])
    >>> bfs_path(grid, (0, 0), (1, 1))
    [(0, 0), (1, 0), (1, 1)]
    >>> bfs_path(np.array([[0, 1], [0, 0]]), (0, 0), (1, 1))  # 0/1 integers: the same
    [(0, 0), (1, 0), (1, 1)]
    """
    obstacles = obstacle_grid(obstacles)
    if not in_bounds(obstacles.shape, start):
        raise ValueError(f"start {tuple(start)} is outside the map of shape {obstacles.shape}")
    steps = bfs_steps(obstacles, goal, connectivity)
    if steps[start] < 0:
        return None
    path = [(int(start[0]), int(start[1]))]
    while steps[path[-1]] > 0:
        here = path[-1]
        path.append(
            next(
                n
                for n, _ in neighbours(obstacles, here, connectivity)
                if steps[n] == steps[here] - 1
            )
        )
    return path
