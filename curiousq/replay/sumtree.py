"""SumTree: a binary tree with priorities in its leaves and sums in its inner nodes.

Concept. To draw leaf ``i`` with probability ``p_i / total``, lay the
priorities end to end on ``[0, total)``, draw ``q`` uniformly and take the
leaf whose segment holds it: ``sum(p[:i]) <= q < sum(p[:i + 1])``.
``Generator.choice(p=...)`` finds it with a cumulative sum over all the
priorities on every call; a sum tree keeps the sums and walks down instead.

Descent. Start at the root. At each node, if ``q`` is below the sum of the
left child, go left; otherwise subtract that sum from ``q`` and go right.
After ``depth = ceil(log2(capacity))`` steps the node is the leaf. An update
writes the leaf and recomputes its ``depth`` ancestors.

Shapes. One float64 array in heap order, of length ``2 L`` with ``L`` the
capacity rounded up to a power of two: the root is node 1, the children of
node ``n`` are ``2n`` and ``2n + 1``, and leaf ``i`` is node ``L + i`` (leaves
past the capacity stay 0). Every method takes a batch: indices ``(B,)``,
priorities ``(B,)``, queries ``(B,)``, and the ``B`` walks go down together,
one level per NumPy operation.

Two rules make it safe. A parent is always *recomputed* as the sum of its two
children (never ``+= new - old``, which drifts), so every node is a fixed
function of the current leaves. A walk enters a child only if its sum is
positive, so it never returns a leaf of priority 0 (an empty replay slot),
even for ``q = total`` or when rounding makes ``q`` pass a node's sum.

:class:`~curiousq.replay.wide_sumtree.WideSumTree` is the same idea with 32
children per node, several times faster in NumPy; prioritized replay uses it.
"""

from __future__ import annotations

import numpy as np

from curiousq.validate import check_nbytes, float_array, index_array, positive_int


def check_update(indices: object, values: object, capacity: int) -> tuple[np.ndarray, np.ndarray]:
    """The checked arguments of ``update``: int64 indices (B,), float64 priorities (B,).

    Raises
    ------
    TypeError, ValueError
        Indices not integers or outside ``[0, capacity)``; values not real
        numbers, NaN, infinite, negative or not of the shape of ``indices``.
    """
    idx = index_array(indices, "indices", capacity)
    if np.ndim(values) == 0 and np.ndim(indices) == 0:
        values = [values]
    vals = float_array(values, "values")
    if vals.shape != idx.shape:
        raise ValueError(f"values must have the shape of indices {idx.shape}, got {vals.shape}")
    if vals.size and vals.min() < 0:
        raise ValueError(f"values (priorities) must be >= 0, got {vals.min()!r}")
    return idx, vals + 0.0  # a copy, with -0.0 stored as 0.0


def check_queries(prefix_sums: object, total: float) -> np.ndarray:
    """The checked queries of ``find``: float64 (B,), each in ``[0, total]``."""
    if np.ndim(prefix_sums) == 0:
        prefix_sums = [prefix_sums]
    q = float_array(prefix_sums, "prefix_sums", (None,), finite=False)  # NaN, inf: below
    if total <= 0.0:
        raise ValueError("cannot query an empty sum tree (every priority is 0)")
    if q.size and not (q.min() >= 0.0 and q.max() <= total):  # False for NaN too
        raise ValueError(f"prefix_sums must lie in [0, total = {total!r}]")
    return q


def check_sample(batch_size: object, rng: object, stratified: object, total: float) -> int:
    """The checked ``batch_size`` of ``sample``; also checks ``rng``, ``stratified``, ``total``."""
    batch_size = positive_int(batch_size, "batch_size")
    if batch_size > 2**16:  # the queries, the uniforms and the leaves found
        check_nbytes(24 * batch_size, f"a sample of batch_size={batch_size}")
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    if not isinstance(stratified, bool | np.bool_):
        raise TypeError(f"stratified must be a bool, got {stratified!r}")
    if total <= 0.0:
        raise ValueError("cannot sample from an empty sum tree (every priority is 0)")
    return batch_size


