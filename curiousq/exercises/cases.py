"""Case generators more than one notebook's exercises draw from.

A case generator takes a ``numpy.random.Generator`` and returns one case's
keyword arguments (a dict), always drawing in the same order: same seed, same
case.
"""

from __future__ import annotations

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
