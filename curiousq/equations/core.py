r"""The equations without their checks: the library's internal API for hot paths.

Each function here is the arithmetic of the function of the same name in
:mod:`curiousq.equations`, which checks its arguments (types, shapes, ranges)
and then calls this one. The library's classes check their inputs once, where
data enters (a constructor, :meth:`curiousq.agents.Agent.observe`, a replay
buffer's ``add``), and then call these on arrays they made themselves, so a
learning step does not repeat the checks at every level.

Not for users: these trust their arguments. Call :mod:`curiousq.equations`
instead; it gives the same numbers, bit for bit (a test checks it).
"""

from __future__ import annotations

import numpy as np


def reduce(values: np.ndarray, reduction: str) -> np.ndarray | float:
    """Reduce per-sample values over the batch: ``"mean"``, ``"sum"`` (floats) or ``"none"``."""
    # sum() / size: np.mean's generic machinery is slow on small batches
    if reduction == "mean":
        return float(values.sum() / values.size)
    if reduction == "sum":
        return float(values.sum())
    if reduction == "none":
        return values
    raise ValueError(f"reduction must be 'mean', 'sum' or 'none', got {reduction!r}")


def max_q_target(
    reward: np.ndarray, q_target_next: np.ndarray, gamma: float, done: np.ndarray
) -> np.ndarray:
    r"""Eq. 24's target :math:`r + \gamma \max_a Q(s', a; w^-)`, 0 bootstrap where ``done``.

    ``reward`` (B,), ``q_target_next`` (B, n_actions), ``done`` a bool array (B,).
    """
    return reward + gamma * np.where(done, 0.0, q_target_next.max(axis=-1))


def double_q_target(
    reward: np.ndarray,
    q_online_next: np.ndarray,
    q_target_next: np.ndarray,
    gamma: float,
    done: np.ndarray,
) -> np.ndarray:
    """Eq. 3-4: the online network's arg-max (first on ties), valued by the target network.

    ``q_online_next`` and ``q_target_next`` are float arrays ``(..., n_actions)``,
    ``reward`` and the bool ``done`` have the batch shape.
    """
    a_star = np.argmax(q_online_next, axis=-1)
    if q_target_next.ndim == 2:  # the usual (B, n_actions) batch: plain fancy indexing
        evaluated = q_target_next[np.arange(a_star.size), a_star]
    else:
        evaluated = np.take_along_axis(q_target_next, a_star[..., None], axis=-1)[..., 0]
    return reward + gamma * np.where(done, 0.0, evaluated)


def dueling_aggregate(v: np.ndarray, a: np.ndarray, how: str) -> np.ndarray:
    """Eq. 11 (``how="max"``) or Wang et al.'s mean: ``v[..., None] + a - baseline(a)``.

    ``v`` has shape ``a.shape[:-1]``; ``how`` is ``"max"`` or ``"mean"``.
    """
    baseline = a.max(axis=-1, keepdims=True) if how == "max" else a.mean(axis=-1, keepdims=True)
    return v[..., None] + a - baseline


def td_loss(
    q: np.ndarray,
    y: np.ndarray,
    weights: np.ndarray | None,
    huber_delta: float | None,
    reduction: str,
) -> np.ndarray | float:
    """Eq. 24: ``mean_i w_i * 0.5 (q_i - y_i)^2`` (Huber with ``huber_delta``).

    ``q``, ``y`` and ``weights`` (None: all 1) have one shape; weights finite and >= 0.
    """
    err = q - y
    if huber_delta is None:
        per = 0.5 * err**2
    else:
        abs_err = np.abs(err)
        d = huber_delta
        per = np.where(abs_err <= d, 0.5 * err**2, d * (abs_err - 0.5 * d))
    if weights is not None:
        per = weights * per
    return reduce(per, reduction)


def forward_loss(pred: np.ndarray, target: np.ndarray, reduction: str) -> np.ndarray | float:
    """Eq. 25: ``0.5 * ||pred - target||^2`` summed over the last axis ``(..., d)``, reduced."""
    diff = pred - target
    per = 0.5 * np.sum(diff * diff, axis=-1)
    return reduce(per, reduction)


def log_softmax(logits: np.ndarray) -> np.ndarray:
    """Log-softmax over the last axis of a float array (the max subtracted first)."""
    z = logits - logits.max(axis=-1, keepdims=True)
    return z - np.log(np.sum(np.exp(z), axis=-1, keepdims=True))


def inverse_loss(log_probs: np.ndarray, actions: np.ndarray, reduction: str) -> np.ndarray | float:
    """Eq. 26: ``-log p(a_i)`` from the log-softmax ``(B, n)`` and actions ``(B,)`` in range."""
    return reduce(-log_probs[np.arange(actions.shape[0]), actions], reduction)


# ----------------------------------------------------------------------------
# Gradients of the losses with respect to the prediction (batch mean)
# ----------------------------------------------------------------------------


def td_loss_grad(
    td_error: np.ndarray, weights: np.ndarray | None, huber_delta: float | None
) -> np.ndarray:
    """``dL/dq_i`` of eq. 24 (mean over the batch): ``w_i clip(e_i, -d, d) / B``, ``e = q - y``.

    Without ``huber_delta`` there is no clip; without ``weights`` all are 1.
    """
    grad = td_error if huber_delta is None else np.clip(td_error, -huber_delta, huber_delta)
    if weights is not None:
        grad = grad * weights
    return grad / td_error.shape[0]


def forward_loss_grad(pred: np.ndarray, target: np.ndarray) -> np.ndarray:
    """``dL/dpred`` of eq. 25 (mean over the batch): ``(pred - target) / B``, dtype of ``pred``."""
    return ((pred - target) / pred.shape[0]).astype(pred.dtype, copy=False)


def inverse_loss_grad(log_probs: np.ndarray, actions: np.ndarray) -> np.ndarray:
    """``dL/dlogits`` of eq. 26 (mean over the batch): ``(softmax(z) - onehot(a)) / B``.

    From the log-softmax ``(B, n)`` and the actions ``(B,)``.
    """
    batch = log_probs.shape[0]
    grad = np.exp(log_probs)
    grad[np.arange(batch), actions] -= 1.0
    grad /= batch
    return grad
