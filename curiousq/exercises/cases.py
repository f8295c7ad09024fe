"""Case generators and judgments more than one notebook's exercises draw from.

A case generator takes a ``numpy.random.Generator`` and returns one case's
keyword arguments (a dict), always drawing in the same order: same seed, same
case. A judgment (:func:`learned_the_map`) turns a build exercise's training
log into its outcome ``(passed, message)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def batch(rng: np.random.Generator, n_actions: int = 4) -> tuple[int, dict]:
    """A batch size ``b`` (2-8) and a batch's rewards, terminal flags and discount."""
    b = int(rng.integers(2, 9))
    return b, {
        "reward": rng.normal(size=b),
        "terminated": rng.random(b) < 0.3,
        "gamma": float(rng.uniform(0.5, 0.99)),
    }


def q_table_case(rng: np.random.Generator) -> dict:
    """``{"q": table}``: a random Q table of shape (states 1-5, actions 2-5)."""
    return {"q": rng.normal(size=(int(rng.integers(1, 6)), int(rng.integers(2, 6))))}


def learned_the_map(
    log: Any, answer: str, learner: str, library: str, size: int
) -> tuple[bool, str]:
    """A build exercise's outcome from a training log's greedy evaluations.

    Passed when the greedy path was optimal in at least half of the
    ``log.n_evals`` evaluations and in the last one (``log.eval("optimal")``,
    a bool array of length ``n_evals``). ``answer`` names the student's part
    (e.g. ``"your target"``), ``learner`` the agent it sits in, ``library``
    the library's own result, ``size`` the side of the map it trained on.
    """
    optimal = log.eval("optimal")
    found, n = int(optimal.sum()), log.n_evals
    if found * 2 < n or not optimal[-1]:
        return False, (
            f"with {answer} the greedy path was optimal in {found} of {n} evaluations"
            f"{'' if optimal[-1] else ', and not at the end'} "
            f"({library}: in most of them, and at the end)"
        )
    return True, (
        f"{learner} with {answer} learned the {size}x{size} map: greedy path optimal "
        f"in {found} of {n} evaluations, and at the end"
    )