class SumTree:
    """A binary sum tree over ``capacity`` non-negative priorities.

    Parameters
    ----------
    capacity : int
        Number of leaves, ``>= 1``; every leaf starts at priority 0.
    track_min : bool, default False
        Also keep a min-tree, so that :attr:`min` (the smallest positive
        priority) is one read.

    Examples
    --------
    >>> tree = SumTree(5)
    >>> tree.update([0, 1, 2, 3], [1.0, 0.0, 2.0, 1.0])
    >>> tree.total, tree.depth
    (4.0, 3)
    >>> tree.find([0.0, 0.99, 1.0, 2.5, 3.5, 4.0]).tolist()
    [0, 0, 2, 2, 3, 3]
    """

    def __init__(self, capacity: int, track_min: bool = False):
        self.capacity = positive_int(capacity, "capacity")
        if not isinstance(track_min, bool | np.bool_):
            raise TypeError(f"track_min must be a bool, got {track_min!r}")
        self.track_min = bool(track_min)
        self.depth = 0  # levels below the root
        while 2**self.depth < self.capacity:
            self.depth += 1
        self._first_leaf = 2**self.depth  # node number of leaf 0
        check_nbytes(
            16 * self._first_leaf * (1 + self.track_min), f"SumTree(capacity={self.capacity})"
        )
        self._sums = np.zeros(2 * self._first_leaf)  # node 0 is unused
        self._mins = np.full(2 * self._first_leaf, np.inf) if self.track_min else None

    @property
    def total(self) -> float:
        """Sum of all priorities (the root)."""
        return float(self._sums[1])

    @property
    def min(self) -> float:
        """Smallest positive priority, ``inf`` if there is none (needs ``track_min``)."""
        if self._mins is None:
            raise AttributeError("SumTree.min needs track_min=True")
        return float(self._mins[1])

    @property
    def leaves(self) -> np.ndarray:
        """Read-only view of the priorities, shape (capacity,) float64."""
        view = self._sums[self._first_leaf : self._first_leaf + self.capacity]
        view.flags.writeable = False
        return view

    def get(self, indices: object) -> np.ndarray:
        """Priorities of the given leaves, shape (B,) float64."""
        return self._sums[self._first_leaf + index_array(indices, "indices", self.capacity)]

    def update(self, indices: object, values: object) -> None:
        """Set ``leaf[indices[b]] = values[b]`` and recompute the sums above them.

        ``indices`` (B,) int in ``[0, capacity)``; if one repeats, its last
        value wins. ``values`` (B,) float, finite and ``>= 0``. On bad input
        (``TypeError`` or ``ValueError``) the tree is unchanged.

        >>> tree = SumTree(3)
        >>> tree.update([0, 2, 0], [5.0, 1.0, 2.0])
        >>> tree.leaves.tolist(), tree.total
        ([2.0, 0.0, 1.0], 3.0)
        """
        idx, vals = check_update(indices, values, self.capacity)
        # NumPy does not say which of repeated writes a[idx] = v lands: keep the last.
        last = idx.size - 1 - np.unique(idx[::-1], return_index=True)[1]
        node = self._first_leaf + idx[last]
        self._sums[node] = vals[last]
        if self._mins is not None:
            self._mins[node] = np.where(vals[last] > 0, vals[last], np.inf)
        for _ in range(self.depth):
            node = node // 2
            self._sums[node] = self._sums[2 * node] + self._sums[2 * node + 1]
            if self._mins is not None:
                self._mins[node] = np.minimum(self._mins[2 * node], self._mins[2 * node + 1])

    def find(self, prefix_sums: object) -> np.ndarray:
        """For each query ``q`` (B,), the leaf ``i`` with ``sum(p[:i]) <= q < sum(p[:i + 1])``.

        Queries must lie in ``[0, total]``; ``q = total`` gives the last leaf
        of positive priority. Returns (B,) int64 leaves, each of priority > 0.
        ``ValueError`` if the tree is empty or a query is NaN or out of range.
        """
        return self._descend(check_queries(prefix_sums, self.total))

    def _descend(self, q: np.ndarray) -> np.ndarray:
        node = np.ones(q.size, dtype=np.int64)  # every walk starts at the root
        for _ in range(self.depth):
            left = 2 * node
            left_sum = self._sums[left]
            # Right if q is past the left child, unless the right child is empty:
            # then q reached the end of this node by rounding or q = total.
            go_right = (q >= left_sum) & (self._sums[left + 1] > 0)
            q = np.where(go_right, q - left_sum, q)
            node = left + go_right
        return node - self._first_leaf

    def sample(
        self, batch_size: int, rng: np.random.Generator, stratified: bool = True
    ) -> np.ndarray:
        """Draw ``batch_size`` leaves, leaf ``i`` with probability ``p_i / total``.

        Stratified (the default, as prioritized replay samples): the total is
        cut into ``B`` equal segments with one query ``(b + U_b) * total / B``
        in each, so a batch covers the whole distribution and comes out
        sorted. ``stratified=False``: ``B`` independent queries ``U_b * total``.
        Returns (B,) int64 leaves of positive priority.

        >>> tree = SumTree(4)
        >>> tree.update([0, 1, 2, 3], [0.0, 1.0, 0.0, 3.0])
        >>> tree.sample(4, np.random.default_rng(0)).tolist()
        [1, 3, 3, 3]
        """
        batch_size = check_sample(batch_size, rng, stratified, self.total)
        u = rng.random(batch_size)
        total = self._sums[1]
        if stratified:  # q_b = (b + u_b) * total / B
            return self._descend((np.arange(batch_size) + u) * (total / batch_size))
        return self._descend(u * total)
