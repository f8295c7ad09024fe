r"""One small pure function per numbered equation of the paper.

Zhao et al., "Application of an Improved Double Q-Learning Algorithm in Ground
Mobile Robots", *Symmetry* 2025. The equation numbers are the paper's; the
restored forms are in ``shared/paper/NOTES.md``. Everything else in curiousq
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

Only NumPy is imported here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

ArrayLike = np.ndarray | float | int

# ----------------------------------------------------------------------------
# validation helpers (shared by all equations)
# ----------------------------------------------------------------------------


def _check_range(
    name: str, value: float, lo: float, hi: float, *, lo_open: bool = False, hi_open: bool = False
) -> float:
    if type(value) is not float and (  # a plain float, the common case, skips the isinstance
        isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating)
    ):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__}")
    v = float(value)
    below = v <= lo if lo_open else v < lo
    above = v >= hi if hi_open else v > hi
    if v != v or below or above:  # v != v: NaN
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        raise ValueError(f"{name} must be in {left}{lo}, {hi}{right}, got {value!r}")
    return v


def _check_alpha(alpha: float) -> float:
    return _check_range("alpha", alpha, 0.0, 1.0, lo_open=True)


def _check_gamma(gamma: float) -> float:
    return _check_range("gamma", gamma, 0.0, 1.0)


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


def _reduce(values: np.ndarray, reduction: str) -> np.ndarray | float:
    # sum() / size: np.mean's generic machinery is slow on small batches
    if reduction == "mean":
        return float(values.sum() / values.size)
    if reduction == "sum":
        return float(values.sum())
    if reduction == "none":
        return values
    raise ValueError(f"reduction must be 'mean', 'sum' or 'none', got {reduction!r}")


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
    alpha, gamma = _check_alpha(alpha), _check_gamma(gamma)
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
    alpha, gamma = _check_alpha(alpha), _check_gamma(gamma)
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
    gamma = _check_gamma(gamma)
    q_target_next = _actions_last("q_target_next", q_target_next)
    batch_shape = q_target_next.shape[:-1]
    done = _mask(terminated, _batch_shape("reward", np.shape(reward), "q_target_next", batch_shape))
    y = _max_q_target(np.asarray(reward), q_target_next, gamma, done)
    return float(y) if np.ndim(y) == 0 else y


def _max_q_target(
    reward: np.ndarray, q_target_next: np.ndarray, gamma: float, done: np.ndarray
) -> np.ndarray:
    """:func:`max_q_target` without the checks: as :func:`_double_q_target`."""
    return reward + gamma * np.where(done, 0.0, q_target_next.max(axis=-1))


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
    gamma = _check_gamma(gamma)
    q_online_next = _actions_last("q_online_next", q_online_next)
    q_target_next = _actions_last("q_target_next", q_target_next)
    if q_online_next.shape != q_target_next.shape:
        raise ValueError(
            f"q_online_next {q_online_next.shape} and q_target_next {q_target_next.shape} "
            "must have the same shape"
        )
    batch_shape = q_online_next.shape[:-1]
    done = _mask(terminated, _batch_shape("reward", np.shape(reward), "q_online_next", batch_shape))
    y = _double_q_target(np.asarray(reward), q_online_next, q_target_next, gamma, done)
    return float(y) if np.ndim(y) == 0 else y


def _double_q_target(
    reward: np.ndarray,
    q_online_next: np.ndarray,
    q_target_next: np.ndarray,
    gamma: float,
    done: np.ndarray,
) -> np.ndarray:
    """:func:`double_q_target` without the checks (the agent's hot path): float arrays
    ``(..., n_actions)``, ``done`` a bool array of the batch shape."""
    a_star = np.argmax(q_online_next, axis=-1)
    if q_target_next.ndim == 2:  # the usual (B, n_actions) batch: plain fancy indexing
        evaluated = q_target_next[np.arange(a_star.size), a_star]
    else:
        evaluated = np.take_along_axis(q_target_next, a_star[..., None], axis=-1)[..., 0]
    return reward + gamma * np.where(done, 0.0, evaluated)


# ----------------------------------------------------------------------------
# Dueling decomposition (eq. 5-11)
# ----------------------------------------------------------------------------


def state_value(q: np.ndarray) -> np.ndarray | float:
    r"""Eq. 8: under a deterministic (greedy) policy, :math:`V(s) = \max_a Q(s, a)`.

    Parameters
    ----------
    q : array, shape (n_actions,) or (B, n_actions)

    Returns
    -------
    float or array, shape (B,)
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
    return _dueling_aggregate(v, a, how)


def _dueling_aggregate(v: np.ndarray, a: np.ndarray, how: str) -> np.ndarray:
    """:func:`dueling_aggregate` without the checks: ``v`` of shape ``a.shape[:-1]``."""
    baseline = a.max(axis=-1, keepdims=True) if how == "max" else a.mean(axis=-1, keepdims=True)
    return v[..., None] + a - baseline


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
    tau = _check_range("tau", tau, 0.0, np.inf)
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
    """
    counts = np.asarray(counts, dtype=np.float64)
    if np.any(counts < 0):
        raise ValueError("counts must be >= 0")
    p = np.exp(-2.0 * counts * np.asarray(u, dtype=np.float64) ** 2)
    return float(p) if np.ndim(p) == 0 else p


def ucb_uncertainty(t: int, counts: ArrayLike) -> np.ndarray | float:
    r"""Eq. 14-15: the uncertainty bonus, with :math:`p = 1/t` and the paper's +1.

    Eq. 14 solves eq. 13 for U: :math:`U = \sqrt{-\log p / (2 N)}`. With
    :math:`p = 1/t` and +1 on the count against division by zero (eq. 15, our
    reading, NOTES.md):

    .. math:: U(a) = \sqrt{\frac{\log t}{2\,(N(a) + 1)}}

    Parameters
    ----------
    t : int >= 1
        Time step (number of selections so far, counting from 1).
    counts : array, shape (n_actions,) or (B, n_actions)
        How often each action was taken, ``>= 0``.

    Examples
    --------
    >>> ucb_uncertainty(1, np.array([0, 3]))
    array([0., 0.])
    """
    if isinstance(t, bool) or not isinstance(t, int | np.integer) or t < 1:
        raise ValueError(f"t must be an integer >= 1, got {t!r}")
    counts = np.asarray(counts, dtype=np.float64)
    if np.any(counts < 0) or not np.all(np.isfinite(counts)):
        raise ValueError("counts must be finite and >= 0")
    u = np.sqrt(np.log(float(t)) / (2.0 * (counts + 1.0)))
    return float(u) if np.ndim(u) == 0 else u


def ucb_select(
    q: np.ndarray,
    counts: np.ndarray,
    t: int,
    c: float = 1.0,
    rng: np.random.Generator | None = None,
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

    Examples
    --------
    >>> ucb_select(np.array([1.0, 0.9]), np.array([10, 0]), t=100)
    1
    """
    c = _check_range("c", c, 0.0, np.inf, hi_open=True)
    q = _actions_last("q", q)
    counts = np.asarray(counts)
    if counts.shape != q.shape:
        raise ValueError(f"counts of shape {counts.shape} must match q of shape {q.shape}")
    return argmax_ties(q + c * ucb_uncertainty(t, counts), rng)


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
    e_scale = _check_range("e_scale", e_scale, 0.0, np.inf)
    i_scale = _check_range("i_scale", i_scale, 0.0, np.inf)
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
    eta = _check_range("eta", eta, 0.0, np.inf)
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
        huber_delta = _check_range("huber_delta", huber_delta, 0.0, np.inf, lo_open=True)
    if weights is not None:
        weights = np.asarray(weights)
        _same_shape("weights", weights, "q", q)
        if not (weights.min(initial=0.0) >= 0 and np.isfinite(weights).all()):
            raise ValueError("weights must be finite and >= 0")
    return _td_loss(q, y, weights, huber_delta, reduction)


def _td_loss(
    q: np.ndarray,
    y: np.ndarray,
    weights: np.ndarray | None,
    huber_delta: float | None,
    reduction: str,
) -> np.ndarray | float:
    """:func:`td_loss` without the checks: arrays of one shape, weights finite and >= 0."""
    err = q - y
    if huber_delta is None:
        per = 0.5 * err**2
    else:
        abs_err = np.abs(err)
        d = huber_delta
        per = np.where(abs_err <= d, 0.5 * err**2, d * (abs_err - 0.5 * d))
    if weights is not None:
        per = weights * per
    return _reduce(per, reduction)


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
    return _forward_loss(pred, target, reduction)


def _forward_loss(pred: np.ndarray, target: np.ndarray, reduction: str) -> np.ndarray | float:
    """:func:`forward_loss` without the checks: arrays of one shape ``(..., d)``."""
    diff = pred - target
    per = 0.5 * np.sum(diff * diff, axis=-1)
    return _reduce(per, reduction)


def log_softmax(logits: np.ndarray) -> np.ndarray:
    """Stable log-softmax over the last axis (log-sum-exp with the max subtracted)."""
    return _log_softmax(_actions_last("logits", logits))


def _log_softmax(logits: np.ndarray) -> np.ndarray:
    """:func:`log_softmax` of a float array, without the checks."""
    z = logits - logits.max(axis=-1, keepdims=True)
    return z - np.log(np.sum(np.exp(z), axis=-1, keepdims=True))


def inverse_loss(
    logits: np.ndarray, actions: np.ndarray, reduction: str = "mean"
) -> np.ndarray | float:
    r"""Eq. 26, the ICM inverse loss: cross-entropy of the true action under the softmax.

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
    return _inverse_loss(_log_softmax(logits), actions, reduction)


def _inverse_loss(log_probs: np.ndarray, actions: np.ndarray, reduction: str) -> np.ndarray | float:
    """:func:`inverse_loss` from the log-softmax ``(B, n)`` and valid actions ``(B,)``."""
    return _reduce(-log_probs[np.arange(actions.shape[0]), actions], reduction)


def icm_loss(l_inverse: ArrayLike, l_forward: ArrayLike, beta: float = 0.8) -> np.ndarray | float:
    r"""The overall ICM loss: :math:`L = (1 - \beta) L_I + \beta L_F`.

    ``beta`` is the proportion of the forward loss: the paper (Table 1) uses
    0.8; Pathak et al. 2017 use 0.2.

    Examples
    --------
    >>> icm_loss(1.0, 2.0, beta=0.8)
    1.8
    """
    beta = _check_range("beta", beta, 0.0, 1.0)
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
        Equation("5", "advantage", r"A(s,a) = Q(s,a) - V(s)", advantage),
        Equation("8", "greedy state value", r"V(s) = \max_a Q(s,a)", state_value),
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
        Equation("14", "UCB uncertainty", r"U(a) = \sqrt{-\log p / (2 N(a))}", ucb_uncertainty),
        Equation(
            "15",
            "UCB uncertainty with p = 1/t",
            r"U(a) = \sqrt{\log t / (2 (N(a) + 1))}",
            ucb_uncertainty,
        ),
        Equation("16", "greedy selection", r"a_t = \arg\max_a Q(a)", ucb_select),
        Equation("17", "UCB selection", r"a_t = \arg\max_a [Q(a) + c U(a)]", ucb_select),
        Equation("18", "count-based intrinsic reward", r"r_i = 1 / N(s_t)", count_bonus),
        Equation("20", "total reward", r"R = e_{scale} r_e + i_{scale} r_i", total_reward),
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
"""Paper equation number -> :class:`Equation`. Eq. 6, 7 and 9 are definitions
realised by eq. 5, 8 and 10; eq. 19, 21 and 22 are the ICM's networks
(:mod:`curiousq.curiosity`)."""
