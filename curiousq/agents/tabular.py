"""The tabular Double Q-learning baseline behind the deep agents' interface.

:class:`TabularAgentAdapter` wraps :class:`curiousq.tabular.DoubleQLearning`
(eq. 2) so that :func:`~curiousq.agents.train`, :func:`~curiousq.agents.greedy_path`
and the checkpoints treat it exactly like an :class:`~curiousq.agents.Agent`:
same ``act`` / ``observe`` / ``begin_episode`` / ``state_dict`` methods, same
log. It learns from every transition at once (no replay), with the reward of
eq. 20 (``e_scale r_e + i_scale r_i``, where ``r_i`` is the optional count
bonus; there is no ICM for a table).
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from curiousq.agents.agent import NonFiniteError
from curiousq.agents.config import AgentConfig
from curiousq.equations import count_bonus, total_reward
from curiousq.explore import EpsilonGreedy
from curiousq.rng import rng_state_array, set_rng_state
from curiousq.tabular import DoubleQLearning


class TabularAgentAdapter:
    """Tabular Double Q-learning with the :class:`~curiousq.agents.Agent` interface.

    Parameters
    ----------
    n_states, n_actions : int
    config : AgentConfig
        Uses ``lr`` (the tabular step size alpha, in (0, 1]), ``gamma``, the
        exploration schedule, ``count_bonus``, ``e_scale``, ``i_scale`` and
        ``seed``; ``icm`` and ``prioritized`` must be False and ``dueling`` None.
    name : str

    Examples
    --------
    >>> from curiousq.agents import make_agent, make_env
    >>> env = make_env("double_q", "20x20-1")
    >>> agent = make_agent("double_q", env, seed=0)
    >>> agent.table.q.shape
    (400, 4)
    """

    def __init__(
        self, n_states: int, n_actions: int, config: AgentConfig, name: str = "double_q"
    ) -> None:
        if not isinstance(config, AgentConfig):
            raise TypeError(f"config must be an AgentConfig, got {type(config).__name__}")
        if config.icm:
            raise ValueError("the tabular agent has no ICM: use icm=False")
        if config.prioritized:
            raise ValueError("the tabular agent has no replay memory: use prioritized=False")
        if config.dueling is not None:
            raise ValueError("the tabular agent has no network head: use dueling=None")
        if config.lr > 1.0:
            raise ValueError(
                f"lr is the tabular step size alpha and must be in (0, 1], got {config.lr}"
            )
        self.config = config
        self.name = name
        seeds = np.random.SeedSequence(config.seed).spawn(5)
        self.table = DoubleQLearning(
            n_states,
            n_actions,
            alpha=config.lr,
            gamma=config.gamma,
            strategy=EpsilonGreedy(config.epsilon_schedule()),
            seed=int(seeds[3].generate_state(1)[0]),
        )
        self.n_states, self.n_actions = int(n_states), int(n_actions)
        self.env_seed = int(seeds[4].generate_state(1)[0] % 2**31)
        self.icm = None
        self.visit_counts: dict[int, int] = {}
        self.last_bonus = 0.0
        self.epsilon = config.epsilon_at(0)
        self.env_steps = self.learn_steps = self.episode = 0

    @classmethod
    def for_env(cls, env: Any, config: AgentConfig, name: str = "double_q") -> TabularAgentAdapter:
        """Sized for an env with discrete observations (``observation_space.n``)."""
        n_states = getattr(env.observation_space, "n", None)
        if n_states is None:
            raise TypeError(
                "the tabular agent needs discrete observations, e.g. "
                "GridWorld(..., observation='index')"
            )
        return cls(int(n_states), int(env.action_space.n), config, name)

    @property
    def rng(self) -> np.random.Generator:
        return self.table.rng

    def begin_episode(self, episode: int, episodes: int) -> None:
        self.table.strategy.begin_episode(episode, episodes)
        self.epsilon = self.table.strategy.epsilon

    def q_values(self, obs: object) -> np.ndarray:
        """``Q(s, .) = (Q_A + Q_B) / 2``, ``(B, n_actions)``, for one state index or a batch."""
        idx = np.atleast_1d(np.asarray(obs))
        if not np.issubdtype(idx.dtype, np.integer):
            raise TypeError(f"observations must be integer state indices, got dtype {idx.dtype}")
        return self.table.q[idx]

    def act(self, obs: object, explore: bool = True) -> int:
        """Epsilon-greedy on ``Q_A + Q_B`` (ties at random); greedy: the first maximal action."""
        s = self.table.state_index(obs)
        if explore:
            return self.table.act(s)
        return int(np.argmax(self.table.action_values(s)))

    def observe(
        self, obs: object, action: int, reward: float, next_obs: object, terminated: bool
    ) -> None:
        """Eq. 2 on the transition, with ``R = e_scale r_e + i_scale r_i`` (eq. 20)."""
        if not math.isfinite(reward):
            raise NonFiniteError(f"the environment's reward is {reward!r}")
        s, s2 = self.table.state_index(obs), self.table.state_index(next_obs)
        r_int = 0.0
        if self.config.count_bonus is not None:
            n = self.visit_counts.get(s2, 0) + 1
            self.visit_counts[s2] = n
            r_int = self.last_bonus = count_bonus(n, self.config.count_bonus)
        r = total_reward(reward, r_int, self.config.e_scale, self.config.i_scale)
        self.table.learn(s, action, r, s2, bool(terminated))
        self.env_steps += 1
        self.learn_steps += 1
        return None

    def curiosity(self, obs: object, actions: object, next_obs: object) -> None:
        return None

    def state_dict(self) -> dict[str, np.ndarray]:
        keys = np.array(sorted(self.visit_counts), dtype=np.int64)
        return {
            "config": np.array(self.config.to_json()),
            "q_a": self.table.q_a.copy(),
            "q_b": self.table.q_b.copy(),
            "rng": rng_state_array(self.table.rng),
            "visit_keys": keys,
            "visit_counts": np.array([self.visit_counts[int(k)] for k in keys], dtype=np.int64),
            "last_bonus": np.array(self.last_bonus),
            "counters": np.array([self.env_steps, self.learn_steps, self.episode], np.int64),
            "epsilon": np.array(self.epsilon),
        }

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        needed = ("config", "q_a", "q_b", "rng", "visit_keys", "visit_counts", "last_bonus")
        missing = [k for k in (*needed, "counters", "epsilon") if k not in state]
        if missing:
            raise ValueError(f"the state is missing keys {missing}")
        if json.loads(str(state["config"])) != self.config.to_dict():
            raise ValueError("the checkpoint was made with another config")
        for name in ("q_a", "q_b"):
            table = getattr(self.table, name)
            if np.shape(state[name]) != table.shape:
                raise ValueError(f"checkpoint table {name} has shape {np.shape(state[name])}")
            table[...] = state[name]
        set_rng_state(self.table.rng, state["rng"])
        self.visit_counts = {
            int(k): int(n) for k, n in zip(state["visit_keys"], state["visit_counts"], strict=True)
        }
        self.last_bonus = float(state["last_bonus"])
        self.env_steps, self.learn_steps, self.episode = (int(v) for v in state["counters"])
        self.epsilon = float(state["epsilon"])
        self.table.strategy.epsilon = self.epsilon

    def __repr__(self) -> str:
        return f"TabularAgentAdapter(DoubleQLearning {self.n_states} x {self.n_actions})"
