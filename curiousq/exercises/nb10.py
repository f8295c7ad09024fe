"""Notebook 10 (the metaheuristics: PSO, SSA, DBO): the exercises.

Besides one PSO move and DBO's role sizes, one "build it":

``pso`` (build it)
    The student's whole PSO loop, ``my_pso(f, lower, upper, pop_size,
    iterations, seed) -> (best_x, best_cost)``, drawing its random numbers in
    the library's order, must equal :func:`curiousq.planners.pso` on edge
    cases (one iteration, a flat cost with ties) and random problems; the
    outcome: it reaches the minimum of a shifted 5-D sphere, and, minimising
    :func:`curiousq.planners.waypoints.path_cost` over two waypoints, plans a
    collision-free path on an easy map.
"""

from __future__ import annotations

import math

import numpy as np

from curiousq.envs import GridMap
from curiousq.exercises.engine import Exercise
from curiousq.planners import pso
from curiousq.planners.dbo import role_sizes
from curiousq.planners.geometry import line_of_sight_many
from curiousq.planners.waypoints import path_cost, path_points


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


def _move(x, v, best_x, g, r1, r2, w, c1, c2, v_max, lower, upper, *, clip_v=True, clip_x=True):
    v = w * v + c1 * r1 * (best_x - x) + c2 * r2 * (g - x)
    if clip_v:
        v = np.clip(v, -v_max, v_max)
    x = x + v
    return np.clip(x, lower, upper) if clip_x else x


def _pm_no_vclip(x, v, best_x, g, r1, r2, w, c1, c2, v_max, lower, upper, seed):
    return _move(x, v, best_x, g, r1, r2, w, c1, c2, v_max, lower, upper, clip_v=False)


def _pm_no_xclip(x, v, best_x, g, r1, r2, w, c1, c2, v_max, lower, upper, seed):
    return _move(x, v, best_x, g, r1, r2, w, c1, c2, v_max, lower, upper, clip_x=False)


def _pm_swapped(x, v, best_x, g, r1, r2, w, c1, c2, v_max, lower, upper, seed):
    return _move(x, v, g, best_x, r1, r2, w, c1, c2, v_max, lower, upper)


def _pm_no_inertia(x, v, best_x, g, r1, r2, w, c1, c2, v_max, lower, upper, seed):
    return _move(x, v, best_x, g, r1, r2, 1.0, c1, c2, v_max, lower, upper)


def _roles_case(rng):
    return {"pop_size": int(rng.integers(4, 200))}


def _roles(pop_size, rounding, at_least_one=True, thieves_rounded=False):
    roll = rounding(pop_size * 6 / 30)
    roll = max(1, roll) if at_least_one else roll
    brood, small = rounding(pop_size * 6 / 30), rounding(pop_size * 7 / 30)
    thief = rounding(pop_size * 11 / 30) if thieves_rounded else pop_size - roll - brood - small
    return roll, brood, small, thief


def _half_up(value):
    return math.floor(value + 0.5)


def _rs_half_up(pop_size):
    return _roles(pop_size, _half_up)


def _rs_floor(pop_size):
    return _roles(pop_size, math.floor)


def _rs_no_minimum(pop_size):
    return _roles(pop_size, round, at_least_one=False)


def _rs_thieves_rounded(pop_size):
    return _roles(pop_size, round, thieves_rounded=True)


# ------------------------------------------------------------------ the whole PSO, built


def _pso_reference(f, lower, upper, pop_size, iterations, seed):
    r = pso(f, lower, upper, pop_size=pop_size, iterations=iterations, seed=seed)
    return r.x, r.cost


class Sphere:
    """The shifted sphere ``sum((x - centre)^2)`` of a population ``(pop, dim)``."""

    def __init__(self, centre: np.ndarray) -> None:
        self.centre = np.asarray(centre, dtype=np.float64)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return np.sum((x - self.centre) ** 2, axis=1)

    def __repr__(self) -> str:
        return f"Sphere(centre={np.round(self.centre, 3).tolist()})"


class Plateau:
    """``round(max(x_0, 0))``: 0 wherever ``x_0 < 0.5``; on the edge case's box every cost ties."""

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return np.maximum(x[:, 0], 0.0).round(0)

    def __repr__(self) -> str:
        return "Plateau()"


def _build_case(rng):
    dim = int(rng.integers(1, 5))
    lower = rng.uniform(-3, 0, size=dim)
    upper = lower + rng.uniform(0.5, 4, size=dim)
    return {
        "f": Sphere(rng.uniform(lower, upper)),
        "lower": lower,
        "upper": upper,
        "pop_size": int(rng.integers(2, 9)),
        "iterations": int(rng.integers(1, 16)),
        "seed": int(rng.integers(1000)),
    }


