"""Target networks: the hard copy of DQN and the Polyak (soft) update.

DQN computes its TD target (eq. 24) with a *target network*, a lagged copy of
the online network. The paper copies every ``TARGET_REPLACE_ITER = 200``
learning steps (Table 1)::

    theta_target <- theta_online                              (hard_update)

The common alternative (DDPG, SAC) moves the target a little every step::

    theta_target <- (1 - tau) theta_target + tau theta_online  (soft_update)

Both are one vector operation on the flat parameter buffers. Make the target
with ``target = online.clone()``.
"""

from __future__ import annotations

from curiousq.nn.module import Module
from curiousq.validate import finite_number


def _check_pair(target: Module, online: Module) -> None:
    for name, m in (("target", target), ("online", online)):
        if not isinstance(m, Module):
            raise TypeError(f"{name} must be a curiousq.nn Module, got {type(m).__name__}")
    if target.shapes() != online.shapes():
        raise ValueError(
            "target and online networks must have the same parameter names and shapes; "
            f"got {target.shapes()} and {online.shapes()}"
        )
    if target.flat_params.dtype != online.flat_params.dtype:
        raise ValueError(
            f"target and online networks must have the same dtype, "
            f"got {target.flat_params.dtype} and {online.flat_params.dtype}"
        )


def hard_update(target: Module, online: Module) -> None:
    """Copy every parameter of ``online`` into ``target`` (``theta_target <- theta_online``).

    Examples
    --------
    >>> from curiousq.nn import mlp
    >>> online = mlp([3, 4, 2], seed=0)
    >>> target = mlp([3, 4, 2], seed=1)
    >>> hard_update(target, online)
    >>> bool(np.array_equal(target.flat_params, online.flat_params))
    True
    """
    _check_pair(target, online)
    target.flat_params[...] = online.flat_params


def soft_update(target: Module, online: Module, tau: float) -> None:
    """Polyak averaging ``theta_target <- (1 - tau) theta_target + tau theta_online``.

    Parameters
    ----------
    target, online : Module
        Same layout and dtype.
    tau : float
        In ``[0, 1]``: 0 leaves the target as it is, 1 is a hard copy.

    Examples
    --------
    >>> from curiousq.nn import mlp
    >>> online, target = mlp([1, 1], seed=0), mlp([1, 1], seed=1)
    >>> expected = 0.9 * target.flat_params + 0.1 * online.flat_params
    >>> soft_update(target, online, tau=0.1)
    >>> bool(np.allclose(target.flat_params, expected))
    True
    """
    _check_pair(target, online)
    tau = finite_number(tau, "tau", low=0, high=1)
    # Written as (1 - tau) target + tau online, so tau = 0 and tau = 1 are exact.
    flat = target.flat_params
    flat *= 1.0 - tau
    flat += tau * online.flat_params
