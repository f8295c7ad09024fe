"""What :func:`~curiousq.agents.train` needs from an agent: :class:`TrainableAgent`.

Both kinds of agent implement it directly: the deep
:class:`~curiousq.agents.Agent` and the tabular agents of
:mod:`curiousq.tabular` (:class:`~curiousq.tabular.QLearning`,
:class:`~curiousq.tabular.DoubleQLearning`). Nothing else is read by the
loop, except the optional networks the divergence guard checks and a deep
agent's ICM (see :mod:`curiousq.agents.guard` and :func:`~curiousq.agents.train`).
For a tabular agent on a :class:`~curiousq.envs.GridWorld` of its size with
``observation="index"``, and a deep agent on one whose observations have its
size and dtype, the loop checks the world once and then calls the agent's
``act_unchecked`` and ``observe_unchecked`` (what ``act`` and ``observe``
call after their checks).
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np


class TrainSettings(Protocol):
    """The settings the loop reads: eq. 20's weights and the discount."""

    @property
    def gamma(self) -> float:
        """Discount; the divergence guard bounds ``|Q|`` by ``R / (1 - gamma)``."""

    @property
    def e_scale(self) -> float:
        """Weight of the environment's reward in ``R = e_scale r_e + i_scale r_i`` (eq. 20)."""

    @property
    def i_scale(self) -> float:
        """Weight of the intrinsic reward in eq. 20."""


@runtime_checkable
class TrainableAgent(Protocol):
    """An agent :func:`~curiousq.agents.train` can run, log, evaluate and checkpoint.

    Attributes
    ----------
    config : TrainSettings
    name : str
        Shown by the progress bar; part of a checkpoint's identity.
    episode : int
        Episodes trained so far: training goes on from here (the loop sets it).
    env_seed : int or None
        Seed of the environment's reset at episode 0.
    epsilon : float
        The exploration probability of the current episode, for the log (NaN if none).
    env_steps, learn_steps : int
        Environment steps and learning steps so far.
    last_bonus : float
        The count bonus ``r_i`` of the last ``observe`` (0 without one).
    """

    config: TrainSettings
    name: str
    episode: int
    env_seed: int | None
    env_steps: int
    learn_steps: int
    last_bonus: float

    @property
    def epsilon(self) -> float: ...

    def begin_episode(self, episode: int, episodes: int) -> None:
        """Before ``env.reset``: the exploration schedule sees ``episode / episodes``."""

    def act(self, obs: Any, explore: bool = True) -> int:
        """The action in ``obs``: exploring, or greedy (deterministic) with ``explore=False``."""

    def observe(
        self, obs: Any, action: int, reward: float, next_obs: Any, terminated: bool
    ) -> dict[str, float] | None:
        """Learn from one transition; the statistics of a learning step, or None."""

    def state_dict(self) -> dict[str, np.ndarray]:
        """The agent's whole state as plain arrays (for checkpoints)."""

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        """Restore :meth:`state_dict` (a ``ValueError`` if it does not fit)."""
