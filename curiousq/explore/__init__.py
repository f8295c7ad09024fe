"""Exploration strategies and schedules (Section 2.3 and eq. 12-18 of the paper).

Every strategy has the same small interface, so the tabular agents and the deep
agents use the same objects:

- ``begin_episode(episode, total)``: set a scheduled parameter (epsilon, tau);
- ``select(q_values, rng, key=None) -> action``: choose, drawing only from
  ``rng`` (ties between equal values are broken at random);
- ``probabilities(q_values, key=None)``: the distribution ``select`` draws from;
- ``update(action, key=None)``: count the action taken (UCB; a no-op elsewhere).

``key`` identifies the state for strategies that keep per-state counts.
:class:`CountBonus` is not a strategy but an intrinsic reward (eq. 18).
"""

from curiousq.explore.boltzmann import Boltzmann
from curiousq.explore.counts import CountBonus
from curiousq.explore.epsilon import EpsilonGreedy, epsilon_greedy, epsilon_greedy_probabilities
from curiousq.explore.schedules import (
    ConstantSchedule,
    LinearSchedule,
    Schedule,
    StepSchedule,
    paper_schedule,
    progress,
)
from curiousq.explore.ucb import UCB

Strategy = EpsilonGreedy | Boltzmann | UCB

__all__ = [
    "UCB",
    "Boltzmann",
    "ConstantSchedule",
    "CountBonus",
    "EpsilonGreedy",
    "LinearSchedule",
    "Schedule",
    "StepSchedule",
    "Strategy",
    "epsilon_greedy",
    "epsilon_greedy_probabilities",
    "paper_schedule",
    "progress",
]
