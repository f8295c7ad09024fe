"""What the population minimisers (PSO, SSA, DBO) share: checks, evaluation, the result.

All three minimise a cost ``f`` over a box ``lower <= x <= upper`` with the
same signature::

    pso(f, lower, upper, *, pop_size=30, iterations=100, seed=None, ...)

``f`` takes the whole population, an array of shape ``(pop, dim)``, and
returns its costs, shape ``(pop,)`` (so it can be vectorised). New positions
outside the box are clipped onto it (the original papers do not say how they
treat the bounds; clipping is what their authors' code does).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from curiousq.rng import make_rng as _make_rng
from curiousq.validate import check_nbytes, is_int, positive_int

CostFunction = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class OptimResult:
    """The outcome of a population minimiser.

    Attributes
    ----------
    x : ndarray, shape (dim,)
        Best point found.
    cost : float
        ``f`` at ``x``.
    history : ndarray, shape (iterations,)
        Best cost so far after each iteration (a convergence curve, as in the
        paper's figures 10-13).
    evaluations : int
        Number of points evaluated (rows passed to ``f``), initial population
        included.
    positions : ndarray, shape (iterations + 1, pop, dim), or None
        The population after initialisation and after every iteration, when
        asked for with ``record=True`` (for stepping through a run).
    method : str
    """

    x: np.ndarray
    cost: float
    history: np.ndarray
    evaluations: int
    positions: np.ndarray | None = field(default=None, repr=False)
    method: str = ""


def make_rng(seed: int | np.random.Generator | None) -> np.random.Generator:
    """A Generator from an int seed, or the Generator itself; ``None`` draws fresh entropy.

    The minimisers take one ``seed`` argument for both (their common
    signature); the checks are those of :func:`curiousq.rng.make_rng`.
    """
    if isinstance(seed, np.random.Generator):
        return _make_rng(rng=seed)
    if is_int(seed) and seed < 0:  # type: ignore[operator]
        raise ValueError(f"seed must be a non-negative int, got {seed}")
    return _make_rng(seed=seed)


def check_bounds(lower: object, upper: object, dim: int | None) -> tuple[np.ndarray, np.ndarray]:
    """``lower`` and ``upper`` as float arrays of shape (dim,), finite, ``lower < upper``.

    Scalars are broadcast to ``dim`` (which is then required).
    """
    lo = np.asarray(lower, dtype=np.float64)
    hi = np.asarray(upper, dtype=np.float64)
    if lo.ndim > 1 or hi.ndim > 1:
        raise ValueError(
            f"lower and upper must be scalars or 1-D, got shapes {lo.shape}, {hi.shape}"
        )
    if dim is None:
        if lo.ndim == 0 and hi.ndim == 0:
            raise ValueError("dim is required when lower and upper are both scalars")
        dim = lo.size if lo.ndim == 1 else hi.size
    dim = positive_int(dim, "dim")
    check_nbytes(16 * dim, f"bounds of dim={dim}")
    try:
        lo, hi = np.broadcast_to(lo, (dim,)).copy(), np.broadcast_to(hi, (dim,)).copy()
    except ValueError:
        raise ValueError(
            f"lower and upper must have {dim} entries, got shapes {lo.shape}, {hi.shape}"
        ) from None
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError("lower and upper must be finite")
    if np.any(lo >= hi):
        i = int(np.flatnonzero(lo >= hi)[0])
        raise ValueError(
            f"lower must be < upper in every dimension; dimension {i}: {lo[i]} >= {hi[i]}"
        )
    return lo, hi


def check_cost_function(f: object) -> CostFunction:
    if not callable(f):
        raise TypeError(f"f must be callable (pop, dim) -> (pop,), got {type(f).__name__}")
    return f  # type: ignore[return-value]


def evaluate(f: CostFunction, x: np.ndarray) -> np.ndarray:
    """``f(x)`` checked: a float array of shape ``(len(x),)`` without NaN.

    ``+inf`` is allowed (an infeasible point), NaN is not: it would make every
    comparison false and silently freeze the search.
    """
    value = f(x)
    try:
        cost = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(
            f"f must return real numbers, an array of shape ({len(x)},); got "
            f"{type(value).__name__} {str(value)[:60]}"
        ) from None
    if cost.shape != (len(x),):
        raise ValueError(
            f"f must return an array of shape ({len(x)},) for a population of shape "
            f"{x.shape}, got shape {cost.shape}"
        )
    if np.any(np.isnan(cost)):
        raise ValueError(f"f returned NaN for {int(np.isnan(cost).sum())} of {len(x)} points")
    return cost


def initial_population(
    rng: np.random.Generator,
    lower: np.ndarray,
    upper: np.ndarray,
    pop_size: int,
    init: np.ndarray | None,
) -> np.ndarray:
    """Uniform random points in the box, or ``init`` (checked, copied)."""
    if init is None:
        return lower + rng.random((pop_size, len(lower))) * (upper - lower)
    x = np.array(init, dtype=np.float64)
    if x.shape != (pop_size, len(lower)):
        raise ValueError(f"init must have shape ({pop_size}, {len(lower)}), got {x.shape}")
    if np.any(x < lower) or np.any(x > upper) or not np.all(np.isfinite(x)):
        raise ValueError("init must lie inside [lower, upper]")
    return x


def problem(
    f: object,
    lower: object,
    upper: object,
    dim: int | None,
    pop_size: object,
    iterations: object,
    seed: int | np.random.Generator | None,
) -> tuple[CostFunction, np.ndarray, np.ndarray, int, int, np.random.Generator]:
    """All the common argument checks in one call."""
    f = check_cost_function(f)
    lo, hi = check_bounds(lower, upper, dim)
    pop = positive_int(pop_size, "pop_size")
    # The minimisers keep a few (pop_size, dim) float64 arrays (positions, velocities,
    # best positions, candidates, ...): refuse a population that cannot fit, before drawing it.
    check_nbytes(8 * 8 * pop * len(lo), f"a population of pop_size={pop} in {len(lo)} dimensions")
    return (
        f,
        lo,
        hi,
        pop,
        positive_int(iterations, "iterations"),
        make_rng(seed),
    )
