"""Linear, ReLU, Tanh: values, initialisation, finite-difference gradients, bad input."""

import numpy as np
import pytest

from curiousq.nn import Linear, ReLU, Tanh, grad_check, init_linear

TOL = 1e-6


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize(("batch", "n_in", "n_out"), [(1, 1, 1), (5, 3, 4), (7, 64, 32), (3, 2, 9)])
def test_linear_gradients(seed, batch, n_in, n_out):
    layer = Linear(n_in, n_out, seed=seed)
    x = np.random.default_rng(seed + 100).normal(size=(batch, n_in))
    errors = grad_check(layer, x, seed=seed)
    assert set(errors) == {"x", "W", "b"}
    assert max(errors.values()) < TOL, errors


@pytest.mark.parametrize("init", ["pytorch", "he", "xavier"])
def test_linear_gradients_every_init(init):
    layer = Linear(4, 3, init=init, seed=0)
    x = np.random.default_rng(1).normal(size=(6, 4))
    assert max(grad_check(layer, x).values()) < TOL


def test_linear_computes_x_w_plus_b():
    layer = Linear(2, 3, seed=0)
    layer.W[...] = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]
    layer.b[...] = [0.5, -0.5, 0.0]
    y = layer.forward(np.array([[1.0, 1.0], [2.0, 0.0]]))
    np.testing.assert_array_equal(y, [[5.5, 6.5, 9.0], [2.5, 3.5, 6.0]])


def test_linear_backward_by_hand():
    layer = Linear(2, 2, seed=0)
    layer.W[...] = [[1.0, 2.0], [3.0, 4.0]]
    x = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    G = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    layer.zero_grad()
    layer.forward(x)
    grad_x = layer.backward(G)
    np.testing.assert_array_equal(layer.dW, x.T @ G)
    np.testing.assert_array_equal(layer.db, [2.0, 2.0])
    np.testing.assert_array_equal(grad_x, G @ layer.W.T)


@pytest.mark.parametrize(("fan_in", "fan_out"), [(64, 32), (200, 100)])
def test_initialisation_statistics(fan_in, fan_out):
    rng = np.random.default_rng(0)
    W, b = init_linear(fan_in, fan_out, "pytorch", rng)
    k = 1 / np.sqrt(fan_in)
    assert np.all(np.abs(W) <= k) and np.all(np.abs(b) <= k)
    assert W.std() == pytest.approx(k / np.sqrt(3), rel=0.1)  # U(-k, k) has std k / sqrt 3
    W, b = init_linear(fan_in, fan_out, "he", rng)
    assert W.std() == pytest.approx(np.sqrt(2 / fan_in), rel=0.1) and np.all(b == 0)
    W, b = init_linear(fan_in, fan_out, "xavier", rng)
    a = np.sqrt(6 / (fan_in + fan_out))
    assert np.all(np.abs(W) <= a) and W.std() == pytest.approx(a / np.sqrt(3), rel=0.1)
    assert np.all(b == 0)
    with pytest.raises(ValueError, match="init must be one of"):
        init_linear(2, 2, "glorot", rng)


@pytest.mark.parametrize("layer_type", [ReLU, Tanh])
@pytest.mark.parametrize("inplace", [False, True])
@pytest.mark.parametrize("shape", [(1, 1), (4, 7), (16, 3)])
def test_activation_gradients(layer_type, inplace, shape):
    # grad_check gives each forward its own copy of x, so in-place layers are checked too.
    x = np.random.default_rng(sum(shape)).normal(size=shape)
    errors = grad_check(layer_type(inplace=inplace), x)
    assert set(errors) == {"x"} and errors["x"] < TOL


def test_relu_values_and_subgradient_at_zero():
    relu = ReLU()
    x = np.array([[-2.0, 0.0, 3.0]])
    np.testing.assert_array_equal(relu.forward(x), [[0.0, 0.0, 3.0]])
    np.testing.assert_array_equal(x, [[-2.0, 0.0, 3.0]])  # not in place: input kept
    np.testing.assert_array_equal(relu.backward(np.ones((1, 3))), [[0.0, 0.0, 1.0]])


def test_inplace_relu_overwrites_its_input():
    x = np.array([[-2.0, 3.0]])
    y = ReLU(inplace=True).forward(x)
    assert y is x and np.array_equal(x, [[0.0, 3.0]])


def test_tanh_values():
    x = np.array([[0.0, 0.5, -1.0]])
    tanh = Tanh()
    np.testing.assert_allclose(tanh.forward(x), np.tanh(x))
    np.testing.assert_allclose(tanh.backward(np.ones((1, 3))), 1 - np.tanh(x) ** 2)


def test_linear_bad_inputs():
    layer = Linear(3, 2, seed=0)
    with pytest.raises(TypeError, match="numpy array"):
        layer.forward([[1.0, 2.0, 3.0]])
    with pytest.raises(ValueError, match=r"2-D \(batch, features\)"):
        layer.forward(np.zeros(3))
    with pytest.raises(ValueError, match="must have 3 features"):
        layer.forward(np.zeros((4, 2)))
    with pytest.raises(TypeError, match="dtype float64"):
        layer.forward(np.zeros((4, 3), dtype=np.float32))
    with pytest.raises(TypeError, match="dtype float64"):
        layer.forward(np.zeros((4, 3), dtype=np.int64))
    with pytest.raises(RuntimeError, match="call forward before backward"):
        Linear(3, 2, seed=0).backward(np.zeros((4, 2)))
    layer.forward(np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r"shape of the last output \(4, 2\)"):
        layer.backward(np.zeros((5, 2)))
    with pytest.raises(TypeError, match="grad_out must have dtype float64"):
        layer.backward(np.zeros((4, 2), dtype=np.float32))
    for bad in (0, -1):
        with pytest.raises(ValueError, match="n_in must be a positive int"):
            Linear(bad, 2, seed=0)
    for bad in (2.5, True):
        with pytest.raises(TypeError, match="n_in must be an int"):
            Linear(bad, 2, seed=0)


def test_activation_bad_inputs():
    for layer in (ReLU(), Tanh()):
        with pytest.raises(TypeError, match="float32 or float64"):
            layer.forward(np.zeros((2, 2), dtype=np.int32))
        with pytest.raises(TypeError, match="numpy array"):
            layer.forward([[1.0]])
        with pytest.raises(RuntimeError, match="call forward before backward"):
            type(layer)().backward(np.zeros((2, 2)))
        layer.forward(np.zeros((2, 2)))
        with pytest.raises(ValueError, match=r"shape of the last output \(2, 2\)"):
            layer.backward(np.zeros((2, 3)))
