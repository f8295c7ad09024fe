"""Notebook 03's exercises (what every exercise satisfies is in test_every_exercise.py):
the two-layer reference equals curiousq.nn.mlp."""

from __future__ import annotations

import numpy as np
from exercise_checks import exercises_of

from curiousq.exercises import nb03

NAMES = exercises_of("03")


def test_the_notebook_has_its_exercises():
    assert NAMES == [
        "linear_backward",
        "relu_backward",
        "advantage",
        "optimal_state_value",
        "q_from_value_and_advantage",
        "identifiable_q",
        "dueling_forward",
        "dueling_backward",
        "two_layer_mlp",
    ]


def test_the_reference_mlp_is_the_librarys():
    rng = np.random.default_rng(4)
    for case in [nb03._mlp_case(rng) for _ in range(5)] + nb03.MLP_EDGES:
        ours = nb03.TwoLayerMLP(case["W1"], case["b1"], case["W2"], case["b2"])
        lib = nb03.library_mlp(case["W1"], case["b1"], case["W2"], case["b2"])
        assert np.allclose(ours.forward(case["x"]), lib.forward(case["x"]))
        lib.zero_grad()
        assert np.allclose(ours.backward(case["grad_out"]), lib.backward(case["grad_out"]))
        g = lib.gradients()
        for mine, theirs in (("W1", "0.W"), ("b1", "0.b"), ("W2", "2.W"), ("b2", "2.b")):
            assert np.allclose(ours.grads[mine], g[theirs])


def test_the_kink_edge_case_sits_on_zero():
    case = nb03.MLP_EDGES[0]
    z = case["x"] @ case["W1"] + case["b1"]
    assert np.any(z == 0.0)


def test_a_class_that_copies_its_weights_cannot_fit():
    class Copies(nb03.TwoLayerMLP):
        def __init__(self, W1, b1, W2, b2):
            super().__init__(W1.copy(), b1.copy(), W2.copy(), b2.copy())

    passed, message = nb03._mlp_outcome(Copies)
    assert not passed and "gradient check" in message
