r"""Tabular Q-learning, eq. 1.

.. math:: Q(s,a) \leftarrow Q(s,a) + \alpha\,[\,r + \gamma \max_{a'} Q(s',a') - Q(s,a)\,]

One table ``Q`` of shape ``(n_states, n_actions)``. The agent acts on ``Q``
with its exploration strategy and, after every step, moves ``Q(s, a)`` a
fraction ``alpha`` towards the target; a terminal step does not bootstrap.
The update does the arithmetic of :func:`curiousq.equations.q_learning_update`
on Python floats.
"""

from __future__ import annotations

import numpy as np

from curiousq.tabular.base import TabularAgent


class QLearning(TabularAgent):
    """Watkins' Q-learning with a table (eq. 1).

    Parameters are those of :class:`~curiousq.tabular.base.TabularAgent`:
    ``n_states``, ``n_actions``, ``alpha``, ``gamma``, ``strategy``,
    ``bonus``, ``initial_q``, ``e_scale``, ``i_scale``, ``seed``, ``env_seed``.

    Examples
    --------
    >>> from curiousq.envs import GridMap, GridWorld, Rewards
    >>> env = GridWorld(GridMap.from_text("S..\\n..G\\n"), observation="index",
    ...                 rewards=Rewards(goal=1.0, collision=0.0))
    >>> agent = QLearning.for_env(env, alpha=0.5, gamma=0.9, seed=0)
    >>> from curiousq.agents import greedy_path, train
    >>> log = train(agent, env, 200, progress=False)
    >>> greedy_path(agent, env).steps  # moves on the greedy path
    3
    """

    def __init__(self, n_states: int, n_actions: int, **kwargs) -> None:
        super().__init__(n_states, n_actions, **kwargs)
        self.table = np.full((self.n_states, self.n_actions), self.initial_q)

    @property
    def q(self) -> np.ndarray:
        """The table itself, shape (n_states, n_actions) (a view: writes change the agent)."""
        return self.table

    def _tables(self) -> dict[str, np.ndarray]:
        return {"table": self.table}

    def action_values(self, state: int) -> np.ndarray:
        """``Q(state, .)``."""
        return self.table[state]

    def update(
        self, state: int, action: int, reward: float, next_state: int, terminated: bool
    ) -> None:
        """Eq. 1 on the entry ``(state, action)``.

        The arithmetic of :func:`curiousq.equations.q_learning_update`, on
        Python floats; the arguments are checked (see
        :meth:`~curiousq.tabular.base.TabularAgent.learn`). A ``ValueError``
        if the new value would overflow to inf (the table unchanged).
        """
        best_next = 0.0 if terminated else max(self.table[next_state].tolist())
        target = reward + self.gamma * best_next
        old = self.table.item(state, action)  # a Python float
        new = old + self.alpha * (target - old)
        if not abs(new) <= self.VALUE_LIMIT:  # overflowed (also true for NaN)
            raise self._overflow(new, state, action)
        self.table[state, action] = new
