"""The textbook binary SumTree (the wide tree has tests/replay/test_wide_sumtree.py;
the public behaviour both share is tested here on both)."""

import doctest
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from replay_stats import chi_square_p_value
from tree_checks import check_queries_land_on_valid_leaves, check_random_updates

import curiousq.replay.sumtree as sumtree_module
from curiousq.replay import SumTree, WideSumTree

# Capacities that are and are not powers of two, depths 0 to 17.
CAPACITIES = [1, 2, 5, 8, 33, 1000, 2000, 70_000, 100_003]


def wide(fanout: int, root_width: int):
    """A maker of WideSumTrees of one shape, called like SumTree(capacity, **kw)."""
    return lambda capacity, **kw: WideSumTree(capacity, fanout, root_width, **kw)


# The public behaviour both trees share is tested once, on both: the binary tree
# at several capacities, the wide tree at several shapes (capacity, fan-out, root
# width), depths 0 to 5. Each file checks its own tree's inner nodes.
TREE_CASES = [pytest.param(SumTree, c, id=f"binary-{c}") for c in CAPACITIES] + [
    pytest.param(wide(f, r), c, id=f"wide-{c}-{f}-{r}")
    for c, f, r in [
        (1, 2, 2),
        (5, 2, 2),
        (33, 32, 32),
        (1024, 32, 32),
        (100, 3, 5),
        (70_000, 16, 64),
    ]
]


def check_invariants(tree: SumTree) -> None:
    """Every inner node is the sum (and min) of its two children; padding is empty."""
    sums, first = tree._sums, tree._first_leaf
    nodes = np.arange(1, first)
    # Recomputed, not accumulated: equal to the last bit to the children's sum.
    np.testing.assert_array_equal(sums[nodes], sums[2 * nodes] + sums[2 * nodes + 1])
    if tree.track_min:
        mins = tree._mins
        np.testing.assert_array_equal(mins[nodes], np.minimum(mins[2 * nodes], mins[2 * nodes + 1]))
    leaves = sums[first:]
    assert np.all(leaves[tree.capacity :] == 0.0)
    assert tree.total == pytest.approx(math.fsum(leaves), rel=1e-12, abs=0)
    if tree.track_min:
        positive = leaves[leaves > 0]
        assert tree.min == (positive.min() if positive.size else math.inf)


@pytest.mark.parametrize(("make", "capacity"), TREE_CASES)
def test_find_matches_a_brute_force_search(make, capacity):
    rng = np.random.default_rng(capacity)
    tree = make(capacity, track_min=True)
    values = rng.random(capacity) * (rng.random(capacity) < 0.7)  # about 30 % zeros
    values[rng.integers(capacity)] = 0.5  # at least one positive leaf
    tree.update(np.arange(capacity), values)
    assert tree.total == pytest.approx(math.fsum(values), rel=1e-12, abs=0)
    assert tree.min == values[values > 0].min()
    q = rng.random(2000) * tree.total
    # searchsorted on the cumsum is the reference away from boundaries
    want = np.searchsorted(np.cumsum(values), q, side="right")
    got = tree.find(q)
    assert (got == want).mean() > 0.999
    assert np.all(values[got] > 0)


