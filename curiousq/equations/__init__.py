r"""One small pure function per numbered equation of the paper.

Zhao et al., "Application of an Improved Double Q-Learning Algorithm in Ground
Mobile Robots", *Symmetry* 2025. The equation numbers are the paper's; the
restored forms are on the documentation's paper page (the text extraction
lost most symbols) and in the equation index. Everything else in curiousq
calls these functions instead of writing the maths a second time, so an
engineer can test a framework implementation against them number for number.

Conventions
-----------
- Batch first. A batch of Q-values has shape ``(B, n_actions)``; rewards,
  targets and masks have shape ``(B,)``. Scalars work wherever a batch does.
- ``terminated`` is a boolean mask: a terminal transition does not bootstrap.
  Truncation (a time limit) is *not* termination and must not be passed here.
- Arg-max ties: :func:`argmax_ties` with ``rng=None`` returns the first maximal
  index (``np.argmax``); with a ``numpy.random.Generator`` it picks uniformly
  among the maximal indices. Exploration code always passes a generator.
- Losses reduce over the batch by ``reduction="mean"`` (default), ``"sum"`` or
  ``"none"`` (per-sample values); over features they always *sum*.

The checks live here; the arithmetic of the equations the learning step calls
on every batch lives in :mod:`curiousq.equations.core`, without checks, for
code that has checked its arrays already. Only NumPy and
:mod:`curiousq.validate` are imported.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from curiousq.equations import core
from curiousq.validate import finite_number, one_of, positive_int

ArrayLike = np.ndarray | float | int

# ----------------------------------------------------------------------------
# shape checks (shared by the equations below)
# ----------------------------------------------------------------------------


def _actions_last(name: str, values: np.ndarray) -> np.ndarray:
    values = np.asarray(values)
    if values.dtype.kind != "f":  # dtype.kind is ~10x cheaper than np.issubdtype
        values = values.astype(np.float64)
    if values.ndim == 0 or values.shape[-1] == 0:
        raise ValueError(f"{name} needs a non-empty last axis of actions, got shape {values.shape}")
    return values


def _mask(terminated: ArrayLike | np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    done = np.asarray(terminated)
    if done.dtype != np.bool_:
        raise TypeError(f"terminated must be boolean, got dtype {done.dtype}")
    if done.shape == shape:  # the usual batch case: nothing to broadcast
        return done
    try:
        return np.broadcast_to(done, shape)
    except ValueError:
        raise ValueError(
            f"terminated of shape {done.shape} does not match the batch shape {shape}"
        ) from None


def _batch_shape(
    a_name: str, a_shape: tuple[int, ...], b_name: str, b_shape: tuple[int, ...]
) -> tuple[int, ...]:
    """The broadcast batch shape of two arguments, or a ValueError naming both."""
    if a_shape == b_shape:
        return a_shape
    try:
        return np.broadcast_shapes(a_shape, b_shape)
    except ValueError:
        raise ValueError(
            f"{a_name} of shape {a_shape} does not match {b_name} of batch shape {b_shape}"
        ) from None


def _updated(q_sa: ArrayLike, alpha: float, target: np.ndarray | float) -> np.ndarray | float:
    """``q_sa + alpha (target - q_sa)``, keeping the shape of ``q_sa``."""
    q_sa = np.asarray(q_sa)
    if _batch_shape("q_sa", q_sa.shape, "the TD target", np.shape(target)) != q_sa.shape:
        raise ValueError(
            f"q_sa of shape {q_sa.shape} does not match the batch shape {np.shape(target)} "
            "of reward and the next-state values"
        )
    new = q_sa + alpha * (target - q_sa)
    return float(new) if np.ndim(new) == 0 else new


def argmax_ties(values: np.ndarray, rng: np.random.Generator | None = None) -> np.ndarray | int:
    """Arg-max over the last axis, with an explicit tie rule.

    Parameters
    ----------
    values : array, shape (..., n)
    rng : numpy.random.Generator, optional
        ``None``: the first maximal index (as ``np.argmax``). A generator: a
        uniformly random one among the maximal indices.

    Returns
    -------
    int for 1-D input, else an int64 array of shape ``values.shape[:-1]``.

    Examples
    --------
    >>> argmax_ties(np.array([1.0, 3.0, 3.0]))
    1
    """
    values = _actions_last("values", values)
    if np.any(np.isnan(values)):
        raise ValueError("values must not contain NaN")
    if rng is None:
        idx = np.argmax(values, axis=-1)
    else:
        is_max = values == values.max(axis=-1, keepdims=True)
        # random keys on the maximal entries only; the largest key wins
        keys = np.where(is_max, rng.random(values.shape), -1.0)
        idx = np.argmax(keys, axis=-1)
    return int(idx) if np.ndim(idx) == 0 else idx.astype(np.int64)


# ----------------------------------------------------------------------------
# Tabular Q-learning and Double Q-learning (eq. 1-2)
# ----------------------------------------------------------------------------


def q_learning_update(
    q_sa: ArrayLike,
    reward: ArrayLike,
    q_next: np.ndarray,
    alpha: float,
    gamma: float,
    terminated: ArrayLike = False,
) -> np.ndarray | float:
    r"""Eq. 1, the tabular Q-learning update.

    .. math:: Q(s,a) \leftarrow Q(s,a) + \alpha\,[\,r + \gamma \max_{a'} Q(s',a') - Q(s,a)\,]

    Parameters
    ----------
    q_sa : float or array, shape (B,)
        Current ``Q(s, a)``.
    reward : float or array, shape (B,)
    q_next : array, shape (n_actions,) or (B, n_actions)
        ``Q(s', .)``; ignored where ``terminated``.
    alpha : float in (0, 1]
    gamma : float in [0, 1]
    terminated : bool or bool array, shape (B,)

    Returns
    -------
    The new value of ``Q(s, a)``, same shape as ``q_sa``.

    Examples
    --------
    >>> q_learning_update(0.0, 1.0, np.array([0.0, 2.0]), alpha=0.5, gamma=0.9)
    1.4
    """
    alpha, gamma = (
        finite_number(alpha, "alpha", low=0.0, high=1.0, low_open=True),
        finite_number(gamma, "gamma", low=0.0, high=1.0),
    )
    q_next = _actions_last("q_next", q_next)
    target = max_q_target(reward, q_next, gamma, terminated)
    return _updated(q_sa, alpha, target)


def double_q_update(
    qa_sa: ArrayLike,
    reward: ArrayLike,
    qa_next: np.ndarray,
    qb_next: np.ndarray,
    alpha: float,
    gamma: float,
    terminated: ArrayLike = False,
) -> np.ndarray | float:
    r"""Eq. 2, the tabular Double Q-learning update of table A (evaluate with B).

    .. math:: Q_A(s,a) \leftarrow Q_A(s,a) + \alpha\,[\,r + \gamma\,
              Q_B(s', \arg\max_{a'} Q_A(s',a')) - Q_A(s,a)\,]

    The caller flips a fair coin to decide which table plays A (van Hasselt
    2010); to update B, swap the arguments. Ties in the arg-max take the first
    maximal action.

    Parameters
    ----------
    qa_sa : float or array, shape (B,)
        ``Q_A(s, a)``.
    reward : float or array, shape (B,)
    qa_next, qb_next : array, shape (n_actions,) or (B, n_actions)
        ``Q_A(s', .)`` selects the action, ``Q_B(s', .)`` evaluates it.
    alpha : float in (0, 1]
    gamma : float in [0, 1]
    terminated : bool or bool array, shape (B,)

    Examples
    --------
    >>> double_q_update(0.0, 1.0, np.array([0.0, 2.0]), np.array([5.0, 1.0]), 0.5, 0.9)
    0.95
    """
    alpha, gamma = (
        finite_number(alpha, "alpha", low=0.0, high=1.0, low_open=True),
        finite_number(gamma, "gamma", low=0.0, high=1.0),
    )
    target = double_q_target(reward, qa_next, qb_next, gamma, terminated)
    return _updated(qa_sa, alpha, target)


# ----------------------------------------------------------------------------
# TD targets (eq. 3-4 and the target of eq. 24)
# ----------------------------------------------------------------------------


def max_q_target(
    reward: ArrayLike, q_target_next: np.ndarray, gamma: float, terminated: ArrayLike = False
) -> np.ndarray | float:
    r"""The DQN target of eq. 4 (right) and eq. 24: bootstrap with the max.

    .. math:: y_t = r_t + \gamma \max_a Q(s_{t+1}, a; w^-)

    and ``y_t = r_t`` where the transition terminated.

    Parameters
    ----------
    reward : float or array, shape (B,)
    q_target_next : array, shape (n_actions,) or (B, n_actions)
        The target network's ``Q(s_{t+1}, .)``.
    gamma : float in [0, 1]
    terminated : bool or bool array, shape (B,)

    Returns
    -------
    float or array, shape (B,)

    Examples
    --------
    >>> max_q_target(np.array([1.0, 1.0]), np.array([[0.0, 2.0], [3.0, 1.0]]), 0.5,
    ...              np.array([False, True]))
    array([2., 1.])
    """
    gamma = finite_number(gamma, "gamma", low=0.0, high=1.0)
    q_target_next = _actions_last("q_target_next", q_target_next)
    batch_shape = q_target_next.shape[:-1]
    done = _mask(terminated, _batch_shape("reward", np.shape(reward), "q_target_next", batch_shape))
    y = core.max_q_target(np.asarray(reward), q_target_next, gamma, done)
    return float(y) if np.ndim(y) == 0 else y


def double_q_target(
    reward: ArrayLike,
    q_online_next: np.ndarray,
    q_target_next: np.ndarray,
    gamma: float,
    terminated: ArrayLike = False,
) -> np.ndarray | float:
    r"""Eq. 3-4: the Double DQN target. The online network selects, the target evaluates.

    .. math:: a^* = \arg\max_a Q(s_{t+1}, a; w), \qquad
              \tilde y_t = r_t + \gamma\, Q(s_{t+1}, a^*; w^-)

    By eq. 3, ``Q(s_{t+1}, a*; w^-) <= max_a Q(s_{t+1}, a; w^-)``, so
    :math:`\tilde y_t \le y_t` of :func:`max_q_target` (for ``gamma >= 0``).
    Terminal transitions give ``r_t``. Ties in the online arg-max take the first
    maximal action.

    Parameters
    ----------
    reward : float or array, shape (B,)
    q_online_next, q_target_next : array, shape (n_actions,) or (B, n_actions)
    gamma : float in [0, 1]
    terminated : bool or bool array, shape (B,)

    Examples
    --------
    >>> double_q_target(1.0, np.array([0.0, 2.0]), np.array([5.0, 1.0]), 0.5)
    1.5
    """
    gamma = finite_number(gamma, "gamma", low=0.0, high=1.0)
    q_online_next = _actions_last("q_online_next", q_online_next)
    q_target_next = _actions_last("q_target_next", q_target_next)
    if q_online_next.shape != q_target_next.shape:
        raise ValueError(
            f"q_online_next {q_online_next.shape} and q_target_next {q_target_next.shape} "
            "must have the same shape"
        )
    batch_shape = q_online_next.shape[:-1]
    done = _mask(terminated, _batch_shape("reward", np.shape(reward), "q_online_next", batch_shape))
    y = core.double_q_target(np.asarray(reward), q_online_next, q_target_next, gamma, done)
    return float(y) if np.ndim(y) == 0 else y


# ----------------------------------------------------------------------------
# Dueling decomposition (eq. 5-11)
# ----------------------------------------------------------------------------


def optimal_state_value(policy_values: np.ndarray) -> np.ndarray | float:
    r"""Eq. 6: the optimal state value is the best value any policy reaches.

    .. math:: V^*(s) = \max_\pi V_\pi(s)

    A definition rather than an algorithm: given the values of a finite set of
    policies, it takes the maximum over the policies, state by state. With a
    greedy policy on an exact ``Q*`` this is the same number as eq. 8,
    :func:`state_value`.

    Parameters
    ----------
    policy_values : array, shape (n_policies,) or (n_policies, ...)
        ``V_pi(s)`` of each policy (axis 0) at each state (the other axes).

    Returns
    -------
    float, or array of shape ``policy_values.shape[1:]``.

    Examples
    --------
    >>> optimal_state_value(np.array([[1.0, 5.0], [3.0, 2.0]]))
    array([3., 5.])
    """
    values = np.asarray(policy_values)
    if values.dtype.kind not in "fiu" or values.dtype == np.bool_:
        raise TypeError(f"policy_values must be real numbers, got dtype {values.dtype}")
    if values.ndim == 0 or values.shape[0] == 0:
        raise ValueError(
            f"policy_values needs a non-empty first axis of policies, got shape {values.shape}"
        )
    if np.any(np.isnan(values)):
        raise ValueError("policy_values must not contain NaN")
    v = values.astype(np.float64, copy=False).max(axis=0)
    return float(v) if np.ndim(v) == 0 else v


def q_from_value_and_advantage(v: ArrayLike, a: np.ndarray) -> np.ndarray:
    r"""Eq. 7: the action value is the state value plus the advantage.

    .. math:: Q^*(s, a) = V^*(s) + A^*(s, a)

    The plain sum, without the identifiability term of eq. 10-11 (see
    :func:`dueling_aggregate`): with it, any constant moved from ``A`` to ``V``
    gives the same ``Q``, which is why the dueling network cannot use it as is.

    Parameters
    ----------
    v : float or array, shape (...,)
        ``V*(s)``; broadcast over the action axis of ``a``.
    a : array, shape (..., n_actions)
        ``A*(s, .)``.

    Returns
    -------
    array, shape of ``a``.

    Examples
    --------
    >>> q_from_value_and_advantage(np.array([1.0, 2.0]), np.array([[0.0, -1.0], [-3.0, 0.0]]))
    array([[ 1.,  0.],
           [-1.,  2.]])
    """
    a = _actions_last("a", a)
    v = np.asarray(v)
    if v.dtype.kind != "f":
        v = v.astype(np.float64)
    if v.shape != a.shape[:-1]:
        raise ValueError(
            f"v of shape {v.shape} must be the batch shape {a.shape[:-1]} of a {a.shape}"
        )
    return v[..., None] + a


def state_value(q: np.ndarray) -> np.ndarray | float:
    r"""Eq. 8: under a deterministic (greedy) policy, :math:`V(s) = \max_a Q(s, a)`.

    Parameters
    ----------
    q : array, shape (n_actions,) or (B, n_actions)

    Returns
    -------
    float or array, shape (B,)

    Examples
    --------
    >>> state_value(np.array([[1.0, 3.0], [4.0, 0.0]]))
    array([3., 4.])
    """
    q = _actions_last("q", q)
    v = q.max(axis=-1)
    return float(v) if np.ndim(v) == 0 else v


def advantage(q: np.ndarray) -> np.ndarray:
    r"""Eq. 5 with eq. 8: :math:`A(s, a) = Q(s, a) - V(s)`, so that :math:`\max_a A = 0` (eq. 9).

    Parameters
    ----------
    q : array, shape (n_actions,) or (B, n_actions)

    Returns
    -------
    array, same shape as ``q``; its maximum over the last axis is 0.

    Examples
    --------
    >>> advantage(np.array([1.0, 3.0, 2.0]))
    array([-2.,  0., -1.])
    """
    q = _actions_last("q", q)
    return q - q.max(axis=-1, keepdims=True)


def dueling_aggregate(v: np.ndarray, a: np.ndarray, how: str = "max") -> np.ndarray:
    r"""Eq. 10-11: combine a value stream and an advantage stream into Q.

    ``how="max"`` (the paper, eq. 11):

    .. math:: Q(s,a) = V(s) + A(s,a) - \max_{a'} A(s,a')

    ``how="mean"`` (Wang et al. 2016, recommended there for stability):

    .. math:: Q(s,a) = V(s) + A(s,a) - \frac{1}{|\mathcal A|} \sum_{a'} A(s,a')

    Subtracting the max (or mean) makes V and A identifiable: adding a
    constant to A no longer changes Q.

    Parameters
    ----------
    v : array, shape (B,), (B, 1) or scalar
    a : array, shape (n_actions,) or (B, n_actions)

    Returns
    -------
    array, shape of ``a``.

    Examples
    --------
    >>> dueling_aggregate(np.array([1.0]), np.array([[0.0, 2.0]]))
    array([[-1.,  1.]])
    """
    a = _actions_last("a", a)
    v = np.asarray(v)
    if v.ndim == a.ndim and v.shape[-1] == 1:
        v = v[..., 0]
    if v.shape != a.shape[:-1]:
        raise ValueError(f"v of shape {v.shape} does not match a of shape {a.shape}")
    if how not in ("max", "mean"):
        raise ValueError(f"how must be 'max' or 'mean', got {how!r}")
    return core.dueling_aggregate(v, a, how)


# ----------------------------------------------------------------------------
# Exploration (eq. 12-18)
# ----------------------------------------------------------------------------


def boltzmann_probabilities(mu: np.ndarray, tau: float) -> np.ndarray:
    r"""Eq. 12, Boltzmann (softmax) action probabilities at temperature ``tau``.

    .. math:: p_i = \frac{\exp(\mu_i / \tau)}{\sum_j \exp(\mu_j / \tau)}

    Computed stably (the max is subtracted first). Limits: ``tau = 0`` is
    greedy (uniform over the maximal actions); ``tau = inf`` is uniform.

    Parameters
    ----------
    mu : array, shape (n_actions,) or (B, n_actions)
        Action values (the paper: mean reward of each action).
    tau : float >= 0

    Returns
    -------
    array, same shape as ``mu``; each row sums to 1.

    Examples
    --------
    >>> boltzmann_probabilities(np.array([0.0, np.log(3.0)]), 1.0)
    array([0.25, 0.75])
    """
    tau = finite_number(tau, "tau", low=0.0, allow_inf=True)
    mu = _actions_last("mu", mu).astype(np.float64)
    if not np.all(np.isfinite(mu)):
        raise ValueError("mu must be finite")
    if tau == 0.0:
        is_max = mu == mu.max(axis=-1, keepdims=True)
        return is_max / is_max.sum(axis=-1, keepdims=True)
    if np.isinf(tau):
        return np.full(mu.shape, 1.0 / mu.shape[-1])
    z = (mu - mu.max(axis=-1, keepdims=True)) / tau
    e = np.exp(z)
    return e / e.sum(axis=-1, keepdims=True)


def hoeffding_probability(counts: ArrayLike, u: ArrayLike) -> np.ndarray | float:
    r"""Eq. 13, Hoeffding's bound: :math:`p = \exp(-2 N(a) U(a)^2)`.

    The probability that the true mean exceeds the sample mean by more than
    ``u`` after ``counts`` samples of rewards in [0, 1].

    Examples
    --------
    >>> round(hoeffding_probability(2, 0.5), 6)  # exp(-2 * 2 * 0.25) = exp(-1)
    0.367879
    """
    counts = np.asarray(counts, dtype=np.float64)
    if np.any(counts < 0):
        raise ValueError("counts must be >= 0")
    p = np.exp(-2.0 * counts * np.asarray(u, dtype=np.float64) ** 2)
    return float(p) if np.ndim(p) == 0 else p


def hoeffding_uncertainty(p: ArrayLike, counts: ArrayLike) -> np.ndarray | float:
    r"""Eq. 14: eq. 13 solved for the uncertainty, :math:`U(a) = \sqrt{-\log p / (2 N(a))}`.

    The width ``U`` such that, after ``N(a)`` rewards in [0, 1], the true mean
    exceeds the sample mean by more than ``U`` with probability at most ``p``
    (the inverse of :func:`hoeffding_probability`). Eq. 15 then chooses
    :math:`p = 1/t` and adds 1 to the count: :func:`ucb_uncertainty`.

    Parameters
    ----------
    p : float or array in (0, 1]
    counts : int or array, ``>= 1``
        ``N(a)``; eq. 14 divides by it (eq. 15's +1 is what allows 0).

    Returns
    -------
    float, or array of the broadcast shape of ``p`` and ``counts``.

    Examples
    --------
    >>> round(hoeffding_uncertainty(np.exp(-2.0), 4), 12)
    0.5
    """
    p = np.asarray(p, dtype=np.float64)
    counts = np.asarray(counts, dtype=np.float64)
    if not np.all((p > 0.0) & (p <= 1.0)):
        raise ValueError(f"p must be in (0, 1], got {p}")
    if not np.all(np.isfinite(counts) & (counts >= 1.0)):
        raise ValueError("counts must be finite and >= 1 (eq. 14 divides by N(a))")
    u = np.sqrt(-np.log(p) / (2.0 * counts))
    return float(u) if np.ndim(u) == 0 else u


UCB_PLUS_ONE = ("count", "denominator")
"""The two readings of eq. 15's "+1" (see :func:`ucb_uncertainty`)."""


def ucb_uncertainty(t: int, counts: ArrayLike, plus_one: str = "count") -> np.ndarray | float:
    r"""Eq. 15: the uncertainty bonus, eq. 14 with :math:`p = 1/t` and the paper's +1.

    Eq. 14 (:func:`hoeffding_uncertainty`) solves eq. 13 for U:
    :math:`U = \sqrt{-\log p / (2 N)}`. With
    :math:`p = 1/t` and +1 on the count against division by zero (eq. 15, our
    reading of the paper's text, see the docs' paper page):

    .. math:: U(a) = \sqrt{\frac{\log t}{2\,(N(a) + 1)}}

    Parameters
    ----------
    t : int >= 1
        Time step (number of selections so far, counting from 1).
    counts : array, shape (n_actions,) or (B, n_actions)
        How often each action was taken, ``>= 0``.
    plus_one : {"count", "denominator"}, default "count"
        Where the "+1" goes. The paper prints ``log t / 2(N(a_t)) + 1``
        under the root, the extraction having lost the brackets: the default
        (our reading) puts it on the count, :math:`2\,(N(a) + 1)`, so that
        the bound is eq. 14 with one more (imagined) try; ``"denominator"``
        reads the print literally, :math:`2\,N(a) + 1`. Both keep an untried
        action finite.

    Examples
    --------
    >>> ucb_uncertainty(1, np.array([0, 3]))
    array([0., 0.])
    >>> np.round(ucb_uncertainty(3, np.array([0, 1]), plus_one="denominator"), 4)
    array([1.0481, 0.6051])
    """
    positive_int(t, "t")
    one_of(plus_one, "plus_one", UCB_PLUS_ONE)
    counts = np.asarray(counts, dtype=np.float64)
    if np.any(counts < 0) or not np.all(np.isfinite(counts)):
        raise ValueError("counts must be finite and >= 0")
    if plus_one == "count":
        u = np.sqrt(np.log(float(t)) / (2.0 * (counts + 1.0)))
    else:
        u = np.sqrt(np.log(float(t)) / (2.0 * counts + 1.0))
    return float(u) if np.ndim(u) == 0 else u


def ucb_select(
    q: np.ndarray,
    counts: np.ndarray,
    t: int,
    c: float = 1.0,
    rng: np.random.Generator | None = None,
    plus_one: str = "count",
) -> np.ndarray | int:
    r"""Eq. 16-17: pick :math:`\arg\max_a [\,Q(a) + c\,U(a)\,]`; ``c = 0`` is greedy (eq. 16).

    Parameters
    ----------
    q : array, shape (n_actions,) or (B, n_actions)
    counts : array, same shape as ``q``
    t : int >= 1
    c : float, finite, >= 0
        Weight of the uncertainty (1 by default).
    rng : numpy.random.Generator, optional
        Breaks ties at random (see :func:`argmax_ties`).
    plus_one : {"count", "denominator"}
        The reading of eq. 15's "+1" (see :func:`ucb_uncertainty`).

    Examples
    --------
    >>> ucb_select(np.array([1.0, 0.9]), np.array([10, 0]), t=100)
    1
    """
    c = finite_number(c, "c", low=0.0)
    q = _actions_last("q", q)
    counts = np.asarray(counts)
    if counts.shape != q.shape:
        raise ValueError(f"counts of shape {counts.shape} must match q of shape {q.shape}")
    return argmax_ties(q + c * ucb_uncertainty(t, counts, plus_one), rng)


def count_bonus(counts: ArrayLike, kind: str = "inverse") -> np.ndarray | float:
    r"""Eq. 18, the count-based intrinsic reward.

    ``kind="inverse"``: :math:`r_i = 1 / N(s_t)` (eq. 18);
    ``kind="sqrt"``: :math:`r_i = 1 / \sqrt{N(s_t)}` (the paper's pseudo-code).

    Parameters
    ----------
    counts : int or array
        Visit counts ``N(s_t) >= 1`` (count the current visit first).

    Examples
    --------
    >>> count_bonus(np.array([1, 4]), kind="sqrt")
    array([1. , 0.5])
    """
    n = np.asarray(counts, dtype=np.float64)
    if np.any(n < 1) or not np.all(np.isfinite(n)):
        raise ValueError("counts must be finite and >= 1 (count the current visit)")
    if kind == "inverse":
        r = 1.0 / n
    elif kind == "sqrt":
        r = 1.0 / np.sqrt(n)
    else:
        raise ValueError(f"kind must be 'inverse' or 'sqrt', got {kind!r}")
    return float(r) if np.ndim(r) == 0 else r


# ----------------------------------------------------------------------------
# The ICM's two models (eq. 19, 21-22)
# ----------------------------------------------------------------------------


def _phi_batch(name: str, phi: np.ndarray) -> np.ndarray:
    phi = np.asarray(phi)
    if phi.dtype.kind != "f":
        phi = phi.astype(np.float64)
    if phi.ndim != 2:
        raise ValueError(f"{name} must have shape (B, d), got {phi.shape}")
    return phi


def forward_model(
    f: Callable[[np.ndarray], np.ndarray], phi: np.ndarray, actions: np.ndarray, n_actions: int
) -> np.ndarray:
    r"""Eq. 19, the ICM forward model: :math:`\hat\phi(s_{t+1}) = f(\phi(s_t), a_t; \theta_F)`.

    What the equation fixes is the model's input: the features of the state
    and the action as a one-hot vector, side by side, ``[phi | one_hot(a)]``
    (the paper's "7 x 64 x 3" = 3 state entries + 4 actions). ``f`` is any
    network mapping that ``(B, d + n_actions)`` input to ``(B, d)``; in
    :mod:`curiousq.curiosity` it is a 64-unit MLP.

    Parameters
    ----------
    f : callable, (B, d + n_actions) -> (B, d)
    phi : array, shape (B, d)
        :math:`\phi(s_t)`.
    actions : int array, shape (B,), values in [0, n_actions)
    n_actions : int >= 1

    Returns
    -------
    array, shape (B, d): the predicted :math:`\hat\phi(s_{t+1})`.

    Examples
    --------
    >>> forward_model(lambda x: x[:, :2] + x[:, 2:4], np.zeros((1, 2)), np.array([1]), 2)
    array([[0., 1.]])
    """
    phi = _phi_batch("phi", phi)
    positive_int(n_actions, "n_actions")
    actions = np.asarray(actions)
    if not np.issubdtype(actions.dtype, np.integer):
        raise TypeError(f"actions must be integers, got dtype {actions.dtype}")
    if actions.shape != phi.shape[:1]:
        raise ValueError(f"actions must have shape ({phi.shape[0]},), got {actions.shape}")
    if actions.size and (actions.min() < 0 or actions.max() >= n_actions):
        raise ValueError(f"actions must be in [0, {n_actions}), got {actions}")
    one_hot = np.eye(n_actions, dtype=phi.dtype)[actions]
    pred = np.asarray(f(np.concatenate([phi, one_hot], axis=1)))
    if pred.shape != phi.shape:
        raise ValueError(f"f must return the shape of phi {phi.shape}, got {pred.shape}")
    return pred


def inverse_model(
    g: Callable[[np.ndarray], np.ndarray], phi: np.ndarray, phi_next: np.ndarray
) -> np.ndarray:
    r"""Eq. 21, the ICM inverse model: :math:`\hat a_t = g(\phi(s_t), \phi(s_{t+1}); \theta_I)`.

    ``g`` maps the two feature vectors side by side, ``[phi | phi_next]`` of
    shape ``(B, 2 d)`` (the paper's "6 x 64 x 4"), to one logit per action;
    :math:`\hat a_t` is their softmax, the distribution over the action that
    led from :math:`s_t` to :math:`s_{t+1}`. Eq. 22 trains :math:`\theta_I` to
    minimise the cross-entropy :math:`L_I` of eq. 26 (:func:`inverse_loss`).

    Parameters
    ----------
    g : callable, (B, 2 d) -> (B, n_actions)
    phi, phi_next : array, shape (B, d)

    Returns
    -------
    array, shape (B, n_actions): probabilities, each row sums to 1.

    Examples
    --------
    >>> g = lambda x: x[:, 2:] - x[:, :2]  # logits phi(s') - phi(s)
    >>> inverse_model(g, np.zeros((1, 2)), np.array([[0.0, np.log(3.0)]]))
    array([[0.25, 0.75]])
    """
    phi = _phi_batch("phi", phi)
    phi_next = _phi_batch("phi_next", phi_next)
    _same_shape("phi", phi, "phi_next", phi_next)
    logits = _actions_last(
        "the logits of g", np.asarray(g(np.concatenate([phi, phi_next], axis=1)))
    )
    if logits.ndim != 2 or logits.shape[0] != phi.shape[0]:
        raise ValueError(f"g must return (B={phi.shape[0]}, n_actions), got {logits.shape}")
    return np.exp(core.log_softmax(logits))


# ----------------------------------------------------------------------------
# Rewards (eq. 20, 23)
# ----------------------------------------------------------------------------


def total_reward(
    r_e: ArrayLike, r_i: ArrayLike, e_scale: float = 0.4, i_scale: float = 0.6
) -> np.ndarray | float:
    r"""Eq. 20, the reward the agent learns from: :math:`R = e_{scale}\, r_e + i_{scale}\, r_i`.

    Table 1 gives ``e_scale = 0.4`` and ``i_scale = 0.6``.

    Examples
    --------
    >>> total_reward(500.0, 1.0)
    200.6
    """
    e_scale = finite_number(e_scale, "e_scale", low=0.0)
    i_scale = finite_number(i_scale, "i_scale", low=0.0)
    r = e_scale * np.asarray(r_e, dtype=np.float64) + i_scale * np.asarray(r_i, dtype=np.float64)
    return float(r) if np.ndim(r) == 0 else r


def curiosity_reward(
    phi_next: np.ndarray, phi_next_hat: np.ndarray, eta: float = 1.0
) -> np.ndarray | float:
    r"""Eq. 23, the ICM curiosity reward: the forward model's error, weighted by eta.

    .. math:: r^{int}_t = \frac{\eta}{2}\, \lVert \hat\phi(s_{t+1}) - \phi(s_{t+1}) \rVert_2^2

    It is a reward, not a loss: nothing back-propagates through it.

    Parameters
    ----------
    phi_next, phi_next_hat : array, shape (d,) or (B, d)
    eta : float >= 0

    Returns
    -------
    float or array, shape (B,)

    Examples
    --------
    >>> curiosity_reward(np.array([[1.0, 2.0]]), np.array([[0.0, 0.0]]), eta=2.0)
    array([5.])
    """
    eta = finite_number(eta, "eta", low=0.0)
    return eta * forward_loss(phi_next_hat, phi_next, reduction="none")


# ----------------------------------------------------------------------------
# Losses (eq. 24-26 and the overall ICM loss)
# ----------------------------------------------------------------------------


def _same_shape(a_name: str, a: np.ndarray, b_name: str, b: np.ndarray) -> None:
    if a.shape != b.shape:
        raise ValueError(f"{a_name} of shape {a.shape} and {b_name} of shape {b.shape} must match")


def td_loss(
    q: np.ndarray,
    y: np.ndarray,
    weights: np.ndarray | None = None,
    huber_delta: float | None = None,
    reduction: str = "mean",
) -> np.ndarray | float:
    r"""Eq. 24, the TD loss of the Q network against a fixed target ``y``.

    .. math:: L_Q = \frac{1}{B} \sum_i w_i\, \tfrac12 (q_i - y_i)^2

    where ``y`` comes from :func:`max_q_target` (DQN) or :func:`double_q_target`
    (Double DQN) and ``w`` are prioritized-replay importance weights (1 when
    ``None``). With ``huber_delta = d`` the squared error is replaced by the
    Huber loss: :math:`\tfrac12 e^2` for :math:`|e| \le d`, else
    :math:`d(|e| - \tfrac12 d)`.

    Parameters
    ----------
    q, y : array, shape (B,)
        ``Q(s_t, a_t)`` and the TD target.
    weights : array, shape (B,), optional, >= 0
    huber_delta : float > 0, optional
    reduction : {"mean", "sum", "none"}

    Examples
    --------
    >>> td_loss(np.array([1.0, 3.0]), np.array([0.0, 0.0]))
    2.5
    """
    q = np.asarray(q)
    y = np.asarray(y)
    _same_shape("q", q, "y", y)
    if huber_delta is not None:
        huber_delta = finite_number(huber_delta, "huber_delta", low=0.0, low_open=True)
    if weights is not None:
        weights = np.asarray(weights)
        _same_shape("weights", weights, "q", q)
        if not (weights.min(initial=0.0) >= 0 and np.isfinite(weights).all()):
            raise ValueError("weights must be finite and >= 0")
    return core.td_loss(q, y, weights, huber_delta, reduction)


def forward_loss(
    pred: np.ndarray, target: np.ndarray, reduction: str = "mean"
) -> np.ndarray | float:
    r"""Eq. 25, the ICM forward loss: :math:`L_F = \tfrac12 \lVert \hat s_{t+1} - s_{t+1} \rVert^2`.

    Summed over features, reduced over the batch. The paper omits the 1/2; we
    keep it (as Pathak et al. 2017) so that the gradient is ``pred - target``
    and eq. 23 is exactly ``eta`` times the per-sample forward loss.

    Parameters
    ----------
    pred, target : array, shape (d,) or (B, d)
    reduction : {"mean", "sum", "none"}

    Examples
    --------
    >>> forward_loss(np.array([[1.0, 1.0], [0.0, 2.0]]), np.zeros((2, 2)))
    1.5
    """
    pred = np.asarray(pred)
    target = np.asarray(target)
    _same_shape("pred", pred, "target", target)
    if pred.ndim == 0:
        raise ValueError("pred must have a feature axis")
    return core.forward_loss(pred, target, reduction)


def log_softmax(logits: np.ndarray) -> np.ndarray:
    """Stable log-softmax over the last axis (log-sum-exp with the max subtracted)."""
    return core.log_softmax(_actions_last("logits", logits))


def inverse_loss(
    logits: np.ndarray, actions: np.ndarray, reduction: str = "mean"
) -> np.ndarray | float:
    r"""Eq. 26, the ICM inverse loss: cross-entropy of the true action under the softmax.

    Eq. 22, :math:`\min_{\theta_I} L_I(\hat a_t, a_t)`, is the inverse model's
    training objective: this loss, minimised over the inverse model's weights.

    .. math:: L_I = -\sum_i a_{t,i} \log \hat a_{t,i}, \qquad
              \hat a_t = \mathrm{softmax}(\text{logits})

    with :math:`a_t` one-hot, so :math:`L_I = -\log \hat a_{t, a_t}`. Computed
    from the logits with log-sum-exp, so large logits do not overflow.

    Parameters
    ----------
    logits : array, shape (B, n_actions)
    actions : int array, shape (B,), values in [0, n_actions)
    reduction : {"mean", "sum", "none"}

    Examples
    --------
    >>> round(inverse_loss(np.array([[0.0, 0.0]]), np.array([1])), 6)
    0.693147
    """
    logits = _actions_last("logits", logits)
    actions = np.asarray(actions)
    if not np.issubdtype(actions.dtype, np.integer):
        raise TypeError(f"actions must be integers, got dtype {actions.dtype}")
    if logits.ndim != 2 or actions.shape != logits.shape[:1]:
        raise ValueError(
            f"logits must be (B, n_actions) and actions (B,), "
            f"got {logits.shape} and {actions.shape}"
        )
    if actions.size and (actions.min() < 0 or actions.max() >= logits.shape[1]):
        raise ValueError(f"actions must be in [0, {logits.shape[1]}), got {actions}")
    return core.inverse_loss(core.log_softmax(logits), actions, reduction)


def icm_loss(l_inverse: ArrayLike, l_forward: ArrayLike, beta: float = 0.8) -> np.ndarray | float:
    r"""The overall ICM loss: :math:`L = (1 - \beta) L_I + \beta L_F`.

    ``beta`` is the proportion of the forward loss: the paper (Table 1) uses
    0.8; Pathak et al. 2017 use 0.2.

    Examples
    --------
    >>> icm_loss(1.0, 2.0, beta=0.8)
    1.8
    """
    beta = finite_number(beta, "beta", low=0.0, high=1.0)
    loss = (1.0 - beta) * np.asarray(l_inverse, dtype=np.float64) + beta * np.asarray(
        l_forward, dtype=np.float64
    )
    return float(loss) if np.ndim(loss) == 0 else loss


# ----------------------------------------------------------------------------
# The registry
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Equation:
    """One entry of :data:`EQUATIONS`: the paper's number, what it is, and its function."""

    number: str
    title: str
    latex: str
    function: Callable[..., object]


EQUATIONS: dict[str, Equation] = {
    e.number: e
    for e in [
        Equation(
            "1",
            "tabular Q-learning update",
            r"Q(s,a) \leftarrow Q(s,a) + \alpha [r + \gamma \max_{a'} Q(s',a') - Q(s,a)]",
            q_learning_update,
        ),
        Equation(
            "2",
            "tabular Double Q-learning update",
            r"Q_A(s,a) \leftarrow Q_A(s,a) + \alpha [r + \gamma Q_B(s', \arg\max_{a'} Q_A(s',a'))"
            r" - Q_A(s,a)]",
            double_q_update,
        ),
        Equation(
            "3",
            "the double estimate never exceeds the max",
            r"Q(s_{t+1}, a^*; w^-) \le \max_a Q(s_{t+1}, a; w^-)",
            double_q_target,
        ),
        Equation(
            "4",
            "Double DQN TD target",
            r"\tilde y_t = r_t + \gamma Q(s_{t+1}, \arg\max_a Q(s_{t+1}, a; w); w^-)",
            double_q_target,
        ),
        Equation("5", "advantage", r"A^*(s,a) = Q^*(s,a) - V^*(s)", advantage),
        Equation("6", "optimal state value", r"V^*(s) = \max_\pi V_\pi(s)", optimal_state_value),
        Equation(
            "7",
            "value plus advantage",
            r"Q^*(s,a) = V^*(s) + A^*(s,a)",
            q_from_value_and_advantage,
        ),
        Equation("8", "greedy state value", r"V^*(s) = \max_a Q^*(s,a)", state_value),
        Equation("9", "the greedy advantage peaks at 0", r"\max_a A^*(s,a) = 0", advantage),
        Equation(
            "10",
            "identifiable decomposition",
            r"Q(s,a) = V(s) + A(s,a) - \max_{a'} A(s,a')",
            dueling_aggregate,
        ),
        Equation(
            "11",
            "dueling aggregation (max or mean)",
            r"Q(s,a;w) = V(s;w_V) + A(s,a;w_A) - \max_{a'} A(s,a';w_A)",
            dueling_aggregate,
        ),
        Equation(
            "12",
            "Boltzmann exploration",
            r"p_i = \exp(\mu_i/\tau) / \sum_j \exp(\mu_j/\tau)",
            boltzmann_probabilities,
        ),
        Equation("13", "Hoeffding bound", r"p = \exp(-2 N(a) U(a)^2)", hoeffding_probability),
        Equation(
            "14",
            "Hoeffding solved for the uncertainty",
            r"U(a) = \sqrt{-\log p / (2 N(a))}",
            hoeffding_uncertainty,
        ),
        Equation(
            "15",
            "UCB uncertainty with p = 1/t",
            r"U(a) = \sqrt{\log t / (2 (N(a) + 1))}",
            ucb_uncertainty,
        ),
        Equation("16", "greedy selection", r"a_t = \arg\max_a Q(a)", ucb_select),
        Equation("17", "UCB selection", r"a_t = \arg\max_a [Q(a) + c U(a)]", ucb_select),
        Equation("18", "count-based intrinsic reward", r"r_i = 1 / N(s_t)", count_bonus),
        Equation(
            "19",
            "ICM forward model",
            r"\hat\phi(s_{t+1}) = f(\phi(s_t), a_t; \theta_F)",
            forward_model,
        ),
        Equation("20", "total reward", r"R = e_{scale} r_e + i_{scale} r_i", total_reward),
        Equation(
            "21",
            "ICM inverse model",
            r"\hat a_t = g(\phi(s_t), \phi(s_{t+1}); \theta_I)",
            inverse_model,
        ),
        Equation(
            "22",
            "inverse objective (the loss of eq. 26, minimised)",
            r"\min_{\theta_I} L_I(\hat a_t, a_t)",
            inverse_loss,
        ),
        Equation(
            "23",
            "curiosity reward",
            r"r^{int}_t = \frac{\eta}{2} \lVert \hat\phi(s_{t+1}) - \phi(s_{t+1}) \rVert^2",
            curiosity_reward,
        ),
        Equation(
            "24",
            "TD loss",
            r"L_Q = \frac12 [Q(s_t,a_t) - y_t]^2",
            td_loss,
        ),
        Equation(
            "25",
            "ICM forward loss",
            r"L_F = \frac12 \lVert \hat s_{t+1} - s_{t+1} \rVert^2",
            forward_loss,
        ),
        Equation(
            "26", "ICM inverse loss", r"L_I = -\sum_i a_{t,i} \log \hat a_{t,i}", inverse_loss
        ),
        Equation("ICM", "overall ICM loss", r"L = (1 - \beta) L_I + \beta L_F", icm_loss),
    ]
}
"""Paper equation number -> :class:`Equation`, all 26 in order, then ``"ICM"``
(the overall ICM loss, unnumbered in the paper). Two numbers can share a
function: eq. 3-4 (the Double DQN target and its bound), 5 and 9 (the
advantage and its zero maximum), 10-11, 16-17 (``c = 0`` is greedy) and 22, 26
(the inverse loss and the objective that minimises it). Eq. 19 and 21 take the
network as an argument; :mod:`curiousq.curiosity` supplies trained ones."""
