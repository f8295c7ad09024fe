"""Notebook 08 (the improved agent): the exercises."""

from __future__ import annotations

from curiousq import equations
from curiousq.exercises.cases import batch
from curiousq.exercises.engine import Exercise


def _improved_target(r_e, r_i, q_online_next, q_target_next, gamma, terminated):
    reward = equations.total_reward(r_e, r_i)  # eq. 20 with Table 1's scales
    return equations.double_q_target(reward, q_online_next, q_target_next, gamma, terminated)


def _improved_case(rng):
    b, case = batch(rng)
    del case["reward"]
    case.update(
        r_e=rng.choice([0.0, -0.1, 1.0, -0.01], size=b),
        r_i=rng.exponential(0.1, size=b),
        q_online_next=rng.normal(size=(b, 4)),
        q_target_next=rng.normal(size=(b, 4)),
    )
    return case


def _total_case(rng):
    return {
        "r_e": rng.normal(size=5),
        "r_i": rng.exponential(size=5),
        "e_scale": float(rng.uniform(0, 1)),
        "i_scale": float(rng.uniform(0, 1)),
    }


EXERCISES: list[Exercise] = [
    Exercise(
        "total_reward", "08", "r_e, r_i, e_scale, i_scale", equations.total_reward, _total_case
    ),
    Exercise(
        "improved_target",
        "08",
        "r_e, r_i, q_online_next, q_target_next, gamma, terminated",
        _improved_target,
        _improved_case,
    ),
]
