"""The layers: `Linear`, and the activations `ReLU` and `Tanh`, with their backward passes.

Each class keeps the contract of `curiousq.nn.module`. The derivations, for
a loss ``L`` and a batch of ``B`` rows (``x`` is ``(B, n_in)``, ``y`` is
``(B, n_out)``, ``G = dL/dy``):

Linear, ``y = x W + b``::

    dL/dW = x^T G          (n_in, n_out)   summed over the batch
    dL/db = 1^T G          (n_out,)        the column sums of G (1: B ones)
    dL/dx = G W^T          (B, n_in)

ReLU, ``y = max(x, 0)``::

    dL/dx = G * [x > 0]    (the subgradient at x = 0 is taken as 0, as in PyTorch)

Tanh, ``y = tanh(x)``::

    dL/dx = G * (1 - y^2)
"""

from __future__ import annotations

import numpy as np

from curiousq.nn.init import init_linear
from curiousq.nn.module import FLOAT_DTYPES, Module, check_batch, check_grad_out
from curiousq.rng import make_rng
from curiousq.validate import check_nbytes, positive_int

_NO_FORWARD = "call forward before backward"


def _check_float_array(x: object, name: str = "x") -> np.ndarray:
    if not isinstance(x, np.ndarray):
        raise TypeError(f"{name} must be a numpy array, got {type(x).__name__}")
    if x.dtype not in FLOAT_DTYPES:
        raise TypeError(f"{name} must be a float32 or float64 array, got dtype {x.dtype}")
    return x


class Linear(Module):
    """Affine layer ``y = x @ W + b`` with ``W`` of shape ``(n_in, n_out)``, ``b`` of ``(n_out,)``.

    Parameters
    ----------
    n_in, n_out : int
        Input and output widths.
    init : {"pytorch", "he", "xavier"}, default "pytorch"
        Initialisation (see `curiousq.nn.init`).
    seed : int, optional
        Seed for the initialisation; or pass ``rng``.
    rng : numpy.random.Generator, optional
        Generator to draw the initial weights from.
    dtype : float64 (default) or float32
        dtype of the parameters, and of the inputs the layer accepts.

    Examples
    --------
    >>> layer = Linear(3, 2, seed=0)
    >>> x = np.ones((5, 3))
    >>> y = layer.forward(x)
    >>> y.shape
    (5, 2)
    >>> grad_x = layer.backward(np.ones_like(y))
    >>> bool(np.allclose(layer.gradients()["b"], 5.0))  # dL/db sums G over the batch
    True
    """

    def __init__(
        self,
        n_in: int,
        n_out: int,
        *,
        init: str = "pytorch",
        seed: int | None = None,
        rng: np.random.Generator | None = None,
        dtype: object = np.float64,
    ) -> None:
        super().__init__()
        self.n_in, self.n_out = positive_int(n_in, "n_in"), positive_int(n_out, "n_out")
        self.init = init
        # W and b drawn in float64, then the parameters and their gradients
        check_nbytes(3 * 8 * (self.n_in + 1) * self.n_out, f"Linear({self.n_in}, {self.n_out})")
        W, b = init_linear(self.n_in, self.n_out, init, make_rng(seed, rng))
        self._own_parameters({"W": W, "b": b}, dtype)
        self._x: np.ndarray | None = None

    # Readable names for the views (they change when a container adopts the layer).
    @property
    def W(self) -> np.ndarray:
        return self._params["W"]

    @property
    def b(self) -> np.ndarray:
        return self._params["b"]

    @property
    def dW(self) -> np.ndarray:
        return self._grads["W"]

    @property
    def db(self) -> np.ndarray:
        return self._grads["b"]

    def forward(self, x: np.ndarray) -> np.ndarray:
        """``y = x @ W + b`` for ``x`` of shape ``(B, n_in)``; returns ``(B, n_out)``."""
        return self._forward(check_batch(x, self.n_in, self.dtype))

    def _forward(self, x: np.ndarray) -> np.ndarray:
        self._x = x
        y = x @ self._params["W"]
        y += self._params["b"]
        return y

    def backward(self, grad_out: np.ndarray) -> np.ndarray:
        """Add ``x^T G`` to ``dW`` and ``1^T G`` to ``db``; return ``G W^T``."""
        return self._backward(self._check_grad(grad_out))

    def _backward(self, grad_out: np.ndarray) -> np.ndarray:
        self._backward_params(grad_out)
        return grad_out @ self._params["W"].T

    def backward_params(self, grad_out: np.ndarray) -> None:
        """Add ``x^T G`` to ``dW`` and ``1^T G`` to ``db`` (no ``G W^T``)."""
        self._backward_params(self._check_grad(grad_out))

    def _backward_params(self, grad_out: np.ndarray) -> None:
        x = self._x
        dW, db = self._grads["W"], self._grads["b"]  # views: += writes into flat_grads
        dW += x.T @ grad_out
        # 1^T G as written above; G.sum(axis=0) would add in another order (other last bits)
        db += np.ones(x.shape[0], dtype=self.dtype) @ grad_out

    def _check_grad(self, grad_out: object) -> np.ndarray:
        if self._x is None:
            raise RuntimeError(_NO_FORWARD)
        return check_grad_out(grad_out, (self._x.shape[0], self.n_out), self.dtype)

    def _clear_cache(self) -> None:
        self._x = None

    def __repr__(self) -> str:
        return f"Linear({self.n_in}, {self.n_out}, dtype={self.dtype})"


