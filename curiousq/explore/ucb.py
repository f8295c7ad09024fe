r"""Upper-confidence-bound exploration, eq. 13-17.

Each action's value gets an uncertainty bonus that shrinks as the action is
tried (eq. 15, with the paper's +1 on the count and :math:`p = 1/t`):

.. math:: U(a) = \sqrt{\frac{\log t}{2\,(N(a) + 1)}}, \qquad
          a_t = \arg\max_a \,[\,Q(a) + c\,U(a)\,]

Convention: ``t`` is the number of selections made so far *in this state*,
counting the current one (so ``t = 1 + sum_a N(a)``). With
``untried_first=True`` (default) an action never tried is taken before any
bonus is compared (at random among the untried ones); this is the usual UCB1
start, and it matters because the +1 makes the bonus of an untried action
finite. Counts are kept per ``key`` (a state index in the tabular agents,
``None`` for a single bandit-style counter).
"""

from __future__ import annotations

import numpy as np

from curiousq.equations import UCB_PLUS_ONE, argmax_ties, ucb_select, ucb_uncertainty
from curiousq.explore._common import as_key, check_q, check_rng
from curiousq.validate import finite_number, integer, one_of, positive_int


class UCB:
    """UCB action selection (eq. 17) with per-state counts.

    Parameters
    ----------
    n_actions : int >= 1
    c : float >= 0
        Weight of the uncertainty (the paper: 1). ``c = 0`` is greedy (eq. 16).
    untried_first : bool
        Take untried actions first (see the module notes).
    plus_one : {"count", "denominator"}, default "count"
        The reading of eq. 15's "+1": on the count (ours) or on ``2 N(a)``
        (the paper's print taken literally); see
        :func:`curiousq.equations.ucb_uncertainty`.

    Notes
    -----
    ``select`` chooses, ``update(action, key)`` counts the action taken; the
    caller calls both (the tabular agents do). ``begin_episode`` does nothing.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> ucb = UCB(2)
    >>> for _ in range(3):
    ...     a = ucb.select(np.array([1.0, 0.0]), rng)
    ...     ucb.update(a)
    >>> ucb.counts().tolist()
    [2, 1]
    """

    def __init__(
        self, n_actions: int, c: float = 1.0, untried_first: bool = True, plus_one: str = "count"
    ) -> None:
        positive_int(n_actions, "n_actions")
        self.plus_one = one_of(plus_one, "plus_one", UCB_PLUS_ONE)
        self.n_actions = int(n_actions)
        self.c = finite_number(c, "c", low=0.0)
        self.untried_first = bool(untried_first)
        self._counts: dict[object, np.ndarray] = {}

    def __repr__(self) -> str:
        extra = "" if self.plus_one == "count" else f", plus_one={self.plus_one!r}"
        flags = f"untried_first={self.untried_first}{extra}"
        return f"UCB(n_actions={self.n_actions}, c={self.c}, {flags})"

    def counts(self, key: object = None) -> np.ndarray:
        """``N(a)`` in the state ``key`` (a copy, int64, shape (n_actions,))."""
        return self._counts.get(as_key(key), np.zeros(self.n_actions, dtype=np.int64)).copy()

    def _check(self, q_values: np.ndarray) -> np.ndarray:
        q = check_q(q_values, batch=False)
        if q.shape != (self.n_actions,):
            raise ValueError(f"q_values must have shape ({self.n_actions},), got {q.shape}")
        return q

    def scores(self, q_values: np.ndarray, key: object = None) -> np.ndarray:
        """``Q(a) + c U(a)`` (eq. 17); ``+inf`` for untried actions when ``untried_first``."""
        q = self._check(q_values)
        n = self.counts(key)
        score = q + self.c * ucb_uncertainty(int(n.sum()) + 1, n, self.plus_one)
        if self.untried_first:
            score = np.where(n == 0, np.inf, score)
        return score

    def begin_episode(self, episode: int, total: int) -> None:
        """Nothing is scheduled."""

    def probabilities(self, q_values: np.ndarray, key: object = None) -> np.ndarray:
        """The choice is deterministic up to ties: uniform over the maximal scores."""
        score = self.scores(q_values, key)
        is_max = score == score.max()
        return is_max / is_max.sum()

    def select(self, q_values: np.ndarray, rng: np.random.Generator, key: object = None) -> int:
        """The action of eq. 17 in state ``key`` (ties at random)."""
        rng = check_rng(rng)
        q = self._check(q_values)
        n = self.counts(key)
        if self.untried_first and np.any(n == 0):
            return argmax_ties(np.where(n == 0, 1.0, 0.0), rng)
        return ucb_select(q, n, int(n.sum()) + 1, self.c, rng, self.plus_one)

    def update(self, action: int, key: object = None) -> None:
        """Count one selection of ``action`` in state ``key``."""
        integer(action, "action", minimum=0, maximum=self.n_actions - 1)
        k = as_key(key)
        if k not in self._counts:
            self._counts[k] = np.zeros(self.n_actions, dtype=np.int64)
        self._counts[k][action] += 1
