"""Checked exercises: compare a student's function with curiousq's on random inputs.

Every notebook ends with exercises. A "write it" exercise gives a stub,

>>> def my_q_learning_update(q_sa, reward, q_next, alpha, gamma, terminated):
...     raise NotImplementedError

and a call ``check("q_learning_update", my_q_learning_update)``. :func:`check`
draws a few seeded random inputs (the :class:`Exercise`'s ``cases``), calls the
student's function and the library's reference on each, and compares:

- the student's function raises ``NotImplementedError`` (the stub): it prints
  "not done yet" and returns ``False``, so an exercise notebook runs top to
  bottom unfilled;
- every case agrees (``numpy.allclose``, shapes equal): it prints a tick and
  returns ``True`` (the solution notebooks ``assert`` it);
- a case disagrees, or the function raises anything else: ``AssertionError``
  (or the function's own error), with the inputs and both answers.

The references are curiousq's public functions (or a small composition of
them), so the exercises test the same equations the library is tested on.
:data:`EXERCISES` lists them by name; :func:`reveal` prints a
predict-then-run exercise's prediction next to the measured value.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from curiousq import equations
from curiousq.envs import GridMap, GridWorld, bfs_steps, path_length, random_map
from curiousq.nn import Linear, ReLU, numerical_gradient
from curiousq.planners import dijkstra, pso
from curiousq.planners.dbo import role_sizes
from curiousq.replay import importance_weights, priority
from curiousq.validate import positive_int

Cases = Callable[[np.random.Generator], dict]


@dataclass(frozen=True)
class Exercise:
    """One checkable exercise: the reference and how to draw its inputs.

    Attributes
    ----------
    name : str
        The key of :data:`EXERCISES`, passed to :func:`check`.
    notebook : str
        The notebook that asks for it, e.g. ``"01"``.
    signature : str
        The arguments the student's function takes, in order.
    reference : callable
        Called with the case's keyword arguments; returns the right answer
        (an array, a float, or a tuple of them).
    cases : callable rng -> dict
        Draws one case's keyword arguments.
    rtol, atol : float
        Tolerances of :func:`numpy.allclose`.
    """

    name: str
    notebook: str
    signature: str
    reference: Callable[..., object]
    cases: Cases
    rtol: float = 1e-7
    atol: float = 1e-9


# ------------------------------------------------------------------ references
# Each one calls curiousq's own functions: the exercise checks the library's maths.


def _observe(cell, shape, goal):
    rows, cols = shape
    start = (0, 0) if tuple(goal) != (0, 0) else (rows - 1, cols - 1)
    grid_map = GridMap(np.zeros(shape, dtype=bool), start=start, goal=tuple(goal))
    return GridWorld(grid_map).observe(tuple(cell))


def _linear_backward(x, W, b, grad_out):
    layer = Linear(W.shape[0], W.shape[1], seed=0)
    layer.W[...] = W
    layer.b[...] = b
    layer.zero_grad()
    layer.forward(x)
    dx = layer.backward(grad_out)
    return dx, layer.dW.copy(), layer.db.copy()


def _relu_backward(x, grad_out):
    relu = ReLU()
    relu.forward(x)
    return relu.backward(grad_out)


def _dueling_backward(v, a, grad_q):
    # finite differences of sum(grad_q * Q(v, a)), eq. 11 with the max
    v, a = v.copy(), a.copy()

    def loss():
        return float(np.sum(grad_q * equations.dueling_aggregate(v, a, "max")))

    return numerical_gradient(loss, v), numerical_gradient(loss, a)


def _path_length(points):
    return path_length(points)


def _sampling_probabilities(td_errors, alpha, eps):
    p = priority(td_errors, alpha, eps)
    return p / p.sum()


def _td_loss_grad(q, y, weights):
    q = q.copy()
    return numerical_gradient(lambda: float(equations.td_loss(q, y, weights)), q)


def _improved_target(r_e, r_i, q_online_next, q_target_next, gamma, terminated):
    reward = equations.total_reward(r_e, r_i)  # eq. 20 with Table 1's scales
    return equations.double_q_target(reward, q_online_next, q_target_next, gamma, terminated)


def _dijkstra_length(obstacles, start, goal):
    grid_map = GridMap(obstacles, start=start, goal=goal)
    return dijkstra(grid_map, 8).length


def _pso_first_move(seed):
    # the library's swarm after one iteration (f, box and sizes as in _pso_case)
    return pso(_pso_cost, *_PSO_BOX, pop_size=5, iterations=1, seed=seed, record=True).positions[1]


_PSO_BOX = (np.array([-1.0, 0.0, 2.0]), np.array([1.0, 4.0, 3.0]))


def _pso_cost(x):
    return np.sum((x - [0.3, 1.0, 2.5]) ** 2, axis=1)


def _pso_move(x, v, best_x, g, r1, r2, w, c1, c2, v_max, lower, upper, seed):
    return _pso_first_move(seed)


# ------------------------------------------------------------------ random cases


def _batch(rng, n_actions=4):
    b = int(rng.integers(2, 9))
    return b, {
        "reward": rng.normal(size=b),
        "terminated": rng.random(b) < 0.3,
        "gamma": float(rng.uniform(0.5, 0.99)),
    }


def _q_learning_case(rng):
    b, case = _batch(rng)
    case.update(
        q_sa=rng.normal(size=b), q_next=rng.normal(size=(b, 4)), alpha=float(rng.uniform(0.1, 1))
    )
    return case


def _double_q_case(rng):
    b, case = _batch(rng)
    case.update(
        qa_sa=rng.normal(size=b),
        qa_next=rng.normal(size=(b, 4)),
        qb_next=rng.normal(size=(b, 4)),
        alpha=float(rng.uniform(0.1, 1)),
    )
    return case


def _targets_case(rng):
    b, case = _batch(rng)
    case.update(q_online_next=rng.normal(size=(b, 4)), q_target_next=rng.normal(size=(b, 4)))
    return case


def _max_target_case(rng):
    b, case = _batch(rng)
    case["q_target_next"] = rng.normal(size=(b, 4))
    return case


def _improved_case(rng):
    b, case = _batch(rng)
    del case["reward"]
    case.update(
        r_e=rng.choice([0.0, -0.1, 1.0, -0.01], size=b),
        r_i=rng.exponential(0.1, size=b),
        q_online_next=rng.normal(size=(b, 4)),
        q_target_next=rng.normal(size=(b, 4)),
    )
    return case


def _observe_case(rng):
    shape = (int(rng.integers(3, 12)), int(rng.integers(3, 12)))
    cell = (int(rng.integers(shape[0])), int(rng.integers(shape[1])))
    goal = (int(rng.integers(shape[0])), int(rng.integers(shape[1])))
    return {"cell": cell, "shape": shape, "goal": goal}


def _path_case(rng):
    n = int(rng.integers(0, 7))
    return {"points": [tuple(p) for p in rng.uniform(0, 10, size=(n, 2))]}


def _q_table_case(rng):
    return {"q": rng.normal(size=(int(rng.integers(1, 6)), int(rng.integers(2, 6))))}


def _linear_case(rng):
    b, n_in, n_out = (int(rng.integers(1, 6)) for _ in range(3))
    return {
        "x": rng.normal(size=(b, n_in)),
        "W": rng.normal(size=(n_in, n_out)),
        "b": rng.normal(size=n_out),
        "grad_out": rng.normal(size=(b, n_out)),
    }


def _relu_case(rng):
    shape = (int(rng.integers(1, 6)), int(rng.integers(1, 6)))
    return {"x": rng.normal(size=shape), "grad_out": rng.normal(size=shape)}


def _dueling_case(rng):
    b, n = int(rng.integers(1, 5)), int(rng.integers(2, 6))
    return {
        "v": rng.normal(size=b),
        "a": rng.normal(size=(b, n)),
        "grad_q": rng.normal(size=(b, n)),
    }


def _boltzmann_case(rng):
    return {"mu": rng.normal(size=(3, 4)) * 3, "tau": float(rng.uniform(0.1, 3))}


def _ucb_case(rng):
    return {"t": int(rng.integers(1, 1000)), "counts": rng.integers(0, 50, size=(3, 4))}


def _count_case(rng):
    return {"counts": rng.integers(1, 100, size=6)}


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


def _td_loss_case(rng):
    b = int(rng.integers(1, 9))
    return {"q": rng.normal(size=b), "y": rng.normal(size=b), "weights": rng.uniform(0, 1, b)}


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


def _total_case(rng):
    return {
        "r_e": rng.normal(size=5),
        "r_i": rng.exponential(size=5),
        "e_scale": float(rng.uniform(0, 1)),
        "i_scale": float(rng.uniform(0, 1)),
    }


def _bfs_case(rng):
    grid_map = random_map(int(rng.integers(4, 10)), 0.3, seed=rng)
    return {"obstacles": grid_map.obstacles.copy(), "source": grid_map.start}


def _dijkstra_case(rng):
    grid_map = random_map(int(rng.integers(4, 10)), 0.25, seed=rng)
    return {"obstacles": grid_map.obstacles.copy(), "start": grid_map.start, "goal": grid_map.goal}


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


EXERCISES: dict[str, Exercise] = {
    e.name: e
    for e in [
        Exercise("observe", "00", "cell, shape, goal", _observe, _observe_case),
        Exercise("path_length", "00", "points", _path_length, _path_case),
        Exercise(
            "q_learning_update",
            "01",
            "q_sa, reward, q_next, alpha, gamma, terminated",
            equations.q_learning_update,
            _q_learning_case,
        ),
        Exercise("state_value", "01", "q", equations.state_value, _q_table_case),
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
        Exercise("linear_backward", "03", "x, W, b, grad_out", _linear_backward, _linear_case),
        Exercise("relu_backward", "03", "x, grad_out", _relu_backward, _relu_case),
        Exercise("advantage", "03", "q", equations.advantage, _q_table_case),
        Exercise(
            "dueling_backward", "03", "v, a, grad_q", _dueling_backward, _dueling_case, 1e-5, 1e-7
        ),
        Exercise(
            "boltzmann_probabilities",
            "04",
            "mu, tau",
            equations.boltzmann_probabilities,
            _boltzmann_case,
        ),
        Exercise("ucb_uncertainty", "04", "t, counts", equations.ucb_uncertainty, _ucb_case),
        Exercise("count_bonus", "04", "counts", equations.count_bonus, _count_case),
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
        Exercise(
            "max_q_target",
            "06",
            "reward, q_target_next, gamma, terminated",
            equations.max_q_target,
            _max_target_case,
        ),
        Exercise("td_loss", "06", "q, y, weights", equations.td_loss, _td_loss_case),
        Exercise("td_loss_grad", "06", "q, y, weights", _td_loss_grad, _td_loss_case, 1e-5, 1e-8),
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
        Exercise("bfs_steps", "09", "obstacles, source", bfs_steps, _bfs_case),
        Exercise(
            "dijkstra_length", "09", "obstacles, start, goal", _dijkstra_length, _dijkstra_case
        ),
        Exercise(
            "pso_move",
            "10",
            "x, v, best_x, g, r1, r2, w, c1, c2, v_max, lower, upper, seed",
            _pso_move,
            _pso_case,
        ),
        Exercise("role_sizes", "10", "pop_size", role_sizes, _roles_case),
    ]
}
"""Exercise name -> :class:`Exercise`, in the notebooks' order."""


