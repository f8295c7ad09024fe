"""The Dung Beetle Optimizer (Xue & Shen 2022).

J. Xue and B. Shen, "Dung beetle optimizer: a new meta-heuristic algorithm
for global optimization", The Journal of Supercomputing 79, 7305-7336
(published online 2022).

The population is split, by fixed index, into four kinds of beetle in the
paper's proportions for ``N = 30`` (6 : 6 : 7 : 11): ball-rolling beetles
(20 %), brood balls (20 %), small beetles (7/30) and thieves (the rest).
``x_i(t)`` is beetle ``i``'s position, ``x_i(t - 1)`` its own previous
position, ``X^w`` the current worst position, ``X^b`` the best position found
so far, ``X*`` the best position of the current generation, ``R = 1 - t / T``
(``t = 1 .. T``), ``Lb, Ub`` the box.

Ball rolling (eq. 1), with ``alpha = 1`` or ``-1`` (-1 with probability
``lambda = 0.1``: a deviation from the original direction, Algorithm 2),
``k = 0.1`` the deflection coefficient, ``b = 0.3``::

    x_i(t+1) = x_i(t) + alpha k x_i(t-1) + b |x_i(t) - X^w|

Dancing (eq. 2), instead of rolling with probability 0.1 per beetle (the
paper's ``delta = rand < 0.9`` test): the beetle met an obstacle and turns by
``theta ~ U[0, pi]`` (no move at 0, pi/2, pi)::

    x_i(t+1) = x_i(t) + tan(theta) |x_i(t) - x_i(t-1)|

Brood balls (eqs. 3-4) lie in the spawning area around ``X*``, which shrinks
as ``R`` falls; ``b1, b2 ~ U(0, 1)`` per dimension::

    Lb* = max(X* (1 - R), Lb),   Ub* = min(X* (1 + R), Ub)
    B_i(t+1) = X* + b1 (B_i(t) - Lb*) + b2 (B_i(t) - Ub*),  then clipped to [Lb*, Ub*]

Small beetles forage in the area around ``X^b`` (eqs. 5-6); ``C1 ~ N(0, 1)``,
``C2 ~ U(0, 1)`` per dimension::

    Lb^b = max(X^b (1 - R), Lb),   Ub^b = min(X^b (1 + R), Ub)
    x_i(t+1) = x_i(t) + C1 (x_i(t) - Lb^b) + C2 (x_i(t) - Ub^b)

Thieves steal around ``X^b`` (eq. 7); ``g ~ N(0, 1)`` per dimension,
``S = 0.5``::

    x_i(t+1) = X^b + S g (|x_i(t) - X*| + |x_i(t) - X^b|)

Each beetle keeps its new position only if it is better (Algorithm 1, "if
the newly generated position is better than before, update it"); so
``x_i(t)`` is a beetle's best position and ``x_i(t - 1)`` the one it held the
iteration before. ``X*`` is the best of the current generation's positions
(the rollers' new ones, the others' latest), which can be worse than ``X^b``.

Where we differ from, or follow, the paper
------------------------------------------
- The areas ``X (1 - R)`` .. ``X (1 + R)`` are written for positive ``X``;
  for a negative coordinate the two ends swap and the paper's max/min give an
  empty interval. We order the two ends first (the same area for ``X >= 0``).
  Being multiplicative, these areas shrink towards the origin's direction,
  so DBO, like SSA, is biased towards 0: the tests put the optimum elsewhere.
- Rolling uses the beetle's *own previous position* ``x_i(t - 1)``, as the
  paper writes; implementations that use the population's previous array in a
  different (sorted) order, or ``x_i(t)``, change the method.
- The dance probability is drawn per beetle, as in Algorithm 1; the authors'
  MATLAB code draws it once per iteration for all rollers, and draws
  ``theta`` as a whole number of degrees.
- New positions are clipped to ``[Lb, Ub]`` (brood balls to ``[Lb*, Ub*]``),
  as in the authors' code.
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


def _area(centre: np.ndarray, r: float, lower: np.ndarray, upper: np.ndarray):
    """``[centre (1 - R), centre (1 + R)]`` (ends ordered) intersected with the box."""
    a, b = centre * (1.0 - r), centre * (1.0 + r)
    return np.maximum(np.minimum(a, b), lower), np.minimum(np.maximum(a, b), upper)


def role_sizes(pop_size: int) -> tuple[int, int, int, int]:
    """Numbers of rollers, brood balls, small beetles, thieves: 6, 6, 7, 11 for 30.

    Examples
    --------
    >>> role_sizes(30), role_sizes(10)
    ((6, 6, 7, 11), (2, 2, 2, 4))
    """
    roll = max(1, round(pop_size * 6 / 30))
    brood = round(pop_size * 6 / 30)
    small = round(pop_size * 7 / 30)
    thief = pop_size - roll - brood - small
    if thief < 0:
        raise ValueError(f"pop_size {pop_size} is too small to hold all four roles")
    return roll, brood, small, thief


def dbo(
    f: CostFunction,
    lower: float | np.ndarray,
    upper: float | np.ndarray,
    *,
    pop_size: int = 30,
    iterations: int = 100,
    seed: int | np.random.Generator | None = None,
    dim: int | None = None,
    k: float = 0.1,
    b: float = 0.3,
    s: float = 0.5,
    deviation: float = 0.1,
    dance: float = 0.1,
    init: np.ndarray | None = None,
    record: bool = False,
    progress: bool = False,
) -> OptimResult:
    """Minimise ``f`` over the box ``[lower, upper]`` with the Dung Beetle Optimizer.

    Parameters
    ----------
    f : callable
        ``f(x)`` with ``x`` of shape (pop, dim) returns the costs, shape (pop,).
    lower, upper : float or ndarray of shape (dim,)
    pop_size : int
        Number of beetles (at least 4: one of each role).
    iterations : int
        ``T``; the brood and foraging areas shrink with ``R = 1 - t / T``.
    seed : int, Generator or None
    dim : int, optional
        Needed when ``lower`` and ``upper`` are both scalars.
    k : float in (0, 0.2]
        Deflection coefficient of ball rolling.
    b : float in (0, 1)
        Weight of the distance to the worst position in ball rolling.
    s : float
        The thieves' step constant ``S``.
    deviation : float in [0, 1]
        ``lambda``, the probability that ``alpha = -1``.
    dance : float in [0, 1]
        Probability that a roller dances instead of rolling (``1 - 0.9``).
    init : ndarray of shape (pop_size, dim), optional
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
    >>> r = dbo(sphere, -5.0, 5.0, dim=3, pop_size=30, iterations=300, seed=0)
    >>> bool(r.cost < 1e-6)
    True
    """
    f, lower, upper, n, iterations, rng = problem(f, lower, upper, dim, pop_size, iterations, seed)
    if n < 4:
        raise ValueError(f"pop_size must be at least 4 for DBO (one beetle per role), got {n}")
    k = finite_number(k, "k", low=0.0, high=0.2)
    b = finite_number(b, "b", low=0.0, high=1.0)
    s = finite_number(s, "s", low=0.0, high=10.0)
    deviation = finite_number(deviation, "deviation", low=0.0, high=1.0)
    dance = finite_number(dance, "dance", low=0.0, high=1.0)
    n_roll, n_brood, n_small, _ = role_sizes(n)
    roll = slice(0, n_roll)
    brood = slice(n_roll, n_roll + n_brood)
    small = slice(n_roll + n_brood, n_roll + n_brood + n_small)
    thief = slice(n_roll + n_brood + n_small, n)
    dim = len(lower)

    x = initial_population(rng, lower, upper, n, init)
    cost = evaluate(f, x)
    x_prev = x.copy()  # each beetle's own previous position x_i(t - 1)
    gen_x, gen_cost = x.copy(), cost.copy()  # the current generation's positions
    history = np.empty(iterations)
    positions = [x.copy()] if record else None
    for t in trange(1, iterations + 1, desc="dbo", disable=not progress, leave=False):
        i_best = int(np.argmin(cost))
        x_b = x[i_best].copy()  # best so far (x holds each beetle's best)
        x_w = x[int(np.argmax(cost))]
        new = x.copy()

        # Ball-rolling beetles: roll (eq. 1) or dance (eq. 2).
        xr, xr_prev = x[roll], x_prev[roll]
        alpha = np.where(rng.random((n_roll, 1)) < deviation, -1.0, 1.0)
        rolled = xr + alpha * k * xr_prev + b * np.abs(xr - x_w)
        theta = rng.uniform(0.0, np.pi, size=(n_roll, 1))
        still = np.isin(theta, (0.0, np.pi / 2, np.pi))
        danced = np.where(still, xr, xr + np.tan(theta) * np.abs(xr - xr_prev))
        dances = rng.random((n_roll, 1)) < dance
        new[roll] = np.clip(np.where(dances, danced, rolled), lower, upper)
        cost_roll = evaluate(f, new[roll])
        gen_x[roll], gen_cost[roll] = new[roll], cost_roll
        x_star = gen_x[int(np.argmin(gen_cost))].copy()  # best of the current generation

        r = 1.0 - t / iterations
        # Brood balls in the spawning area around X* (eqs. 3-4).
        lo_s, hi_s = _area(x_star, r, lower, upper)
        b1 = rng.random((n_brood, dim))
        b2 = rng.random((n_brood, dim))
        spawned = x_star + b1 * (x[brood] - lo_s) + b2 * (x[brood] - hi_s)
        new[brood] = np.clip(spawned, lo_s, hi_s)
        # Small beetles forage around X^b (eqs. 5-6).
        lo_b, hi_b = _area(x_b, r, lower, upper)
        c1 = rng.standard_normal((n_small, 1))
        c2 = rng.random((n_small, dim))
        foraged = x[small] + c1 * (x[small] - lo_b) + c2 * (x[small] - hi_b)
        new[small] = np.clip(foraged, lower, upper)
        # Thieves steal around X^b (eq. 7).
        g = rng.standard_normal((n - thief.start, dim))
        stolen = x_b + s * g * (np.abs(x[thief] - x_star) + np.abs(x[thief] - x_b))
        new[thief] = np.clip(stolen, lower, upper)

        rest = slice(n_roll, n)
        cost_rest = evaluate(f, new[rest])
        gen_x[rest], gen_cost[rest] = new[rest], cost_rest
        new_cost = np.concatenate([cost_roll, cost_rest])

        # Keep a move only if it is better; remember where each beetle was.
        x_prev = x.copy()
        better = new_cost < cost
        x[better], cost[better] = new[better], new_cost[better]
        history[t - 1] = cost.min()
        if positions is not None:
            positions.append(x.copy())
    i = int(np.argmin(cost))
    return OptimResult(
        x=x[i].copy(),
        cost=float(cost[i]),
        history=history,
        evaluations=n * (iterations + 1),
        positions=None if positions is None else np.stack(positions),
        method="dbo",
    )
