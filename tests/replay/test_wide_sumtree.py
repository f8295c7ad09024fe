import doctest
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from replay_stats import chi_square_p_value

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


def check_queries_land_on_valid_leaves(tree: WideSumTree, queries) -> None:
    leaves = np.array(tree.leaves)
    got = tree.find(queries)
    assert got.dtype == np.int64 and got.shape == (len(queries),)
    assert np.all(got < tree.capacity)
    assert np.all(leaves[got] > 0), "returned a leaf of priority 0"
    # The returned leaf's interval [sum(leaf[:i]), sum(leaf[:i+1])) holds q,
    # up to rounding; math.fsum gives the exactly rounded sums.
    slack = tree.total * 1e-12
    for q, i in zip(queries, got, strict=True):
        assert math.fsum(leaves[:i]) - slack <= q <= math.fsum(leaves[: i + 1]) + slack


@pytest.mark.parametrize(("capacity", "fanout", "root_width"), SHAPES)
def test_find_matches_a_brute_force_search(capacity, fanout, root_width):
    rng = np.random.default_rng(capacity)
    tree = WideSumTree(capacity, fanout, root_width, track_min=True)
    values = rng.random(capacity) * (rng.random(capacity) < 0.7)  # about 30 % zeros
    values[rng.integers(capacity)] = 0.5  # at least one positive leaf
    tree.update(np.arange(capacity), values)
    check_invariants(tree)
    q = rng.random(2000) * tree.total
    # searchsorted on the float cumsum is the reference away from boundaries.
    want = np.searchsorted(np.cumsum(values), q, side="right")
    got = tree.find(q)
    agree = got == want
    assert agree.mean() > 0.999
    assert np.all(values[got] > 0)