_BUILD_EDGES = (
    {  # one iteration: w is w_start (the schedule divides by max(iterations - 1, 1))
        "f": Sphere(np.array([0.3, 1.0, 2.5])),
        "lower": np.array([-1.0, 0.0, 2.0]),
        "upper": np.array([1.0, 4.0, 3.0]),
        "pop_size": 5,
        "iterations": 1,
        "seed": 9,
    },
    {  # a centre outside the box: the swarm piles up on the bound
        "f": Sphere(np.array([5.0, -5.0])),
        "lower": np.array([-1.0, -1.0]),
        "upper": np.array([1.0, 1.0]),
        "pop_size": 6,
        "iterations": 12,
        "seed": 4,
    },
    {  # equal costs: a personal best is replaced only by a strictly better point
        "f": Plateau(),
        "lower": np.array([-2.0, -1.0]),
        "upper": np.array([0.4, 1.0]),
        "pop_size": 4,
        "iterations": 6,
        "seed": 1,
    },
)


def _my_pso(
    f,
    lower,
    upper,
    pop_size,
    iterations,
    seed,
    *,
    greedy=False,
    clip_v=True,
    clip_x=True,
    constant_w=False,
    swarm_best_from_current=False,
    ties_replace=False,
    scalar_r=False,
):
    """PSO with switches: the library's with the defaults, a named mistake with one switched."""
    rng = np.random.default_rng(seed)
    dim = len(lower)
    x = lower + rng.random((pop_size, dim)) * (upper - lower)
    v_lim = 0.2 * (upper - lower)
    v = rng.uniform(-v_lim, v_lim, size=x.shape)
    cost = f(x)
    best_x, best_cost = x.copy(), cost.copy()
    g = int(np.argmin(best_cost))
    for it in range(iterations):
        w = 0.9 if constant_w else 0.9 + (0.4 - 0.9) * (it / max(iterations - 1, 1))
        if scalar_r:
            r1, r2 = rng.random(), rng.random()
        else:
            r1, r2 = rng.random(x.shape), rng.random(x.shape)
        social = x[int(np.argmin(cost))] if swarm_best_from_current else best_x[g]
        v = w * v + 2.0 * r1 * (best_x - x) + 2.0 * r2 * (social - x)
        if clip_v:
            v = np.clip(v, -v_lim, v_lim)
        new_x = x + v
        if clip_x:
            new_x = np.clip(new_x, lower, upper)
        new_cost = f(new_x)
        if greedy:  # move only where better
            keep = new_cost < cost
            x = np.where(keep[:, None], new_x, x)
            cost = np.where(keep, new_cost, cost)
        else:
            x, cost = new_x, new_cost
        better = cost <= best_cost if ties_replace else cost < best_cost
        best_x[better], best_cost[better] = x[better], cost[better]
        g = int(np.argmin(best_cost))
    return best_x[g].copy(), float(best_cost[g])


def _pso_mistake(**switch):
    def wrong(f, lower, upper, pop_size, iterations, seed):
        return _my_pso(f, lower, upper, pop_size, iterations, seed, **switch)

    return wrong


EASY_MAP = GridMap.from_text("S....\n.###.\n....G\n")
"""The outcome's easy map: a bar of three obstacles between start and goal."""


def _outcome(my_pso) -> tuple[bool, str]:
    centre = np.array([0.5, -1.5, 2.0, 1.0, -0.25])
    x, cost = my_pso(Sphere(centre), np.full(5, -5.0), np.full(5, 5.0), 30, 200, 0)
    x = np.asarray(x, dtype=np.float64)
    if not (np.shape(x) == (5,) and float(cost) < 1e-6 and np.allclose(x, centre, atol=1e-3)):
        return False, (
            f"on the 5-D sphere centred at {centre.tolist()} (box [-5, 5], 30 particles, 200 "
            f"iterations) your PSO ended at cost {float(cost):.3g}, x = {np.round(x, 4)}; "
            "curiousq's reaches below 1e-6"
        )
    k = 2
    rows, cols = EASY_MAP.shape
    lower, upper = np.zeros(2 * k), np.tile([float(rows), float(cols)], k)
    wx, wcost = my_pso(lambda pop: path_cost(EASY_MAP, pop), lower, upper, 20, 60, 0)
    pts = path_points(EASY_MAP, np.asarray(wx, dtype=np.float64))
    free = bool(np.all(line_of_sight_many(EASY_MAP, pts[:-1], pts[1:])))
    length = float(np.sum(np.hypot(*np.diff(pts, axis=0).T)))
    if not free:
        return False, (
            f"minimising path_cost over {k} waypoints on the easy map, your PSO's best path "
            f"{np.round(pts, 2).tolist()} still collides (cost {float(wcost):.4g})"
        )
    return True, (
        f"reached the sphere's minimum (cost {float(cost):.1e}) and planned a collision-free "
        f"path of length {length:.3f} through {k} waypoints on the easy map"
    )


