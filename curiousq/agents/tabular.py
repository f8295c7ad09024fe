"""The ``double_q`` preset: tabular Double Q-learning built from an :class:`AgentConfig`.

:func:`double_q_agent` returns a :class:`curiousq.tabular.DoubleQLearning`
(eq. 2) itself: it implements :class:`~curiousq.agents.TrainableAgent`, so
:func:`~curiousq.agents.train`, :func:`~curiousq.agents.greedy_path` and the
checkpoints treat it like a deep agent. It learns from every transition at
once (no replay), with the reward of eq. 20 (``e_scale r_e + i_scale r_i``,
where ``r_i`` is the optional count bonus; there is no ICM for a table).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from curiousq.agents.config import AgentConfig
from curiousq.explore import CountBonus, EpsilonGreedy
from curiousq.tabular import DoubleQLearning


def double_q_agent(env: Any, config: AgentConfig, name: str = "double_q") -> DoubleQLearning:
    """Tabular Double Q-learning sized for ``env`` (discrete observations), set by ``config``.

    Uses ``lr`` (the tabular step size alpha, in (0, 1]), ``gamma``, the
    exploration schedule, ``count_bonus``, ``e_scale``, ``i_scale`` and
    ``seed`` (the same seed streams as a deep agent: the agent's generator
    from the fourth child seed, the environment's first reset from the
    fifth); ``icm`` and ``prioritized`` must be False and ``dueling`` None.
    The agent keeps ``config`` as its ``config``.

    Examples
    --------
    >>> from curiousq.agents import make_agent, make_env
    >>> env = make_env("double_q", "20x20-1")
    >>> agent = make_agent("double_q", env, seed=0)
    >>> agent.q.shape, agent.name
    ((400, 4), 'double_q')
    """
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
    n_states = getattr(env.observation_space, "n", None)
    if n_states is None:
        raise TypeError(
            "the tabular agent needs discrete observations, e.g. "
            "GridWorld(..., observation='index')"
        )
    seeds = np.random.SeedSequence(config.seed).spawn(5)
    bonus = None if config.count_bonus is None else CountBonus(config.count_bonus)
    agent = DoubleQLearning(
        int(n_states),
        int(env.action_space.n),
        alpha=config.lr,
        gamma=config.gamma,
        strategy=EpsilonGreedy(config.epsilon_schedule()),
        bonus=bonus,
        e_scale=config.e_scale,
        i_scale=config.i_scale,
        seed=int(seeds[3].generate_state(1)[0]),
        env_seed=int(seeds[4].generate_state(1)[0] % 2**31),
    )
    agent.config = config
    agent.name = name
    return agent
