"""Notebook 05 (prioritized replay): the exercises.

- ``priority``, ``sampling_probabilities``, ``importance_weights`` (write it);
- ``sum_tree`` (build it): a sum tree class (``update``, ``total``,
  ``find``). Its answers are compared with :class:`curiousq.replay.SumTree`
  on update sequences and queries that include the edges (a leaf of priority
  0, a query exactly on a segment's boundary, the query ``q = total``, an
  index repeated in one update); then :class:`~curiousq.replay.PrioritizedReplay`
  samples through it (``tree=``, the documented seam) and the sampled
  frequencies must pass a chi-square test against ``p_i^alpha / sum p^alpha``.
"""

from __future__ import annotations

import math

import numpy as np

from curiousq.exercises.engine import Exercise
from curiousq.replay import PrioritizedReplay, SumTree, importance_weights, priority

# ------------------------------------------------------------------ the three formulas


def _sampling_probabilities(td_errors, alpha, eps):
    p = priority(td_errors, alpha, eps)
    return p / p.sum()


def _priority_case(rng):
    return {
        "td_errors": rng.normal(size=int(rng.integers(1, 10))) * 2,
        "alpha": float(rng.uniform(0, 1)),
        "eps": float(rng.uniform(1e-6, 1e-2)),
    }


def _weights_case(rng):
    n = int(rng.integers(10, 1000))
    return {
        "probabilities": rng.uniform(1e-4, 1, size=int(rng.integers(1, 9))) / n,
        "size": n,
        "beta": float(rng.uniform(0, 1)),
    }


PRIORITY_EDGES = [
    {"td_errors": np.array([0.0, -0.5, 2.0, -3.0]), "alpha": 0.6, "eps": 0.01},  # 0 and signs
    {"td_errors": np.array([1.0, -4.0, 0.0]), "alpha": 0.0, "eps": 1e-6},  # alpha 0: all 1
]


def _no_abs(td_errors, alpha, eps):
    with np.errstate(invalid="ignore"):  # a negative error to a fractional power: NaN
        return (td_errors + eps) ** alpha


PRIORITY_MISTAKES = {
    "the TD error without abs (the priority uses |delta|: the sign does not matter)": _no_abs,
    "eps added after the power: |delta|^alpha + eps instead of (|delta| + eps)^alpha": (
        lambda td_errors, alpha, eps: np.abs(td_errors) ** alpha + eps
    ),
    "alpha left out: |delta| + eps": lambda td_errors, alpha, eps: np.abs(td_errors) + eps,
}

PROBABILITY_MISTAKES = {
    "the priorities themselves, not divided by their sum": lambda td_errors, alpha, eps: (
        (np.abs(td_errors) + eps) ** alpha
    ),
    "|delta| / sum |delta| without eps and alpha": lambda td_errors, alpha, eps: (
        np.abs(td_errors) / np.abs(td_errors).sum()
    ),
    "eps added after the power: |delta|^alpha + eps, then normalised": (
        lambda td_errors, alpha, eps: (
            (np.abs(td_errors) ** alpha + eps) / (np.abs(td_errors) ** alpha + eps).sum()
        )
    ),
}

WEIGHTS_EDGES = [
    {"probabilities": np.array([0.5, 0.1, 0.25]), "size": 10, "beta": 0.0},  # beta 0: all 1
    {"probabilities": np.array([0.02, 0.01, 0.04, 0.01]), "size": 50, "beta": 1.0},
]

WEIGHTS_MISTAKES = {
    "the weights not normalised by their max (w / max w: the largest weight is 1)": (
        lambda probabilities, size, beta: (size * probabilities) ** -beta
    ),
    "(N P)^beta without the minus sign (rare transitions must weigh more)": (
        lambda probabilities, size, beta: (
            (size * probabilities) ** beta / ((size * probabilities) ** beta).max()
        )
    ),
    "normalised by the smallest weight instead of the largest": (
        lambda probabilities, size, beta: (
            (size * probabilities) ** -beta / ((size * probabilities) ** -beta).min()
        )
    ),
}

# ------------------------------------------------------------------ the sum tree (build it)


def tree_total(tree) -> float:
    """A tree's total, whether ``total`` is an attribute, a property or a method."""
    total = tree.total
    return float(total() if callable(total) else total)


def _drive_tree(tree_class, case):
    """Build a tree, apply the updates, return (total, leaves found for the queries)."""
    tree = tree_class(case["capacity"])
    for indices, values in case["updates"]:
        tree.update(np.asarray(indices), np.asarray(values, dtype=float))
    found = np.asarray(tree.find(np.asarray(case["queries"], dtype=float))).astype(np.int64)
    return tree_total(tree), found


