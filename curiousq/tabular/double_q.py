r"""Tabular Double Q-learning, eq. 2 (van Hasselt 2010).

Two tables. After every step a fair coin picks the one to update, say A; A
selects the next action and B evaluates it:

.. math:: Q_A(s,a) \leftarrow Q_A(s,a) + \alpha\,[\,r + \gamma\,
          Q_B(s', \arg\max_{a'} Q_A(s',a')) - Q_A(s,a)\,]

(and the same with A and B swapped). Because the table that picks the
maximising action is not the one that values it, the noise that makes
``max`` overestimate (eq. 3) no longer adds up. The agent acts on the sum
``Q_A + Q_B``; the estimate it reports (:attr:`q`) is the mean. The update is
:func:`curiousq.equations.double_q_update`.
"""

from __future__ import annotations

import numpy as np

from curiousq.equations import double_q_update
from curiousq.tabular.base import TabularAgent


class DoubleQLearning(TabularAgent):
    """Double Q-learning with two tables (eq. 2).

    Parameters are those of :class:`~curiousq.tabular.base.TabularAgent`.
    The coin is drawn from the agent's generator.

    Notes
    -----
    Acting on the sum instead of the mean changes nothing for epsilon-greedy
    or UCB's arg-max, but it doubles the values a Boltzmann strategy sees:
    ``Boltzmann(tau)`` here behaves like ``Boltzmann(tau / 2)`` on the mean.

    Examples
    --------
    >>> from curiousq.envs import GridMap, GridWorld, Rewards
    >>> env = GridWorld(GridMap.from_text("S..\\n..G\\n"), observation="index",
    ...                 rewards=Rewards(goal=1.0, collision=0.0))
    >>> agent = DoubleQLearning.for_env(env, alpha=0.5, gamma=0.9, seed=0)
    >>> from curiousq.agents import greedy_path, train
    >>> log = train(agent, env, 300, progress=False)
    >>> greedy_path(agent, env).steps
    3
    """

    VALUE_LIMIT = float(np.finfo(np.float64).max) / 2  # Q_A + Q_B must stay finite

    def __init__(self, n_states: int, n_actions: int, **kwargs) -> None:
        super().__init__(n_states, n_actions, **kwargs)
        self.q_a = np.full((self.n_states, self.n_actions), self.initial_q)
        self.q_b = np.full((self.n_states, self.n_actions), self.initial_q)

    @property
    def q(self) -> np.ndarray:
        """The estimate ``(Q_A + Q_B) / 2``, shape (n_states, n_actions) (a new array)."""
        return 0.5 * (self.q_a + self.q_b)

    def _tables(self) -> dict[str, np.ndarray]:
        return {"q_a": self.q_a, "q_b": self.q_b}

    def action_values(self, state: int) -> np.ndarray:
        """``Q_A(state, .) + Q_B(state, .)``."""
        return self.q_a[state] + self.q_b[state]

    def learn(
        self, state: int, action: int, reward: float, next_state: int, terminated: bool
    ) -> None:
        """Eq. 2 on one table, chosen by a fair coin; the other evaluates.

        The arguments are checked as in :meth:`QLearning.learn` (before the coin is drawn).
        """
        state, action, reward, next_state, terminated = self._check_transition(
            state, action, reward, next_state, terminated
        )
        first, second = (self.q_a, self.q_b) if self.rng.random() < 0.5 else (self.q_b, self.q_a)
        new = double_q_update(
            first[state, action],
            reward,
            first[next_state],
            second[next_state],
            self.alpha,
            self.gamma,
            terminated,
        )
        first[state, action] = self._checked_value(new, state, action)
