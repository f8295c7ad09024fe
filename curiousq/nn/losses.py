r"""Losses that return ``(loss, grad)``: the value and its gradient with respect to the prediction.

The value of each loss is computed by the paper's equation in
`curiousq.equations` (so the maths lives in one place); this module adds
the gradient, which is what `Module.backward` takes. All three losses
**average over the batch** (divide by ``B``); over features they **sum**.

| loss | value: mean over the batch of | gradient w.r.t. the prediction |
|---|---|---|
| `td_loss` (eq. 24) | `w_i (q_i - y_i)^2 / 2` | `w_i (q_i - y_i) / B` |
| ... with `huber_delta = d` | `w_i huber_d(q_i - y_i)` | `w_i clip(q_i - y_i, -d, d) / B` |
| `squared_error_loss` (eq. 25) | `||p_i - t_i||^2 / 2` | `(p_i - t_i) / B` |
| `cross_entropy_loss` (eq. 26) | `-log softmax(z_i)[a_i]` | `(softmax(z_i) - onehot(a_i)) / B` |

Compared with PyTorch: ``td_loss`` is ``0.5 * F.mse_loss(q, y)`` (1-D ``q``);
with ``huber_delta = 1`` it is ``F.smooth_l1_loss(q, y)``;
``squared_error_loss`` is ``0.5 * d * F.mse_loss(pred, target)`` for ``d``
features; ``cross_entropy_loss`` is ``F.cross_entropy(logits, actions)``.
"""

from __future__ import annotations

import numpy as np

from curiousq import equations
from curiousq.equations import core
from curiousq.nn.module import FLOAT_DTYPES


def _float_array(x: object, name: str) -> np.ndarray:
    if not isinstance(x, np.ndarray):
        raise TypeError(f"{name} must be a numpy array, got {type(x).__name__}")
    if x.dtype not in FLOAT_DTYPES:
        raise TypeError(f"{name} must be a float32 or float64 array, got dtype {x.dtype}")
    if x.ndim == 0 or x.shape[0] == 0:
        raise ValueError(f"{name} must hold a non-empty batch (batch first), got shape {x.shape}")
    if not np.isfinite(x).all():
        raise ValueError(f"{name} must be finite, got NaN or inf")
    return x


def _actions(actions: object, batch: int, n: int) -> np.ndarray:
    if not isinstance(actions, np.ndarray) or actions.dtype.kind not in "iu":
        raise TypeError("actions must be an integer numpy array of shape (B,)")
    if actions.shape != (batch,):
        raise ValueError(f"actions must have shape ({batch},), got {actions.shape}")
    if batch and (actions.min() < 0 or actions.max() >= n):
        raise ValueError(
            f"actions must be in [0, {n}), got values from {actions.min()} to {actions.max()}"
        )
    return actions


