"""SGD, Adam (by hand, Kingma & Ba's Algorithm 1), clipping, denormal flush, state, fitting."""

import numpy as np
import pytest

from curiousq.nn import SGD, Adam, Linear, ReLU, clip_grad_norm, mlp, squared_error_loss
from curiousq.nn.optim import FLUSH_EVERY, flush_tiny


def adam_by_hand(theta, grads, lr, b1, b2, eps):
    """Kingma & Ba (2015), Algorithm 1, literally."""
    m = np.zeros_like(theta)
    v = np.zeros_like(theta)
    for t, g in enumerate(grads, start=1):
        m = b1 * m + (1 - b1) * g
        v = b2 * v + (1 - b2) * g**2
        m_hat = m / (1 - b1**t)
        v_hat = v / (1 - b2**t)
        theta = theta - lr * m_hat / (np.sqrt(v_hat) + eps)
    return theta, m, v


@pytest.mark.parametrize(
    ("lr", "betas", "eps"), [(1e-3, (0.9, 0.999), 1e-8), (0.1, (0.5, 0.9), 1e-3)]
)
def test_adam_matches_the_algorithm_by_hand(lr, betas, eps):
    layer = Linear(3, 2, seed=0)
    rng = np.random.default_rng(1)
    grads = [rng.normal(size=layer.num_parameters) for _ in range(5)]
    expected, m, v = adam_by_hand(layer.flat_params.copy(), grads, lr, *betas, eps)
    opt = Adam(layer, lr=lr, betas=betas, eps=eps)
    for g in grads:
        layer.flat_grads[...] = g
        opt.step()
    assert opt.t == 5
    np.testing.assert_allclose(layer.flat_params, expected, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(opt.m, m, rtol=1e-13)
    np.testing.assert_allclose(opt.v, v, rtol=1e-13)


def test_adam_first_step_is_lr_times_sign():
    layer = Linear(2, 2, seed=0)
    layer.flat_grads[...] = [3.0, -0.2, 1e-3, -50.0, 7.0, -1.0]
    before = layer.flat_params.copy()
    Adam(layer, lr=0.01).step()
    np.testing.assert_allclose(
        layer.flat_params - before, -0.01 * np.sign(layer.flat_grads), rtol=1e-4
    )


def test_sgd_with_and_without_momentum_by_hand():
    layer = Linear(2, 1, seed=0)
    start = layer.flat_params.copy()
    g1, g2 = np.array([1.0, -2.0, 0.5]), np.array([0.5, 0.5, -1.0])
    opt = SGD(layer, lr=0.1, momentum=0.9)
    layer.flat_grads[...] = g1
    opt.step()
    layer.flat_grads[...] = g2
    opt.step()
    v1 = g1
    v2 = 0.9 * v1 + g2
    np.testing.assert_allclose(layer.flat_params, start - 0.1 * v1 - 0.1 * v2, rtol=1e-14)
    plain = Linear(2, 1, seed=0)
    plain.flat_grads[...] = g1
    SGD(plain, lr=0.5).step()
    np.testing.assert_allclose(plain.flat_params, start - 0.5 * g1, rtol=1e-14)


@pytest.mark.parametrize(
    "make_opt", [lambda n: Adam(n, lr=1e-2), lambda n: SGD(n, lr=0.05, momentum=0.9)]
)
def test_fits_a_small_regression(make_opt):
    rng = np.random.default_rng(0)
    x = rng.uniform(-1, 1, size=(128, 2))
    y = np.stack([np.sin(2 * x[:, 0]) * x[:, 1], x[:, 0] ** 2 - x[:, 1]], axis=1)
    net = mlp([2, 32, 32, 2], activation="tanh", seed=0)
    opt = make_opt(net)
    first = squared_error_loss(net.forward(x), y)[0]
    for _ in range(1500):
        net.zero_grad()
        loss, grad = squared_error_loss(net.forward(x), y)
        net.backward(grad)
        opt.step()
    assert loss < 0.01 * first and loss < 2e-3, (first, loss)


def test_linear_regression_recovers_the_weights():
    rng = np.random.default_rng(2)
    W_true, b_true = rng.normal(size=(3, 2)), rng.normal(size=2)
    x = rng.normal(size=(200, 3))
    y = x @ W_true + b_true
    layer = Linear(3, 2, seed=0)
    opt = Adam(layer, lr=0.05)
    for _ in range(2000):
        layer.zero_grad()
        _, grad = squared_error_loss(layer.forward(x), y)
        layer.backward(grad)
        opt.step()
    np.testing.assert_allclose(layer.W, W_true, atol=1e-4)
    np.testing.assert_allclose(layer.b, b_true, atol=1e-4)


def test_clip_grad_norm():
    layer = Linear(2, 2, seed=0)
    layer.flat_grads[...] = [3.0, 4.0, 0.0, 0.0, 0.0, 0.0]
    assert clip_grad_norm(layer, 10.0) == pytest.approx(5.0)
    np.testing.assert_array_equal(layer.flat_grads[:2], [3.0, 4.0])  # below the limit: unchanged
    assert clip_grad_norm(layer, 1.0) == pytest.approx(5.0)
    np.testing.assert_allclose(np.linalg.norm(layer.flat_grads), 1.0, rtol=1e-6)
    np.testing.assert_allclose(layer.flat_grads[:2], [0.6, 0.8], rtol=1e-6)  # direction kept
    # The views see the clipped values: one vector op on the flat buffer.
    np.testing.assert_allclose(layer.dW[0], [0.6, 0.8], rtol=1e-6)
    with pytest.raises(ValueError, match=r"max_norm must be in \(0.0, inf\)"):
        clip_grad_norm(layer, 0.0)


def test_denormal_flush_every_hundred_steps():
    layer = Linear(1, 1, seed=0, dtype=np.float32)
    opt = Adam(layer, lr=1e-3)
    layer.flat_grads[...] = [1.0, 0.0]
    opt.step()
    layer.flat_grads[...] = 0.0  # from now on: a dead unit
    for _ in range(FLUSH_EVERY - 1):
        opt.step()
    assert opt.t == FLUSH_EVERY
    # m = 0.1 * 0.9^99 ~ 3e-6 is far from tiny: kept. Then it decays; the flush catches it.
    assert opt.m[0] > 0
    for _ in range(8 * FLUSH_EVERY):
        opt.step()
        assert not (0 < abs(opt.m[0]) < np.finfo(np.float32).tiny)  # never denormal
    assert opt.m[0] == 0.0
    x = np.array([1e-31, -5e-301, 3e-300, 1.0])
    flush_tiny(x)
    np.testing.assert_array_equal(x, [1e-31, 0.0, 3e-300, 1.0])


def test_state_dict_resumes_exactly():
    rng = np.random.default_rng(0)
    a = Linear(3, 2, seed=0)
    grads = [rng.normal(size=a.num_parameters) for _ in range(6)]
    opt_a = Adam(a, lr=0.01)
    for g in grads[:3]:
        a.flat_grads[...] = g
        opt_a.step()
    # Resume a copy from the saved parameters and optimiser state ...
    b = Linear(3, 2, seed=1)
    b.flat_params[...] = a.flat_params
    opt_b = Adam(b, lr=0.01)
    state = opt_a.state_dict()
    assert int(state["t"]) == 3
    opt_b.load_state_dict(state)
    # ... and both continue the same way, bit for bit.
    for g in grads[3:]:
        for layer, opt in ((a, opt_a), (b, opt_b)):
            layer.flat_grads[...] = g
            opt.step()
    np.testing.assert_array_equal(a.flat_params, b.flat_params)
    assert opt_b.t == 6 and np.array_equal(opt_a.m, opt_b.m) and np.array_equal(opt_a.v, opt_b.v)
    sgd = SGD(Linear(1, 1, seed=0), lr=0.1, momentum=0.5)
    sgd.load_state_dict({"velocity": np.array([1.0, 2.0]), "t": np.array(4)})
    assert sgd.t == 4 and np.array_equal(sgd.velocity, [1.0, 2.0])


def test_bad_arguments():
    layer = Linear(2, 2, seed=0)
    with pytest.raises(ValueError, match=r"lr must be in \(0.0, inf\)"):
        Adam(layer, lr=0.0)
    with pytest.raises(ValueError, match="lr must be finite"):
        SGD(layer, lr=float("nan"))
    with pytest.raises(ValueError, match="betas must be two numbers"):
        Adam(layer, betas=(0.9, 1.0))
    with pytest.raises(ValueError, match=r"eps must be in \(0.0, inf\)"):
        Adam(layer, eps=-1.0)
    with pytest.raises(ValueError, match="momentum must be < 1"):
        SGD(layer, lr=0.1, momentum=1.0)
    with pytest.raises(TypeError, match=r"curiousq\.nn Module"):
        Adam(np.zeros(3))
    with pytest.raises(ValueError, match="no parameters"):
        Adam(ReLU())
    opt = Adam(layer)
    with pytest.raises(ValueError, match="Adam state must have keys"):
        opt.load_state_dict({"m": opt.m})
    with pytest.raises(ValueError, match="must have shape"):
        opt.load_state_dict({"m": np.zeros(2), "v": opt.v, "t": np.array(1)})
    with pytest.raises(ValueError, match="non-negative integer scalar"):
        opt.load_state_dict({"m": opt.m, "v": opt.v, "t": np.array(1.5)})
