r"""Epsilon-greedy exploration (Section 2.3 of the paper).

With probability :math:`\varepsilon` the agent takes a uniformly random action,
otherwise the greedy one, so (for a unique greedy action)

.. math:: P(a^*) = 1 - \varepsilon + \frac{\varepsilon}{|\mathcal A|}, \qquad
          P(a \ne a^*) = \frac{\varepsilon}{|\mathcal A|}.

When several actions share the maximal value, the greedy share
:math:`1 - \varepsilon` is split evenly between them (ties broken at random).
Here epsilon is the probability of a random action; the paper's Table 1 value
0.9 is the probability of the *greedy* action (NOTES.md).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from curiousq.equations import argmax_ties
from curiousq.explore._common import check_q, check_rng
from curiousq.explore.schedules import Schedule, as_schedule
from curiousq.validate import finite_number


def _check_epsilon(epsilon: float) -> float:
    return finite_number(epsilon, "epsilon", low=0.0, high=1.0)


def epsilon_greedy(
    greedy_action: Callable[[], int], n_actions: int, epsilon: float, rng: np.random.Generator
) -> int:
    """One epsilon-greedy choice: a uniform random action with probability ``epsilon``.

    Otherwise ``greedy_action()``. The coin is drawn first, and then (when it
    says explore) the random action, so the greedy action, a network's
    forward pass for a deep agent, is computed only when it is taken. The
    random action may be the greedy one: the probabilities are those of
    :func:`epsilon_greedy_probabilities`.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> epsilon_greedy(lambda: 2, 4, 0.0, rng)
    2
    """
    if rng.random() < epsilon:
        return int(rng.integers(n_actions))
    return greedy_action()


def epsilon_greedy_probabilities(q_values: np.ndarray, epsilon: float) -> np.ndarray:
    r"""The action distribution of epsilon-greedy.

    .. math:: p_a = \frac{\varepsilon}{|\mathcal A|}
              + (1 - \varepsilon)\,\frac{[a \in \arg\max Q]}{|\arg\max Q|}

    Parameters
    ----------
    q_values : array, shape (n_actions,) or (B, n_actions)
    epsilon : float in [0, 1]

    Returns
    -------
    array, same shape as ``q_values``; rows sum to 1.

    Examples
    --------
    >>> epsilon_greedy_probabilities(np.array([0.0, 1.0]), 0.2)
    array([0.1, 0.9])
    """
    epsilon = _check_epsilon(epsilon)
    q = check_q(q_values)
    is_max = q == q.max(axis=-1, keepdims=True)
    greedy = is_max / is_max.sum(axis=-1, keepdims=True)
    return epsilon / q.shape[-1] + (1.0 - epsilon) * greedy


class EpsilonGreedy:
    """Epsilon-greedy action selection with a constant or scheduled epsilon.

    Parameters
    ----------
    epsilon : float in [0, 1] or schedule
        A number, or a callable ``(episode, total) -> float`` from
        :mod:`curiousq.explore.schedules` (e.g. :func:`paper_schedule`).

    Notes
    -----
    The strategy interface shared by all of :mod:`curiousq.explore`:
    ``begin_episode(episode, total)`` (sets the scheduled parameter),
    ``select(q_values, rng, key=None)``, ``probabilities(q_values, key=None)``
    and ``update(action, key=None)`` (a no-op here: epsilon-greedy keeps no
    counts). ``select`` accepts a batch ``(B, n_actions)`` and returns ``(B,)``.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> EpsilonGreedy(0.0).select(np.array([0.0, 2.0, 1.0]), rng)
    1
    """

    def __init__(self, epsilon: float | Schedule = 0.1) -> None:
        self.schedule = as_schedule(epsilon, "epsilon")
        self.epsilon = _check_epsilon(self.schedule(0, 1))

    def __repr__(self) -> str:
        return f"EpsilonGreedy(epsilon={self.schedule!r})"

    def begin_episode(self, episode: int, total: int) -> None:
        """Set ``epsilon`` from the schedule for this episode (0-based) of ``total``."""
        self.epsilon = _check_epsilon(self.schedule(episode, total))

    def probabilities(self, q_values: np.ndarray, key: object = None) -> np.ndarray:
        """See :func:`epsilon_greedy_probabilities` (``key`` is ignored)."""
        return epsilon_greedy_probabilities(q_values, self.epsilon)

    def select(
        self, q_values: np.ndarray, rng: np.random.Generator, key: object = None
    ) -> np.ndarray | int:
        """Draw an action (an int, or an int64 array for a batch)."""
        rng = check_rng(rng)
        q = check_q(q_values)
        n_actions = q.shape[-1]
        if q.ndim == 1:
            return epsilon_greedy(lambda: int(argmax_ties(q, rng)), n_actions, self.epsilon, rng)
        # a batch: one coin per row
        explore = rng.random(q.shape[0]) < self.epsilon
        action = np.where(explore, rng.integers(n_actions, size=q.shape[0]), argmax_ties(q, rng))
        return action.astype(np.int64)

    def update(self, action: int, key: object = None) -> None:
        """Nothing to count."""