@pytest.mark.parametrize(("make", "capacity"), TREE_CASES)
def test_edges_zero_total_and_just_below_total(make, capacity):
    rng = np.random.default_rng(1)
    tree = make(capacity)
    # Only the first leaves are positive, as in a replay buffer not yet full.
    filled = max(1, capacity // 3)
    tree.update(np.arange(filled), rng.random(filled) + 1e-3)
    total = tree.total
    queries = [0.0, total, np.nextafter(total, 0.0), total * (1 - 1e-15), total / 2]
    got = tree.find(queries)
    assert np.all(got < filled)
    assert got[0] == 0
    assert got[1] == filled - 1  # q = total -> the last positive leaf
    check_queries_land_on_valid_leaves(tree, queries)


@pytest.mark.parametrize(
    "make", [SumTree, wide(2, 2), wide(4, 4)], ids=["binary", "wide2", "wide4"]
)
def test_query_at_total_skips_trailing_zero_leaves_and_subtrees(make):
    tree = make(64)
    tree.update([0, 1, 2, 3], [1.0, 2.0, 0.0, 0.0])
    assert tree.find([tree.total, 2.9999999999999996, 1.0, 0.999]).tolist() == [1, 1, 1, 0]


def test_guard_survives_inner_sums_that_drifted_from_the_leaves():
    # Inner nodes a little larger than the sum of their children, so that a
    # query can pass both children: the walk must still end on a positive leaf.
    rng = np.random.default_rng(2)
    for capacity in (33, 1000, 70_000):
        tree = SumTree(capacity)
        filled = capacity - 7
        tree.update(np.arange(filled), rng.random(filled) * (rng.random(filled) < 0.5))
        tree.update([0], [1.0])
        inner = tree._sums[: tree._first_leaf]
        inner[inner > 0] *= 1 + 1e-6
        total = tree.total
        q = np.concatenate([[total, np.nextafter(total, 0)], rng.random(500) * total])
        got = tree.find(q)
        assert np.all(np.array(tree.leaves)[got] > 0)
        assert np.all(got < filled)


@pytest.mark.parametrize("make", [SumTree, wide(4, 4)], ids=["binary", "wide"])
def test_huge_dynamic_range_still_gives_valid_leaves(make):
    tree = make(200)
    values = np.where(np.arange(200) % 2 == 0, 1e15, 1e-15)
    values[150:] = 0.0
    tree.update(np.arange(200), values)
    total = tree.total
    q = np.concatenate([[0.0, total, np.nextafter(total, 0)], np.linspace(0, total, 300)])
    assert np.all(values[tree.find(q)] > 0)


@pytest.mark.parametrize("make", [SumTree, wide(2, 2)], ids=["binary", "wide"])
def test_repeated_index_last_value_wins_and_no_negative_zero(make):
    tree = make(10)
    tree.update([3, 3, 5, 3], [1.0, 2.0, 4.0, 7.0])
    assert tree.get([3, 5]).tolist() == [7.0, 4.0]
    assert tree.total == 11.0
    tree.update([3], [-0.0])
    assert math.copysign(1.0, tree.get(3)[0]) == 1.0  # stored as +0.0
    assert tree.total == 4.0
    tree.update(5, 2.5)  # a scalar index and value
    assert tree.total == 2.5


def test_rebuild_from_leaves_is_bit_identical_to_the_update_history():
    rng = np.random.default_rng(4)
    for capacity in (1000, 2000, 70_000):
        tree = SumTree(capacity, track_min=True)
        for _ in range(300):
            idx = rng.integers(0, capacity, size=rng.integers(1, 80))
            tree.update(idx, rng.exponential(size=idx.size) ** 3)
        rebuilt = SumTree(capacity, track_min=True)
        rebuilt.update(np.arange(capacity), np.array(tree.leaves))
        np.testing.assert_array_equal(tree._sums, rebuilt._sums)
        np.testing.assert_array_equal(tree._mins, rebuilt._mins)


TREES = {"binary": SumTree, "wide": wide(3, 3)}


@pytest.mark.parametrize("make", TREES.values(), ids=TREES.keys())
def test_min_tracks_the_smallest_positive_priority(make):
    tree = make(50, track_min=True)
    assert tree.min == math.inf
    tree.update([4, 10, 20], [3.0, 0.5, 2.0])
    assert tree.min == 0.5
    tree.update([10], [0.0])  # emptied: ignored by min
    assert tree.min == 2.0
    with pytest.raises(AttributeError, match="track_min"):
        _ = make(5).min


@pytest.mark.parametrize("make", TREES.values(), ids=TREES.keys())
def test_leaves_view_is_read_only(make):
    tree = make(5)
    with pytest.raises(ValueError):
        tree.leaves[0] = 1.0


@pytest.mark.parametrize(
    ("indices", "values", "error", "match"),
    [
        ([0, 1], [1.0, -0.5], ValueError, ">= 0"),
        ([0, 1], [1.0, -5e-324], ValueError, ">= 0"),
        ([0, 1], [1.0, np.nan], ValueError, "finite"),
        ([0, 1], [np.inf, 1.0], ValueError, "finite"),
        ([0, 1], [1.0], ValueError, "shape"),
        ([0, 10], [1.0, 1.0], ValueError, r"\[0, 10\)"),
        ([-1], [1.0], ValueError, r"\[0, 10\)"),
        (np.array([2**63 + 5], dtype=np.uint64), [1.0], ValueError, r"\[0, 10\)"),
        ([0.0], [1.0], TypeError, "integers"),
        ([True], [1.0], TypeError, "integers"),
        ([[0, 1]], [[1.0, 1.0]], ValueError, "1-D"),
        ([0], ["x"], TypeError, "values|real numbers"),
    ],
)
@pytest.mark.parametrize("make", TREES.values(), ids=TREES.keys())
def test_bad_updates_raise_and_leave_the_tree_unchanged(make, indices, values, error, match):
    tree = make(10, track_min=True)
    tree.update([1, 2], [1.0, 2.0])
    with pytest.raises(error, match=match):
        tree.update(indices, values)
    assert tree.leaves.tolist() == [0.0, 1.0, 2.0] + [0.0] * 7
    assert (tree.total, tree.min) == (3.0, 1.0)
    assert tree.find([0.5, 1.5, 3.0]).tolist() == [1, 2, 2]


def test_extreme_but_valid_priorities_and_queries():
    top = np.finfo(np.float64).max
    SumTree(4).update([0, 1, 2, 3], [0.0, 5e-324, 1.0, top / 4])
    tree = SumTree(4)
    tree.update([0, 1, 2], [0.0, 2.5, 0.5])  # total 3.0
    assert tree.find([0.0, 2.5, 3.0]).tolist() == [1, 2, 2]
    for bad in (np.nextafter(3.0, 4.0), -5e-324, np.nan, np.inf):
        with pytest.raises(ValueError, match="prefix_sums"):
            tree.find([0.0, bad])
    tree = SumTree(4)
    tree.update([0, 1], [-0.0, 5e-324])  # -0.0 is stored as 0.0, a subnormal is kept
    assert tree.find([-0.0, 0.0, 5e-324]).tolist() == [1, 1, 1]
    assert np.signbit(tree.leaves).tolist() == [False] * 4


@pytest.mark.parametrize("make", [SumTree, WideSumTree], ids=["binary", "wide"])
def test_bad_queries_raise(make):
    tree = make(10)
    with pytest.raises(ValueError, match="empty"):
        tree.find([0.0])
    tree.update([0], [2.0])
    for bad in ([-0.1], [2.0000001], [np.nan], [[1.0]]):
        with pytest.raises(ValueError, match="prefix_sums"):
            tree.find(bad)


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"capacity": 0}, ValueError),
        ({"capacity": 2.0}, TypeError),
        ({"capacity": True}, TypeError),
        ({"capacity": 4, "track_min": 1}, TypeError),
    ],
)
def test_bad_construction(kwargs, error):
    with pytest.raises(error):
        SumTree(**kwargs)


