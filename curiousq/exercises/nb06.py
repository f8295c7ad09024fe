"""Notebook 06 (from DQN to dueling Double DQN): the exercises."""

from __future__ import annotations

from curiousq import equations
from curiousq.exercises.cases import batch
from curiousq.exercises.engine import Exercise
from curiousq.nn import numerical_gradient


def _td_loss_grad(q, y, weights):
    q = q.copy()
    return numerical_gradient(lambda: float(equations.td_loss(q, y, weights)), q)


def _max_target_case(rng):
    b, case = batch(rng)
    case["q_target_next"] = rng.normal(size=(b, 4))
    return case


def _td_loss_case(rng):
    b = int(rng.integers(1, 9))
    return {"q": rng.normal(size=b), "y": rng.normal(size=b), "weights": rng.uniform(0, 1, b)}


EXERCISES: list[Exercise] = [
    Exercise(
        "max_q_target",
        "06",
        "reward, q_target_next, gamma, terminated",
        equations.max_q_target,
        _max_target_case,
    ),
    Exercise("td_loss", "06", "q, y, weights", equations.td_loss, _td_loss_case),
    Exercise("td_loss_grad", "06", "q, y, weights", _td_loss_grad, _td_loss_case, 1e-5, 1e-8),
]
