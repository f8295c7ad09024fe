"""Notebook 10 (the metaheuristics: PSO, SSA, DBO): the exercises."""

from __future__ import annotations

import numpy as np

from curiousq.exercises.engine import Exercise
from curiousq.planners import pso
from curiousq.planners.dbo import role_sizes


def _pso_first_move(seed):
    # the library's swarm after one iteration (f, box and sizes as in _pso_case)
    return pso(_pso_cost, *_PSO_BOX, pop_size=5, iterations=1, seed=seed, record=True).positions[1]


_PSO_BOX = (np.array([-1.0, 0.0, 2.0]), np.array([1.0, 4.0, 3.0]))


def _pso_cost(x):
    return np.sum((x - [0.3, 1.0, 2.5]) ** 2, axis=1)


def _pso_move(x, v, best_x, g, r1, r2, w, c1, c2, v_max, lower, upper, seed):
    return _pso_first_move(seed)


def _pso_case(rng):
    # the library's own draws for seed s, in its order: x, v, then r1 and r2
    seed = int(rng.integers(1000))
    lower, upper = _PSO_BOX
    draw = np.random.default_rng(seed)
    x = lower + draw.random((5, 3)) * (upper - lower)
    v_max = 0.2 * (upper - lower)
    v = draw.uniform(-v_max, v_max, size=(5, 3))
    r1, r2 = draw.random((5, 3)), draw.random((5, 3))
    g = x[np.argmin(_pso_cost(x))]
    return dict(
        x=x,
        v=v,
        best_x=x.copy(),
        g=g,
        r1=r1,
        r2=r2,
        w=0.9,
        c1=2.0,
        c2=2.0,
        v_max=v_max,
        lower=lower,
        upper=upper,
        seed=seed,
    )


def _roles_case(rng):
    return {"pop_size": int(rng.integers(4, 200))}


EXERCISES: list[Exercise] = [
    Exercise(
        "pso_move",
        "10",
        "x, v, best_x, g, r1, r2, w, c1, c2, v_max, lower, upper, seed",
        _pso_move,
        _pso_case,
    ),
    Exercise("role_sizes", "10", "pop_size", role_sizes, _roles_case),
]