class Activation(Module):
    """An elementwise activation without parameters, differentiated through its output.

    Subclasses give ``function(x, out)`` and ``derivative(y)``, the derivative
    written in terms of the output ``y`` (which is all that backward keeps):
    ``dL/dx = G * derivative(y)``.

    Parameters
    ----------
    inplace : bool, default False
        Overwrite the input with the output in ``forward`` (saves a new array
        per call). Only for inputs nobody else holds: `mlp` uses it behind
        each of its Linear layers, whose outputs are new arrays. As PyTorch's
        ``nn.ReLU(inplace=True)``; ``backward`` always returns a new array.
    """

    def __init__(self, inplace: bool = False) -> None:
        super().__init__()
        self.inplace = bool(inplace)
        self._y: np.ndarray | None = None

    @staticmethod
    def function(x: np.ndarray, out: np.ndarray | None) -> np.ndarray:
        raise NotImplementedError

    @staticmethod
    def derivative(y: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def forward(self, x: np.ndarray) -> np.ndarray:
        """The activation of ``x``, elementwise, any shape."""
        return self._forward(_check_float_array(x))

    def _forward(self, x: np.ndarray) -> np.ndarray:
        self._y = self.function(x, out=x if self.inplace else None)
        return self._y

    def backward(self, grad_out: np.ndarray) -> np.ndarray:
        """``G * derivative(y)`` for the output ``y`` of the last forward."""
        if self._y is None:
            raise RuntimeError(_NO_FORWARD)
        return self._backward(check_grad_out(grad_out, self._y.shape, self._y.dtype))

    def _backward(self, grad_out: np.ndarray) -> np.ndarray:
        return grad_out * self.derivative(self._y)

    def _clear_cache(self) -> None:
        self._y = None

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(inplace=True)" if self.inplace else f"{type(self).__name__}()"
        )


class ReLU(Activation):
    """Rectified linear unit ``y = max(x, 0)``; derivative ``[y > 0]``.

    ``y > 0`` exactly where ``x > 0``; the subgradient at exactly 0 is taken as
    0, as in PyTorch. ``inplace`` as for `Activation`.

    Examples
    --------
    >>> relu = ReLU()
    >>> relu.forward(np.array([[-1.0, 2.0]]))
    array([[0., 2.]])
    >>> relu.backward(np.array([[5.0, 5.0]]))
    array([[0., 5.]])
    """

    @staticmethod
    def function(x: np.ndarray, out: np.ndarray | None) -> np.ndarray:
        return np.maximum(x, 0.0, out=out)

    @staticmethod
    def derivative(y: np.ndarray) -> np.ndarray:
        return y > 0


class Tanh(Activation):
    """Hyperbolic tangent ``y = tanh(x)``; derivative ``1 - y^2``.

    ``inplace`` as for `Activation`.

    Examples
    --------
    >>> tanh = Tanh()
    >>> y = tanh.forward(np.array([[0.0, 1.0]]))
    >>> tanh.backward(np.ones((1, 2)))[0, 0]  # tanh'(0) = 1
    np.float64(1.0)
    """

    @staticmethod
    def function(x: np.ndarray, out: np.ndarray | None) -> np.ndarray:
        return np.tanh(x, out=out)

    @staticmethod
    def derivative(y: np.ndarray) -> np.ndarray:
        return 1.0 - y * y


ACTIVATIONS: dict[str, type[Module]] = {"relu": ReLU, "tanh": Tanh}
