"""Chains of modules: `Sequential` and the multilayer perceptron builder `mlp`.

``Sequential(f1, f2, f3)`` computes ``y = f3(f2(f1(x)))``. Its backward pass is
the chain rule read backwards: ``dL/dx = f1'(f2'(f3'(dL/dy)))``, each layer
adding its own parameter gradients on the way.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np

from curiousq.nn.layers import ACTIVATIONS, Linear
from curiousq.nn.module import Module
from curiousq.rng import make_rng


class Sequential(Module):
    """Modules applied one after the other; parameter keys ``"0.W"``, ``"0.b"``, ``"2.W"``, ...

    The container owns one flat parameter buffer for all of its layers (see
    `curiousq.nn.module`).

    Parameters
    ----------
    *layers : Module
        The modules, first applied first. No layers is the identity.
    dtype : float64 or float32, optional
        Only needed when no layer has parameters; otherwise the layers' common dtype.

    Examples
    --------
    >>> from curiousq.nn import Linear, ReLU
    >>> net = Sequential(Linear(3, 4, seed=0), ReLU(), Linear(4, 2, seed=1))
    >>> sorted(net.parameters())
    ['0.W', '0.b', '2.W', '2.b']
    >>> net.num_parameters
    26
    """

    def __init__(self, *layers: Module, dtype: object | None = None) -> None:
        super().__init__()
        self.layers: list[Module] = list(layers)
        self._own_children(((str(i), layer) for i, layer in enumerate(self.layers)), dtype)

    # The first layer checks the input and the last one the gradient; the layers in
    # between take arrays that layers made, unchecked (Module._forward).
    def forward(self, x: np.ndarray) -> np.ndarray:
        if not self.layers:
            return x
        x = self.layers[0].forward(x)
        for layer in self.layers[1:]:
            x = layer._forward(x)
        return x

    def _forward(self, x: np.ndarray) -> np.ndarray:
        for layer in self.layers:
            x = layer._forward(x)
        return x

    def backward(self, grad_out: np.ndarray) -> np.ndarray:
        if not self.layers:
            return grad_out
        grad_out = self.layers[-1].backward(grad_out)
        return self._backward_below(grad_out, len(self.layers) - 1, input_grad=True)

    def _backward(self, grad_out: np.ndarray) -> np.ndarray:
        return self._backward_below(grad_out, len(self.layers), input_grad=True)

    def backward_params(self, grad_out: np.ndarray) -> None:
        if len(self.layers) == 1:
            self.layers[0].backward_params(grad_out)
        elif self.layers:
            grad_out = self.layers[-1].backward(grad_out)
            self._backward_below(grad_out, len(self.layers) - 1, input_grad=False)

    def _backward_params(self, grad_out: np.ndarray) -> None:
        self._backward_below(grad_out, len(self.layers), input_grad=False)

    def _backward_below(
        self, grad_out: np.ndarray, stop: int, input_grad: bool
    ) -> np.ndarray | None:
        """Unchecked backward through ``layers[stop - 1], ..., layers[0]``.

        Without ``input_grad`` the first layer only adds its parameter
        gradients, and None is returned.
        """
        if stop == 0:
            return grad_out
        for layer in reversed(self.layers[1:stop]):
            grad_out = layer._backward(grad_out)
        if input_grad:
            return self.layers[0]._backward(grad_out)
        self.layers[0]._backward_params(grad_out)
        return None

    def __len__(self) -> int:
        return len(self.layers)

    def __getitem__(self, i: int) -> Module:
        return self.layers[i]

    def __repr__(self) -> str:
        inner = "".join(f"\n  ({i}) {layer!r}" for i, layer in enumerate(self.layers))
        return f"Sequential({inner}\n)" if self.layers else "Sequential()"


def mlp(
    sizes: Sequence[int],
    *,
    activation: str = "relu",
    output_activation: str | None = None,
    init: str = "pytorch",
    seed: int | None = None,
    rng: np.random.Generator | None = None,
    dtype: object = np.float64,
) -> Sequential:
    """A multilayer perceptron: ``Linear, act, Linear, act, ..., Linear[, output act]``.

    ``mlp([3, 64, 32, 4])`` is the paper's Q network without the dueling head
    (Section 4.1, "3 x 64 x 32 x 4"); ``mlp([7, 64, 3])`` its ICM forward model
    and ``mlp([6, 64, 4])`` its inverse model.

    Parameters
    ----------
    sizes : sequence of int
        Widths from input to output; at least two.
    activation : {"relu", "tanh"}, default "relu"
        Between the linear layers.
    output_activation : {"relu", "tanh"} or None, default None
        After the last linear layer (None: the output is linear).
    init : {"pytorch", "he", "xavier"}, default "pytorch"
        Initialisation of every linear layer.
    seed, rng
        Source of the initial weights: one Generator is drawn from in layer order.
    dtype : float64 (default) or float32

    Returns
    -------
    Sequential

    Examples
    --------
    >>> net = mlp([3, 64, 32, 4], seed=0)
    >>> net.forward(np.zeros((2, 3))).shape
    (2, 4)
    >>> net.num_parameters  # (3*64 + 64) + (64*32 + 32) + (32*4 + 4)
    2468
    """
    sizes = list(sizes)
    if len(sizes) < 2:
        raise ValueError(f"sizes must list at least an input and an output width, got {sizes}")
    for name in (activation, output_activation):
        if name is not None and name not in ACTIVATIONS:
            raise ValueError(f"activation must be one of {sorted(ACTIVATIONS)}, got {name!r}")
    generator = make_rng(seed, rng)
    layers: list[Module] = []
    for i, (n_in, n_out) in enumerate(itertools.pairwise(sizes)):
        layers.append(Linear(n_in, n_out, init=init, rng=generator, dtype=dtype))
        last = i == len(sizes) - 2
        # In place: each activation overwrites the new array its Linear layer returned.
        if not last:
            layers.append(ACTIVATIONS[activation](inplace=True))
        elif output_activation is not None:
            layers.append(ACTIVATIONS[output_activation](inplace=True))
    return Sequential(*layers)
