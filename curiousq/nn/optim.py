"""Optimisers (SGD with momentum, Adam) and global-norm gradient clipping.

They work on a module's flat buffers (`curiousq.nn.module`), so one step
is a handful of vector operations on ``flat_params`` and ``flat_grads``,
whatever the number of layers. The work arrays are allocated once.

SGD with momentum ``mu`` (PyTorch's form, no dampening)::

    v <- mu v + g
    theta <- theta - lr v

Adam (Kingma & Ba 2015, Algorithm 1, step ``t = 1, 2, ...``)::

    m <- beta1 m + (1 - beta1) g
    v <- beta2 v + (1 - beta2) g^2
    m_hat = m / (1 - beta1^t)
    v_hat = v / (1 - beta2^t)
    theta <- theta - lr m_hat / (sqrt(v_hat) + eps)

The paper trains with Adam at ``lr = 1e-4`` (Table 1, alpha).

Denormal numbers: where a gradient stays exactly zero (a dead ReLU unit),
``m`` (and later ``v``) decay geometrically towards zero and, after some
hundreds of steps in float32 (thousands in float64), become *denormal*
(below ``np.finfo(dtype).tiny``), which makes every operation on them some
tens of times slower on x86 CPUs. So every ``FLUSH_EVERY = 100`` steps the
optimisers set moment entries below ``1e8 * tiny`` (1.2e-30 in float32,
2.2e-300 in float64) to exactly zero. Such an entry moves its parameter by
less than ``lr * 1e-22`` per step, which rounds away in either dtype.
"""

from __future__ import annotations

import math

import numpy as np

from curiousq.nn.module import Module
from curiousq.validate import finite_number

FLUSH_EVERY = 100


def flush_tiny(x: np.ndarray) -> None:
    """Set the entries of ``x`` with ``|x| < 1e8 * tiny`` to zero, in place (see module docstring).

    Examples
    --------
    >>> x = np.array([1e-31, -1e-31, 1e-3], dtype=np.float32)
    >>> flush_tiny(x)
    >>> x
    array([0.   , 0.   , 0.001], dtype=float32)
    """
    threshold = 1e8 * float(np.finfo(x.dtype).tiny)
    np.putmask(x, np.abs(x) < threshold, 0.0)


def _check_module(module: object) -> Module:
    if not isinstance(module, Module):
        raise TypeError(f"module must be a curiousq.nn Module, got {type(module).__name__}")
    if module.num_parameters == 0:
        raise ValueError("module has no parameters to optimise")
    return module


def _check_positive(value: float, name: str, allow_zero: bool = False) -> float:
    return finite_number(value, name, low=0.0, low_open=not allow_zero)


class SGD:
    """Stochastic gradient descent with optional momentum (PyTorch's convention).

    Parameters
    ----------
    module : Module
        The network whose ``flat_params`` are updated from its ``flat_grads``.
    lr : float
        Learning rate, > 0.
    momentum : float, default 0.0
        In ``[0, 1)``; 0 is plain gradient descent ``theta <- theta - lr g``.

    Examples
    --------
    >>> from curiousq.nn import Linear
    >>> layer = Linear(1, 1, seed=0)
    >>> layer.flat_grads[:] = 1.0
    >>> before = layer.flat_params.copy()
    >>> SGD(layer, lr=0.1).step()
    >>> bool(np.allclose(layer.flat_params, before - 0.1))
    True
    """

    def __init__(self, module: Module, lr: float, momentum: float = 0.0) -> None:
        self.module = _check_module(module)
        self.lr = _check_positive(lr, "lr")
        self.momentum = _check_positive(momentum, "momentum", allow_zero=True)
        if self.momentum >= 1.0:
            raise ValueError(f"momentum must be < 1, got {momentum!r}")
        self.velocity = np.zeros_like(module.flat_params)
        self._tmp = np.zeros_like(module.flat_params)
        self.t = 0

    def step(self) -> None:
        """Apply one update from the current gradients (does not zero them)."""
        params, grads = self.module.flat_params, self.module.flat_grads
        self.t += 1
        if self.momentum == 0.0:
            np.multiply(grads, self.lr, out=self._tmp)
        else:
            self.velocity *= self.momentum
            self.velocity += grads
            np.multiply(self.velocity, self.lr, out=self._tmp)
            if self.t % FLUSH_EVERY == 0:
                flush_tiny(self.velocity)
        params -= self._tmp

    def state_dict(self) -> dict[str, np.ndarray]:
        """Copies of the optimiser state, to save with the network (no pickle needed)."""
        return {"velocity": self.velocity.copy(), "t": np.array(self.t, dtype=np.int64)}

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        """Restore the state saved by `state_dict`."""
        self.t = _load_state(state, {"velocity": self.velocity}, "SGD")


