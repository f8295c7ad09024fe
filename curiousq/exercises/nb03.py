"""Notebook 03 (neural networks by hand): the exercises."""

from __future__ import annotations

import numpy as np

from curiousq import equations
from curiousq.exercises.cases import q_table_case
from curiousq.exercises.engine import Exercise
from curiousq.nn import Linear, ReLU, numerical_gradient


def _linear_backward(x, W, b, grad_out):
    layer = Linear(W.shape[0], W.shape[1], seed=0)
    layer.W[...] = W
    layer.b[...] = b
    layer.zero_grad()
    layer.forward(x)
    dx = layer.backward(grad_out)
    return dx, layer.dW.copy(), layer.db.copy()


def _relu_backward(x, grad_out):
    relu = ReLU()
    relu.forward(x)
    return relu.backward(grad_out)


def _dueling_backward(v, a, grad_q):
    # finite differences of sum(grad_q * Q(v, a)), eq. 11 with the max
    v, a = v.copy(), a.copy()

    def loss():
        return float(np.sum(grad_q * equations.dueling_aggregate(v, a, "max")))

    return numerical_gradient(loss, v), numerical_gradient(loss, a)


def _linear_case(rng):
    b, n_in, n_out = (int(rng.integers(1, 6)) for _ in range(3))
    return {
        "x": rng.normal(size=(b, n_in)),
        "W": rng.normal(size=(n_in, n_out)),
        "b": rng.normal(size=n_out),
        "grad_out": rng.normal(size=(b, n_out)),
    }


def _relu_case(rng):
    shape = (int(rng.integers(1, 6)), int(rng.integers(1, 6)))
    return {"x": rng.normal(size=shape), "grad_out": rng.normal(size=shape)}


def _dueling_case(rng):
    b, n = int(rng.integers(1, 5)), int(rng.integers(2, 6))
    return {
        "v": rng.normal(size=b),
        "a": rng.normal(size=(b, n)),
        "grad_q": rng.normal(size=(b, n)),
    }


EXERCISES: list[Exercise] = [
    Exercise("linear_backward", "03", "x, W, b, grad_out", _linear_backward, _linear_case),
    Exercise("relu_backward", "03", "x, grad_out", _relu_backward, _relu_case),
    Exercise("advantage", "03", "q", equations.advantage, q_table_case),
    Exercise(
        "dueling_backward", "03", "v, a, grad_q", _dueling_backward, _dueling_case, 1e-5, 1e-7
    ),
]
