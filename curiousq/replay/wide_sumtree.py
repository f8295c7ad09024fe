"""WideSumTree: the sum tree of :mod:`curiousq.replay.sumtree`, wide and tuned for NumPy.

Same queries, same leaves found (tested against :class:`~curiousq.replay.SumTree`
on exact sums), another shape: 32 children per inner node and a root of up to
4096 children searched with one ``searchsorted``, so a million leaves need 2
levels below the root instead of 20. A batched level costs about the same
dozen NumPy calls whatever its width, so this is what it buys
(``benchmarks/bench_replay.py``): sample 64 + update 64 about 3x faster than
the binary tree at 1,000,000 and 5x at 2,000, and prioritized replay's
``sample(64)`` + ``update_priorities`` at capacity 1,000,000 in 200-275 µs,
x108-228 against the same path around ``Generator.choice(p=...)`` on a busy
machine (x63-86 on a quiet one). :class:`~curiousq.replay.PrioritizedReplay`
uses it, and its stored results were made with it: the binary tree adds the
priorities in another order, so its totals can differ in the last bits. The
design is explained in ``docs/guide/replay.md``.
"""

from __future__ import annotations

import numpy as np

from curiousq.replay.sumtree import check_queries, check_sample, check_update
from curiousq.validate import check_nbytes, index_array, integer, positive_int

DEFAULT_FANOUT = 32
"""Children of every inner node below the root."""

DEFAULT_ROOT_WIDTH = 4096
"""Most children the root may have before another level is added."""


