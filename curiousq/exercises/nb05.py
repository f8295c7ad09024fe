"""Notebook 05 (prioritized replay): the exercises."""

from __future__ import annotations

from curiousq.exercises.engine import Exercise
from curiousq.replay import importance_weights, priority


def _sampling_probabilities(td_errors, alpha, eps):
    p = priority(td_errors, alpha, eps)
    return p / p.sum()


def _priority_case(rng):
    return {
        "td_errors": rng.normal(size=int(rng.integers(1, 10))) * 2,
        "alpha": float(rng.uniform(0, 1)),
        "eps": float(rng.uniform(1e-6, 1e-2)),
    }


def _weights_case(rng):
    n = int(rng.integers(10, 1000))
    return {
        "probabilities": rng.uniform(1e-4, 1, size=int(rng.integers(1, 9))) / n,
        "size": n,
        "beta": float(rng.uniform(0, 1)),
    }


EXERCISES: list[Exercise] = [
    Exercise("priority", "05", "td_errors, alpha, eps", priority, _priority_case),
    Exercise(
        "sampling_probabilities",
        "05",
        "td_errors, alpha, eps",
        _sampling_probabilities,
        _priority_case,
    ),
    Exercise(
        "importance_weights",
        "05",
        "probabilities, size, beta",
        importance_weights,
        _weights_case,
    ),
]
