"""Check your own DQN, PER or ICM against curiousq's reference (issue 24; work in progress)."""

from curiousq.testing.functions import (
    CHECKS,
    check_boltzmann_probabilities,
    check_curiosity_reward,
    check_double_dqn_target,
    check_dqn_target,
    check_dueling_aggregation,
    check_dueling_gradient,
    check_epsilon_schedule,
    check_forward_loss,
    check_importance_weights,
    check_inverse_loss,
    check_priorities,
    check_td_loss,
    check_td_loss_gradient,
    check_ucb_uncertainty,
)
from curiousq.testing.report import TOLERANCES, Report, SubCheck

__all__ = [
    "CHECKS",
    "TOLERANCES",
    "Report",
    "SubCheck",
    "check_boltzmann_probabilities",
    "check_curiosity_reward",
    "check_double_dqn_target",
    "check_dqn_target",
    "check_dueling_aggregation",
    "check_dueling_gradient",
    "check_epsilon_schedule",
    "check_forward_loss",
    "check_importance_weights",
    "check_inverse_loss",
    "check_priorities",
    "check_td_loss",
    "check_td_loss_gradient",
    "check_ucb_uncertainty",
]
