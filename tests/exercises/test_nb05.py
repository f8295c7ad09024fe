"""Notebook 05's exercises (what every exercise satisfies is in test_every_exercise.py):
the sum-tree outcome (chi-square through PrioritizedReplay(tree=...))."""

from __future__ import annotations

import numpy as np
from exercise_checks import exercises_of

from curiousq.exercises import check, nb05
from curiousq.replay import SumTree

NAMES = exercises_of("05")


def test_the_notebook_has_its_exercises():
    assert NAMES == ["priority", "sampling_probabilities", "importance_weights", "sum_tree"]


def test_a_list_with_a_total_method_passes_too():
    class WithMethod(nb05.ListSumTree):
        def total(self):  # a method instead of a property
            return float(sum(self.leaves))

    assert check("sum_tree", WithMethod)


def test_the_chi_square_rejects_a_wrong_distribution():
    assert nb05._tree_outcome(SumTree)[0]
    passed, message = nb05._tree_outcome(nb05._Adds)
    assert not passed and "chi-square" in message


def test_the_critical_value():
    # Wilson-Hilferty against tabulated 0.1 % points of chi-square (df 5: 20.52, df 11: 31.26)
    assert abs(nb05.chi_square_critical(5) - 20.52) < 0.3
    assert abs(nb05.chi_square_critical(11) - 31.26) < 0.3


def test_the_edge_cases_hit_the_boundaries():
    case = nb05.TREE_EDGES[0]
    total, found = nb05._drive_tree(SumTree, case)
    assert total == 7.0 and found.tolist() == [0, 2, 3, 4, 4, 4]


def test_the_sampled_slots_follow_p_alpha():
    counts = nb05.sampled_counts(SumTree(len(nb05.TREE_TD)))
    p = (np.abs(nb05.TREE_TD) + 1e-6) ** nb05.TREE_ALPHA
    assert np.allclose(counts / counts.sum(), p / p.sum(), atol=0.01)