def td_loss(
    q: np.ndarray,
    y: np.ndarray,
    *,
    actions: np.ndarray | None = None,
    weights: np.ndarray | None = None,
    huber_delta: float | None = None,
) -> tuple[float, np.ndarray]:
    r"""Eq. 24, the TD loss and its gradient.

    $$L = \frac1B \sum_i w_i \tfrac12 (q_i - y_i)^2$$

    Parameters
    ----------
    q : ndarray, float, shape (B,) or (B, n_actions)
        ``Q(s_i, a_i)``; or all Q values of the batch, in which case ``actions``
        picks one per row and the gradient is zero for the other actions.
    y : ndarray, shape (B,)
        The TD target (a constant: no gradient flows into it).
    actions : int ndarray, shape (B,), optional
        Required when ``q`` is 2-D.
    weights : ndarray, shape (B,), optional, >= 0
        Importance-sampling weights of prioritized replay (1 when omitted).
    huber_delta : float > 0, optional
        Use the Huber loss with this threshold instead of the squared error.

    Returns
    -------
    loss : float
    grad : ndarray, shape and dtype of ``q``
        ``dL/dq``.

    Examples
    --------
    >>> q = np.array([[1.0, 5.0], [3.0, 0.0]])
    >>> loss, grad = td_loss(q, np.array([0.0, 0.0]), actions=np.array([0, 0]))
    >>> loss  # (1/2) (1^2 + 3^2) / 2
    2.5
    >>> grad
    array([[0.5, 0. ],
           [1.5, 0. ]])
    """
    q = _float_array(q, "q")
    if q.ndim == 2:
        if actions is None:
            raise ValueError("q is 2-D (B, n_actions): pass actions (B,) to pick Q(s, a)")
        q_sa = q[np.arange(q.shape[0]), _actions(actions, q.shape[0], q.shape[1])]
    elif q.ndim == 1:
        if actions is not None:
            raise ValueError("actions are only used with a 2-D q of shape (B, n_actions)")
        q_sa = q
    else:
        raise ValueError(f"q must have shape (B,) or (B, n_actions), got {q.shape}")
    y = _float_array(y, "y")
    loss = equations.td_loss(q_sa, y, weights=weights, huber_delta=huber_delta)  # checks the rest
    grad_sa = core.td_loss_grad(
        q_sa - y, None if weights is None else np.asarray(weights), huber_delta
    )
    if q.ndim == 1:
        return loss, grad_sa.astype(q.dtype, copy=False)
    grad = np.zeros_like(q)
    grad[np.arange(q.shape[0]), actions] = grad_sa
    return loss, grad


def squared_error_loss(pred: np.ndarray, target: np.ndarray) -> tuple[float, np.ndarray]:
    r"""Eq. 25, the ICM forward loss (a squared error) and its gradient.

    $$L = \frac1B \sum_i \tfrac12 \lVert p_i - t_i \rVert^2$$

    Parameters
    ----------
    pred : ndarray, float, shape (B, d)
    target : ndarray, shape (B, d)

    Returns
    -------
    loss : float
    grad : ndarray, shape and dtype of ``pred``: ``(pred - target) / B``.

    Examples
    --------
    >>> loss, grad = squared_error_loss(np.array([[1.0, 1.0], [0.0, 2.0]]), np.zeros((2, 2)))
    >>> loss
    1.5
    >>> grad
    array([[0.5, 0.5],
           [0. , 1. ]])
    """
    pred = _float_array(pred, "pred")
    target = _float_array(target, "target")
    if pred.ndim != 2:
        raise ValueError(f"pred must have shape (B, d), got {pred.shape}")
    loss = equations.forward_loss(pred, target)  # checks the shapes
    return loss, core.forward_loss_grad(pred, target)


def cross_entropy_loss(logits: np.ndarray, actions: np.ndarray) -> tuple[float, np.ndarray]:
    r"""Eq. 26, softmax cross-entropy from logits, with its gradient.

    $L = \frac1B \sum_i -\log \mathrm{softmax}(z_i)_{a_i}$, computed with
    log-sum-exp so that large logits neither overflow nor lose precision. The
    gradient is $(\mathrm{softmax}(z_i) - \mathrm{onehot}(a_i)) / B$.

    Parameters
    ----------
    logits : ndarray, float, shape (B, n_actions)
    actions : int ndarray, shape (B,)
        The true actions.

    Returns
    -------
    loss : float
    grad : ndarray, shape and dtype of ``logits``

    Examples
    --------
    >>> loss, grad = cross_entropy_loss(np.array([[0.0, 0.0]]), np.array([1]))
    >>> round(loss, 6), grad
    (0.693147, array([[ 0.5, -0.5]]))
    """
    logits = _float_array(logits, "logits")
    if logits.ndim != 2:
        raise ValueError(f"logits must have shape (B, n_actions), got {logits.shape}")
    actions = _actions(actions, logits.shape[0], logits.shape[1])
    log_probs = core.log_softmax(logits)
    loss = core.inverse_loss(log_probs, actions, "mean")
    return loss, core.inverse_loss_grad(log_probs, actions).astype(logits.dtype, copy=False)
