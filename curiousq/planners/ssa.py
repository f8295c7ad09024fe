"""The Sparrow Search Algorithm (Xue & Shen 2020).

J. Xue and B. Shen, "A novel swarm intelligence optimization approach: sparrow
search algorithm", Systems Science & Control Engineering 8(1), 2020, 22-34.

Each iteration sorts the ``n`` sparrows by cost (rank ``i = 1`` is the best)
and moves three groups; ``T`` is the number of iterations, ``X^t`` the
positions at iteration ``t``, all updates read ``X^t``:

Producers (the best ``PD * n``; the paper's eq. 3), with one alarm value
``R2 ~ U(0, 1)`` per iteration and the safety threshold ``ST``::

    X_i <- X_i * exp(-i / (alpha T))   if R2 < ST    (alpha ~ U(0, 1] per sparrow)
    X_i <- X_i + Q L                   if R2 >= ST   (Q ~ N(0, 1), L = a row of ones)

Scroungers (the others, ranks ``i > PD * n``; eq. 4). ``X_P`` is the best
position among the producers' new ones, ``X_worst`` the current worst::

    X_i <- Q exp((X_worst - X_i) / i^2)      if i > n / 2   (the hungry ones fly off)
    X_i <- X_P + |X_i - X_P| A+ L            otherwise

``A`` is a 1 x dim row of random +-1 and ``A+ = A^T (A A^T)^-1 = A^T / dim``,
so ``|X_i - X_P| A+ L`` is the same number ``sum_j |X_ij - X_Pj| A_j / dim``
in every dimension.

Scouts (``SD * n`` sparrows drawn at random from the whole population, aware
of danger; eq. 5), with ``f_i`` a scout's cost, ``f_g`` and ``f_w`` the
current best and worst costs, ``X_best`` the best position::

    X_i <- X_best + beta |X_i - X_best|                      if f_i > f_g
    X_i <- X_i + K |X_i - X_worst| / ((f_i - f_w) + eps)     if f_i = f_g

``beta ~ N(0, 1)`` per dimension, ``K ~ U(-1, 1)``, ``eps`` the smallest
constant that avoids division by zero. A scout's move replaces the
producer or scrounger move it would otherwise make. Finally (the paper's
Algorithm 1: "if the new location is better than before, update it") each
sparrow keeps its new position only if it costs less. Defaults are the
paper's experimental settings: ``PD = 0.2``, ``SD = 0.1``, ``ST = 0.8``.

Where popular implementations deviate
-------------------------------------
- The producer factor ``exp(-i / (alpha T))`` depends on the rank ``i``, not
  on the iteration; some codes write ``exp(-t / (alpha T))`` or flip the
  sign. Either way, with ``R2 < ST`` (80 % of iterations) the producers are
  *multiplied* by a factor below 1, i.e. pulled towards the origin: SSA is
  biased towards 0, which is why the tests put the optimum elsewhere.
- The scouts must be drawn from the whole population. The widely copied
  MATLAB code indexes the sorted order twice (``sortIndex(b(j))`` with ``b``
  already sorted indices), so its scouts are not the ones it drew.
- The scroungers' ``A+ L`` term is a scalar per sparrow, as above; writing it
  elementwise (``A * |X - X_P|``) changes the method.

Bounds: new positions are clipped to ``[lower, upper]``, as the authors' code
does.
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

_EPS = np.finfo(np.float64).tiny


def ssa(
    f: CostFunction,
    lower: float | np.ndarray,
    upper: float | np.ndarray,
    *,
    pop_size: int = 30,
    iterations: int = 100,
    seed: int | np.random.Generator | None = None,
    dim: int | None = None,
    producers: float = 0.2,
    scouts: float = 0.1,
    safety: float = 0.8,
    init: np.ndarray | None = None,
    record: bool = False,
    progress: bool = False,
) -> OptimResult:
    """Minimise ``f`` over the box ``[lower, upper]`` with the Sparrow Search Algorithm.

    Parameters
    ----------
    f : callable
        ``f(x)`` with ``x`` of shape (pop, dim) returns the costs, shape (pop,).
    lower, upper : float or ndarray of shape (dim,)
    pop_size : int
        Number of sparrows ``n`` (at least 2).
    iterations : int
        ``T``, also used in the producers' factor ``exp(-i / (alpha T))``.
    seed : int, Generator or None
    dim : int, optional
        Needed when ``lower`` and ``upper`` are both scalars.
    producers : float in (0, 1)
        ``PD``, share of producers (at least one sparrow).
    scouts : float in [0, 1]
        ``SD``, share of scouts.
    safety : float in [0.5, 1]
        ``ST``, the safety threshold.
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
    >>> r = ssa(sphere, -5.0, 5.0, dim=3, pop_size=20, iterations=200, seed=0)
    >>> bool(r.cost < 1e-8)
    True
    """
    f, lower, upper, n, iterations, rng = problem(f, lower, upper, dim, pop_size, iterations, seed)
    if n < 2:
        raise ValueError(f"pop_size must be at least 2 for SSA, got {n}")
    producers = finite_number(producers, "producers", low=0.0, high=1.0)
    scouts = finite_number(scouts, "scouts", low=0.0, high=1.0)
    safety = finite_number(safety, "safety", low=0.5, high=1.0)
    n_prod = min(max(1, round(producers * n)), n - 1)
    n_scout = round(scouts * n)
    dim = len(lower)

    x = initial_population(rng, lower, upper, n, init)
    cost = evaluate(f, x)
    evaluations = n
    history = np.empty(iterations)
    positions = [x.copy()] if record else None
    for it in trange(iterations, desc="ssa", disable=not progress, leave=False):
        order = np.argsort(cost, kind="stable")
        xs, cs = x[order], cost[order]  # sorted: rank i = index + 1
        rank = np.arange(1, n + 1)[:, None]
        x_best, f_best = xs[0], cs[0]
        x_worst, f_worst = xs[-1], cs[-1]
        new = xs.copy()

        # Producers.
        p = slice(0, n_prod)
        if rng.random() < safety:  # no predator: search widely
            alpha = 1.0 - rng.random((n_prod, 1))  # in (0, 1]
            new[p] = xs[p] * np.exp(-rank[p] / (alpha * iterations))
        else:  # alarm: fly away, a normal step in every dimension alike
            new[p] = xs[p] + rng.standard_normal((n_prod, 1))
        new[p] = np.clip(new[p], lower, upper)
        cost_p = evaluate(f, new[p])
        x_p = new[p][np.argmin(cost_p)]

        # Scroungers.
        s = slice(n_prod, n)
        hungry = rank[s, 0] > n / 2
        q = rng.standard_normal((n - n_prod, 1))
        with np.errstate(over="ignore"):
            far = q * np.exp((x_worst - xs[s]) / rank[s] ** 2)
        a = rng.choice([-1.0, 1.0], size=(n - n_prod, dim))
        near = x_p + (np.abs(xs[s] - x_p) * a).sum(axis=1, keepdims=True) / dim
        new[s] = np.where(hungry[:, None], far, near)

        # Scouts, drawn from the whole population.
        k = rng.choice(n, size=n_scout, replace=False)
        at_best = cs[k] == f_best
        beta = rng.standard_normal((n_scout, dim))
        kk = rng.uniform(-1.0, 1.0, size=(n_scout, 1))
        to_best = x_best + beta * np.abs(xs[k] - x_best)
        away = xs[k] + kk * np.abs(xs[k] - x_worst) / ((cs[k] - f_worst)[:, None] + _EPS)
        new[k] = np.where(at_best[:, None], away, to_best)

        # exp() may overflow to inf (clipped onto the bound below); 0 * inf = nan
        # needs Q == 0 exactly, but would poison the search, so it becomes 0.
        new = np.clip(np.nan_to_num(new, nan=0.0, posinf=np.inf, neginf=-np.inf), lower, upper)
        new_cost = np.empty(n)
        fresh = np.ones(n, dtype=bool)
        fresh[:n_prod] = False
        fresh[k] = True  # scouts that were producers moved again
        new_cost[~fresh] = cost_p[~fresh[:n_prod]]
        new_cost[fresh] = evaluate(f, new[fresh])
        evaluations += n_prod + int(fresh.sum())

        # Keep a move only if it is better; back to the sparrows' own order.
        better = new_cost < cs
        xs[better], cs[better] = new[better], new_cost[better]
        x[order], cost[order] = xs, cs
        history[it] = cs.min()
        if positions is not None:
            positions.append(x.copy())
    i = int(np.argmin(cost))
    return OptimResult(
        x=x[i].copy(),
        cost=float(cost[i]),
        history=history,
        evaluations=evaluations,
        positions=None if positions is None else np.stack(positions),
        method="ssa",
    )
