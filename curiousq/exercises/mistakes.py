"""Named mistakes (and the edge cases that expose them) shared by the exercises and the kit.

The exercise checker (:mod:`curiousq.exercises`) and the testing kit
(:mod:`curiousq.testing`) diagnose a wrong answer the same way: by finding the
named wrong variant it equals on the failing case. The variants of one
notebook's exercises live in its ``nbNN`` module; this module holds those the
kit needs for equations that no exercise covers with mistakes yet (the dueling
aggregation and its gradient, Boltzmann and UCB probabilities, epsilon
schedules), in dicts ``{diagnosis: variant}`` ready for an
:class:`~curiousq.exercises.engine.Exercise`'s ``mistakes``. A diagnosis is
written to follow "likely mistake: ".

It also holds :func:`dueling_backward`, the exact gradient of eq. 11 through
the library's own :class:`~curiousq.nn.DuelingHead` (not a second copy of it).
"""

from __future__ import annotations

import numpy as np

from curiousq.explore import LinearSchedule, StepSchedule
from curiousq.nn import DuelingHead

# ------------------------------------------------------------- the dueling aggregation (eq. 11)


def dueling_backward(
    v: np.ndarray, a: np.ndarray, grad_q: np.ndarray, how: str = "max"
) -> tuple[np.ndarray, np.ndarray]:
    r"""``(dL/dV, dL/dA)`` of eq. 11 (``how="max"``) or its mean form, from ``G = dL/dQ``.

    The library's :class:`~curiousq.nn.DuelingHead` run on the features
    ``h = [V | A]`` with an identity ``streams`` layer, so that ``dL/dh`` is
    ``dL/d[V | A]``: ``dL/dV = sum_a G`` and ``dL/dA = G - S onehot(argmax A)``
    (max; ties: the first maximal advantage) or ``G - S / n`` (mean).
    Shapes: ``v`` (B,), ``a`` and ``grad_q`` (B, n); returns (B,) and (B, n).
    """
    a = np.asarray(a)
    b, n = a.shape
    head = DuelingHead(1 + n, n, how, seed=0, dtype=a.dtype)
    head.streams.W[...] = np.eye(1 + n, dtype=a.dtype)
    head.streams.b[...] = 0.0
    h = np.concatenate([np.asarray(v, dtype=a.dtype).reshape(b, 1), a], axis=1)
    head.forward(h)
    g = head.backward(np.asarray(grad_q, dtype=a.dtype))
    return g[:, 0], g[:, 1:]


def _agg_mean(v, a):
    return v[:, None] + a - a.mean(axis=1, keepdims=True)


def _agg_max(v, a):
    return v[:, None] + a - a.max(axis=1, keepdims=True)


def _agg_none(v, a):
    return v[:, None] + a


def _agg_mean_batch_axis(v, a):
    return v[:, None] + a - a.mean(axis=0, keepdims=True)


def _agg_from_q(v, a):  # the max of V + A subtracted: V cancels
    q = v[:, None] + a
    return q - q.max(axis=1, keepdims=True)


DUELING_MISTAKES = {
    "max": {  # with notebook 03's identifiable_q mistakes (V + A, the max over axis 0)
        "the advantage mean where the max was asked (eq. 11 subtracts max_a' A)": _agg_mean,
        "the max of V + A subtracted (V cancels out)": _agg_from_q,
    },
    "mean": {
        "the advantage max where the mean was asked": _agg_max,
        "V + A without subtracting the mean (V and A are then not identifiable)": _agg_none,
        "the mean over the batch (axis 0) instead of over the actions": _agg_mean_batch_axis,
    },
}
"""Wrong variants ``(v, a) -> Q`` of the dueling aggregation, by the aggregation asked."""


def _rows(x):
    return np.arange(x.shape[0])


def _grad_max(v, a, grad_q):
    return dueling_backward(v, a, grad_q, "max")


def _grad_max_constant(v, a, grad_q):  # no gradient through the subtracted max
    return grad_q.sum(axis=1), grad_q.copy()


def _grad_last_tie(v, a, grad_q):
    n = a.shape[1]
    k = n - 1 - a[:, ::-1].argmax(axis=1)
    s = grad_q.sum(axis=1)
    da = grad_q.copy()
    da[_rows(a), k] -= s
    return s, da


def _grad_every_tie(v, a, grad_q):  # the max's gradient to every maximal advantage
    s = grad_q.sum(axis=1)
    is_max = a == a.max(axis=1, keepdims=True)
    return s, grad_q - s[:, None] * is_max


def _grad_sign(v, a, grad_q):
    s = grad_q.sum(axis=1)
    da = grad_q.copy()
    da[_rows(a), a.argmax(axis=1)] += s
    return s, da


DUELING_GRADIENT_MISTAKES = {
    "max": {  # with notebook 03's dueling_backward mistakes (the mean's gradient, no -S, ...)
        "a tie sent to the last maximal advantage, not the first": _grad_last_tie,
        "the gradient of the max sent to every maximal advantage at a tie": _grad_every_tie,
        "the subtracted max's gradient added instead of subtracted": _grad_sign,
    },
    "mean": {
        "the max's gradient where the mean was asked": _grad_max,
        "no gradient through the subtracted mean (it is not a constant)": _grad_max_constant,
    },
}
"""Wrong variants ``(v, a, grad_q) -> (dV, dA)`` of the dueling gradient."""

