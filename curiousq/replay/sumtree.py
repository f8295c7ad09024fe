"""SumTree: priorities in the leaves, sums in the inner nodes, batched queries.

A sum tree stores one non-negative priority per leaf; every inner node holds
the sum of its children, so the root holds the total. To draw leaf ``i`` with
probability ``p_i / total``, draw ``q`` uniformly in ``[0, total)`` and walk
down from the root: at each node go to the first child whose running (prefix)
sum exceeds ``q``, and subtract the mass of the children to its left. A walk
costs one step per level instead of the ``O(capacity)`` cumulative sum that
``numpy.random.Generator.choice(p=...)`` computes on every call.

Shape of the tree, and why it is wide
-------------------------------------
The textbook tree is binary. In NumPy every level of a batched descent costs
about the same handful of array operations (gather the children's values, a
``cumsum``, a comparison), whether a node has 2 children or 32, so the time
goes with the number of levels: a wide tree is much faster. Here

- every inner node below the root has ``fanout`` children (32 by default), and
- the root may have up to ``root_width`` children (4096 by default). Every
  query visits the root, so its children are found with one
  ``numpy.searchsorted`` on one prefix-sum array, with no gather at all; the
  price is one running sum over the root's children after each update,
  which is cheap next to another level.

A capacity of one million then needs 2 levels below the root (31,250 leaf
rows, 977 root children) instead of 20 for a binary tree, and a capacity up
to ``root_width`` needs none: the root's children are the leaves.
``benchmarks/bench_replay.py`` measures fan-outs 2 to 64 and root widths.

Storage: ``_levels[0]`` is the root's children, shape ``(R,)``. For
``d >= 1``, ``_levels[d]`` has shape ``(nodes at depth d, fanout)``: row
``j`` holds the values of the children of node ``j`` at depth ``d``, and
flattening it gives the values of the nodes at depth ``d + 1``. The leaves
are the flattened last level (leaves past ``capacity`` are padding, always 0).
The root's prefix sums are kept with a leading 0, ``[0, p_0, p_0 + p_1, ...]``,
so that the mass left of child ``c`` is entry ``c`` for every ``c``.

Sampling: :meth:`SumTree.sample` draws a batch the way prioritized replay
does (stratified), building its queries itself, so they need no checks;
:meth:`SumTree.find` descends for queries of your own and checks them.

Speed on small arrays
---------------------
A call into NumPy costs about a microsecond whatever it computes on 64
values, so the code counts calls: the running sums are ``np.add.accumulate``
and the row sums ``np.add.reduce``, the ufuncs that ``np.cumsum`` and
``np.sum`` call after a few microseconds of dispatch (same results, bit for
bit).

Floating point: recompute *and* guard
-------------------------------------
- Recompute: an update never pushes a difference ``new - old`` up the tree,
  which is the usual source of drift over millions of updates. Each inner
  node on an updated path is recomputed as the sum of its current children,
  so every node is a fixed function of the current leaves whatever the
  history, and a subtree of zero leaves sums to exactly zero.
- Guard: the ``cumsum`` of a row in the descent need not equal, to the last
  bit, the parent's stored sum (a different summation order), and a query
  may equal the total. When ``q`` is not below the last prefix sum of a row,
  the descent takes the *last child of positive value* instead of running off
  the end. A child is only ever entered when its value is positive, so the
  descent never returns a leaf of priority 0, a padding leaf, or (in a replay
  buffer, whose empty slots have priority 0) a slot not yet filled.
"""

from __future__ import annotations

import numpy as np

from curiousq.validate import check_nbytes, index_array

DEFAULT_FANOUT = 32
"""Children of every inner node below the root (see ``benchmarks/bench_replay.py``)."""

DEFAULT_ROOT_WIDTH = 4096
"""Most children the root may have before another level is added."""


_INTEGER = (int, np.integer)
_BOOL = (bool, np.bool_)