class WideSumTree:
    """A sum tree with ``fanout`` children per node and a wide root, batched.

    Parameters
    ----------
    capacity : int
        Number of leaves, ``>= 1``. Every leaf starts at priority 0.
    fanout : int, default 32
        Children of every inner node below the root, ``>= 2``.
    root_width : int, default 4096
        Most children the root may have, ``>= 2``. Levels of ``fanout``
        children are added until the root has at most this many.
    track_min : bool, default False
        Also keep a min-tree so that :attr:`min` (the smallest *positive*
        priority) is cheap.

    Notes
    -----
    Storage: ``_levels[0]`` holds the root's children, shape ``(R,)``; for
    ``d >= 1``, ``_levels[d]`` has shape ``(nodes at depth d, fanout)`` and
    row ``j`` holds the children of node ``j`` at depth ``d``. The leaves are
    the flattened last level (padding past ``capacity`` stays 0).

    Examples
    --------
    >>> tree = WideSumTree(5, fanout=2, root_width=2)
    >>> tree.update([0, 1, 2, 3], [1.0, 0.0, 2.0, 1.0])
    >>> tree.total, tree.depth
    (4.0, 2)
    >>> tree.find([0.0, 0.99, 1.0, 2.5, 3.5, 4.0]).tolist()
    [0, 0, 2, 2, 3, 3]
    """

    def __init__(
        self,
        capacity: int,
        fanout: int = DEFAULT_FANOUT,
        root_width: int = DEFAULT_ROOT_WIDTH,
        track_min: bool = False,
    ):
        self.capacity = positive_int(capacity, "capacity")
        self.fanout = integer(fanout, "fanout", minimum=2)
        self.root_width = integer(root_width, "root_width", minimum=2)
        if not isinstance(track_min, bool | np.bool_):
            raise TypeError(f"track_min must be a bool, got {track_min!r}")
        self.track_min = bool(track_min)
        # Leaves padded to whole rows, the inner levels, float64, twice with the min-tree.
        leaves = self.capacity + self.fanout
        check_nbytes(
            8 * (1 + self.track_min) * (leaves + leaves // (self.fanout - 1) + self.root_width),
            f"WideSumTree(capacity={self.capacity})",
        )
        # counts = [leaves, their parents, ..., the root's children]
        counts = [self.capacity]
        while counts[-1] > self.root_width:
            counts.append(-(-counts[-1] // self.fanout))
        self.depth = len(counts) - 1  # levels below the root
        shapes = [(counts[-1],)] + [(n, self.fanout) for n in reversed(counts[1:])]
        self._levels = [np.zeros(shape) for shape in shapes]
        # Min-tree of the same shape; +inf means "no positive leaf below".
        self._mins = [np.full(shape, np.inf) for shape in shapes] if self.track_min else []
        self._flat_levels = [level.reshape(-1) for level in self._levels]  # same memory
        self._flat_mins = [level.reshape(-1) for level in self._mins]
        # [0, p_0, p_0 + p_1, ...] over the root's children, shape (R + 1,): the
        # mass left of child c is entry c. Recomputed when an update made it stale.
        self._root_prefix = np.zeros(self._levels[0].size + 1)
        self._root_prefix_stale = False
        self._strata = np.arange(0)  # 0, 1, ..., B - 1 for stratified sampling, cached
        self._before_row = np.arange(0)  # see _find

    # ------------------------------------------------------------------ reads
    def _prefix(self) -> np.ndarray:
        if self._root_prefix_stale:
            # add.accumulate is np.cumsum without its dispatch (a few µs a call)
            np.add.accumulate(self._levels[0], out=self._root_prefix[1:])
            self._root_prefix_stale = False
        return self._root_prefix

    @property
    def total(self) -> float:
        """Sum of all priorities, as a Python float (the root's last prefix sum)."""
        return float(self._prefix()[-1])

    @property
    def min(self) -> float:
        """Smallest positive priority, ``inf`` if there is none (needs ``track_min``)."""
        if not self.track_min:
            raise AttributeError("WideSumTree.min needs track_min=True")
        return float(self._mins[0].min())

    @property
    def leaves(self) -> np.ndarray:
        """Read-only view of the priorities, shape (capacity,) float64."""
        view = self._flat_levels[-1][: self.capacity]
        view.flags.writeable = False
        return view

    def get(self, indices: object) -> np.ndarray:
        """Priorities of the given leaves, shape (B,) float64."""
        return self._flat_levels[-1][index_array(indices, "indices", self.capacity)]

    # ----------------------------------------------------------------- writes
    def update(self, indices: object, values: object) -> None:
        """Set ``leaf[indices[b]] = values[b]`` and recompute every sum above them.

        ``indices`` (B,) int in ``[0, capacity)``; if one repeats, its last
        value wins. ``values`` (B,) float, finite and ``>= 0``. On bad input
        (``TypeError`` or ``ValueError``) the tree is unchanged.

        >>> tree = WideSumTree(3)
        >>> tree.update([0, 2, 0], [5.0, 1.0, 2.0])  # the last 0 wins
        >>> tree.leaves.tolist(), tree.total
        ([2.0, 0.0, 1.0], 3.0)
        """
        self.update_unchecked(*check_update(indices, values, self.capacity))

    def update_unchecked(self, indices: np.ndarray, values: np.ndarray) -> None:
        """:meth:`update` without its checks, for callers whose input is valid by construction.

        ``indices`` must be a 1-D int64 array in ``[0, capacity)`` and
        ``values`` a float64 array of its shape, finite and ``>= 0`` (no
        ``-0.0``). Nothing is checked: other input corrupts the tree silently.
        Prioritized replay calls it for the slots its own ``sample`` returned
        and the priorities it computed.
        """
        idx, vals = indices, values
        leaves = self._flat_levels[-1]
        leaves[idx] = vals
        # NumPy does not say which value lands when an index repeats; if a
        # repeated index got different values, write them again, last one wins.
        if idx.size > 1 and (leaves.take(idx) != vals).any():
            order = np.argsort(idx, kind="stable")
            last = np.ones(idx.size, dtype=bool)
            last[:-1] = idx[order][1:] != idx[order][:-1]
            idx, vals = idx[order[last]], vals[order[last]]
            leaves[idx] = vals
        self._propagate(self._levels, self._flat_levels, idx, np.add.reduce)  # np.sum's ufunc
        if self.track_min:
            self._flat_mins[-1][idx] = np.where(vals > 0, vals, np.inf)
            self._propagate(self._mins, self._flat_mins, idx, np.minimum.reduce)
        self._root_prefix_stale = True

    def _propagate(self, levels: list, flats: list, idx: np.ndarray, op) -> None:
        """Recompute the ancestors of the leaves ``idx`` (already written) with ``op``."""
        node = idx
        for d in range(self.depth, 0, -1):
            node = node // self.fanout  # the parents (rows of level d) that changed
            # Each parent from all its children (no deltas); a repeated parent
            # gathers the same row, so it gets the same value.
            flats[d - 1][node] = op(levels[d].take(node, axis=0), axis=1)

    # ---------------------------------------------------------------- queries
    def find(self, prefix_sums: object) -> np.ndarray:
        """For each query ``q`` (B,), the leaf ``i`` with ``sum(p[:i]) <= q < sum(p[:i + 1])``.

        Queries must lie in ``[0, total]``; ``q = total`` gives the last leaf
        of positive priority. Returns (B,) int64 leaves, each of priority > 0.
        ``ValueError`` if the tree is empty or a query is NaN or out of range.
        """
        return self._find(check_queries(prefix_sums, self.total))

    def _find(self, q: np.ndarray, ascending: bool = False) -> np.ndarray:
        """The batched descent for queries ``q`` (B,) float64; needs ``total > 0``.

        Any ``q >= 0`` is safe, even slightly above the total: the guard sends
        it to the last child of positive value. ``ascending=True`` promises
        that ``q`` does not decrease (stratified queries), so that the root's
        guard reads the last child found instead of the largest.
        """
        # Root: one searchsorted over the prefix sums of its children.
        prefix = self._prefix()
        width = prefix.size - 1
        node = prefix[1:].searchsorted(q, side="right")  # first child with prefix > q
        if (node[-1] if ascending else node.max()) == width:  # guard: some q >= total
            node[node == width] = np.flatnonzero(self._levels[0])[-1]
        if self.depth == 0:
            return node
        q = q - prefix.take(node)  # mass left of the child (prefix[0] = 0)

        # Flat position of prefix[b, -1], the entry before row b's first one (cached).
        if self._before_row.size != q.size:
            self._before_row = np.arange(-1, q.size * self.fanout - 1, self.fanout)
        before_row = self._before_row
        for d in range(1, self.depth + 1):
            children = self._levels[d].take(node, axis=0)  # (B, fanout)
            prefix = np.add.accumulate(children, axis=1)  # cumsum, without its dispatch
            above = prefix > q[:, None]
            # First child whose prefix sum exceeds q; its value is > 0.
            child = above.argmax(axis=1)
            if not above[:, -1].all():  # guard: q reached the row's sum
                off_end = ~above[:, -1]
                positive = children[off_end] > 0
                child[off_end] = self.fanout - 1 - positive[:, ::-1].argmax(axis=1)
            node = node * self.fanout + child
            if d < self.depth:  # mass left of the child: prefix[c - 1], or 0 for c = 0
                q = q - np.where(child > 0, prefix.take(before_row + child), 0.0)
        return node

    def sample(
        self, batch_size: int, rng: np.random.Generator, stratified: bool = True
    ) -> np.ndarray:
        """Draw ``batch_size`` leaves, leaf ``i`` with probability ``p_i / total``.

        The same queries as :meth:`SumTree.sample <curiousq.replay.SumTree.sample>`:
        stratified ``(b + U_b) * total / B`` by default, ``U_b * total`` with
        ``stratified=False``. Returns (B,) int64 leaves of positive priority.

        >>> tree = WideSumTree(4)
        >>> tree.update([0, 1, 2, 3], [0.0, 1.0, 0.0, 3.0])
        >>> tree.sample(4, np.random.default_rng(0)).tolist()
        [1, 3, 3, 3]
        """
        total = self._prefix()[-1]
        batch_size = check_sample(batch_size, rng, stratified, total)
        u = rng.random(batch_size)
        if not stratified:
            return self._find(u * total)
        if self._strata.size != batch_size:
            self._strata = np.arange(batch_size)
        # In [0, total] up to rounding at the top, which the guard handles.
        return self._find((self._strata + u) * (total / batch_size), ascending=True)
