"""Tabular Q-learning (eq. 1) and Double Q-learning (eq. 2), value iteration,
and the maximization-bias experiment (Sutton & Barto, Example 6.7).

The agents are trained by :func:`curiousq.agents.train`, the loop of the deep
agents too; :func:`curiousq.agents.greedy_path` follows their greedy policy
(or that of a Q table such as value iteration's Q*).
"""

from curiousq.tabular.base import TabularAgent, TabularConfig
from curiousq.tabular.double_q import DoubleQLearning
from curiousq.tabular.maximization_bias import maximization_bias
from curiousq.tabular.q_learning import QLearning
from curiousq.tabular.value_iteration import transition_model, value_iteration

__all__ = [
    "DoubleQLearning",
    "QLearning",
    "TabularAgent",
    "TabularConfig",
    "maximization_bias",
    "transition_model",
    "value_iteration",
]
