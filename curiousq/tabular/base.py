"""What the tabular agents share: acting, the training loop, saving.

:class:`TabularAgent` holds everything that is not the update rule: the
exploration strategy, the random generator, an optional count bonus, the
training loop over a Gymnasium-style environment with discrete observations,
and ``.npz`` saving. :class:`~curiousq.tabular.QLearning` (eq. 1) and
:class:`~curiousq.tabular.DoubleQLearning` (eq. 2) add only their tables,
``action_values`` and ``learn``.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from curiousq.equations import _check_alpha, _check_gamma, argmax_ties
from curiousq.explore import CountBonus, EpsilonGreedy
from curiousq.files import atomic_write
from curiousq.nn.io import load_arrays
from curiousq.tabular.value_iteration import greedy_path
from curiousq.validate import check_nbytes, finite_number, is_int, non_negative_int, positive_int

# ``train`` returns these arrays, one entry per episode.
HISTORY_KEYS = ("episode", "return", "length", "success")


def _positive_int(name: str, value: object) -> int:
    return positive_int(value, name)


def reached_goal(env: Any, terminated: bool, info: dict) -> bool:
    """Whether an episode that ended with ``terminated`` and ``info`` succeeded.

    ``info["success"]`` or ``info["is_success"]`` when the environment gives
    one; for a :class:`~curiousq.envs.GridWorld`, standing on the goal;
    otherwise ``terminated``.
    """
    for key in ("success", "is_success"):
        if key in info:
            return bool(info[key])
    grid_map = getattr(env, "grid_map", None)
    if grid_map is not None and "cell" in info:
        return bool(terminated) and tuple(info["cell"]) == tuple(grid_map.goal)
    return bool(terminated)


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
        Count-based intrinsic reward (eq. 18) added to the environment's
        reward for the state reached: the agent learns from ``r + bonus``;
        the returns it reports are the environment's alone.
    initial_q : float
        Initial value of every table entry.
    seed : int, optional
        Seeds the agent's generator, which draws the actions, the Double-Q
        coin and the environment's seed at the first ``reset`` of ``train``.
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
        seed: int | None = None,
    ) -> None:
        self.n_states = _positive_int("n_states", n_states)
        self.n_actions = _positive_int("n_actions", n_actions)
        # the tables (two at most) and the visit counts, before allocating any of them
        check_nbytes(
            8 * self.n_states * (2 * self.n_actions + 1),
            f"a table of {self.n_states} states x {self.n_actions} actions",
        )
        self.alpha = _check_alpha(alpha)
        self.gamma = _check_gamma(gamma)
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
        self.state_visits = np.zeros(self.n_states, dtype=np.int64)
        self.episode = 0  # episodes trained so far (resume with train(start_episode=...))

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

    def learn(self, state: int, action: int, reward: float, next_state: int, terminated: bool):
        """Update the table(s) with one transition."""
        raise NotImplementedError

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
        if not is_int(action):
            raise TypeError(f"action must be an int, got {type(action).__name__} {action!r}")
        if not 0 <= action < self.n_actions:  # type: ignore[operator]
            raise ValueError(f"action must be in [0, {self.n_actions}), got {action}")
        r = finite_number(reward, "reward")
        if not isinstance(terminated, bool | np.bool_):
            raise TypeError(f"terminated must be a bool, got {type(terminated).__name__}")
        return s, int(action), r, s2, bool(terminated)  # type: ignore[call-overload]

    VALUE_LIMIT = float(np.finfo(np.float64).max)
    """Largest |table entry| allowed (DoubleQLearning: half, so that Q_A + Q_B stays finite)."""

    def _checked_value(self, value: float, state: int, action: int) -> float:
        """An updated table entry, refused if it overflowed (huge rewards or initial values)."""
        if not abs(value) <= self.VALUE_LIMIT:  # also False for NaN
            raise ValueError(
                f"the update of Q({state}, {action}) gives {value}: the rewards or the table "
                "values are too large to be added up in float64"
            )
        return value

    # -- acting --------------------------------------------------------------
    def state_index(self, observation: object) -> int:
        """Check a discrete observation and return it as an int."""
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

    def act(self, state: int, greedy: bool = False) -> int:
        """The exploring action (``strategy.select``) or, with ``greedy``, an arg-max.

        Ties in the greedy action are broken at random with the agent's generator.
        ``state`` must be an int in ``[0, n_states)`` (see :meth:`state_index`).
        """
        state = self.state_index(state)
        q = self.action_values(state)
        if greedy:
            return int(argmax_ties(q, self.rng))
        return int(self.strategy.select(q, self.rng, key=state))

    # -- training --------------------------------------------------------------
    def train(
        self,
        env: Any,
        episodes: int,
        *,
        start_episode: int = 0,
        max_steps: int | None = None,
        progress: bool = True,
        callback: Callable[[TabularAgent, dict[str, Any]], None] | None = None,
    ) -> dict[str, np.ndarray]:
        """Train for episodes ``start_episode, ..., episodes - 1``.

        Each episode: ``strategy.begin_episode(episode, episodes)`` (so a
        schedule sees the progress ``episode / episodes``), ``env.reset()``,
        then act, step, learn until the episode terminates or is truncated.
        Truncation bootstraps (it is not termination). Ctrl-C stops cleanly
        after the current step; the tables are kept, and
        ``train(env, episodes, start_episode=agent.episode)`` goes on.

        Parameters
        ----------
        env : Gymnasium-style environment with discrete observations
        episodes : int >= 1
            Total number of episodes of the schedule.
        start_episode : int in [0, episodes)
        max_steps : int, optional
            Also end (truncate) an episode after this many steps.
        progress : bool
            Show a tqdm progress bar.
        callback : callable, optional
            Called after every episode as ``callback(agent, stats)`` with that
            episode's ``stats`` (the keys of the returned dict, as scalars),
            e.g. to record ``agent.q[start].max()`` as training goes on.

        Returns
        -------
        dict of arrays, one entry per episode run:
        ``"episode"`` (int), ``"return"`` (sum of the environment's rewards),
        ``"length"`` (steps), ``"success"`` (bool, see :func:`reached_goal`).
        """
        episodes = _positive_int("episodes", episodes)
        if isinstance(start_episode, bool) or not isinstance(start_episode, int | np.integer):
            raise TypeError(f"start_episode must be an int, got {type(start_episode).__name__}")
        if not 0 <= start_episode < episodes:
            raise ValueError(f"start_episode must be in [0, {episodes}), got {start_episode}")
        if max_steps is not None:
            max_steps = _positive_int("max_steps", max_steps)
        n_obs = getattr(env.observation_space, "n", None)
        if n_obs != self.n_states or env.action_space.n != self.n_actions:
            raise ValueError(
                f"the agent's table is {self.n_states} x {self.n_actions}, the environment has "
                f"{n_obs} discrete observations and {env.action_space.n} actions"
            )
        history: dict[str, list] = {k: [] for k in HISTORY_KEYS}
        bar = tqdm(range(start_episode, episodes), disable=not progress, desc=type(self).__name__)
        try:
            for episode in bar:
                self.strategy.begin_episode(episode, episodes)
                env_seed = int(self.rng.integers(2**31)) if episode == start_episode else None
                obs, info = env.reset(seed=env_seed)
                state = self.state_index(obs)
                self.state_visits[state] += 1
                total, steps, terminated = 0.0, 0, False
                while True:
                    action = self.act(state)
                    self.strategy.update(action, key=state)
                    obs, reward, terminated, truncated, info = env.step(action)
                    next_state = self.state_index(obs)
                    self.state_visits[next_state] += 1
                    learn_reward = reward + (self.bonus.visit(next_state) if self.bonus else 0.0)
                    self.learn(state, action, learn_reward, next_state, terminated)
                    total += reward
                    steps += 1
                    state = next_state
                    if terminated or truncated or (max_steps is not None and steps >= max_steps):
                        break
                stats = dict(
                    zip(
                        HISTORY_KEYS,
                        (episode, total, steps, reached_goal(env, terminated, info)),
                        strict=True,
                    )
                )
                for key, value in stats.items():
                    history[key].append(value)
                self.episode = episode + 1
                if callback is not None:
                    callback(self, stats)
        except KeyboardInterrupt:
            tqdm.write(
                f"interrupted after {self.episode} episodes; resume with "
                f"train(env, {episodes}, start_episode={self.episode})"
            )
        finally:
            bar.close()
        dtypes = (np.int64, np.float64, np.int64, bool)
        return {k: np.array(history[k], dtype=d) for k, d in zip(HISTORY_KEYS, dtypes, strict=True)}

    def greedy_path(self, env: Any, start: tuple[int, int] | None = None) -> list[tuple[int, int]]:
        """The greedy path of the current Q estimate on a GridWorld; see
        :func:`curiousq.tabular.greedy_path`."""
        return greedy_path(self.q, env, start=start)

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
            alpha, gamma = _check_alpha(meta["alpha"]), _check_gamma(meta["gamma"])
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
