"""The judgment the build exercises of notebooks 06 and 08 share (curiousq.exercises.cases)."""

from __future__ import annotations

import numpy as np

from curiousq.exercises.cases import learned_the_map


class _Log:
    def __init__(self, optimal):
        self.optimal = np.array(optimal, dtype=bool)
        self.n_evals = len(optimal)

    def eval(self, key):
        assert key == "optimal"
        return self.optimal


def _judge(optimal):
    return learned_the_map(_Log(optimal), "your step", "the agent", "the library's", 6)


def test_half_the_evaluations_and_the_last_pass():
    passed, message = _judge([False, True, False, True])
    assert passed
    assert message == (
        "the agent with your step learned the 6x6 map: greedy path optimal "
        "in 2 of 4 evaluations, and at the end"
    )


def test_fewer_than_half_fail():
    passed, message = _judge([False, False, True, False, False, True])
    assert not passed and "optimal in 2 of 6 evaluations (the library's:" in message


def test_a_miss_at_the_end_fails_and_is_said():
    passed, message = _judge([True, True, True, False])
    assert not passed and "3 of 4 evaluations, and not at the end" in message