class Adam:
    """Adam with bias correction, exactly as Kingma & Ba (2015) write it (module docstring).

    The same update as ``torch.optim.Adam`` with default arguments.

    Parameters
    ----------
    module : Module
        The network to optimise.
    lr : float, default 1e-3
        Step size ``alpha`` (the paper: 1e-4).
    betas : (float, float), default (0.9, 0.999)
        Decay rates of the first and second moment estimates, each in ``[0, 1)``.
    eps : float, default 1e-8
        Added to ``sqrt(v_hat)``.

    Attributes
    ----------
    t : int
        Number of steps taken.
    m, v : ndarray
        First and second moment estimates, shaped like ``module.flat_params``.

    Examples
    --------
    >>> from curiousq.nn import Linear
    >>> layer = Linear(2, 1, seed=0)
    >>> opt = Adam(layer, lr=0.01)
    >>> layer.flat_grads[:] = [1.0, -2.0, 3.0]
    >>> before = layer.flat_params.copy()
    >>> opt.step()
    >>> np.round(layer.flat_params - before, 6)  # the first step is lr * sign(g)
    array([-0.01,  0.01, -0.01])
    """

    def __init__(
        self,
        module: Module,
        lr: float = 1e-3,
        betas: tuple[float, float] = (0.9, 0.999),
        eps: float = 1e-8,
    ) -> None:
        self.module = _check_module(module)
        self.lr = _check_positive(lr, "lr")
        if (
            not isinstance(betas, tuple | list)
            or len(betas) != 2
            or not all(0.0 <= finite_number(b, "betas") < 1.0 for b in betas)
        ):
            raise ValueError(f"betas must be two numbers in [0, 1), got {betas!r}")
        self.beta1, self.beta2 = float(betas[0]), float(betas[1])
        self.eps = _check_positive(eps, "eps")
        self.t = 0
        self.m = np.zeros_like(module.flat_params)
        self.v = np.zeros_like(module.flat_params)
        self._tmp = np.zeros_like(module.flat_params)

    def step(self) -> None:
        """Apply one Adam update from the current gradients (does not zero them)."""
        params, g, tmp = self.module.flat_params, self.module.flat_grads, self._tmp
        b1, b2 = self.beta1, self.beta2
        self.t += 1
        # m <- b1 m + (1 - b1) g ;  v <- b2 v + (1 - b2) g^2   (in place, no new arrays)
        self.m *= b1
        np.multiply(g, 1.0 - b1, out=tmp)
        self.m += tmp
        self.v *= b2
        np.multiply(g, g, out=tmp)
        tmp *= 1.0 - b2
        self.v += tmp
        # theta <- theta - lr * m_hat / (sqrt(v_hat) + eps), with the bias corrections
        # folded into scalars: m_hat = m / bc1, sqrt(v_hat) = sqrt(v) / sqrt(bc2).
        bc1 = 1.0 - b1**self.t
        bc2 = 1.0 - b2**self.t
        np.sqrt(self.v, out=tmp)
        tmp /= math.sqrt(bc2)
        tmp += self.eps
        np.divide(self.m, tmp, out=tmp)
        tmp *= self.lr / bc1
        params -= tmp
        if self.t % FLUSH_EVERY == 0:
            flush_tiny(self.m)
            flush_tiny(self.v)

    def state_dict(self) -> dict[str, np.ndarray]:
        """Copies of ``m``, ``v`` and the step count ``t``, for exact resumption."""
        return {"m": self.m.copy(), "v": self.v.copy(), "t": np.array(self.t, dtype=np.int64)}

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        """Restore the state saved by `state_dict`."""
        self.t = _load_state(state, {"m": self.m, "v": self.v}, "Adam")


def _load_state(state: dict[str, np.ndarray], into: dict[str, np.ndarray], who: str) -> int:
    """Check ``state`` (the vectors of ``into`` plus the step count ``t``), copy it, return t."""
    want = {*into, "t"}
    if set(state) != want:
        raise ValueError(f"{who} state must have keys {sorted(want)}, got {sorted(state)}")
    t = np.asarray(state["t"])
    if t.shape != () or not np.issubdtype(t.dtype, np.integer) or int(t) < 0:
        raise ValueError(f"{who} state 't' must be a non-negative integer scalar, got {t!r}")
    for key, target in into.items():
        value = np.asarray(state[key])
        if value.shape != target.shape:
            raise ValueError(
                f"{who} state {key!r} must have shape {target.shape}, got {value.shape}"
            )
        if value.dtype.kind != "f":
            raise ValueError(f"{who} state {key!r} must be floating, got dtype {value.dtype}")
        if not np.isfinite(value).all():
            raise ValueError(f"{who} state {key!r} holds NaN or inf")
    for key, target in into.items():
        target[...] = state[key]
    return int(t)


def clip_grad_norm(module: Module, max_norm: float) -> float:
    """Scale all gradients together so that their global L2 norm is at most ``max_norm``.

    ``g <- g * min(1, max_norm / (||g|| + 1e-6))`` over the whole flat gradient
    vector (PyTorch's ``clip_grad_norm_``). Returns the norm *before* clipping.

    Examples
    --------
    >>> from curiousq.nn import Linear
    >>> layer = Linear(1, 1, seed=0)
    >>> layer.flat_grads[:] = [3.0, 4.0]
    >>> clip_grad_norm(layer, 1.0)
    5.0
    >>> round(float(np.linalg.norm(layer.flat_grads)), 5)
    1.0
    """
    if not isinstance(module, Module):
        raise TypeError(f"module must be a curiousq.nn Module, got {type(module).__name__}")
    max_norm = _check_positive(max_norm, "max_norm")
    grads = module.flat_grads
    norm = float(np.sqrt(np.dot(grads, grads)))
    scale = max_norm / (norm + 1e-6)
    if scale < 1.0:
        grads *= scale
    return norm
