"""Particle Swarm Optimisation with an inertia weight (Shi & Eberhart 1998).

Y. Shi and R. Eberhart, "A modified particle swarm optimizer", IEEE
International Conference on Evolutionary Computation, 1998, pp. 69-73, added
the inertia weight ``w`` to Kennedy and Eberhart's PSO (1995). For particle
``i`` and dimension ``d``, with ``r1, r2 ~ U(0, 1)`` drawn anew for every
particle, dimension and iteration::

    v_id <- w v_id + c1 r1 (p_id - x_id) + c2 r2 (p_gd - x_id)
    v_id <- clip(v_id, -v_max_d, v_max_d)            (the velocity limit)
    x_id <- x_id + v_id

``p_i`` is particle ``i``'s own best position so far (its "personal best"),
``p_g`` the best of all. Every particle moves every iteration, whether the new
position is better or not; only the bests are kept greedily. ``w`` falls
linearly from ``w_start`` to ``w_end`` over the run (Shi & Eberhart found a
time-decreasing ``w`` better than a fixed one; 0.9 -> 0.4 is the schedule of
their 1999 follow-up, and the common default). ``c1 = c2 = 2`` as in the
paper.

Where popular implementations deviate
-------------------------------------
A common variant moves a particle only when the new position is better
("greedy" acceptance). Then ``x_i`` always equals ``p_i``, the cognitive term
``c1 r1 (p_i - x_i)`` is always zero and the method is no longer PSO; it
stalls easily. Here positions always move.

Bounds: the paper does not treat them. New positions are clipped to
``[lower, upper]`` (the velocity is kept).
"""

from __future__ import annotations

import numpy as np
from tqdm.auto import trange

from curiousq.planners.minimize import (
    CostFunction,
    OptimResult,
    evaluate,
    initial_population,
    problem,
)
from curiousq.validate import finite_number


def pso(
    f: CostFunction,
    lower: float | np.ndarray,
    upper: float | np.ndarray,
    *,
    pop_size: int = 30,
    iterations: int = 100,
    seed: int | np.random.Generator | None = None,
    dim: int | None = None,
    w_start: float = 0.9,
    w_end: float = 0.4,
    c1: float = 2.0,
    c2: float = 2.0,
    v_max: float = 0.2,
    init: np.ndarray | None = None,
    record: bool = False,
    progress: bool = False,
) -> OptimResult:
    """Minimise ``f`` over the box ``[lower, upper]`` with inertia-weight PSO.

    Parameters
    ----------
    f : callable
        ``f(x)`` with ``x`` of shape (pop, dim) returns the costs, shape (pop,).
    lower, upper : float or ndarray of shape (dim,)
        The box; ``lower < upper`` in every dimension.
    pop_size : int
        Number of particles.
    iterations : int
        Number of velocity-and-position updates.
    seed : int, Generator or None
        Same seed, same run.
    dim : int, optional
        Needed when ``lower`` and ``upper`` are both scalars.
    w_start, w_end : float
        Inertia weight, linearly from ``w_start`` (first iteration) to
        ``w_end`` (last); equal values give a constant weight.
    c1, c2 : float
        Cognitive (own best) and social (swarm best) acceleration constants.
    v_max : float in (0, 1]
        Velocity limit per dimension, as a share of ``upper - lower``.
        Initial velocities are uniform in ``[-v_max, v_max]`` too.
    init : ndarray of shape (pop_size, dim), optional
        Initial positions (default: uniform in the box).
    record : bool
        Keep every iteration's population in ``result.positions``.
    progress : bool
        Show a progress bar (``tqdm.auto``). To continue a long run, pass its
        last population (``result.positions[-1]``) as ``init``; internal state
        (velocities, previous positions) then starts afresh.

    Returns
    -------
    OptimResult

    Examples
    --------
    >>> sphere = lambda x: np.sum((x - 1.5) ** 2, axis=1)
    >>> r = pso(sphere, -5.0, 5.0, dim=3, pop_size=20, iterations=200, seed=0)
    >>> bool(r.cost < 1e-8), np.round(r.x, 3).tolist()
    (True, [1.5, 1.5, 1.5])
    """
    f, lower, upper, pop_size, iterations, rng = problem(
        f, lower, upper, dim, pop_size, iterations, seed
    )
    for name, value in (("w_start", w_start), ("w_end", w_end), ("c1", c1), ("c2", c2)):
        finite_number(value, name, low=0.0, high=10.0)
    v_max = finite_number(v_max, "v_max", low=0.0, high=1.0, low_open=True)
    v_lim = v_max * (upper - lower)

    x = initial_population(rng, lower, upper, pop_size, init)
    v = rng.uniform(-v_lim, v_lim, size=x.shape)
    cost = evaluate(f, x)
    best_x, best_cost = x.copy(), cost.copy()  # personal bests p_i
    g = int(np.argmin(best_cost))  # index of the swarm's best p_g
    history = np.empty(iterations)
    positions = [x.copy()] if record else None
    for it in trange(iterations, desc="pso", disable=not progress, leave=False):
        w = w_start + (w_end - w_start) * (it / max(iterations - 1, 1))
        r1 = rng.random(x.shape)
        r2 = rng.random(x.shape)
        v = w * v + c1 * r1 * (best_x - x) + c2 * r2 * (best_x[g] - x)
        v = np.clip(v, -v_lim, v_lim)
        x = np.clip(x + v, lower, upper)
        cost = evaluate(f, x)
        better = cost < best_cost
        best_x[better], best_cost[better] = x[better], cost[better]
        g = int(np.argmin(best_cost))
        history[it] = best_cost[g]
        if positions is not None:
            positions.append(x.copy())
    return OptimResult(
        x=best_x[g].copy(),
        cost=float(best_cost[g]),
        history=history,
        evaluations=pop_size * (iterations + 1),
        positions=None if positions is None else np.stack(positions),
        method="pso",
    )
