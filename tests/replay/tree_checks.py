"""Checks both sum trees' tests use (the binary SumTree and the WideSumTree)."""

import math

import numpy as np
from hypothesis import strategies as st

PRIORITIES = st.one_of(
    st.just(0.0),
    st.floats(1e-12, 1e12, allow_nan=False, allow_infinity=False),
    st.floats(0.0, 1.0),
)


def check_queries_land_on_valid_leaves(tree, queries) -> None:
    """Every query lands on a leaf of positive priority whose interval holds it."""
    leaves = np.array(tree.leaves)
    got = tree.find(queries)
    assert got.dtype == np.int64 and got.shape == (len(queries),)
    assert np.all(got < tree.capacity)
    assert np.all(leaves[got] > 0), "returned a leaf of priority 0"
    # The leaf's interval [sum(p[:i]), sum(p[:i+1])) holds q, up to rounding;
    # math.fsum gives the exactly rounded sums.
    slack = tree.total * 1e-12
    for q, i in zip(queries, got, strict=True):
        assert math.fsum(leaves[:i]) - slack <= q <= math.fsum(leaves[: i + 1]) + slack


def check_random_updates(tree, data, check_invariants) -> None:
    """Random batches of updates (repeated indices, zeros, tiny and huge priorities).

    After each batch: the leaves follow sequential semantics (the last write
    wins), ``check_invariants(tree)`` (the tree's own inner nodes) holds, and
    queries at 0, at the total and just below it land on valid leaves.
    """
    capacity = tree.capacity
    reference = np.zeros(capacity)
    for _ in range(data.draw(st.integers(1, 15), label="n_updates")):
        idx = data.draw(st.lists(st.integers(0, capacity - 1), min_size=1, max_size=20))
        vals = data.draw(st.lists(PRIORITIES, min_size=len(idx), max_size=len(idx)))
        tree.update(idx, vals)
        for i, v in zip(idx, vals, strict=True):
            reference[i] = v
        np.testing.assert_array_equal(tree.leaves, reference)
        check_invariants(tree)
        if tree.total > 0:
            total = tree.total
            u = data.draw(st.floats(0.0, 1.0))
            check_queries_land_on_valid_leaves(
                tree, [0.0, total, np.nextafter(total, 0.0), u * total]
            )