def _tree_case(rng):
    capacity = int(rng.integers(1, 20))
    updates = []
    leaves = np.zeros(capacity)
    for _ in range(int(rng.integers(1, 5))):
        idx = rng.integers(0, capacity, size=int(rng.integers(1, capacity + 1)))
        # integer priorities: the prefix sums are exact, so exact boundaries can be asked
        vals = rng.integers(0, 4, size=idx.size).astype(float)
        updates.append((idx.tolist(), vals.tolist()))
        for i, v in zip(idx, vals, strict=True):
            leaves[i] = v
    if leaves.sum() == 0:
        updates.append(([0], [1.0]))
        leaves[0] = 1.0
    total = leaves.sum()
    prefix = np.cumsum(leaves)
    boundaries = prefix[:-1][prefix[:-1] > 0]  # exactly on a segment's start
    queries = np.concatenate([rng.random(4) * total, boundaries[:3], [0.0, total]])
    return {"capacity": capacity, "updates": updates, "queries": queries.tolist()}


TREE_EDGES = [
    {  # leaves 1, 0, 2, 1, 3 (capacity 5: not a power of two); queries 0, 1, 3, 4, 7 = total
        "capacity": 5,
        "updates": [([0, 1, 2, 3, 4], [1.0, 5.0, 2.0, 1.0, 3.0]), ([1], [0.0])],
        "queries": [0.0, 1.0, 3.0, 4.0, 6.5, 7.0],
    },
    {  # an index repeated in one update: the last value wins
        "capacity": 4,
        "updates": [([2, 0, 2], [7.0, 1.0, 2.0])],
        "queries": [0.0, 1.0, 3.0],
    },
    {  # the last leaves empty: q = total must not return them
        "capacity": 8,
        "updates": [([0, 1, 2], [2.0, 1.0, 1.0])],
        "queries": [1.0, 2.0, 3.0, 4.0],
    },
]


class ListSumTree:
    """A plain list-based stand-in (no tree): the checks compare it with the library's."""

    def __init__(self, capacity: int) -> None:
        self.leaves = [0.0] * capacity

    @property
    def total(self) -> float:
        return float(sum(self.leaves))

    def update(self, indices, values) -> None:
        for i, v in zip(indices, values, strict=True):
            self.leaves[int(i)] = float(v)

    def find(self, prefix_sums) -> np.ndarray:
        out = []
        for q in prefix_sums:
            run, last = 0.0, 0
            for i, p in enumerate(self.leaves):
                if p > 0:
                    last = i
                    if self.in_leaf(q, run, run + p):
                        break
                run += p
            out.append(last)
        return np.array(out, dtype=np.int64)

    @staticmethod
    def in_leaf(q: float, lo: float, hi: float) -> bool:
        """Whether ``q`` falls in the leaf covering ``[lo, hi)`` (``q >= lo`` is known)."""
        return q < hi


class _LeftOnBoundary(ListSumTree):
    @staticmethod
    def in_leaf(q, lo, hi):
        return q <= hi  # a boundary q = sum(p[:i + 1]) stays in leaf i


class _Adds(ListSumTree):
    def update(self, indices, values):
        for i, v in zip(indices, values, strict=True):
            self.leaves[int(i)] += float(v)


class _RunsOffTheEnd(ListSumTree):
    def find(self, prefix_sums):
        out = []
        for q in prefix_sums:
            run, leaf = 0.0, 0
            for leaf, p in enumerate(self.leaves):  # noqa: B007 (the leaf where it stops)
                if q < run + p:
                    break
                run += p
            out.append(leaf)
        return np.array(out, dtype=np.int64)


class _FirstWins(ListSumTree):
    def update(self, indices, values):
        seen = set()
        for i, v in zip(indices, values, strict=True):
            if int(i) not in seen:
                self.leaves[int(i)] = float(v)
                seen.add(int(i))


TREE_MISTAKES = {
    "a query on a boundary q = sum(p[:i]) goes to leaf i - 1 (leaf i's segment is "
    "[sum(p[:i]), sum(p[:i + 1])): compare q < sum, not q <= sum)": _LeftOnBoundary,
    "update adds the new priority to the old one (it must replace it)": _Adds,
    "q = total runs past the last leaf of positive priority (to an empty leaf)": _RunsOffTheEnd,
    "a repeated index keeps its first value (the last one must win)": _FirstWins,
}

TREE_ALPHA, TREE_BATCHES, TREE_BATCH = 0.6, 400, 32
TREE_TD = np.array([0.5, 2.0, 0.05, 0.0, 1.2, 0.3, 3.0, 0.8, 0.1, 1.7, 0.02, 0.6])


