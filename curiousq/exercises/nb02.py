"""Notebook 02 (Double Q-learning): the exercises."""

from __future__ import annotations

from curiousq import equations
from curiousq.exercises.cases import batch
from curiousq.exercises.engine import Exercise


def _double_q_case(rng):
    b, case = batch(rng)
    case.update(
        qa_sa=rng.normal(size=b),
        qa_next=rng.normal(size=(b, 4)),
        qb_next=rng.normal(size=(b, 4)),
        alpha=float(rng.uniform(0.1, 1)),
    )
    return case


def _targets_case(rng):
    b, case = batch(rng)
    case.update(q_online_next=rng.normal(size=(b, 4)), q_target_next=rng.normal(size=(b, 4)))
    return case


EXERCISES: list[Exercise] = [
    Exercise(
        "double_q_update",
        "02",
        "qa_sa, reward, qa_next, qb_next, alpha, gamma, terminated",
        equations.double_q_update,
        _double_q_case,
    ),
    Exercise(
        "double_q_target",
        "02",
        "reward, q_online_next, q_target_next, gamma, terminated",
        equations.double_q_target,
        _targets_case,
    ),
]