def _check_int(value: object, name: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, _INTEGER):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return int(value)


def as_indices(indices: object, name: str, high: int) -> np.ndarray:
    """Validate integer indices in ``[0, high)``; return them as a 1-D int64 array.

    A scalar becomes an array of one element; an empty list is allowed.

    Raises
    ------
    TypeError
        The values are not integers (bools are refused too).
    ValueError
        Not 1-D, or a value outside ``[0, high)``.
    """
    return index_array(indices, name, high)


def _last_write_wins(idx: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Drop repeated indices, keeping each one's last value.

    NumPy does not promise which value lands when ``a[idx] = v`` repeats an
    index; the result must be the same on every machine.
    """
    if idx.size < 2:
        return idx, values
    order = np.argsort(idx, kind="stable")
    sorted_idx = idx[order]
    last = np.ones(idx.size, dtype=bool)
    last[:-1] = sorted_idx[1:] != sorted_idx[:-1]
    keep = order[last]
    return idx[keep], values[keep]


class SumTree:
    """A sum tree over ``capacity`` non-negative priorities, with batched queries.

    Parameters
    ----------
    capacity : int
        Number of leaves, ``>= 1``. Every leaf starts at priority 0.
    fanout : int, default 32
        Children of every inner node below the root, ``>= 2``. With
        ``fanout=2, root_width=2`` this is the textbook binary tree.
    root_width : int, default 4096
        Most children the root may have, ``>= 2``. Levels of ``fanout``
        children are added until the root has at most this many.
    track_min : bool, default False
        Also keep a min-tree so that :attr:`min` (the smallest *positive*
        priority) is cheap; prioritized replay needs it to normalise
        importance weights over the whole buffer.

    Notes
    -----
    Shapes: :meth:`update` takes ``indices`` (B,) int and ``values`` (B,)
    float; :meth:`find` takes prefix sums (B,) and returns leaf indices (B,)
    int64. Priorities are float64 whatever the replay buffer's dtype, so that
    sums over a million leaves keep their precision.

    Examples
    --------
    >>> tree = SumTree(5, fanout=2, root_width=2)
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
        self.capacity = _check_int(capacity, "capacity", 1)
        self.fanout = _check_int(fanout, "fanout", 2)
        self.root_width = _check_int(root_width, "root_width", 2)
        if not isinstance(track_min, _BOOL):
            raise TypeError(f"track_min must be a bool, got {track_min!r}")
        self.track_min = bool(track_min)
        # Leaves padded to whole rows (at most fanout - 1 more), the inner levels (a
        # fraction 1 / (fanout - 1) more), float64, twice with the min-tree.
        leaves = self.capacity + self.fanout
        check_nbytes(
            8 * (1 + self.track_min) * (leaves + leaves // (self.fanout - 1) + self.root_width),
            f"SumTree(capacity={self.capacity})",
        )

        # Group nodes into rows of `fanout` until few enough remain for the root:
        # counts = [leaves, their parents, ..., the root's children].
        counts = [self.capacity]
        while counts[-1] > self.root_width:
            counts.append(-(-counts[-1] // self.fanout))
        self.depth = len(counts) - 1  # levels below the root
        # Level d >= 1 has one row per node at depth d (the root's children are depth 1).
        shapes = [(counts[-1],)] + [(n, self.fanout) for n in reversed(counts[1:])]
        self._levels = [np.zeros(shape) for shape in shapes]
        # Min-tree of the same shape; +inf means "no positive leaf below".
        self._mins = [np.full(shape, np.inf) for shape in shapes] if self.track_min else []
        # Flat views of every level (the same memory), for writes by node index.
        self._flat_levels = [level.reshape(-1) for level in self._levels]
        self._flat_mins = [level.reshape(-1) for level in self._mins]
        # 0 then the prefix sums of the root's children, shape (R + 1,),
        # recomputed in place when an update has made it stale. The leading 0
        # is the mass left of child 0.
        self._root_prefix = np.zeros(self._levels[0].size + 1)
        self._root_prefix_stale = False
        self._strata = np.arange(0)  # 0, 1, ..., B - 1 for stratified sampling, cached
        self._before_row = np.arange(0)  # see _find

    # ------------------------------------------------------------------ reads
    def _prefix(self) -> np.ndarray:
        """``[0, p_0, p_0 + p_1, ...]`` over the root's children, shape (R + 1,)."""
        if self._root_prefix_stale:
            # add.accumulate is cumsum without np.cumsum's dispatch (a few µs a call).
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
            raise AttributeError("SumTree.min needs track_min=True")
        return float(self._mins[0].min())

    @property
    def leaves(self) -> np.ndarray:
        """Read-only view of the priorities, shape (capacity,) float64."""
        view = self._flat_levels[-1][: self.capacity]
        view.flags.writeable = False
        return view

    def get(self, indices: object) -> np.ndarray:
        """Priorities of the given leaves, shape (B,) float64."""
        return self._flat_levels[-1][as_indices(indices, "indices", self.capacity)]

    # ----------------------------------------------------------------- writes
    def update(self, indices: object, values: object) -> None:
        """Set ``leaf[indices[b]] = values[b]`` and recompute every sum above them.

        Parameters
        ----------
        indices : array_like of int, shape (B,)
            Leaves in ``[0, capacity)``. If an index repeats, its last value wins.
        values : array_like of float, shape (B,)
            New priorities, finite and ``>= 0`` (0 empties a leaf).

        Raises
        ------
        TypeError, ValueError
            Indices not integers or out of range; values NaN, infinite,
            negative or not of the shape of ``indices``. The tree is unchanged.

        Examples
        --------
        >>> tree = SumTree(3)
        >>> tree.update([0, 2, 0], [5.0, 1.0, 2.0])  # the last 0 wins
        >>> tree.leaves.tolist(), tree.total
        ([2.0, 0.0, 1.0], 3.0)
        """
        idx = as_indices(indices, "indices", self.capacity)
        try:
            vals = np.asarray(values, dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError(f"values must be an array of floats, got {values!r}") from None
        if vals.ndim == 0 and np.ndim(indices) == 0:
            vals = vals.reshape(1)
        if vals.shape != idx.shape:
            raise ValueError(f"values must have the shape of indices {idx.shape}, got {vals.shape}")
        if not np.all(np.isfinite(vals)):
            raise ValueError("values (priorities) must be finite, got NaN or inf")
        if not np.all(vals >= 0):
            raise ValueError(f"values (priorities) must be >= 0, got {vals.min()}")
        vals = vals + 0.0  # store -0.0 as 0.0
        self._update(idx, vals)

    def _update(self, idx: np.ndarray, vals: np.ndarray) -> None:
        """:meth:`update` without the checks: idx int64 in range, vals finite >= 0."""
        leaves = self._flat_levels[-1]
        leaves[idx] = vals
        # NumPy does not say which value lands when an index repeats; if a
        # repeated index got different values, write them again, last one wins.
        if idx.size > 1 and (leaves.take(idx) != vals).any():
            idx, vals = _last_write_wins(idx, vals)
            leaves[idx] = vals
        self._propagate(self._levels, self._flat_levels, idx, np.add.reduce)  # np.sum's ufunc
        if self.track_min:
            self._flat_mins[-1][idx] = np.where(vals > 0, vals, np.inf)
            self._propagate(self._mins, self._flat_mins, idx, np.minimum.reduce)
        self._root_prefix_stale = True

    def _propagate(
        self, levels: list[np.ndarray], flats: list[np.ndarray], idx: np.ndarray, op
    ) -> None:
        """Recompute the ancestors of the leaves ``idx`` (already written) with ``op``.

        ``flats`` are flat views of ``levels``.
        """
        node = idx
        for d in range(self.depth, 0, -1):
            node = node // self.fanout  # the parents (rows of level d) that changed
            # Recompute each parent from all its children: no running deltas.
            # A repeated parent gathers the same row, so it gets the same value.
            flats[d - 1][node] = op(levels[d].take(node, axis=0), axis=1)

    # ---------------------------------------------------------------- queries
    def find(self, prefix_sums: object) -> np.ndarray:
        """For each ``q``, the leaf ``i`` with ``sum(leaf[:i]) <= q < sum(leaf[:i+1])``.

        Parameters
        ----------
        prefix_sums : array_like of float, shape (B,)
            Queries in ``[0, total]``. ``q = total`` is allowed and gives the
            last leaf of positive priority.

        Returns
        -------
        ndarray of int64, shape (B,)
            Leaf indices; each leaf has positive priority and is ``< capacity``.

        Raises
        ------
        ValueError
            The tree is empty (total 0), or a query is NaN, negative or above
            the total.
        """
        q = np.asarray(prefix_sums, dtype=np.float64)
        if q.ndim == 0:
            q = q.reshape(1)
        if q.ndim != 1:
            raise ValueError(f"prefix_sums must be 1-D, got shape {q.shape}")
        total = self.total
        if total <= 0.0:
            raise ValueError("cannot query an empty SumTree (every priority is 0)")
        if q.size and not (q.min() >= 0.0 and q.max() <= total):  # NaN fails too
            raise ValueError(f"prefix_sums must lie in [0, total = {total!r}]")
        return self._find(q)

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
            # First child whose prefix sum exceeds q; its value is > 0
            # because prefix[c] > q >= prefix[c - 1].
            child = above.argmax(axis=1)
            if not above[:, -1].all():  # guard: q reached the row's sum (rounding, or q = total)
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

        Stratified (the default, as prioritized replay samples): the total is
        cut into ``B`` equal segments and segment ``b`` gets one query
        ``q_b = (b + U_b) * total / B`` with ``U_b ~ U[0, 1)``; a batch then
        covers the whole distribution. Each draw, taken from a random segment,
        still has probability ``p_i / total``, but the draws of one batch are
        not independent. ``stratified=False`` draws ``q_b = U_b * total``:
        independent draws, like ``Generator.choice(p=...)``.

        Parameters
        ----------
        batch_size : int
            ``B >= 1``. Leaves can repeat (sampling is with replacement).
        rng : numpy.random.Generator
            Source of the ``B`` uniforms.
        stratified : bool, default True
            One query per equal segment of the total (``False``: ``B``
            independent queries over the whole total).

        Returns
        -------
        ndarray of int64, shape (B,)
            Leaves of positive priority, ``< capacity``; non-decreasing when
            stratified.

        Raises
        ------
        TypeError, ValueError
            ``batch_size`` not an integer ``>= 1``, ``rng`` not a Generator,
            or the tree is empty (total 0).

        Examples
        --------
        >>> tree = SumTree(4)
        >>> tree.update([0, 1, 2, 3], [0.0, 1.0, 0.0, 3.0])
        >>> tree.sample(4, np.random.default_rng(0)).tolist()
        [1, 3, 3, 3]
        """
        batch_size = _check_int(batch_size, "batch_size", 1)
        if batch_size > 2**16:  # the queries, the strata and the leaves found
            check_nbytes(24 * batch_size, f"a sample of batch_size={batch_size}")
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        if not isinstance(stratified, _BOOL):
            raise TypeError(f"stratified must be a bool, got {stratified!r}")
        total = self._prefix()[-1]
        if total <= 0.0:
            raise ValueError("cannot sample from an empty SumTree (every priority is 0)")
        u = rng.random(batch_size)
        if not stratified:
            return self._find(u * total)
        if self._strata.size != batch_size:
            self._strata = np.arange(batch_size)
        # The queries need no checks: each lies in [0, total], up to rounding
        # at the top, which the descent's guard handles.
        return self._find((self._strata + u) * (total / batch_size), ascending=True)
