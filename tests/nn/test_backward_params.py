"""backward_params: the parameter gradients of backward, without dL/dx; checks at the boundary."""

import numpy as np
import pytest

from curiousq.nn import DuelingNetwork, Linear, ReLU, Sequential, grad_check, mlp


def _networks():
    yield "linear", Linear(4, 3, seed=0)
    yield "mlp", mlp([4, 8, 5, 3], seed=1)
    yield "mlp-tanh-out", mlp([4, 6, 3], activation="tanh", output_activation="tanh", seed=2)
    yield "one-layer sequential", Sequential(Linear(4, 3, seed=3))
    yield "dueling", DuelingNetwork(4, 3, hidden=(8, 5), seed=4)
    yield "dueling-mean", DuelingNetwork(4, 3, hidden=(6,), aggregation="mean", seed=5)
    yield "dueling-no-trunk", DuelingNetwork(4, 3, hidden=(), seed=6)


@pytest.mark.parametrize("name", [name for name, _ in _networks()])
def test_backward_params_adds_the_same_gradients_as_backward(name):
    net = dict(_networks())[name]
    rng = np.random.default_rng(7)
    x, g = rng.normal(size=(6, 4)), rng.normal(size=(6, 3))
    net.forward(x)
    net.zero_grad()
    assert net.backward(g).shape == x.shape
    expected = net.flat_grads.copy()
    net.zero_grad()
    assert net.backward_params(g) is None
    np.testing.assert_array_equal(net.flat_grads, expected)  # the same numbers, bit for bit
    net.backward_params(g)  # and it adds, like backward
    np.testing.assert_array_equal(net.flat_grads, 2 * expected)


def test_backward_params_passes_a_gradient_check():
    net = DuelingNetwork(3, 4, hidden=(5, 4), seed=0)
    rng = np.random.default_rng(1)
    x, w = rng.normal(size=(5, 3)), rng.normal(size=(5, 4))

    def loss_and_grad():
        q = net.forward(x)
        net.zero_grad()
        net.backward_params(w)
        return float(np.sum(w * q))

    def loss():
        return float(np.sum(w * net.forward(x)))

    loss_and_grad()
    analytic = net.flat_grads.copy()
    numeric = np.zeros_like(analytic)
    for i in range(analytic.size):
        old = net.flat_params[i]
        net.flat_params[i] = old + 1e-6
        up = loss()
        net.flat_params[i] = old - 1e-6
        down = loss()
        net.flat_params[i] = old
        numeric[i] = (up - down) / 2e-6
    np.testing.assert_allclose(analytic, numeric, rtol=1e-6, atol=1e-8)
    assert max(grad_check(net, x).values()) < 1e-6  # and backward still passes its check


def test_containers_still_check_their_input_and_gradient():
    for net in (mlp([3, 4, 2], seed=0), DuelingNetwork(3, 2, hidden=(4,), seed=0)):
        with pytest.raises(ValueError, match="must have 3 features"):
            net.forward(np.zeros((2, 4)))
        with pytest.raises(TypeError, match="dtype float64"):
            net.forward(np.zeros((2, 3), dtype=np.float32))
        net.forward(np.zeros((2, 3)))
        for backward in (net.backward, net.backward_params):
            with pytest.raises(ValueError, match=r"shape of the last output \(2, 2\)"):
                backward(np.zeros((3, 2)))
            with pytest.raises(TypeError, match="grad_out must have dtype float64"):
                backward(np.zeros((2, 2), dtype=np.float32))
    with pytest.raises(RuntimeError, match="call forward before backward"):
        Linear(3, 2, seed=0).backward_params(np.zeros((2, 2)))
    with pytest.raises(TypeError, match="float32 or float64"):
        Sequential(ReLU()).forward(np.zeros((2, 2), dtype=np.int64))
