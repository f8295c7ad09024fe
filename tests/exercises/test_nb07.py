"""Notebook 07's own exercise tests (what every exercise satisfies: test_every_exercise.py)."""

from __future__ import annotations

import numpy as np
import pytest
from exercise_checks import exercises_of

from curiousq.curiosity import ICM
from curiousq.exercises import EXERCISES, nb07

NAMES = exercises_of("07")


def test_the_notebook_has_its_exercises():
    assert {"forward_model", "inverse_model", "icm_losses"} <= set(NAMES)


def test_the_edge_cases_overflow_a_naive_softmax():
    big = EXERCISES["inverse_loss"].edge_cases[0]["logits"]
    with np.errstate(over="ignore", invalid="ignore"):
        assert not np.all(np.isfinite(np.exp(big)))


def test_loss_seam_icm_is_the_library_icm_bit_for_bit():
    s, a, s2 = nb07.visited_transitions()
    ours, theirs = nb07.LossSeamICM(3, 4, lr=1e-3, seed=2), ICM(3, 4, lr=1e-3, seed=2)
    for i in range(10):
        batch = (np.arange(32) * 7 + i) % len(s)
        r_ours, l_ours = ours.reward_and_update(s[batch], a[batch], s2[batch])
        r_theirs, l_theirs = theirs.reward_and_update(s[batch], a[batch], s2[batch])
        assert np.array_equal(r_ours, r_theirs) and l_ours == l_theirs
    assert np.array_equal(ours.networks.flat_params, theirs.networks.flat_params)
    ours.networks.zero_grad()
    theirs.networks.zero_grad()
    assert ours.loss_and_grad(s[:8], a[:8], s2[:8]) == theirs.loss_and_grad(s[:8], a[:8], s2[:8])
    assert np.array_equal(ours.networks.flat_grads, theirs.networks.flat_grads)


def test_loss_seam_icm_refuses_an_encoder_and_wrong_gradient_shapes():
    with pytest.raises(ValueError, match="encoder"):
        nb07.LossSeamICM(3, 4, encoder=(8,))

    class Flat(nb07.LossSeamICM):
        def forward_loss_and_grad(self, pred, target):
            return 0.0, np.zeros(pred.shape[0])

    s, a, s2 = nb07.visited_transitions()
    with pytest.raises(ValueError, match="shapes"):
        Flat(3, 4, seed=0).update(s[:4], a[:4], s2[:4])


def test_the_outcome_rejects_losses_that_do_not_learn():
    mistakes = EXERCISES["icm_losses"].mistakes
    sign = mistakes["the forward gradient with the wrong sign (target - pred)"]
    ok, message = EXERCISES["icm_losses"].outcome(sign)
    assert not ok and "went from" in message
    before, after = nb07.curiosity_fall(nb07.LossSeamICM)
    assert after < 0.05 * before
