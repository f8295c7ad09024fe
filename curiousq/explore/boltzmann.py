r"""Boltzmann (softmax) exploration, eq. 12.

.. math:: p_i = \frac{\exp(\mu_i / \tau)}{\sum_j \exp(\mu_j / \tau)}

A high temperature :math:`\tau` explores (``tau -> inf`` is uniform), a low one
exploits (``tau = 0`` is greedy with random tie-breaking). The probabilities
come from :func:`curiousq.equations.boltzmann_probabilities`, which subtracts
the maximum first so large values do not overflow.
"""

from __future__ import annotations

import numpy as np

from curiousq.equations import boltzmann_probabilities
from curiousq.explore._common import check_q, check_rng, sample
from curiousq.explore.schedules import Schedule, as_schedule
from curiousq.validate import finite_number


def _check_tau(tau: float) -> float:
    return finite_number(tau, "tau", low=0.0, allow_inf=True)


class Boltzmann:
    """Softmax action selection (eq. 12) with a constant or scheduled temperature.

    Parameters
    ----------
    tau : float >= 0 or schedule
        A number or a callable ``(episode, total) -> float``.

    Notes
    -----
    Same interface as :class:`~curiousq.explore.EpsilonGreedy`; ``select``
    accepts a batch ``(B, n_actions)``. The temperature is on the scale of the
    values it is given: a reward of 500 needs a larger ``tau`` than a reward of 1.

    Examples
    --------
    >>> Boltzmann(1.0).probabilities(np.array([0.0, np.log(3.0)]))
    array([0.25, 0.75])
    """

    def __init__(self, tau: float | Schedule = 1.0) -> None:
        self.schedule = as_schedule(tau, "tau")
        self.tau = _check_tau(self.schedule(0, 1))

    def __repr__(self) -> str:
        return f"Boltzmann(tau={self.schedule!r})"

    def begin_episode(self, episode: int, total: int) -> None:
        """Set ``tau`` from the schedule for this episode (0-based) of ``total``."""
        self.tau = _check_tau(self.schedule(episode, total))

    def probabilities(self, q_values: np.ndarray, key: object = None) -> np.ndarray:
        """Eq. 12 at the current temperature (``key`` is ignored)."""
        return boltzmann_probabilities(check_q(q_values), self.tau)

    def select(
        self, q_values: np.ndarray, rng: np.random.Generator, key: object = None
    ) -> np.ndarray | int:
        """Draw an action from eq. 12 (an int, or an int64 array for a batch)."""
        rng = check_rng(rng)
        return sample(self.probabilities(q_values), rng)

    def update(self, action: int, key: object = None) -> None:
        """Nothing to count."""