DUELING_TIES = {  # exact ties among the advantages: the tie rule shows in the gradient
    "v": np.array([0.5, -1.0, 2.0]),
    "a": np.array([[1.0, 1.0, 0.0, -1.0], [0.0, 2.0, 2.0, 2.0], [3.0, -3.0, 0.5, 3.0]]),
    "grad_q": np.array([[0.5, -1.0, 2.0, 0.25], [1.0, 1.0, -0.5, 0.0], [-2.0, 0.5, 1.0, 1.5]]),
}

# ------------------------------------------------------------------ Boltzmann (eq. 12)


def _boltzmann_naive(mu, tau):
    with np.errstate(over="ignore", invalid="ignore"):
        e = np.exp(mu / tau)
        return e / e.sum(axis=-1, keepdims=True)


def _boltzmann_times_tau(mu, tau):
    z = mu * tau
    e = np.exp(z - z.max(axis=-1, keepdims=True))
    return e / e.sum(axis=-1, keepdims=True)


def _boltzmann_no_tau(mu, tau):
    e = np.exp(mu - mu.max(axis=-1, keepdims=True))
    return e / e.sum(axis=-1, keepdims=True)


def _boltzmann_batch_axis(mu, tau):
    z = mu / tau
    e = np.exp(z - z.max(axis=0, keepdims=True))
    return e / e.sum(axis=0, keepdims=True)


BOLTZMANN_MISTAKES = {
    "exp(mu / tau) without subtracting the max (it overflows for mu / tau of order 1e3)": (
        _boltzmann_naive
    ),
    "mu * tau where eq. 12 divides by the temperature": _boltzmann_times_tau,
    "the temperature left out (softmax of mu)": _boltzmann_no_tau,
    "the softmax over the batch (axis 0) instead of over the actions": _boltzmann_batch_axis,
}
"""Wrong variants ``(mu, tau) -> p`` of eq. 12."""

BOLTZMANN_LARGE = {  # mu / tau of order 1e3: a softmax without the max subtracted overflows
    "mu": np.array([[1000.0, 998.0, 1001.0, -5.0], [3.0, 1.0, 2.0, 0.0]]),
    "tau": 0.5,
}

# ------------------------------------------------------------------ UCB (eq. 15)


def _ucb_denominator(t, counts):
    return np.sqrt(np.log(float(t)) / (2.0 * np.asarray(counts, dtype=float) + 1.0))


def _ucb_no_sqrt(t, counts):
    return np.log(float(t)) / (2.0 * (np.asarray(counts, dtype=float) + 1.0))


def _ucb_log_t_plus_one(t, counts):
    return np.sqrt(np.log(float(t) + 1.0) / (2.0 * (np.asarray(counts, dtype=float) + 1.0)))


def _ucb_no_two(t, counts):
    return np.sqrt(np.log(float(t)) / (np.asarray(counts, dtype=float) + 1.0))


def _ucb_no_plus_one(t, counts):
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.sqrt(np.log(float(t)) / (2.0 * np.asarray(counts, dtype=float)))


UCB_MISTAKES = {
    "count": {
        "the +1 on the denominator, 2 N + 1 (the literal print; curiousq reads 2 (N + 1))": (
            _ucb_denominator
        ),
        "the square root is missing": _ucb_no_sqrt,
        "log(t + 1) instead of log t": _ucb_log_t_plus_one,
        "the 2 of Hoeffding's bound is missing": _ucb_no_two,
        "no +1 on the count (an untried action's bonus is infinite)": _ucb_no_plus_one,
    },
    "denominator": {
        "the +1 on the count, 2 (N + 1), where 2 N + 1 was asked": (
            lambda t, counts: np.sqrt(
                np.log(float(t)) / (2.0 * (np.asarray(counts, dtype=float) + 1.0))
            )
        ),
        "the square root is missing": lambda t, counts: _ucb_denominator(t, counts) ** 2,
        "no +1 (an untried action's bonus is infinite)": _ucb_no_plus_one,
    },
}
"""Wrong variants ``(t, counts) -> U`` of eq. 15, by the reading of its "+1"."""

UCB_UNTRIED = {"t": 10, "counts": np.array([[0, 1, 5, 0], [3, 0, 2, 7]])}
"""Untried actions (N = 0) beside tried ones."""

# ------------------------------------------------------------------ epsilon schedules


class _AtOrAbove(StepSchedule):
    def __call__(self, episode: int, total: int) -> float:
        value = self.start
        for threshold, v in self.steps:
            if episode / total >= threshold:
                value = v
        return value


def _paper_like(cls):
    return cls(0.7, ((0.4, 0.3), (0.8, 0.05)))


def _greedy_probability(episode: int, total: int) -> float:
    return 1.0 - _paper_like(StepSchedule)(episode, total)


def _counted_from_one(episode: int, total: int) -> float:
    return _paper_like(StepSchedule)(min(episode + 1, total - 1), total)


PAPER_SCHEDULE_MISTAKES = {
    "the thresholds compared with >= (the paper's test is strict: at 40 % the old value holds)": (
        _paper_like(_AtOrAbove)
    ),
    "epsilon as the probability of the greedy action (1 - epsilon): curiousq's epsilon is "
    "the probability of a random action": _greedy_probability,
    "the progress counted from episode 1, (episode + 1) / total": _counted_from_one,
    "a linear decay from 0.7 to 0.05 where the paper steps": LinearSchedule(0.7, 0.05),
}
"""Wrong variants ``(episode, total) -> epsilon`` of :func:`~curiousq.explore.paper_schedule`."""
