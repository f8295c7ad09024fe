"""PrioritizedReplay(tree=...): a sum tree of one's own (notebook 05's exercise seam)."""

import numpy as np
import pytest

from curiousq.replay import PrioritizedReplay, SumTree
from curiousq.replay.prioritized import TreeAdapter


def _filled(tree=None, n=40, seed=0):
    per = PrioritizedReplay(n, obs_shape=1, seed=seed, tree=tree)
    zeros = np.zeros((n, 1))
    per.add_batch(zeros, np.zeros(n, int), np.zeros(n), zeros, np.zeros(n, bool))
    per.update_priorities(np.arange(n), np.random.default_rng(1).normal(size=n))
    return per


def test_the_textbook_tree_gives_the_same_batches_and_weights():
    wide, binary = _filled(), _filled(SumTree(40))
    assert isinstance(binary.tree, TreeAdapter)
    for _ in range(50):
        (_, i1, w1), (_, i2, w2) = wide.sample(8), binary.sample(8)
        assert np.array_equal(i1, i2)
        assert np.allclose(w1, w2, rtol=1e-12)
    assert np.allclose(wide.probabilities(), binary.probabilities(), rtol=1e-12)


def test_repeated_slots_keep_the_last_priority_in_the_copy():
    per = _filled(SumTree(40))
    per.update_priorities([3, 3], [5.0, 0.5])
    assert per.tree.leaves[3] == pytest.approx((0.5 + per.eps) ** per.alpha)
    assert per.tree.leaves[3] == pytest.approx(per.tree.tree.leaves[3])


class _ZeroLeafTree(SumTree):
    def find(self, prefix_sums):  # always leaf 0, whatever its priority
        return np.zeros(np.size(prefix_sums), dtype=np.int64)


def test_a_tree_that_returns_an_empty_slot_is_named():
    per = PrioritizedReplay(10, obs_shape=1, seed=0, tree=_ZeroLeafTree(10))
    per.add(np.zeros(1), 0, 0.0, np.zeros(1), False)
    per.add(np.zeros(1), 0, 0.0, np.zeros(1), False)
    per.tree.update_unchecked(np.array([0]), np.array([0.0]))
    with pytest.raises(ValueError, match=r"_ZeroLeafTree\.find"):
        per.sample(4)


def test_an_object_that_is_not_a_tree_is_refused():
    with pytest.raises(TypeError, match="update"):
        PrioritizedReplay(10, obs_shape=1, tree=object())


def test_load_state_dict_needs_the_default_tree():
    per = _filled(SumTree(40))
    with pytest.raises(TypeError, match="default tree"):
        per.load_state_dict(_filled().state_dict())
