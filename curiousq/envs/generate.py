"""Random obstacle maps with a guaranteed path from start to goal.

The paper (section 4.3) places obstacles "randomly" on 20x20, 25x25 and 30x30
grids and gives neither the density nor the start and goal. :func:`random_map`
draws such maps reproducibly from a seed; the shipped maps
(:mod:`curiousq.envs.shipped`) were made with it by
:mod:`curiousq.envs.make_maps`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from curiousq.envs.gridmap import GridMap
from curiousq.envs.moves import reachable_mask
from curiousq.validate import check_nbytes, finite_number, is_int, positive_int

MAX_CELLS = 10**8
"""The most cells :func:`random_map` draws (10^4 x 10^4): larger is refused before allocating."""

BYTES_PER_CELL = 32
"""Peak memory of :func:`random_map` per cell (measured: about 30 bytes)."""


def _as_size(size: object) -> tuple[int, int]:
    def ok(v: object) -> bool:
        return is_int(v) and v >= 1  # type: ignore[operator]

    if ok(size):
        shape = (int(size), int(size))  # type: ignore[call-overload]
    elif isinstance(size, Sequence) and len(size) == 2 and all(ok(v) for v in size):
        shape = (int(size[0]), int(size[1]))
    else:
        raise TypeError(f"size must be a positive int or a (rows, cols) pair of them, got {size!r}")
    if shape[0] * shape[1] < 2:
        raise ValueError(f"size must hold at least 2 cells (start and goal), got {shape}")
    return shape


def random_map(
    size: int | tuple[int, int],
    obstacle_ratio: float,
    seed: int | np.random.Generator,
    *,
    start: Sequence[int] | None = None,
    goal: Sequence[int] | None = None,
    connectivity: int = 4,
    fill_unreachable: bool = False,
    max_tries: int = 100,
    name: str = "",
) -> GridMap:
    """Draw a random obstacle map on which the goal is reachable from the start.

    Exactly ``round(obstacle_ratio * rows * cols)`` obstacles are placed on
    cells drawn uniformly without replacement from all cells except the start
    and the goal. A draw whose goal cannot be reached from the start (under
    ``connectivity``) is thrown away and drawn again, at most ``max_tries``
    times in total.

    Parameters
    ----------
    size : int or (rows, cols)
        An int ``n`` means ``n x n``.
    obstacle_ratio : float in [0, 1)
        Share of all cells that are obstacles (before ``fill_unreachable``).
    seed : int or numpy.random.Generator
        Same seed, same map.
    start, goal : (row, col), optional
        Default: opposite corners, start ``(0, 0)`` (north-west) and goal
        ``(rows - 1, cols - 1)`` (south-east).
    connectivity : {4, 8}
        The motion model under which the path must exist.
    fill_unreachable : bool
        Turn free cells that cannot be reached from the start into
        obstacles, so that every free cell is reachable (the obstacle share
        then grows a little).
    max_tries : int >= 1
    name : str

    Returns
    -------
    GridMap

    Raises
    ------
    ValueError
        More than :data:`MAX_CELLS` cells or than the memory allows (checked
        before allocating), ``obstacle_ratio`` outside [0, 1), more obstacles than cells, bad
        ``start``/``goal``, or no connected map within ``max_tries`` draws.

    Examples
    --------
    >>> m = random_map(20, 0.25, seed=0)
    >>> m.shape, m.start, m.goal, m.obstacle_ratio
    ((20, 20), (0, 0), (19, 19), 0.25)
    >>> random_map((4, 6), 0.3, seed=1) == random_map((4, 6), 0.3, seed=1)
    True
    """
    rows, cols = _as_size(size)
    ratio = finite_number(obstacle_ratio, "obstacle_ratio", low=0, high=1, high_open=True)
    if not is_int(connectivity) or connectivity not in (4, 8):
        raise ValueError(f"connectivity must be 4 or 8, got {connectivity!r}")
    max_tries = positive_int(max_tries, "max_tries")
    if isinstance(seed, np.random.Generator):
        rng = seed
    elif is_int(seed) and seed >= 0:  # type: ignore[operator]
        rng = np.random.default_rng(int(seed))  # type: ignore[call-overload]
    else:
        raise TypeError(f"seed must be a non-negative int or a numpy Generator, got {seed!r}")
    # the grid and its copy, the candidate cells (int64, twice while np.delete runs), the
    # picks and the search's distances (int64): about 30 bytes per cell measured at the peak
    check_nbytes(BYTES_PER_CELL * rows * cols, f"random_map of size {(rows, cols)}")
    if rows * cols > MAX_CELLS:
        raise ValueError(
            f"random_map of size {(rows, cols)} has {rows * cols:,} cells, more than its limit "
            f"of {MAX_CELLS:,} (about {BYTES_PER_CELL * MAX_CELLS / 2**30:.0f} GiB at the peak)"
        )
    empty = np.zeros((rows, cols), dtype=bool)
    # GridMap checks start and goal (on the map, distinct) with the argument's name.
    probe = GridMap(
        empty,
        (0, 0) if start is None else start,
        (rows - 1, cols - 1) if goal is None else goal,
    )
    s, g = probe.start, probe.goal
    n_obstacles = round(ratio * rows * cols)
    # every cell index but the start's and the goal's, in order (as an array: no Python loop)
    others_arr = np.delete(
        np.arange(rows * cols, dtype=np.int64), [s[0] * cols + s[1], g[0] * cols + g[1]]
    )
    if n_obstacles > len(others_arr):
        raise ValueError(
            f"obstacle_ratio {obstacle_ratio} asks for {n_obstacles} obstacles but only "
            f"{len(others_arr)} cells are neither start nor goal"
        )
    for _ in range(max_tries):
        grid = empty.copy()
        picks = rng.choice(others_arr, size=n_obstacles, replace=False)
        grid.flat[picks] = True
        reach = reachable_mask(grid, s, connectivity)
        if reach[g]:
            if fill_unreachable:
                grid |= ~reach
            return GridMap(grid, s, g, name=name)
    raise ValueError(
        f"no map of size {(rows, cols)} with obstacle_ratio {obstacle_ratio} connected "
        f"start {s} to goal {g} in {max_tries} tries; lower obstacle_ratio or raise max_tries"
    )
