r"""Tabular Double Q-learning, eq. 2 (van Hasselt 2010).

Two tables. After every step a fair coin picks the one to update, say A; A
selects the next action and B evaluates it:

.. math:: Q_A(s,a) \leftarrow Q_A(s,a) + \alpha\,[\,r + \gamma\,
          Q_B(s', \arg\max_{a'} Q_A(s',a')) - Q_A(s,a)\,]

(and the same with A and B swapped). Because the table that picks the
maximising action is not the one that values it, the noise that makes
``max`` overestimate (eq. 3) no longer adds up. The agent acts on the sum
``Q_A + Q_B``; the estimate it reports (:attr:`q`) is the mean. The update
does the arithmetic of :func:`curiousq.equations.double_q_update` on Python
floats (four numbers per step: NumPy would cost more than the sums).
"""

from __future__ import annotations

import numpy as np

from curiousq.tabular.base import TabularAgent


class DoubleQLearning(TabularAgent):
    """Double Q-learning with two tables (eq. 2).

    Parameters are those of :class:`~curiousq.tabular.base.TabularAgent`,
    and ``alternate``. The coin is drawn from the agent's generator.

    alternate : bool, default False
        The paper says the two tables are used "alternately"; our reading
        (the default) is van Hasselt's fair coin per update. ``True`` is the
        other reading: the updates go to A, B, A, B, ... in turn and no coin
        is drawn (the turn is part of :meth:`state_dict`). ``False`` is bit
        for bit the coin version.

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

    def __init__(self, n_states: int, n_actions: int, *, alternate: bool = False, **kwargs) -> None:
        if not isinstance(alternate, bool | np.bool_):
            raise TypeError(f"alternate must be a bool, got {type(alternate).__name__}")
        super().__init__(n_states, n_actions, **kwargs)
        self.alternate = bool(alternate)
        self.turn = 0  # with alternate: updates so far (even: A's turn)
        self.q_a = np.full((self.n_states, self.n_actions), self.initial_q)
        self.q_b = np.full((self.n_states, self.n_actions), self.initial_q)

    def _settings(self) -> dict:
        settings = super()._settings()
        if self.alternate:  # only then: the default's settings stay as they were
            settings["alternate"] = True
        return settings

    def state_dict(self) -> dict[str, np.ndarray]:
        """As :meth:`TabularAgent.state_dict`, plus ``turn`` with ``alternate=True``."""
        state = super().state_dict()
        if self.alternate:
            state["turn"] = np.array(self.turn, dtype=np.int64)
        return state

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        """As :meth:`TabularAgent.load_state_dict`; with ``alternate=True`` also ``turn``."""
        if self.alternate and "turn" not in state:
            raise ValueError("the state is missing keys ['turn']")
        super().load_state_dict(state)
        if self.alternate:
            self.turn = int(state["turn"])

    @property
    def q(self) -> np.ndarray:
        """The estimate ``(Q_A + Q_B) / 2``, shape (n_states, n_actions) (a new array)."""
        return 0.5 * (self.q_a + self.q_b)

    def _tables(self) -> dict[str, np.ndarray]:
        return {"q_a": self.q_a, "q_b": self.q_b}

    def action_values(self, state: int) -> np.ndarray:
        """``Q_A(state, .) + Q_B(state, .)``."""
        return self.q_a[state] + self.q_b[state]

    def update(
        self, state: int, action: int, reward: float, next_state: int, terminated: bool
    ) -> None:
        """Eq. 2 on one table, chosen by a fair coin (or in turn); the other evaluates.

        The arithmetic of :func:`curiousq.equations.double_q_update` (the
        first maximal action on ties), on Python floats; the arguments are
        checked (see :meth:`~curiousq.tabular.base.TabularAgent.learn`).
        """
        if self.alternate:  # the other reading of "alternately": A, B, A, B, ...
            a_first = self.turn % 2 == 0
            self.turn += 1
        else:
            a_first = self.rng.random() < 0.5
        first, second = (self.q_a, self.q_b) if a_first else (self.q_b, self.q_a)
        # the updated table picks the next action, the other one values it
        row = first[next_state].tolist()
        best = row.index(max(row))  # the first maximal action, as np.argmax
        evaluated = 0.0 if terminated else second.item(next_state, best)  # a Python float
        target = reward + self.gamma * evaluated
        old = first.item(state, action)
        new = old + self.alpha * (target - old)
        if not abs(new) <= self.VALUE_LIMIT:  # overflowed (also true for NaN)
            raise self._overflow(new, state, action)
        first[state, action] = new