EXERCISES: list[Exercise] = [
    Exercise(
        "pso_move",
        "10",
        "x, v, best_x, g, r1, r2, w, c1, c2, v_max, lower, upper, seed",
        _pso_move,
        _pso_case,
        mistakes={
            "the velocity limit v_max is not applied": _pm_no_vclip,
            "the new positions are not clipped to the box [lower, upper]": _pm_no_xclip,
            "the roles of the own best and the swarm's best swapped": _pm_swapped,
            "the inertia weight w is missing (the old velocity kept whole)": _pm_no_inertia,
        },
        hints=(
            "A particle's new velocity mixes its old one, a pull towards its own best and a "
            "pull towards the swarm's best; then it moves, whether the result is better or not.",
            "Everything is (pop, dim) except g (dim,), w, c1, c2 (numbers) and v_max, lower, "
            "upper (dim,): broadcasting does the rest. Limit the velocity, then the position.",
            "v = clip(w v + c1 r1 (best_x - x) + c2 r2 (g - x), -v_max, v_max); "
            "x = clip(x + v, lower, upper).",
        ),
    ),
    Exercise(
        "role_sizes",
        "10",
        "pop_size",
        role_sizes,
        _roles_case,
        edge_cases=[{"pop_size": 45}, {"pop_size": 2}, {"pop_size": 30}],
        mistakes={
            "rounding half up (the spec rounds half to even, as Python's round: 10.5 -> 10)": (
                _rs_half_up
            ),
            "rounding down (int() or floor) instead of to the nearest": _rs_floor,
            "no roller for a small population (at least one is required)": _rs_no_minimum,
            "the thieves rounded too, instead of taking the rest": _rs_thieves_rounded,
        },
        hints=(
            "Three roles are a fixed share of the population, rounded; the fourth takes "
            "whatever is left, so the four always add up to pop_size.",
            "Python's round() rounds half to even (round(10.5) == 10): at pop_size 45 the small "
            "beetles are 45 * 7 / 30 = 10.5. Return a tuple of four ints.",
            "rollers = max(1, round(6 n / 30)); brood = round(6 n / 30); small = round(7 n / 30); "
            "thieves = n - the others.",
        ),
    ),
    Exercise(
        "pso",
        "10",
        "f, lower, upper, pop_size, iterations, seed -> (best_x, best_cost)",
        _pso_reference,
        _build_case,
        kind="build",
        edge_cases=_BUILD_EDGES,
        mistakes={
            "greedy acceptance: a particle moves only where it improves (then PSO stalls)": (
                _pso_mistake(greedy=True)
            ),
            "the velocity limit v_max is not applied": _pso_mistake(clip_v=False),
            "the positions are not clipped to the box": _pso_mistake(clip_x=False),
            "a constant inertia w = 0.9 (it falls linearly to 0.4 over the run)": _pso_mistake(
                constant_w=True
            ),
            "the swarm's best taken from the current positions, not the personal bests": (
                _pso_mistake(swarm_best_from_current=True)
            ),
            "a personal best replaced by an equally good point (only a strictly better one)": (
                _pso_mistake(ties_replace=True)
            ),
            "r1 and r2 drawn once per iteration, not per particle and dimension": _pso_mistake(
                scalar_r=True
            ),
        },
        hints=(
            "Exercise 1's move, repeated: after each move evaluate f, keep each particle's "
            "best point (strictly better only) and the best of those bests. The inertia w "
            "falls linearly from 0.9 at the first iteration to 0.4 at the last.",
            "Draw in this order from rng = np.random.default_rng(seed): x = lower + rng.random("
            "(pop, dim)) * (upper - lower); v uniform in [-v_max, v_max] with v_max = 0.2 (upper "
            "- lower); then in each iteration r1 = rng.random((pop, dim)), then r2.",
            "w = 0.9 + (0.4 - 0.9) * it / max(iterations - 1, 1); the swarm's best is "
            "best_x[argmin(best_cost)] (the first of ties); return (best_x[g], best_cost[g]).",
        ),
        outcome=_outcome,
    ),
]
