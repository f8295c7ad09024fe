"""Notebook 01 (Q-learning): the exercises."""

from __future__ import annotations

from curiousq import equations
from curiousq.exercises.cases import batch, q_table_case
from curiousq.exercises.engine import Exercise


def _q_learning_case(rng):
    b, case = batch(rng)
    case.update(
        q_sa=rng.normal(size=b), q_next=rng.normal(size=(b, 4)), alpha=float(rng.uniform(0.1, 1))
    )
    return case


EXERCISES: list[Exercise] = [
    Exercise(
        "q_learning_update",
        "01",
        "q_sa, reward, q_next, alpha, gamma, terminated",
        equations.q_learning_update,
        _q_learning_case,
    ),
    Exercise("state_value", "01", "q", equations.state_value, q_table_case),
]