def test_depth_is_the_number_of_levels_below_the_root():
    assert [SumTree(n).depth for n in (1, 2, 3, 4, 5, 1024, 1025)] == [0, 1, 2, 2, 3, 10, 11]
    assert SumTree(1_000_000).depth == 20
    assert SumTree(5)._sums.shape == (16,)  # 8 leaves in heap order, node 0 unused


# ------------------------------------------------------------------ sample
SAMPLE_CASES = [pytest.param(SumTree, c, id=f"binary-{c}") for c in (7, 33, 1000, 2000)] + [
    pytest.param(wide(f, r), c, id=f"wide-{c}-{f}-{r}")
    for c, f, r in [(7, 32, 4096), (33, 32, 32), (1000, 4, 4), (2000, 32, 4096), (5000, 16, 64)]
]
BOTH = pytest.mark.parametrize(
    "make", [SumTree, wide(16, 64), wide(3, 5)], ids=["binary", "wide16", "wide3"]
)


@pytest.mark.parametrize(("make", "capacity"), SAMPLE_CASES)
@pytest.mark.parametrize("stratified", [True, False])
def test_sample_frequencies_match_the_priorities_chi_square(make, capacity, stratified):
    rng = np.random.default_rng(capacity)
    tree = make(capacity)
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


@BOTH
def test_stratified_sample_puts_one_draw_in_each_segment(make):
    # Equal priorities and as many draws as leaves: segment b holds exactly leaf b.
    for capacity in (64, 300):
        tree = make(capacity)
        tree.update(np.arange(capacity), np.full(capacity, 0.5))
        for seed in range(5):
            got = tree.sample(capacity, np.random.default_rng(seed))
            np.testing.assert_array_equal(got, np.arange(capacity))


@BOTH
def test_sample_is_the_descent_of_its_documented_queries(make):
    tree = make(5000)
    tree.update(np.arange(5000), np.random.default_rng(0).random(5000))
    for stratified in (True, False):
        got = tree.sample(50, np.random.default_rng(7), stratified=stratified)
        u = np.random.default_rng(7).random(50)
        q = (np.arange(50) + u) * (tree.total / 50) if stratified else u * tree.total
        np.testing.assert_array_equal(got, tree.find(q))
        again = tree.sample(50, np.random.default_rng(7), stratified=stratified)
        np.testing.assert_array_equal(got, again)  # same seed, same leaves


@BOTH
def test_sample_refuses_bad_arguments_and_an_empty_tree(make):
    tree = make(10)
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


# ----------------------------------------------------------- property tests
@settings(max_examples=60, deadline=None)
@given(capacity=st.integers(1, 300), data=st.data())
def test_invariants_hold_under_random_update_sequences(capacity, data):
    check_random_updates(SumTree(capacity, track_min=True), data, check_invariants)


def test_module_doctests():
    assert doctest.testmod(sumtree_module, extraglobs={"np": np}).failed == 0
