"""Notebook 07 (curiosity, the ICM): the exercises."""

from __future__ import annotations

from curiousq import equations
from curiousq.exercises.engine import Exercise


def _forward_case(rng):
    b, d = int(rng.integers(1, 6)), int(rng.integers(1, 6))
    return {"pred": rng.normal(size=(b, d)), "target": rng.normal(size=(b, d))}


def _inverse_case(rng):
    b, n = int(rng.integers(1, 6)), int(rng.integers(2, 6))
    return {"logits": rng.normal(size=(b, n)) * 5, "actions": rng.integers(0, n, size=b)}


def _curiosity_case(rng):
    case = _forward_case(rng)
    return {"phi_next": case["target"], "phi_next_hat": case["pred"], "eta": rng.uniform(0, 2)}


def _icm_case(rng):
    return {
        "l_inverse": rng.exponential(size=3),
        "l_forward": rng.exponential(size=3),
        "beta": float(rng.uniform(0, 1)),
    }


EXERCISES: list[Exercise] = [
    Exercise("forward_loss", "07", "pred, target", equations.forward_loss, _forward_case),
    Exercise("inverse_loss", "07", "logits, actions", equations.inverse_loss, _inverse_case),
    Exercise(
        "curiosity_reward",
        "07",
        "phi_next, phi_next_hat, eta",
        equations.curiosity_reward,
        _curiosity_case,
    ),
    Exercise("icm_loss", "07", "l_inverse, l_forward, beta", equations.icm_loss, _icm_case),
]
