"""curiousq.equations.core gives the checked equations' numbers, bit for bit."""

import numpy as np
import pytest

from curiousq import equations
from curiousq.equations import core
from curiousq.nn import losses


@pytest.fixture(params=[np.float64, np.float32])
def batch(request):
    rng = np.random.default_rng(7)
    dt = request.param
    B, n = 16, 4
    return {
        "q": rng.normal(size=(B, n)).astype(dt),
        "q2": rng.normal(size=(B, n)).astype(dt),
        "r": rng.normal(size=B).astype(dt),
        "done": rng.random(B) < 0.3,
        "v": rng.normal(size=B).astype(dt),
        "y": rng.normal(size=B).astype(dt),
        "w": rng.random(B).astype(dt),
        "a": rng.integers(n, size=B),
        "pred": rng.normal(size=(B, 3)).astype(dt),
        "target": rng.normal(size=(B, 3)).astype(dt),
    }


def same(a, b):
    assert np.asarray(a).dtype == np.asarray(b).dtype
    np.testing.assert_array_equal(a, b)


def test_targets(batch):
    b = batch
    same(
        core.max_q_target(b["r"], b["q"], 0.9, b["done"]),
        equations.max_q_target(b["r"], b["q"], 0.9, b["done"]),
    )
    same(
        core.double_q_target(b["r"], b["q"], b["q2"], 0.9, b["done"]),
        equations.double_q_target(b["r"], b["q"], b["q2"], 0.9, b["done"]),
    )


@pytest.mark.parametrize("how", ["max", "mean"])
def test_dueling_aggregate(batch, how):
    b = batch
    same(
        core.dueling_aggregate(b["v"], b["q"], how),
        equations.dueling_aggregate(b["v"], b["q"], how),
    )


@pytest.mark.parametrize("huber", [None, 0.5])
@pytest.mark.parametrize("reduction", ["mean", "sum", "none"])
def test_td_loss_and_its_gradient(batch, huber, reduction):
    b = batch
    q_sa = b["q"][np.arange(16), b["a"]]
    same(
        core.td_loss(q_sa, b["y"], b["w"], huber, reduction),
        equations.td_loss(q_sa, b["y"], b["w"], huber, reduction),
    )
    loss, grad = losses.td_loss(b["q"], b["y"], actions=b["a"], weights=b["w"], huber_delta=huber)
    expected = np.zeros_like(b["q"])
    expected[np.arange(16), b["a"]] = core.td_loss_grad(q_sa - b["y"], b["w"], huber)
    same(grad, expected)
    assert loss == core.td_loss(q_sa, b["y"], b["w"], huber, "mean")


def test_icm_losses_and_gradients(batch):
    b = batch
    same(
        core.forward_loss(b["pred"], b["target"], "none"),
        equations.forward_loss(b["pred"], b["target"], "none"),
    )
    same(
        core.forward_loss_grad(b["pred"], b["target"]),
        losses.squared_error_loss(b["pred"], b["target"])[1],
    )
    same(core.log_softmax(b["q"]), equations.log_softmax(b["q"]))
    log_probs = core.log_softmax(b["q"])
    assert core.inverse_loss(log_probs, b["a"], "mean") == equations.inverse_loss(b["q"], b["a"])
    _, grad = losses.cross_entropy_loss(b["q"], b["a"])
    same(grad, core.inverse_loss_grad(log_probs, b["a"]).astype(b["q"].dtype))


def test_reduce():
    x = np.array([1.0, 2.0, 4.0])
    assert core.reduce(x, "mean") == pytest.approx(7 / 3)
    assert core.reduce(x, "sum") == 7.0
    assert core.reduce(x, "none") is x
    with pytest.raises(ValueError, match="reduction"):
        core.reduce(x, "max")