# ------------------------------------------------------------------ checking


def _same(expected: object, got: object, rtol: float, atol: float) -> bool:
    if isinstance(expected, tuple):
        return (
            isinstance(got, tuple | list)
            and len(got) == len(expected)
            and all(_same(e, g, rtol, atol) for e, g in zip(expected, got, strict=True))
        )
    e, g = np.asarray(expected), np.asarray(got)
    if e.shape != g.shape:
        return False
    if e.dtype.kind in "biu" and g.dtype.kind in "biu":
        return bool(np.array_equal(e, g))
    try:
        return bool(np.allclose(g, e, rtol=rtol, atol=atol, equal_nan=True))
    except TypeError:  # not numbers at all
        return False


def _show(value: object) -> str:
    with np.printoptions(precision=4, suppress=True, threshold=40):
        return repr(value)


def check(name: str, fn: Callable[..., object], n_cases: int = 5, seed: int = 0) -> bool:
    """Compare ``fn`` with the library on ``n_cases`` random cases of exercise ``name``.

    Parameters
    ----------
    name : str
        A key of :data:`EXERCISES`.
    fn : callable
        The student's function, taking the exercise's ``signature`` as keyword
        arguments (it gets copies: changing them in place does no harm).
    n_cases : int >= 1
    seed : int
        Case ``i`` is drawn from ``numpy.random.default_rng([seed, i])``.

    Returns
    -------
    bool
        ``True`` when every case agrees; ``False`` (and a "not done yet"
        message) when ``fn`` raises ``NotImplementedError``.

    Raises
    ------
    AssertionError
        A case disagrees: the message shows its inputs, the expected answer
        and ``fn``'s.
    KeyError
        ``name`` is not an exercise.
    """
    if name not in EXERCISES:
        raise KeyError(f"no exercise {name!r}; the exercises are {sorted(EXERCISES)}")
    if not callable(fn):
        raise TypeError(f"fn must be a function, got {type(fn).__name__}")
    positive_int(n_cases, "n_cases")
    ex = EXERCISES[name]
    for i in range(n_cases):
        case = ex.cases(np.random.default_rng([seed, i]))
        expected = ex.reference(**copy.deepcopy(case))
        try:
            got = fn(**copy.deepcopy(case))
        except NotImplementedError:
            print(f"… {name}: not done yet (fill in the function, then run this cell again)")
            return False
        if not _same(expected, got, ex.rtol, ex.atol):
            raise AssertionError(
                f"{name}: case {i} differs from curiousq.\n"
                f"  inputs:   {_show(case)}\n"
                f"  expected: {_show(expected)}\n"
                f"  got:      {_show(got)}"
            )
    print(f"✓ {name}: agrees with curiousq on {n_cases} random cases")
    return True


def reveal(prediction: object, measured: object, what: str = "the result") -> bool | None:
    """Print a predict-then-run exercise's ``prediction`` beside the ``measured`` value.

    Returns ``None`` (and asks for a prediction) while ``prediction`` is
    ``None``; otherwise whether the two agree (numbers and arrays: within 10 %
    or 0.01; anything else: ``==``).
    """
    if prediction is None:
        print(f"… write your prediction of {what} first (replace the None), then run this cell")
        return None
    try:  # numbers and arrays of numbers: within 10 % (or 0.01)
        p, m = np.asarray(prediction, float), np.asarray(measured, float)
    except (TypeError, ValueError):  # words
        close = prediction == measured
    else:
        close = p.shape == m.shape and bool(np.allclose(p, m, 0.1, 0.01))
    verdict = "right" if close else "not quite"
    print(f"you predicted {prediction!r}; measured {_show(measured)}: {verdict}")
    return close
