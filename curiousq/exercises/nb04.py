"""Notebook 04 (exploration): the exercises."""

from __future__ import annotations

from curiousq import equations
from curiousq.exercises.engine import Exercise


def _boltzmann_case(rng):
    return {"mu": rng.normal(size=(3, 4)) * 3, "tau": float(rng.uniform(0.1, 3))}


def _ucb_case(rng):
    return {"t": int(rng.integers(1, 1000)), "counts": rng.integers(0, 50, size=(3, 4))}


def _count_case(rng):
    return {"counts": rng.integers(1, 100, size=6)}


EXERCISES: list[Exercise] = [
    Exercise(
        "boltzmann_probabilities",
        "04",
        "mu, tau",
        equations.boltzmann_probabilities,
        _boltzmann_case,
    ),
    Exercise("ucb_uncertainty", "04", "t, counts", equations.ucb_uncertainty, _ucb_case),
    Exercise("count_bonus", "04", "counts", equations.count_bonus, _count_case),
]
