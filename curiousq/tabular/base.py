"""What the tabular agents share: acting, learning from a transition, saving.

:class:`TabularAgent` holds everything that is not the update rule: the
exploration strategy, the random generator, an optional count bonus, the
:class:`~curiousq.agents.TrainableAgent` methods that
:func:`curiousq.agents.train` calls (``begin_episode``, ``act``,
``observe``, ``state_dict``) and ``.npz`` saving.
:class:`~curiousq.tabular.QLearning` (eq. 1) and
:class:`~curiousq.tabular.DoubleQLearning` (eq. 2) add only their tables,
``action_values`` and ``update``.

A transition is checked once, where it enters (:meth:`TabularAgent.observe`
or :meth:`TabularAgent.learn`); ``update`` then works on plain Python
numbers. One step of training touches four table entries, so the arithmetic
is done on Python floats and short lists: NumPy pays off on whole tables,
not on four numbers.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from curiousq.explore import CountBonus, EpsilonGreedy
from curiousq.files import atomic_write
from curiousq.nn.io import load_arrays
from curiousq.rng import rng_state_array, set_rng_state
from curiousq.validate import (
    check_nbytes,
    finite_number,
    integer,
    is_int,
    non_negative_int,
    positive_int,
)

INTEGERS = (int, np.integer)  # a bool is an int too: refused apart
BOOLS = (bool, np.bool_)


def greedy_action(values: list[float], rng: np.random.Generator) -> int:
    """A maximal entry of ``values``, ties broken at random by one key per action.

    The draws and the choice of :func:`curiousq.equations.argmax_ties` with a
    generator (a random key for every action; among the maximal entries the
    one with the largest key), on a Python list: on four actions plain Python
    is several times faster than NumPy.
    """
    keys = rng.random(len(values)).tolist()  # drawn even without a tie, as argmax_ties does
    best = max(values)
    if values.count(best) == 1:  # the usual case: no tie
        return values.index(best)
    ties = [a for a, value in enumerate(values) if value == best]
    return max(ties, key=lambda a: keys[a])


@dataclass(frozen=True)
class TabularConfig:
    """The settings of a tabular agent that :func:`curiousq.agents.train` reads.

    A deep agent's :class:`~curiousq.agents.AgentConfig` has the same fields
    (the ``double_q`` preset's agent keeps its AgentConfig instead).
    """

    gamma: float
    e_scale: float = 1.0
    i_scale: float = 1.0

    def to_dict(self) -> dict[str, float]:
        return dataclasses.asdict(self)


class TabularAgent:
    """Base class of the tabular agents (not used on its own).

    Parameters
    ----------
    n_states, n_actions : int >= 1
        Sizes of the table. For a GridWorld with ``observation="index"``:
        ``env.n_cells`` and ``env.n_actions`` (see :meth:`for_env`).
    alpha : float in (0, 1]
        Learning rate.
    gamma : float in [0, 1]
        Discount.
    strategy : exploration strategy, optional
        Any object of :mod:`curiousq.explore` (``select``, ``update``,
        ``begin_episode``); default ``EpsilonGreedy(0.1)``.
    bonus : CountBonus, optional
        Count-based intrinsic reward ``r_i`` (eq. 18) of the state reached,
        added to the environment's reward ``r`` by eq. 20 (below); ``train``
        logs the two apart (``extrinsic``, ``intrinsic``).
    initial_q : float
        Initial value of every table entry.
    e_scale, i_scale : float >= 0, default 1
        The weights of eq. 20: the agent learns from
        ``R = e_scale r + i_scale r_i`` (``r_i`` the count bonus).
    seed : int, optional
        Seeds the agent's generator, which draws the environment's seed (when
        ``env_seed`` is not given: first, here), the actions and the Double-Q coin.
    env_seed : int, optional
        Seed of the environment's reset at episode 0 of
        :func:`curiousq.agents.train`.

    Attributes
    ----------
    config : TabularConfig
        ``gamma``, ``e_scale``, ``i_scale``, for :func:`curiousq.agents.train`.
    name : str
        The class name; the ``double_q`` preset's agent is called ``"double_q"``.
    episode, env_steps, learn_steps : int
        Episodes, steps and updates trained so far.
    state_visits : int array, shape (n_states,)
        Visits of each state during training (the first state of every episode too).
    last_bonus : float
        The count bonus of the last :meth:`observe` (0 without one).
    """

    def __init__(
        self,
        n_states: int,
        n_actions: int,
        *,
        alpha: float = 0.1,
        gamma: float = 0.9,
        strategy: Any = None,
        bonus: CountBonus | None = None,
        initial_q: float = 0.0,
        e_scale: float = 1.0,
        i_scale: float = 1.0,
        seed: int | None = None,
        env_seed: int | None = None,
    ) -> None:
        self.n_states = positive_int(n_states, "n_states")
        self.n_actions = positive_int(n_actions, "n_actions")
        # the tables (two at most) and the visit counts, before allocating any of them
        check_nbytes(
            8 * self.n_states * (2 * self.n_actions + 1),
            f"a table of {self.n_states} states x {self.n_actions} actions",
        )
        self.alpha = finite_number(alpha, "alpha", low=0.0, high=1.0, low_open=True)
        self.gamma = finite_number(gamma, "gamma", low=0.0, high=1.0)
        self.strategy = EpsilonGreedy(0.1) if strategy is None else strategy
        for method in ("select", "update", "begin_episode"):
            if not callable(getattr(self.strategy, method, None)):
                raise TypeError(f"strategy must have a {method}() method (see curiousq.explore)")
        if bonus is not None and not isinstance(bonus, CountBonus):
            raise TypeError(f"bonus must be a CountBonus or None, got {type(bonus).__name__}")
        self.bonus = bonus
        self.initial_q = finite_number(
            initial_q, "initial_q", low=-self.VALUE_LIMIT, high=self.VALUE_LIMIT
        )
        if seed is not None and not is_int(seed):
            raise TypeError(f"seed must be an int or None, got {type(seed).__name__}")
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        if env_seed is None:
            env_seed = int(self.rng.integers(2**31))
        self.env_seed = integer(env_seed, "env_seed", minimum=0)
        self.config: Any = TabularConfig(
            self.gamma,
            finite_number(e_scale, "e_scale", low=0.0),
            finite_number(i_scale, "i_scale", low=0.0),
        )
        self.name = type(self).__name__
        self.state_visits = np.zeros(self.n_states, dtype=np.int64)
        self.last_bonus = 0.0
        self.episode = self.env_steps = self.learn_steps = 0
        self._first_step = True  # the next observe is the first of an episode

    @classmethod
    def for_env(cls, env: Any, **kwargs: Any) -> TabularAgent:
        """An agent sized for ``env`` (``observation_space.n`` x ``action_space.n``).

        Examples
        --------
        >>> from curiousq.envs import GridMap, GridWorld
        >>> from curiousq.tabular import QLearning
        >>> env = GridWorld(GridMap.from_text("S.\\n.G\\n"), observation="index")
        >>> QLearning.for_env(env).q.shape
        (4, 4)
        """
        n_states = getattr(env.observation_space, "n", None)
        if n_states is None:
            raise ValueError(
                "the environment's observations are not discrete "
                '(use GridWorld(..., observation="index"))'
            )
        return cls(int(n_states), int(env.action_space.n), **kwargs)

    # -- what the subclasses define --------------------------------------
    def action_values(self, state: int) -> np.ndarray:
        """The values the agent acts on in ``state``, shape (n_actions,)."""
        raise NotImplementedError

    def update(
        self, state: int, action: int, reward: float, next_state: int, terminated: bool
    ) -> None:
        """The update rule on one transition whose arguments are already checked.

        ``state`` and ``next_state`` are integers (Python or NumPy) in
        ``[0, n_states)``, ``action`` an int in ``[0, n_actions)``, ``reward``
        a finite float, ``terminated`` a bool (what :meth:`learn` and
        :meth:`observe` make of their arguments).
        """
        raise NotImplementedError

    def learn(
        self, state: object, action: object, reward: object, next_state: object, terminated: object
    ) -> None:
        """Update the table(s) with one transition (the reward as it is, no count bonus).

        Raises ``TypeError``/``ValueError`` for a state or action out of range,
        a non-finite reward or a non-bool ``terminated`` (the tables unchanged,
        no random draw), and ``ValueError`` if the new value would overflow.
        """
        self.update(*self._check_transition(state, action, reward, next_state, terminated))

    @property
    def q(self) -> np.ndarray:
        """The Q estimate, shape (n_states, n_actions)."""
        raise NotImplementedError

    def _tables(self) -> dict[str, np.ndarray]:
        raise NotImplementedError

    def _check_transition(
        self, state: object, action: object, reward: object, next_state: object, terminated: object
    ) -> tuple[int, int, float, int, bool]:
        """The arguments of :meth:`learn`, checked: indices in range, a finite reward, a bool."""
        s, s2 = self.state_index(state), self.state_index(next_state)
        if isinstance(action, BOOLS) or not isinstance(action, INTEGERS):
            raise TypeError(f"action must be an int, got {type(action).__name__} {action!r}")
        if not 0 <= action < self.n_actions:  # type: ignore[operator]
            raise ValueError(f"action must be in [0, {self.n_actions}), got {action}")
        if type(reward) is float and math.isfinite(reward):  # the usual case: the env's float
            r = reward
        else:
            r = finite_number(reward, "reward")
        if not isinstance(terminated, BOOLS):
            raise TypeError(f"terminated must be a bool, got {type(terminated).__name__}")
        return s, int(action), r, s2, bool(terminated)  # type: ignore[call-overload]

    VALUE_LIMIT = float(np.finfo(np.float64).max)
    """Largest |table entry| allowed (DoubleQLearning: half, so that Q_A + Q_B stays finite)."""

    def _overflow(self, value: float, state: int, action: int) -> ValueError:
        """The error of an update whose new value overflowed (huge rewards or initial values).

        The updates refuse a value beyond :attr:`VALUE_LIMIT` (``not abs(new) <=
        VALUE_LIMIT``, which is also true for NaN) and leave the table as it was.
        """
        return ValueError(
            f"the update of Q({state}, {action}) gives {value}: the rewards or the table "
            "values are too large to be added up in float64"
        )

    # -- acting --------------------------------------------------------------
    def state_index(self, observation: object) -> int:
        """A discrete observation (an integer or a 0-d integer array), checked, as an int."""
        if isinstance(observation, INTEGERS) and not isinstance(observation, bool):
            # the usual case: an int, or the env's numpy.int64
            s = int(observation)  # type: ignore[call-overload]
        else:
            obs = np.asarray(observation)
            if obs.shape != () or obs.dtype.kind not in "iu":
                raise TypeError(
                    f"observations must be integer state indices, got {observation!r} "
                    '(use GridWorld(..., observation="index"))'
                )
            s = int(obs)
        if not 0 <= s < self.n_states:
            raise ValueError(f"state {s} is outside [0, {self.n_states})")
        return s

    def act(self, state: object, explore: bool = True) -> int:
        """The exploring action (``strategy.select``) or, with ``explore=False``, the greedy one.

        The greedy action is the first maximal one (deterministic, no random
        draw), as in :func:`curiousq.agents.greedy_path`. ``state`` must be
        an integer in ``[0, n_states)`` (see :meth:`state_index`); then
        :meth:`act_unchecked` chooses.
        """
        return self.act_unchecked(self.state_index(state), explore)

    def act_unchecked(self, state: int, explore: bool = True) -> int:
        """:meth:`act` for a state index already checked: an int in ``[0, n_states)``.

        :func:`curiousq.agents.train` calls it when it has checked once that
        the environment's observations are this table's state indices. With
        an :class:`~curiousq.explore.EpsilonGreedy` strategy the choice is
        made here, on Python numbers (the draws and the action of
        ``EpsilonGreedy.select``, see :func:`~curiousq.explore.epsilon_greedy`
        and :func:`greedy_action`); other strategies get the NumPy row.
        """
        if not explore:
            values = self.action_values(state).tolist()
            return values.index(max(values))  # the first maximal one, as np.argmax
        if type(self.strategy) is EpsilonGreedy:
            # EpsilonGreedy.select's draws (the coin, then a random action or the keys of
            # greedy_action), on Python numbers
            if self.rng.random() < self.strategy.epsilon:
                return int(self.rng.integers(self.n_actions))
            return greedy_action(self.action_values(state).tolist(), self.rng)
        return int(self.strategy.select(self.action_values(state), self.rng, key=state))

    @property
    def epsilon(self) -> float:
        """The strategy's exploration probability (NaN for a strategy without one)."""
        return float(getattr(self.strategy, "epsilon", math.nan))

    # -- training (the TrainableAgent protocol of curiousq.agents.train) ------------
    def begin_episode(self, episode: int, episodes: int) -> None:
        """Start an episode: ``strategy.begin_episode`` (a schedule sees ``episode / episodes``)."""
        self.strategy.begin_episode(episode, episodes)
        self._first_step = True

    def observe(
        self, obs: object, action: int, reward: float, next_obs: object, terminated: bool
    ) -> None:
        """Learn from one transition: the count bonus of ``next_obs``, then the update.

        The reward learned from is ``R = e_scale r + i_scale r_i`` (eq. 20),
        with ``r_i`` the bonus of the state reached (0 without one). Also
        counts the visits (:attr:`state_visits`) and the action for the
        strategy (``strategy.update``, UCB's counts). Returns None: no
        statistics, so the divergence guard of ``train`` has nothing to check.
        The transition is checked first (states and action in range, a finite
        reward, a bool), then :meth:`observe_unchecked` learns from it.
        """
        # checked before anything changes: a refused transition leaves the agent as it was
        self.observe_unchecked(*self._check_transition(obs, action, reward, next_obs, terminated))

    def observe_unchecked(
        self, state: int, action: int, reward: float, next_state: int, terminated: bool
    ) -> None:
        """:meth:`observe` for a transition already checked (see :meth:`update`).

        :func:`curiousq.agents.train` calls it when it has checked once that
        the environment's observations are this table's state indices (a
        :class:`~curiousq.envs.GridWorld` of the table's size, whose rewards
        are floats and flags bools by construction).
        """
        if self._first_step:
            self.state_visits[state] += 1
            self._first_step = False
        self.strategy.update(action, key=state)
        self.state_visits[next_state] += 1
        r_int = self.bonus.visit(next_state) if self.bonus is not None else 0.0
        self.last_bonus = r_int
        r = self.config.e_scale * reward + self.config.i_scale * r_int  # eq. 20
        self.update(state, action, r, next_state, terminated)
        self.env_steps += 1
        self.learn_steps += 1

    def _settings(self) -> dict[str, Any]:
        bonus = None if self.bonus is None else [self.bonus.kind, self.bonus.scale]
        return {
            "class": type(self).__name__,
            "shape": [self.n_states, self.n_actions],
            "alpha": self.alpha,
            "initial_q": self.initial_q,
            "bonus": bonus,
            "config": self.config.to_dict(),
        }

    def state_dict(self) -> dict[str, np.ndarray]:
        """Everything training changes, as plain arrays (for checkpoints).

        The tables, the generator, the visit and bonus counts and the
        counters, and the settings (checked by :meth:`load_state_dict`). The
        exploration strategy's own state (UCB's counts) is not saved.
        """
        state = {f"table.{k}": v.copy() for k, v in self._tables().items()}
        state["settings"] = np.array(json.dumps(self._settings(), sort_keys=True))
        state["rng"] = rng_state_array(self.rng)
        state["state_visits"] = self.state_visits.copy()
        state["counters"] = np.array([self.env_steps, self.learn_steps, self.episode], np.int64)
        state["last_bonus"] = np.array(self.last_bonus)
        if self.bonus is not None:
            counts = self.bonus.counts
            state["bonus_keys"] = np.array(list(counts), dtype=np.int64)
            state["bonus_counts"] = np.array(list(counts.values()), dtype=np.int64)
        return state

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        """Restore :meth:`state_dict`; a ``ValueError`` (agent unchanged) if it does not fit."""
        tables = {k: f"table.{k}" for k in self._tables()}
        needed = ["settings", "rng", "state_visits", "counters", "last_bonus", *tables.values()]
        if self.bonus is not None:
            needed += ["bonus_keys", "bonus_counts"]
        missing = [k for k in needed if k not in state]
        if missing:
            raise ValueError(f"the state is missing keys {missing}")
        if json.loads(str(state["settings"])) != json.loads(json.dumps(self._settings())):
            raise ValueError("the state was made by an agent with other settings")
        shape = (self.n_states, self.n_actions)
        for key in tables.values():
            if np.shape(state[key]) != shape:
                raise ValueError(f"{key} has shape {np.shape(state[key])}, expected {shape}")
        if np.shape(state["state_visits"]) != (self.n_states,):
            raise ValueError(f"state_visits has shape {np.shape(state['state_visits'])}")
        counters = [non_negative_int(int(v), "counters") for v in state["counters"]]
        if len(counters) != 3:
            raise ValueError(f"counters must hold 3 numbers, got {len(counters)}")
        before = self.rng.bit_generator.state
        set_rng_state(self.rng, state["rng"])  # checks the state before changing the generator
        if self.bonus is not None:
            keys, counts = state["bonus_keys"], state["bonus_counts"]
            try:
                self.bonus.load_counts({int(k): int(n) for k, n in zip(keys, counts, strict=True)})
            except (TypeError, ValueError):
                self.rng.bit_generator.state = before
                raise
        for name, key in tables.items():
            getattr(self, name)[...] = state[key]
        self.state_visits[...] = state["state_visits"]
        self.env_steps, self.learn_steps, self.episode = counters
        self.last_bonus = float(state["last_bonus"])

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}({self.n_states} x {self.n_actions}, "
            f"alpha={self.alpha}, gamma={self.gamma})"
        )

    # -- saving -------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> None:
        """Write the tables, visit counts and settings to an ``.npz`` file (atomically).

        The exploration strategy and the generator state are not saved.
        """
        path = Path(path)
        meta = {
            "class": type(self).__name__,
            "alpha": self.alpha,
            "gamma": self.gamma,
            "episode": self.episode,
        }
        with atomic_write(path) as f:
            np.savez(
                f, meta=np.array(json.dumps(meta)), state_visits=self.state_visits, **self._tables()
            )

    def load(self, path: str | os.PathLike) -> None:
        """Restore what :meth:`save` wrote into this agent (same class and table size).

        Everything is checked before anything is assigned: on a ``ValueError``
        (naming the file and what is wrong) the agent is unchanged.
        """
        arrays = load_arrays(path)
        expected = {"meta", "state_visits", *self._tables()}
        missing, unexpected = sorted(expected - set(arrays)), sorted(set(arrays) - expected)
        if missing or unexpected:
            raise ValueError(
                f"{path} is not a saved {type(self).__name__}: missing keys {missing}, "
                f"unexpected keys {unexpected}"
            )
        try:
            meta = json.loads(str(arrays["meta"]))
            if not isinstance(meta, dict):
                raise ValueError("meta is not a JSON object")
            if meta.get("class") != type(self).__name__:
                raise ValueError(f"it holds a {meta.get('class')!r}, not a {type(self).__name__}")
            missing = sorted({"alpha", "gamma", "episode"} - set(meta))
            if missing:
                raise ValueError(f"meta has no {', '.join(missing)}")
            alpha, gamma = (
                finite_number(meta["alpha"], "alpha", low=0.0, high=1.0, low_open=True),
                finite_number(meta["gamma"], "gamma", low=0.0, high=1.0),
            )
            episode = non_negative_int(meta["episode"], "meta episode")
            shape = (self.n_states, self.n_actions)
            tables = {}
            for name in self._tables():
                table = arrays[name]
                if table.shape != shape or table.dtype.kind != "f":
                    raise ValueError(
                        f"table {name} is {table.dtype} of shape {table.shape}, "
                        f"expected float64 of shape {shape}"
                    )
                if not np.isfinite(table).all():
                    raise ValueError(f"table {name} holds NaN or inf")
                tables[name] = table
            visits = arrays["state_visits"]
            if visits.shape != (self.n_states,) or visits.dtype.kind not in "iu":
                raise ValueError(
                    f"state_visits is {visits.dtype} of shape {visits.shape}, "
                    f"expected integers of shape ({self.n_states},)"
                )
            if visits.size and visits.min() < 0:
                raise ValueError("state_visits holds negative counts")
        except (ValueError, TypeError) as err:
            raise ValueError(f"{path}: {err}") from err
        for name, table in tables.items():
            getattr(self, name)[...] = table
        self.state_visits[...] = visits
        self.alpha, self.gamma, self.episode = alpha, gamma, episode
        if self.config.gamma != gamma:
            self.config = dataclasses.replace(self.config, gamma=gamma)
