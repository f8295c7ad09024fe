import doctest
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tree_checks import check_random_updates

import curiousq.replay.wide_sumtree as wide_module
from curiousq.replay import SumTree, WideSumTree

# Shapes: (capacity, fanout, root_width), with depths 0 to 5, capacities that
# are and are not powers of the fan-out.
SHAPES = [
    (1, 2, 2),
    (5, 2, 2),
    (8, 2, 2),
    (32, 32, 32),
    (33, 32, 32),
    (1024, 32, 32),
    (1000, 4, 4),
    (100, 3, 5),
    (2000, 32, 4096),
    (70_000, 16, 64),
]


def check_invariants(tree: WideSumTree) -> None:
    """Every inner node is the sum (and min) of its children; padding is empty."""
    levels = tree._levels
    for d in range(1, tree.depth + 1):
        parent_values = levels[d - 1].reshape(-1)
        rows = levels[d].shape[0]
        # Recomputed, not accumulated: equal to the last bit to the row's sum.
        np.testing.assert_array_equal(parent_values[:rows], levels[d].sum(axis=1))
        # ...and to the exact sum within rounding.
        for j in range(rows):
            assert parent_values[j] == pytest.approx(math.fsum(levels[d][j]), rel=1e-13, abs=0)
        assert np.all(parent_values[rows:] == 0.0)
        if tree.track_min:
            np.testing.assert_array_equal(
                tree._mins[d - 1].reshape(-1)[:rows], tree._mins[d].min(axis=1)
            )
    leaves = levels[-1].reshape(-1)
    assert np.all(leaves[tree.capacity :] == 0.0)
    assert tree.total == pytest.approx(math.fsum(leaves), rel=1e-12, abs=0)
    if tree.track_min:
        positive = leaves[leaves > 0]
        assert tree.min == (positive.min() if positive.size else math.inf)


def test_ascending_queries_at_the_total_are_guarded_too():
    # sample() tells the descent its queries are sorted; the root's guard then
    # reads the last query's child. A last query at the total must still land
    # on the last positive leaf, with trailing zero leaves and subtrees.
    for capacity, fanout, root_width in [(64, 2, 2), (2000, 32, 4096), (5000, 16, 64)]:
        tree = WideSumTree(capacity, fanout, root_width)
        tree.update(np.arange(capacity // 2), np.linspace(1.0, 2.0, capacity // 2))
        total = tree.total
        q = np.array([0.0, total / 3, np.nextafter(total, 0.0), total])
        got = tree._find(q, ascending=True)
        np.testing.assert_array_equal(got, tree.find(q))
        assert got[-1] == capacity // 2 - 1


def test_guard_survives_inner_sums_that_drifted_from_the_leaves():
    # Simulate float drift: inner nodes a little larger than the sum of their
    # children, so a query can pass every child's prefix sum. The guard must
    # still return a positive leaf inside the filled range.
    rng = np.random.default_rng(2)
    for capacity, fanout, root_width in [(1000, 4, 4), (70_000, 16, 64), (33, 32, 32)]:
        tree = WideSumTree(capacity, fanout, root_width)
        filled = capacity - 7
        tree.update(np.arange(filled), rng.random(filled) * (rng.random(filled) < 0.5) + 0.0)
        tree.update([0], [1.0])
        for level in tree._levels[:-1]:
            level[level > 0] *= 1 + 1e-6  # inner values only: leaves keep theirs
        tree._root_prefix_stale = True
        total = tree.total
        q = np.concatenate([[total, np.nextafter(total, 0)], rng.random(500) * total])
        got = tree.find(q)
        leaves = np.array(tree.leaves)
        assert np.all(leaves[got] > 0)
        assert np.all(got < filled)


def test_rebuild_from_leaves_is_bit_identical_to_the_update_history():
    # Checkpoints store only the leaves; the rebuilt tree must equal the
    # original to the last bit so that sampling resumes identically.
    rng = np.random.default_rng(4)
    for capacity, fanout, root_width in [(70_000, 16, 64), (2000, 32, 4096), (1000, 3, 4)]:
        tree = WideSumTree(capacity, fanout, root_width, track_min=True)
        for _ in range(300):
            idx = rng.integers(0, capacity, size=rng.integers(1, 80))
            tree.update(idx, rng.exponential(size=idx.size) ** 3)
        rebuilt = WideSumTree(capacity, fanout, root_width, track_min=True)
        rebuilt.update(np.arange(capacity), np.array(tree.leaves))
        for a, b in zip(tree._levels + tree._mins, rebuilt._levels + rebuilt._mins, strict=True):
            np.testing.assert_array_equal(a, b)
        assert tree.total == rebuilt.total


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"capacity": 0}, ValueError),
        ({"capacity": 2.0}, TypeError),
        ({"capacity": 4, "fanout": 1}, ValueError),
        ({"capacity": 4, "root_width": 1}, ValueError),
        ({"capacity": 4, "track_min": 1}, TypeError),
    ],
)
def test_bad_construction(kwargs, error):
    with pytest.raises(error):
        WideSumTree(**kwargs)


