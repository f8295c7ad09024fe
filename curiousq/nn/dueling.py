r"""The dueling architecture (paper eq. 5-11): a value stream, an advantage stream, one Q.

A dueling Q network shares a trunk of features ``h = f(s)`` and splits into a
value head ``V(s) = h w_V + b_V`` (one output) and an advantage head
``A(s, .) = h W_A + b_A`` (one output per action), aggregated per sample by
`curiousq.equations.dueling_aggregate`:

- ``"max"`` (the paper, eq. 11): $Q(s,a) = V(s) + A(s,a) - \max_{a'} A(s,a')$
- ``"mean"`` (Wang et al. 2016): $Q(s,a) = V(s) + A(s,a) - \frac1n \sum_{a'} A(s,a')$

Why subtract anything? ``Q = V + A`` alone is not identifiable: ``V + c`` and
``A - c`` give the same Q for every ``c``. With the max subtracted, the greedy
action has ``Q = V`` (eq. 8-10: ``max_a A* = 0``); with the mean, ``V`` is the
average of Q over the actions. Either way V and A are pinned down.

Backward pass, for ``G = dL/dQ`` of shape ``(B, n)`` and ``S = sum_a G[:, a]``:

- mean: ``dL/dV = S`` and ``dL/dA = G - S / n``.
- max: ``dL/dV = S`` and ``dL/dA = G - S * onehot(k*)``, with ``k*`` the arg-max
  of ``A`` per row. This is the gradient wherever the arg-max is unique, and a
  subgradient at a tie; the tie rule is **the first maximal index** (as
  ``np.argmax``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from curiousq.equations import core
from curiousq.nn.layers import Linear
from curiousq.nn.module import Module, check_batch, check_grad_out
from curiousq.nn.sequential import Sequential, mlp
from curiousq.rng import make_rng
from curiousq.validate import positive_int

AGGREGATIONS = ("max", "mean")


def _check_aggregation(aggregation: str) -> str:
    if aggregation not in AGGREGATIONS:
        raise ValueError(f"aggregation must be one of {AGGREGATIONS}, got {aggregation!r}")
    return aggregation


class DuelingHead(Module):
    """Value and advantage heads on a feature vector, aggregated into Q (eq. 11).

    The two heads are linear maps of the same features ``h``: ``V = h w_V + b_V``
    and ``A = h W_A + b_A``. They are stored side by side in one
    `Linear` layer, ``streams``, of width ``1 + n_actions``:
    column 0 of its output is ``V`` and columns ``1 ..`` are ``A``. That is
    exactly two separate layers, computed by one matrix product instead of two.

    Parameters
    ----------
    n_features : int
        Width of the features ``h`` (the trunk's output).
    n_actions : int
        Number of actions.
    aggregation : {"max", "mean"}, default "max"
        The paper's max (eq. 11) or Wang et al.'s mean.
    init, seed, rng, dtype
        As for `Linear` (``"pytorch"`` draws the bounds from
        ``n_features``, as two separate PyTorch layers would).

    Attributes
    ----------
    streams : Linear
        ``n_features -> 1 + n_actions``; parameter keys ``"streams.W"``,
        ``"streams.b"``. Column 0 is the value head, columns 1.. the advantage head.
    last_value, last_advantage : ndarray or None
        ``V`` of shape ``(B,)`` and ``A`` of shape ``(B, n_actions)`` from the last forward.

    Examples
    --------
    >>> head = DuelingHead(4, 3, seed=0)
    >>> q = head.forward(np.random.default_rng(1).normal(size=(2, 4)))
    >>> bool(np.allclose(q.max(axis=1), head.last_value))  # "max": the greedy Q is V
    True
    >>> head.value_weights().shape, head.advantage_weights().shape
    ((4, 1), (4, 3))
    """

    def __init__(
        self,
        n_features: int,
        n_actions: int,
        aggregation: str = "max",
        *,
        init: str = "pytorch",
        seed: int | None = None,
        rng: np.random.Generator | None = None,
        dtype: object = np.float64,
    ) -> None:
        super().__init__()
        self.aggregation = _check_aggregation(aggregation)
        self.n_features = positive_int(n_features, "n_features")
        self.n_actions = positive_int(n_actions, "n_actions")
        generator = make_rng(seed, rng)
        self.streams = Linear(n_features, 1 + n_actions, init=init, rng=generator, dtype=dtype)
        self._own_children([("streams", self.streams)])
        self.last_value: np.ndarray | None = None
        self.last_advantage: np.ndarray | None = None

    def value_weights(self) -> np.ndarray:
        """``w_V``, shape ``(n_features, 1)``: a view into the parameters."""
        return self.streams.W[:, :1]

    def advantage_weights(self) -> np.ndarray:
        """``W_A``, shape ``(n_features, n_actions)``: a view into the parameters."""
        return self.streams.W[:, 1:]

    def forward(self, h: np.ndarray) -> np.ndarray:
        """Q of shape ``(B, n_actions)`` from features ``h`` of shape ``(B, n_features)``."""
        return self._forward(check_batch(h, self.n_features, self.dtype, "h"))

    def _forward(self, h: np.ndarray) -> np.ndarray:
        out = self.streams._forward(h)  # [V | A], shape (B, 1 + n)
        v, a = out[:, 0], out[:, 1:]
        self.last_value, self.last_advantage = v, a
        return core.dueling_aggregate(v, a, self.aggregation)

    def backward(self, grad_out: np.ndarray) -> np.ndarray:
        """``dL/dh`` from ``G = dL/dQ``; adds the heads' gradients."""
        return self._backward(self._check_grad(grad_out))

    def backward_params(self, grad_out: np.ndarray) -> None:
        self._backward_params(self._check_grad(grad_out))

    def _backward(self, grad_out: np.ndarray) -> np.ndarray:
        return self.streams._backward(self._grad_streams(grad_out))

    def _backward_params(self, grad_out: np.ndarray) -> None:
        self.streams._backward_params(self._grad_streams(grad_out))

    def _check_grad(self, grad_out: object) -> np.ndarray:
        """``grad_out`` checked against the last forward (its Q's shape and dtype)."""
        a = self.last_advantage
        if a is None:
            raise RuntimeError("call forward before backward")
        return check_grad_out(grad_out, a.shape, a.dtype)

    def _grad_streams(self, grad_out: np.ndarray) -> np.ndarray:
        """``dL/d[V | A]`` from ``G = dL/dQ`` (a gradient of the last forward's shape)."""
        a = self.last_advantage
        grad = np.empty((a.shape[0], 1 + self.n_actions), dtype=grad_out.dtype)  # [V | A]
        grad_v, grad_a = grad[:, 0], grad[:, 1:]  # views: written in place
        grad_v[...] = grad_out.sum(axis=1)  # dL/dV = S = sum_a G
        grad_a[...] = grad_out
        if self.aggregation == "mean":
            grad_a -= grad_v[:, None] / self.n_actions  # dL/dA = G - S / n
        else:
            # dL/dA = G - S onehot(k*), k* = arg-max of A; ties: the first maximal index.
            k = np.argmax(a, axis=1)
            grad_a[np.arange(a.shape[0]), k] -= grad_v
        return grad

    def _clear_cache(self) -> None:
        super()._clear_cache()
        self.last_value = self.last_advantage = None

    def __repr__(self) -> str:
        return (
            f"DuelingHead({self.n_features}, {self.n_actions}, "
            f"aggregation={self.aggregation!r}, dtype={self.dtype})"
        )


class DuelingNetwork(Module):
    """A dueling Q network: an MLP trunk with ReLUs, then a `DuelingHead`.

    The default is the paper's network (Section 4.1): input 3 = (x, y, angle),
    hidden 64 and 32 with ReLU, value head 1, advantage head 4, eq. 11's max.
    Parameter keys: ``"trunk.0.W"``, ``"trunk.0.b"``, ``"trunk.2.W"``,
    ``"trunk.2.b"``, ``"head.streams.W"`` (column 0: value head, columns 1..:
    advantage head) and ``"head.streams.b"``.

    Parameters
    ----------
    n_inputs : int, default 3
    n_actions : int, default 4
    hidden : sequence of int, default (64, 32)
        Widths of the trunk's layers (each followed by the activation). Empty:
        the heads read the input directly.
    aggregation : {"max", "mean"}, default "max"
    activation : {"relu", "tanh"}, default "relu"
    init : {"pytorch", "he", "xavier"}, default "pytorch"
    seed, rng
        One Generator initialises the trunk, then the heads.
    dtype : float64 (default) or float32

    Examples
    --------
    >>> net = DuelingNetwork(seed=0)
    >>> s = np.random.default_rng(1).uniform(size=(5, 3))
    >>> v, a, q = net.streams(s)
    >>> v.shape, a.shape, q.shape
    ((5,), (5, 4), (5, 4))
    >>> bool(np.allclose(q, v[:, None] + a - a.max(axis=1, keepdims=True)))
    True
    """

    def __init__(
        self,
        n_inputs: int = 3,
        n_actions: int = 4,
        hidden: Sequence[int] = (64, 32),
        aggregation: str = "max",
        *,
        activation: str = "relu",
        init: str = "pytorch",
        seed: int | None = None,
        rng: np.random.Generator | None = None,
        dtype: object = np.float64,
    ) -> None:
        super().__init__()
        _check_aggregation(aggregation)
        generator = make_rng(seed, rng)
        hidden = list(hidden)
        if hidden:
            self.trunk = mlp(
                [n_inputs, *hidden],
                activation=activation,
                output_activation=activation,
                init=init,
                rng=generator,
                dtype=dtype,
            )
        else:
            self.trunk = Sequential(dtype=dtype)
        n_features = hidden[-1] if hidden else n_inputs
        self.head = DuelingHead(
            n_features, n_actions, aggregation, init=init, rng=generator, dtype=dtype
        )
        self._own_children([("trunk", self.trunk), ("head", self.head)])
        self.n_inputs, self.n_actions, self.hidden = n_inputs, n_actions, tuple(hidden)

    @property
    def aggregation(self) -> str:
        """``"max"`` or ``"mean"``; can be switched on a built network."""
        return self.head.aggregation

    @aggregation.setter
    def aggregation(self, how: str) -> None:
        self.head.aggregation = _check_aggregation(how)

    # The trunk checks the input and the head the gradient (Module._forward).
    def forward(self, x: np.ndarray) -> np.ndarray:
        """Q values ``(B, n_actions)`` for states ``x`` of shape ``(B, n_inputs)``."""
        if not self.hidden:
            return self.head.forward(x)
        return self.head._forward(self.trunk.forward(x))

    def _forward(self, x: np.ndarray) -> np.ndarray:
        return self.head._forward(self.trunk._forward(x))

    def backward(self, grad_out: np.ndarray) -> np.ndarray:
        return self.trunk._backward(self.head.backward(grad_out))

    def backward_params(self, grad_out: np.ndarray) -> None:
        if not self.hidden:
            self.head.backward_params(grad_out)
        else:
            self.trunk._backward_params(self.head.backward(grad_out))

    # The unchecked passes (the module contract), for a caller whose gradient is of the
    # last forward's Q (the agent's TD step).
    def _backward(self, grad_out: np.ndarray) -> np.ndarray:
        return self.trunk._backward(self.head._backward(grad_out))

    def _backward_params(self, grad_out: np.ndarray) -> None:
        if not self.hidden:
            self.head._backward_params(grad_out)
        else:
            self.trunk._backward_params(self.head._backward(grad_out))

    def streams(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(V, A, Q)`` for a batch: shapes ``(B,)``, ``(B, n_actions)``, ``(B, n_actions)``.

        Runs `forward` (so it replaces the cache of the last forward).
        """
        q = self.forward(x)
        head = self.head
        return np.array(head.last_value), np.array(head.last_advantage), q

    def __repr__(self) -> str:
        return (
            f"DuelingNetwork({self.n_inputs}, {self.n_actions}, hidden={self.hidden}, "
            f"aggregation={self.aggregation!r}, dtype={self.dtype})"
        )