def chi_square_critical(df: int, z: float = 3.09) -> float:
    """Upper quantile of the chi-square distribution (Wilson-Hilferty); z = 3.09 is 0.1 %."""
    return df * (1 - 2 / (9 * df) + z * math.sqrt(2 / (9 * df))) ** 3


def sampled_counts(tree, td_errors=TREE_TD, batches=TREE_BATCHES, batch=TREE_BATCH, seed=0):
    """How often PrioritizedReplay(tree=tree) draws each slot, over ``batches`` batches."""
    n = len(td_errors)
    per = PrioritizedReplay(n, obs_shape=1, alpha=TREE_ALPHA, seed=seed, tree=tree)
    zeros = np.zeros((n, 1))
    per.add_batch(zeros, np.zeros(n, dtype=int), np.zeros(n), zeros, np.zeros(n, dtype=bool))
    per.update_priorities(np.arange(n), td_errors)
    counts = np.zeros(n)
    for _ in range(batches):
        counts += np.bincount(per.sample(batch)[1], minlength=n)
    return counts


def _tree_outcome(answer):
    n = len(TREE_TD)
    counts = sampled_counts(answer(n))
    p = priority(TREE_TD, TREE_ALPHA)
    expected = counts.sum() * p / p.sum()
    stat = float(np.sum((counts - expected) ** 2 / expected))
    critical = chi_square_critical(n - 1)
    message = (
        f"PrioritizedReplay(tree=your tree) drew {int(counts.sum()):,} samples; chi-square "
        f"against p^alpha / sum p^alpha: {stat:.1f} (df {n - 1}, 0.1 % critical value "
        f"{critical:.1f})"
    )
    return stat < critical, message


EXERCISES: list[Exercise] = [
    Exercise(
        "priority",
        "05",
        "td_errors, alpha, eps",
        priority,
        _priority_case,
        edge_cases=PRIORITY_EDGES,
        mistakes=PRIORITY_MISTAKES,
        hints=(
            "A transition's priority grows with the size of its TD error, whatever its sign; "
            "eps keeps an error of 0 sampleable, alpha sets how strongly size counts.",
            "td_errors has shape (B,); the answer too. eps goes inside the power.",
            "p = (|delta| + eps) ** alpha, with np.abs.",
        ),
    ),
    Exercise(
        "sampling_probabilities",
        "05",
        "td_errors, alpha, eps",
        _sampling_probabilities,
        _priority_case,
        edge_cases=PRIORITY_EDGES,
        mistakes=PROBABILITY_MISTAKES,
        hints=(
            "P(i) is transition i's share of the total priority: probabilities over the "
            "buffer sum to 1.",
            "Compute the priorities first (Exercise 1), shape (B,); then one sum over all of them.",
            "P = p / p.sum() with p = (|delta| + eps) ** alpha.",
        ),
    ),
    Exercise(
        "importance_weights",
        "05",
        "probabilities, size, beta",
        importance_weights,
        _weights_case,
        edge_cases=WEIGHTS_EDGES,
        mistakes=WEIGHTS_MISTAKES,
        hints=(
            "A transition replayed more often than uniformly (N P(i) > 1) must weigh less, by "
            "the factor (N P(i))^-beta; dividing by the largest weight of the batch keeps "
            "every weight at most 1.",
            "probabilities (B,) are the sampled P(i); size is N; the answer has shape (B,) and "
            "its largest entry is 1.",
            "w = (size * probabilities) ** -beta; then w / w.max().",
        ),
    ),
    Exercise(
        "sum_tree",
        "05",
        "class MySumTree(capacity): update(indices, values), total, find(prefix_sums)",
        SumTree,
        _tree_case,
        kind="build",
        edge_cases=TREE_EDGES,
        mistakes=TREE_MISTAKES,
        apply=_drive_tree,
        outcome=_tree_outcome,
        hints=(
            "Leaves hold the priorities, every inner node the sum of its children, the root "
            "the total. To find the leaf whose segment [sum(p[:i]), sum(p[:i + 1])) holds q, "
            "walk down from the root: go left if q is below the left child's sum, else "
            "subtract that sum and go right.",
            "A heap array of length 2 L (L = capacity rounded up to a power of two): root at "
            "1, children of n at 2n and 2n + 1, leaf i at L + i. update sets leaves (the last "
            "value of a repeated index wins) and recomputes their parents; find takes an array "
            "of queries and returns an int array of leaves.",
            "in find, go right when q >= sums[2n] and the right child's sum is positive "
            "(so q = total never lands on an empty leaf); q -= sums[2n] when you do.",
        ),
    ),
]