def test_depth_is_the_number_of_levels_below_the_root():
    assert WideSumTree(4096).depth == 0  # the root's children are the leaves
    assert WideSumTree(4097).depth == 1
    assert WideSumTree(1_000_000).depth == 2  # 977 root children, 31,250 leaf rows
    assert WideSumTree(1_000_000, fanout=2, root_width=2).depth == 19
    assert [lv.shape for lv in WideSumTree(1_000_000)._levels] == [(977,), (977, 32), (31250, 32)]


def test_checks_of_indices_priorities_and_queries_at_their_edges():
    # negatives and huge unsigned values are out of range
    for bad in ([-1], [np.iinfo(np.int64).min], np.array([2**63 + 5], dtype=np.uint64), [10]):
        with pytest.raises(ValueError, match=r"\[0, 10\)"):
            WideSumTree(10).update(bad, [1.0])

    top = np.finfo(np.float64).max
    WideSumTree(4).update([0, 1, 2, 3], [0.0, 5e-324, 1.0, top])  # every finite value >= 0
    for bad in (-5e-324, -1.0, -np.inf, np.inf, np.nan, -np.nan):
        with pytest.raises(ValueError, match="values"):
            WideSumTree(4).update([0, 1], [1.0, bad])
    tree = WideSumTree(4)
    tree.update([0, 1, 2], [0.0, 2.5, 0.5])  # total 3.0
    tree.find([0.0, 2.5, 3.0])
    for bad in (np.nextafter(3.0, 4.0), -5e-324, np.nan, np.inf):
        with pytest.raises(ValueError, match="prefix_sums"):
            tree.find([0.0, bad])
    tree = WideSumTree(4)
    tree.update([0, 1], [-0.0, 5e-324])  # -0.0 is stored as 0.0, a subnormal is kept
    assert tree.find([-0.0, 0.0, 5e-324]).tolist() == [1, 1, 1]  # -0.0 is the query 0
    assert np.signbit(tree.leaves).tolist() == [False] * 4
    assert tree.leaves[1] == 5e-324


# ----------------------------------------------------------- property tests
shapes = st.tuples(
    st.integers(1, 300), st.integers(2, 9), st.integers(2, 20)
)  # capacity, fanout, root_width


@settings(max_examples=60, deadline=None)
@given(shape=shapes, data=st.data())
def test_invariants_hold_under_random_update_sequences(shape, data):
    check_random_updates(WideSumTree(*shape, track_min=True), data, check_invariants)


def test_module_doctests():
    assert doctest.testmod(wide_module).failed == 0


# ------------------------------------------- the wide tree and the binary tree agree
# Integer or dyadic priorities (k / 64) keep every sum exact in both trees, so
# whatever order each tree adds them in, both must find the same leaves.
exact_priorities = st.one_of(
    st.just(0.0),
    st.integers(1, 2**20).map(float),
    st.integers(1, 2**10).map(lambda k: k / 64),
)


@settings(max_examples=80, deadline=None)
@given(shape=shapes, data=st.data())
def test_wide_and_binary_trees_find_the_same_leaves(shape, data):
    capacity, fanout, root_width = shape
    wide = WideSumTree(capacity, fanout, root_width, track_min=True)
    plain = SumTree(capacity, track_min=True)
    for _ in range(data.draw(st.integers(1, 8), label="n_updates")):
        # repeated indices (the last value wins in both) and zeros included
        idx = data.draw(st.lists(st.integers(0, capacity - 1), min_size=1, max_size=20))
        vals = data.draw(st.lists(exact_priorities, min_size=len(idx), max_size=len(idx)))
        wide.update(idx, vals)
        plain.update(idx, vals)
        np.testing.assert_array_equal(wide.leaves, plain.leaves)
        assert wide.total == plain.total == math.fsum(plain.leaves)
        assert wide.min == plain.min
        if plain.total == 0:
            continue
        total = plain.total
        # every leaf boundary (exact cumulative sums), the total itself, just below
        # it, and random queries
        u = data.draw(st.lists(st.floats(0.0, 1.0), min_size=1, max_size=10))
        bounds = np.concatenate([[0.0], np.cumsum(plain.leaves)])
        queries = np.concatenate([bounds, [total, np.nextafter(total, 0.0)], np.array(u) * total])
        np.testing.assert_array_equal(wide.find(queries), plain.find(queries))
        seed = data.draw(st.integers(0, 2**32 - 1), label="seed")
        for stratified in (True, False):
            a = wide.sample(17, np.random.default_rng(seed), stratified=stratified)
            b = plain.sample(17, np.random.default_rng(seed), stratified=stratified)
            np.testing.assert_array_equal(a, b)


def test_wide_and_binary_trees_agree_at_a_large_capacity():
    # Two levels below a 977-wide root against 20 binary levels, integer priorities.
    rng = np.random.default_rng(11)
    n = 1_000_000
    p = rng.integers(0, 1000, n).astype(float)
    wide, plain = WideSumTree(n), SumTree(n)
    wide.update(np.arange(n), p)
    plain.update(np.arange(n), p)
    assert wide.total == plain.total
    q = np.concatenate([rng.random(5000) * plain.total, [0.0, plain.total]])
    np.testing.assert_array_equal(wide.find(q), plain.find(q))
