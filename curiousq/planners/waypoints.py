"""Path planning with the metaheuristics: a polyline through k free waypoints.

The paper compares its agent with PSO, SSA and DBO but does not say how they
encode a path. We use the usual encoding (NOTES.md, section 5): a path is the
polyline

    start centre -> w_1 -> ... -> w_k -> goal centre

in continuous ``(row, col)`` coordinates, the decision vector is
``x = (r_1, c_1, ..., r_k, c_k)`` in the box ``[0, rows] x [0, cols]``, and its
cost is

    cost(x) = length(x) + penalty * blocked(x) + collision_cost * hits(x)

where ``blocked`` is the exact length of the polyline inside obstacles or off
the map (:func:`curiousq.planners.geometry.blocked_length`) and ``hits`` the
number of its segments that collide: with a blocked part, or through a pinch
vertex (:func:`curiousq.planners.geometry.examine_segments`; a pinch adds no
blocked length, and SSA, which moves all coordinates alike, finds such
diagonals). The length term alone lets an
optimiser clip a corner by a hair (a blocked length of 1e-4 costs less than
the detour); the fixed ``collision_cost`` per colliding segment (default
``rows + cols``, more than any detour) removes that incentive. A path is
*collision-free* when every segment passes the exact line-of-sight test
(:func:`curiousq.planners.geometry.line_of_sight`). A collision-free path can
never be shorter than :func:`curiousq.planners.any_angle_shortest`.

Initialisation (the paper does not state it)
--------------------------------------------
``init="random"`` (default): waypoints uniform in the map, the minimisers'
own initialisation. This is the honest choice for reproducing the paper: the
metaheuristic has to find the route itself.

``init="astar"``: one individual starts exactly on waypoints that trace the
smoothed 8-connected A* path (:func:`astar_waypoints`), the others there plus
Gaussian noise of ``init_spread`` cells. When ``k`` is at least the number of
bends of that path, the first individual is collision-free, and since all
three minimisers keep their best point, so is the result: it lies between the
any-angle optimum and the smoothed A* path. This makes the metaheuristics path
*refiners*; a comparison seeded with A* no longer measures what the
metaheuristic finds on its own.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from curiousq.envs import GridMap, path_length
from curiousq.planners.dbo import dbo
from curiousq.planners.geometry import (
    examine_segments,
    line_of_sight_many,
    polyline_blocked_length,
    polyline_length,
)
from curiousq.planners.grid_search import astar
from curiousq.planners.minimize import OptimResult, make_rng
from curiousq.planners.pso import pso
from curiousq.planners.smoothing import smooth
from curiousq.planners.ssa import ssa
from curiousq.validate import finite_number, positive_int

METHODS = {"pso": pso, "ssa": ssa, "dbo": dbo}


@dataclass(frozen=True)
class PathPlanResult:
    """What :func:`plan_path` returns.

    Attributes
    ----------
    path : list of (row, col) floats
        Start centre, the k waypoints, goal centre.
    length : float
        Euclidean length of ``path``.
    collision_free : bool
        Every segment has line of sight (exact test).
    blocked_length : float
        Length of ``path`` inside obstacles or off the map.
    cost : float
        ``length + penalty * blocked_length``.
    history : ndarray, shape (iterations,)
        Best cost after each iteration (convergence curve).
    method : str
    optim : OptimResult
        The minimiser's own result (with ``positions`` when ``record=True``).
    """

    path: list[tuple[float, float]]
    length: float
    collision_free: bool
    blocked_length: float
    cost: float
    history: np.ndarray
    method: str
    optim: OptimResult = field(repr=False)


def path_points(grid_map: GridMap, x: np.ndarray) -> np.ndarray:
    """Decision vectors (..., 2k) to polylines (..., k + 2, 2).

    Each polyline is the start centre, the k waypoints, the goal centre.

    Examples
    --------
    >>> m = GridMap.from_text("S..\\n..G\\n")
    >>> path_points(m, [0.5, 1.5]).tolist()
    [[0.5, 0.5], [0.5, 1.5], [1.5, 2.5]]
    """
    x = np.asarray(x, dtype=np.float64)
    pts = x.reshape((*x.shape[:-1], -1, 2))
    start = np.broadcast_to(np.add(grid_map.start, 0.5), (*pts.shape[:-2], 1, 2))
    goal = np.broadcast_to(np.add(grid_map.goal, 0.5), (*pts.shape[:-2], 1, 2))
    return np.concatenate([start, pts, goal], axis=-2)


def path_cost(
    grid_map: GridMap,
    x: np.ndarray,
    penalty: float = 100.0,
    collision_cost: float | None = None,
) -> np.ndarray:
    """The cost of the polylines encoded by ``x`` (shape (pop, 2k)), see the module docstring.

    ``length + penalty * blocked length + collision_cost * (colliding
    segments)``; ``collision_cost=None`` means ``rows * cols``.

    Examples
    --------
    >>> m = GridMap.from_text("S#.\\n..G\\n")
    >>> # around the obstacle: length 3; through it: length 3, 1 blocked, 1 hit
    >>> x = np.array([[1.5, 0.5], [0.5, 2.5]])
    >>> path_cost(m, x, penalty=10.0, collision_cost=5.0).tolist()
    [3.0, 18.0]
    """
    if collision_cost is None:
        collision_cost = float(grid_map.shape[0] * grid_map.shape[1])
    pts = path_points(grid_map, x)
    blocked, hit = examine_segments(
        grid_map, pts[..., :-1, :].reshape(-1, 2), pts[..., 1:, :].reshape(-1, 2)
    )
    shape = (*pts.shape[:-2], pts.shape[-2] - 1)
    blocked, hits = blocked.reshape(shape).sum(-1), hit.reshape(shape).sum(-1)
    return polyline_length(pts) + penalty * blocked + collision_cost * hits


def astar_waypoints(grid_map: GridMap, k: int) -> np.ndarray:
    """k waypoints that trace the smoothed 8-connected A* path, shape (k, 2).

    When the smoothed path has at most k bends, the waypoints are its bends
    plus extra points spread along its longest segments, so the polyline *is*
    the smoothed path (collision-free). With fewer waypoints than bends they
    are spaced evenly by arc length along it (and may cut corners).

    Examples
    --------
    >>> m = GridMap.from_text("S..\\n.#.\\n..G\\n")
    >>> astar_waypoints(m, 2).tolist()  # halfway along the first leg, then the bend
    [[0.5, 1.5], [0.5, 2.5]]
    """
    result = astar(grid_map, 8)
    if not result.found:
        raise ValueError("init='astar' needs a path from start to goal; A* found none")
    pts = np.array(smooth(result.path, grid_map))
    bends = len(pts) - 2
    if bends > k:
        seg = np.hypot(*np.diff(pts, axis=0).T)
        along = np.concatenate([[0.0], np.cumsum(seg)])
        targets = along[-1] * np.arange(1, k + 1) / (k + 1)
        return np.stack(
            [np.interp(targets, along, pts[:, 0]), np.interp(targets, along, pts[:, 1])], 1
        )
    # Give each segment a share of the k - bends extra points, longest first.
    seg = np.hypot(*np.diff(pts, axis=0).T)
    extra = np.zeros(len(seg), dtype=int)
    for _ in range(k - bends):
        extra[np.argmax(seg / (extra + 1))] += 1
    out = []
    for i, n_extra in enumerate(extra):
        for j in range(1, n_extra + 1):
            # A dyadic fraction keeps the point exactly on the segment (the
            # ends are multiples of 1/2), so the pieces keep line of sight.
            share = round(1024 * j / (n_extra + 1)) / 1024
            out.append(pts[i] + (pts[i + 1] - pts[i]) * share)
        if i + 1 < len(pts) - 1:
            out.append(pts[i + 1])
    return np.array(out).reshape(k, 2)


def plan_path(
    grid_map: GridMap,
    method: str = "pso",
    *,
    waypoints: int = 5,
    pop_size: int = 30,
    iterations: int = 100,
    seed: int | np.random.Generator | None = None,
    penalty: float = 100.0,
    collision_cost: float | None = None,
    init: str = "random",
    init_spread: float = 0.25,
    record: bool = False,
    **options: object,
) -> PathPlanResult:
    """Plan a polyline path with PSO, SSA or DBO (see the module docstring).

    Parameters
    ----------
    grid_map : GridMap
    method : {"pso", "ssa", "dbo"}
    waypoints : int
        k, the number of free waypoints between start and goal (dimension 2k).
    pop_size, iterations, seed
        Passed to the minimiser.
    penalty : float > 0
        Cost per unit of length inside obstacles or off the map.
    collision_cost : float >= 0, optional
        Cost per segment with a blocked part; default ``rows * cols``.
    init : {"random", "astar"}
        How the population starts (module docstring).
    init_spread : float >= 0
        Standard deviation, in cells, of the noise around the A* waypoints.
    record : bool
        Keep the populations (``result.optim.positions``).
    **options
        Further keyword arguments of the minimiser (e.g. ``w_start`` for PSO).

    Returns
    -------
    PathPlanResult

    Examples
    --------
    >>> m = GridMap.from_text("S....\\n.###.\\n....G\\n")
    >>> r = plan_path(m, "pso", waypoints=2, pop_size=20, iterations=60, seed=0)
    >>> r.collision_free, round(r.length, 2) >= 4.47
    (True, True)
    """
    if not isinstance(grid_map, GridMap):
        raise TypeError(f"grid_map must be a GridMap, got {type(grid_map).__name__}")
    if method not in METHODS:
        raise ValueError(f"method must be one of {sorted(METHODS)}, got {method!r}")
    k = positive_int(waypoints, "waypoints")
    penalty = finite_number(penalty, "penalty", low=0.0, low_open=True)  # 0: obstacles free
    if init not in ("random", "astar"):
        raise ValueError(f"init must be 'random' or 'astar', got {init!r}")
    init_spread = finite_number(init_spread, "init_spread", low=0.0)
    if collision_cost is not None:
        collision_cost = finite_number(collision_cost, "collision_cost", low=0.0)
    rows, cols = grid_map.shape
    lower = np.zeros(2 * k)
    upper = np.tile([float(rows), float(cols)], k)
    rng = make_rng(seed)
    start_pop = None
    if init == "astar":
        pop = positive_int(pop_size, "pop_size")
        centre = astar_waypoints(grid_map, k).ravel()
        noise = rng.normal(0.0, init_spread, size=(pop, 2 * k))
        noise[0] = 0.0
        start_pop = np.clip(centre + noise, lower, upper)

    def cost(x: np.ndarray) -> np.ndarray:
        return path_cost(grid_map, x, penalty, collision_cost)

    result = METHODS[method](
        cost,
        lower,
        upper,
        pop_size=pop_size,
        iterations=iterations,
        seed=rng,
        init=start_pop,
        record=record,
        **options,
    )
    pts = path_points(grid_map, result.x)
    free = bool(np.all(line_of_sight_many(grid_map, pts[:-1], pts[1:])))
    blocked = float(polyline_blocked_length(grid_map, pts))
    path = [(float(r), float(c)) for r, c in pts]
    return PathPlanResult(
        path=path,
        length=path_length(path),
        collision_free=free,
        blocked_length=blocked,
        cost=float(result.cost),
        history=result.history,
        method=method,
        optim=result,
    )