@pytest.mark.parametrize(("capacity", "fanout", "root_width"), SHAPES)
def test_edges_zero_total_and_just_below_total(capacity, fanout, root_width):
    rng = np.random.default_rng(1)
    tree = WideSumTree(capacity, fanout, root_width)
    # Only the first `filled` leaves are positive, as in a replay buffer
    # that has not wrapped yet; the rest and the padding are 0.
    filled = max(1, capacity // 3)
    tree.update(np.arange(filled), rng.random(filled) + 1e-3)
    total = tree.total
    queries = [0.0, total, np.nextafter(total, 0.0), total * (1 - 1e-15), total / 2]
    got = tree.find(queries)
    assert np.all(got < filled)
    assert got[0] == 0
    assert got[1] == filled - 1  # q = total -> the last positive leaf
    check_queries_land_on_valid_leaves(tree, queries)


def test_query_at_total_skips_trailing_zero_leaves_at_every_level():
    # Leaves 0..3 positive, everything after (including whole subtrees) zero.
    tree = WideSumTree(64, fanout=2, root_width=2)
    tree.update([0, 1, 2, 3], [1.0, 2.0, 0.0, 0.0])
    assert tree.find([tree.total, 2.9999999999999996, 1.0, 0.999]).tolist() == [1, 1, 1, 0]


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


def test_huge_dynamic_range_still_gives_valid_leaves():
    tree = WideSumTree(200, fanout=4, root_width=4)
    values = np.where(np.arange(200) % 2 == 0, 1e15, 1e-15)
    values[150:] = 0.0
    tree.update(np.arange(200), values)
    check_invariants(tree)
    rng = np.random.default_rng(3)
    q = np.concatenate(
        [[0.0, tree.total, np.nextafter(tree.total, 0)], rng.random(300) * tree.total]
    )
    got = tree.find(q)
    assert np.all(values[got] > 0)


def test_repeated_index_last_value_wins_and_no_negative_zero():
    tree = WideSumTree(10, fanout=2, root_width=2)
    tree.update([3, 3, 5, 3], [1.0, 2.0, 4.0, 7.0])
    assert tree.get([3, 5]).tolist() == [7.0, 4.0]
    assert tree.total == 11.0
    tree.update([3], [-0.0])
    assert math.copysign(1.0, tree.get(3)[0]) == 1.0  # stored as +0.0
    assert tree.total == 4.0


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


def test_bad_queries_raise():
    tree = WideSumTree(10)
    with pytest.raises(ValueError, match="empty"):
        tree.find([0.0])
    tree.update([0], [2.0])
    for bad in ([-0.1], [2.0000001], [np.nan], [[1.0]]):
        with pytest.raises(ValueError):
            tree.find(bad)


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


# ------------------------------------------------------------------ sample
@pytest.mark.parametrize(
    ("capacity", "fanout", "root_width"),
    [(7, 32, 4096), (33, 32, 32), (1000, 4, 4), (2000, 32, 4096), (5000, 16, 64)],
)
@pytest.mark.parametrize("stratified", [True, False])
def test_sample_frequencies_match_the_priorities_chi_square(
    capacity, fanout, root_width, stratified
):
    rng = np.random.default_rng(capacity)
    tree = WideSumTree(capacity, fanout, root_width)
    p = rng.uniform(0.1, 3.0, capacity) * (rng.random(capacity) < 0.8)  # some zeros
    p[0] = 1.0
    tree.update(np.arange(capacity), p)
    counts = np.zeros(capacity, dtype=np.int64)
    for _ in range(max(40, 3 * capacity // 64)):
        got = tree.sample(64, rng, stratified=stratified)
        assert got.dtype == np.int64 and got.shape == (64,)
        assert stratified is False or np.all(np.diff(got) >= 0)
        counts += np.bincount(got, minlength=capacity)
    assert np.all(counts[p == 0] == 0)
    positive = p > 0
    expected = p[positive] / p.sum()
    assert chi_square_p_value(counts[positive], expected) > 1e-3
    assert chi_square_p_value(counts[positive], np.full(expected.size, 1 / expected.size)) < 1e-6


def test_stratified_sample_puts_one_draw_in_each_segment():
    # Equal priorities and as many draws as leaves: segment b holds exactly leaf b.
    for capacity, fanout, root_width in [(64, 32, 4096), (64, 4, 4), (300, 3, 5)]:
        tree = WideSumTree(capacity, fanout, root_width)
        tree.update(np.arange(capacity), np.full(capacity, 0.5))
        for seed in range(5):
            got = tree.sample(capacity, np.random.default_rng(seed))
            np.testing.assert_array_equal(got, np.arange(capacity))


def test_sample_is_the_descent_of_its_documented_queries():
    tree = WideSumTree(5000, 16, 64)
    tree.update(np.arange(5000), np.random.default_rng(0).random(5000))
    for stratified in (True, False):
        got = tree.sample(50, np.random.default_rng(7), stratified=stratified)
        u = np.random.default_rng(7).random(50)
        q = (np.arange(50) + u) * (tree.total / 50) if stratified else u * tree.total
        np.testing.assert_array_equal(got, tree.find(q))
        again = tree.sample(50, np.random.default_rng(7), stratified=stratified)
        np.testing.assert_array_equal(got, again)  # same seed, same leaves


def test_sample_refuses_bad_arguments_and_an_empty_tree():
    tree = WideSumTree(10)
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="empty"):
        tree.sample(4, rng)
    tree.update([3], [1.0])
    for bad, error in [(0, ValueError), (-2, ValueError), (2.0, TypeError), (True, TypeError)]:
        with pytest.raises(error, match="batch_size"):
            tree.sample(bad, rng)
    for bad in (None, 0, np.random.RandomState(0)):
        with pytest.raises(TypeError, match="rng"):
            tree.sample(4, bad)
    with pytest.raises(TypeError, match="stratified"):
        tree.sample(4, rng, stratified=1)
    assert tree.sample(4, rng).tolist() == [3, 3, 3, 3]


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
priorities = st.one_of(
    st.just(0.0),
    st.floats(1e-12, 1e12, allow_nan=False, allow_infinity=False),
    st.floats(0.0, 1.0),
)


@settings(max_examples=60, deadline=None)
@given(shape=shapes, data=st.data())
def test_invariants_hold_under_random_update_sequences(shape, data):
    capacity, fanout, root_width = shape
    tree = WideSumTree(capacity, fanout, root_width, track_min=True)
    reference = np.zeros(capacity)
    n_updates = data.draw(st.integers(1, 15), label="n_updates")
    for _ in range(n_updates):
        idx = data.draw(st.lists(st.integers(0, capacity - 1), min_size=1, max_size=20))
        vals = data.draw(st.lists(priorities, min_size=len(idx), max_size=len(idx)))
        tree.update(idx, vals)
        for i, v in zip(idx, vals, strict=True):
            reference[i] = v  # sequential semantics: the last write wins
        np.testing.assert_array_equal(tree.leaves, reference)
        check_invariants(tree)
        if tree.total > 0:
            total = tree.total
            u = data.draw(st.floats(0.0, 1.0))
            check_queries_land_on_valid_leaves(
                tree, [0.0, total, np.nextafter(total, 0.0), u * total]
            )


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
