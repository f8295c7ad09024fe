"""Check your own DQN, PER or ICM against curiousq's reference, in one call.

Three lines in your test file:

>>> from curiousq.testing import assert_double_dqn_target  # doctest: +SKIP
>>> def test_my_target():  # doctest: +SKIP
...     assert_double_dqn_target(my_double_dqn_target)

or every sub-check as its own test, the pattern of scikit-learn's
``parametrize_with_checks``:

>>> @parametrize_with_checks({"double_dqn_target": my_target})  # doctest: +SKIP
... def test_against_curiousq(check):
...     check()

Each ``check_*`` returns a :class:`Report` (named sub-checks, the first
failing case with its inputs, curiousq's answer and yours, the tolerance for
the dtype, and the name of the mistake when it matches a known one);
``assert_*`` raises ``AssertionError`` with that report unless it passes.
The checks share the exercise checker's cases, references and named mistakes
(:mod:`curiousq.exercises`). PyTorch is never imported by this package; the
adapters of :mod:`curiousq.testing.torch_adapter` import it when used.

:data:`CHECKS` lists them: function checks (:mod:`curiousq.testing.functions`)
and component checks (:mod:`curiousq.testing.components`,
:mod:`curiousq.testing.step`).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

from curiousq.testing.components import (
    NetworkFunctions,
    ReferenceReplay,
    check_dueling_network,
    check_prioritized_replay,
    check_sum_tree,
    curiousq_network,
    vectorized_tree,
)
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
from curiousq.testing.parametrize import parametrize_with_checks
from curiousq.testing.report import TOLERANCES, Report, SubCheck
from curiousq.testing.step import check_improved_step


def _asserting(check: Callable[..., Report]) -> Callable[..., Report]:
    @functools.wraps(check)
    def assert_(*args: Any, **kwargs: Any) -> Report:
        return check(*args, **kwargs).raise_if_failed()

    assert_.__name__ = assert_.__qualname__ = "assert_" + check.__name__.removeprefix("check_")
    assert_.__doc__ = (
        f"Like :func:`{check.__name__}`, but raises ``AssertionError`` with the report unless "
        "every sub-check passes; returns the report.\n\n" + (check.__doc__ or "")
    )
    return assert_


assert_dqn_target = _asserting(check_dqn_target)
assert_double_dqn_target = _asserting(check_double_dqn_target)
assert_dueling_aggregation = _asserting(check_dueling_aggregation)
assert_dueling_gradient = _asserting(check_dueling_gradient)
assert_td_loss = _asserting(check_td_loss)
assert_td_loss_gradient = _asserting(check_td_loss_gradient)
assert_priorities = _asserting(check_priorities)
assert_importance_weights = _asserting(check_importance_weights)
assert_forward_loss = _asserting(check_forward_loss)
assert_inverse_loss = _asserting(check_inverse_loss)
assert_curiosity_reward = _asserting(check_curiosity_reward)
assert_epsilon_schedule = _asserting(check_epsilon_schedule)
assert_boltzmann_probabilities = _asserting(check_boltzmann_probabilities)
assert_ucb_uncertainty = _asserting(check_ucb_uncertainty)
assert_sum_tree = _asserting(check_sum_tree)
assert_prioritized_replay = _asserting(check_prioritized_replay)
assert_dueling_network = _asserting(check_dueling_network)
assert_improved_step = _asserting(check_improved_step)

__all__ = [
    "CHECKS",
    "TOLERANCES",
    "NetworkFunctions",
    "ReferenceReplay",
    "Report",
    "SubCheck",
    "curiousq_network",
    "parametrize_with_checks",
    "vectorized_tree",
]
__all__ += [name for name in dir() if name.startswith(("check_", "assert_"))]
