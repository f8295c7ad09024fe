"""Eq. 15's two readings of the "+1": on the count (default) or on 2 N(a)."""

import numpy as np
import pytest

from curiousq.equations import ucb_select, ucb_uncertainty
from curiousq.explore import UCB


def test_the_two_readings():
    counts = np.array([0, 1, 4])
    t = 7
    assert np.allclose(ucb_uncertainty(t, counts), np.sqrt(np.log(t) / (2 * (counts + 1))))
    literal = ucb_uncertainty(t, counts, plus_one="denominator")
    assert np.allclose(literal, np.sqrt(np.log(t) / (2 * counts + 1)))
    assert np.all(literal > ucb_uncertainty(t, counts))  # 2N + 1 < 2N + 2


def test_the_reading_can_change_the_choice():
    # on small random tables the two readings sometimes pick different actions
    rng = np.random.default_rng(0)
    differs = 0
    for _ in range(2000):
        q, n = rng.normal(size=4) * 0.3, rng.integers(0, 6, size=4)
        t = int(n.sum()) + 1
        differs += ucb_select(q, n, t) != ucb_select(q, n, t, plus_one="denominator")
    assert differs > 0


def test_ucb_strategy_passes_the_reading_on():
    q = np.zeros(3)
    default, literal = (
        UCB(3, untried_first=False),
        UCB(3, untried_first=False, plus_one="denominator"),
    )
    for s in (default, literal):
        s.update(0)
    assert np.allclose(literal.scores(q), ucb_uncertainty(2, [1, 0, 0], plus_one="denominator"))
    assert np.allclose(default.scores(q), ucb_uncertainty(2, [1, 0, 0]))
    assert "plus_one" in repr(literal) and "plus_one" not in repr(default)


def test_unknown_reading():
    with pytest.raises(ValueError, match="plus_one"):
        ucb_uncertainty(2, [1], plus_one="both")
    with pytest.raises(ValueError, match="plus_one"):
        UCB(2, plus_one="1")
