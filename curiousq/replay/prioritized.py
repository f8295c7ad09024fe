r"""Prioritized experience replay, proportional variant (Schaul et al. 2016).

The paper adds prioritized replay to its Double DQN so that transitions with
a large TD error, the ones the network predicts worst, are replayed more
often. The paper gives no formulas for it; curiousq follows Schaul et al.,
"Prioritized Experience Replay", ICLR 2016, section 3.3-3.4:

$$p_i = (|\delta_i| + \epsilon)^\alpha, \qquad
  P(i) = \frac{p_i}{\sum_k p_k}, \qquad
  w_i = \frac{(N \, P(i))^{-\beta}}{\max_j w_j}.$$

- ``alpha`` (0.6) sets how much prioritisation is used: 0 is uniform
  replay. The priority is stored already raised to ``alpha``.
- A new transition enters with the largest priority given so far (1 before
  the first update), so each one is replayed at least once soon.
- Stratified sampling: the total priority is cut into ``B`` equal segments
  and one prefix sum is drawn uniformly in each, so a batch covers the whole
  distribution (Schaul et al., appendix B.2.1).
- Importance-sampling weights undo the bias of non-uniform replay; ``beta``
  is annealed linearly from ``beta_start`` (0.4) to 1 over ``beta_steps``
  calls of ``sample``: at ``beta = 1`` the correction is exact.

Normalising the weights (``normalize``): ``"batch"`` (default, as
Dopamine) divides by the largest weight in the batch; ``"buffer"`` (as
OpenAI Baselines) by the largest weight possible in the buffer,
``(N P_min)^-beta``, with ``P_min`` kept by a min-tree; ``"none"`` returns
the raw ``(N P(i))^-beta``. ``docs/guide/replay.md`` compares them.

Sum tree: :class:`~curiousq.replay.wide_sumtree.WideSumTree`, not the binary
:class:`~curiousq.replay.SumTree`. Both find the same slots, but they add the
priorities in another order, so the total (hence ``P(i)`` and the weights)
can differ in the last bit, and every stored result was made with the wide
tree; it is also several times faster at large capacities.

Return convention: :meth:`PrioritizedReplay.sample` returns
``(batch, indices, weights)``; feed the batch's TD errors back with
``update_priorities(indices, td_errors)`` (checked), or
``update_priorities_unchecked`` from a learning step whose TD errors are known
to be finite. ``ReplayBuffer.sample`` returns the batch alone.
"""

from __future__ import annotations

import math

import numpy as np

from curiousq.replay.buffer import Batch, ReplayBuffer, check_batch_size
from curiousq.replay.wide_sumtree import DEFAULT_FANOUT, DEFAULT_ROOT_WIDTH, WideSumTree
from curiousq.validate import finite_number, float_array, index_array, one_of, positive_int

NORMALIZE = ("batch", "buffer", "none")


def _unit(value: object, name: str) -> float:
    return finite_number(value, name, low=0.0, high=1.0)


def _positive(value: object, name: str) -> float:
    return finite_number(value, name, low=0.0, low_open=True)


def _priority(td_errors: np.ndarray, alpha: float, eps: float) -> np.ndarray:
    """``(|delta| + eps) ** alpha``: the one place the priority is computed."""
    return (np.abs(td_errors) + eps) ** alpha


def priority(td_errors: object, alpha: float = 0.6, eps: float = 1e-6) -> np.ndarray:
    """Proportional priority ``p = (|delta| + eps) ** alpha`` (Schaul et al. 2016, eq. 1).

    Parameters
    ----------
    td_errors : array_like of float, shape (B,)
        TD errors ``delta``, finite, of either sign.
    alpha : float in [0, 1], default 0.6
        0 gives every transition priority 1 (uniform replay).
    eps : float > 0, default 1e-6
        Keeps a transition with ``delta = 0`` sampleable.

    Returns
    -------
    ndarray of float64, shape (B,)
        Positive priorities.

    Examples
    --------
    >>> priority([0.0, -1.0, 3.0], alpha=0.5, eps=1.0).tolist()
    [1.0, 1.4142135623730951, 2.0]
    """
    alpha = _unit(alpha, "alpha")
    eps = _positive(eps, "eps")
    return _priority(float_array(td_errors, "td_errors"), alpha, eps)


def importance_weights(
    probabilities: object,
    size: int,
    beta: float,
    normalize: str = "batch",
    min_probability: float | None = None,
) -> np.ndarray:
    """Importance-sampling weights ``w_i = (N P(i))^-beta / max w`` (Schaul et al. 2016).

    Parameters
    ----------
    probabilities : array_like of float, shape (B,)
        ``P(i)`` of the sampled transitions, in ``(0, 1]``.
    size : int
        ``N``, the number of transitions in the buffer.
    beta : float in [0, 1]
        Amount of correction; 1 is exact.
    normalize : {"batch", "buffer", "none"}, default "batch"
        Divide by the largest weight in this batch, by the largest possible
        weight in the buffer (needs ``min_probability``), or not at all (see
        ``docs/guide/replay.md`` for why ``"batch"`` is the default).
    min_probability : float, optional
        Smallest ``P`` in the buffer, for ``normalize="buffer"``.

    Returns
    -------
    ndarray of float64, shape (B,)
        Weights; with ``"buffer"`` or ``"batch"`` all in ``(0, 1]``.

    Examples
    --------
    >>> importance_weights([0.5, 0.25, 0.25], size=3, beta=1.0, normalize="none").tolist()
    [0.6666666666666666, 1.3333333333333333, 1.3333333333333333]
    >>> importance_weights([0.5, 0.25], size=3, beta=1.0, normalize="buffer", min_probability=0.25)
    array([0.5, 1. ])
    """
    beta = _unit(beta, "beta")
    one_of(normalize, "normalize", NORMALIZE)
    size = positive_int(size, "size")
    probs = np.asarray(probabilities, dtype=np.float64)
    if probs.size and not (np.all(probs > 0) and np.all(probs <= 1)):
        raise ValueError("probabilities must lie in (0, 1]")
    if normalize == "buffer":
        if min_probability is None or not 0 < min_probability <= 1:
            raise ValueError(
                f"normalize='buffer' needs min_probability in (0, 1], got {min_probability!r}"
            )
        if probs.size and probs.min() < min_probability:
            raise ValueError("min_probability is larger than a sampled probability")
    return _weights(probs, size, beta, normalize, min_probability)


def _weights(
    probs: np.ndarray, size: int, beta: float, normalize: str, min_probability
) -> np.ndarray:
    w = (size * probs) ** -beta
    if normalize == "batch":
        w /= w.max()
    elif normalize == "buffer":
        w /= (size * min_probability) ** -beta  # the largest weight possible now
    return w


def annealed_beta(step: int, beta_start: float = 0.4, beta_steps: int = 100_000) -> float:
    """``beta`` after ``step`` samples: linear from ``beta_start`` to 1 over ``beta_steps``.

    Examples
    --------
    >>> [annealed_beta(t, 0.4, 10) for t in (0, 5, 10, 20)]
    [0.4, 0.7, 1.0, 1.0]
    """
    return beta_start + (1.0 - beta_start) * min(step / beta_steps, 1.0)


class TreeAdapter:
    """A sum tree of your own (``update``, ``total``, ``find``) as prioritized replay uses one.

    :class:`PrioritizedReplay` calls ``update_unchecked``, ``sample``,
    ``total``, ``leaves`` and ``min`` on its tree; this adapter provides them
    from the three methods a textbook sum tree has. It keeps a copy of the
    priorities it wrote (``leaves``, for ``P(i)`` and ``min``) and draws the
    same stratified queries as :meth:`SumTree.sample <curiousq.replay.SumTree.sample>`,
    ``q_b = (b + U_b) * total / B`` (capped at ``total``), answered by the
    tree's ``find``. A leaf that ``find`` returns outside ``[0, capacity)`` or
    of priority 0 is a ``ValueError`` naming the tree.

    Parameters
    ----------
    tree : object
        With ``update(indices, values)``, a ``total`` (attribute, property or
        method) and ``find(prefix_sums) -> leaves``.
    capacity : int
        The buffer's capacity.
    fanout, root_width : int
        Kept for the buffer's settings only.
    """

    def __init__(self, tree: object, capacity: int, fanout: int, root_width: int) -> None:
        for name in ("update", "find"):
            if not callable(getattr(tree, name, None)):
                raise TypeError(f"tree must have an {name}() method, got {type(tree).__name__}")
        if not hasattr(tree, "total"):
            raise TypeError(f"tree must have a total, got {type(tree).__name__}")
        self.tree = tree
        self.capacity = positive_int(capacity, "capacity")
        self.fanout, self.root_width = fanout, root_width
        self.track_min = False
        self._leaves = np.zeros(self.capacity)

    @property
    def leaves(self) -> np.ndarray:
        """The priorities written so far, shape (capacity,) (read-only view)."""
        view = self._leaves[:]
        view.flags.writeable = False
        return view

    @property
    def total(self) -> float:
        """The tree's own total (an attribute, a property or a method of the tree)."""
        total = self.tree.total
        return float(total() if callable(total) else total)

    @property
    def min(self) -> float:
        """Smallest positive priority written (``inf`` if none)."""
        positive = self._leaves[self._leaves > 0]
        return float(positive.min()) if positive.size else math.inf

    def update_unchecked(self, indices: np.ndarray, values: np.ndarray) -> None:
        """``tree.update(indices, values)``; the copy keeps the last value of a repeated slot."""
        last = indices.size - 1 - np.unique(indices[::-1], return_index=True)[1]
        self._leaves[indices[last]] = values[last]
        self.tree.update(indices, values)

    def sample(self, batch_size: int, rng: np.random.Generator) -> np.ndarray:
        """``batch_size`` stratified queries answered by ``tree.find``, as int64 (B,)."""
        total = self.total
        u = rng.random(batch_size)
        q = np.minimum((np.arange(batch_size) + u) * (total / batch_size), total)
        found = np.asarray(self.tree.find(q))
        if found.shape != (batch_size,) or found.dtype.kind not in "iu":
            raise ValueError(
                f"{type(self.tree).__name__}.find returned {found.dtype} of shape "
                f"{found.shape}, expected {batch_size} integer leaves"
            )
        idx = found.astype(np.int64)
        bad = (idx < 0) | (idx >= self.capacity)
        if not bad.any():
            bad = self._leaves[idx] <= 0
        if bad.any():
            b = int(np.argmax(bad))
            raise ValueError(
                f"{type(self.tree).__name__}.find({q[b]!r}) returned leaf {idx[b]}, "
                "which is outside the buffer or has priority 0"
            )
        return idx


class PrioritizedReplay:
    """Proportional prioritized replay over a :class:`ReplayBuffer` and a :class:`WideSumTree`.

    Parameters
    ----------
    capacity : int
        Most transitions kept (the paper: 2000).
    obs_shape : int or tuple of int
        Shape of one observation.
    alpha : float in [0, 1], default 0.6
        Priority exponent; 0 gives uniform replay.
    beta_start : float in [0, 1], default 0.4
        Importance-sampling exponent at the first ``sample``.
    beta_steps : int, default 100_000
        Number of ``sample`` calls over which ``beta`` rises linearly to 1.
    eps : float > 0, default 1e-6
        Added to ``|delta|`` so that no priority is zero.
    normalize : {"batch", "buffer", "none"}, default "batch"
        How the weights are normalised (see the module docstring).
    fanout, root_width : int
        Shape of the sum tree (see :class:`WideSumTree`).
    dtype : float32 or float64, default float64
        Storage type of observations and rewards, and type of the weights.
    seed : int, optional; rng : numpy.random.Generator, optional
        One generator serves storage and sampling.
    tree : sum tree, optional
        Your own sum tree instead of the default :class:`WideSumTree` (the
        seam of notebook 05's sum-tree exercise): any object with
        ``update(indices, values)``, ``total`` and ``find(prefix_sums)`` over
        at least ``capacity`` leaves, all 0 at the start, e.g.
        :class:`~curiousq.replay.SumTree`. It is wrapped in a
        :class:`TreeAdapter` (``fanout`` and ``root_width`` are then unused,
        and :meth:`load_state_dict` is refused). Default ``None``: the wide
        tree, bit for bit as before.

    Attributes
    ----------
    buffer : ReplayBuffer
        Owns the transitions.
    tree : WideSumTree
        Priorities ``p_i = (|delta_i| + eps)^alpha``; empty slots have 0.
    max_priority : float
        Largest priority given so far (1.0 before any update); new
        transitions enter with it.
    step : int
        Number of ``sample`` calls so far; drives ``beta``.

    Examples
    --------
    >>> per = PrioritizedReplay(100, obs_shape=3, beta_steps=1000, seed=0)
    >>> for t in range(10):
    ...     _ = per.add([t, 0, 0], action=0, reward=0.0, next_obs=[t + 1, 0, 0], terminated=False)
    >>> batch, indices, weights = per.sample(4)
    >>> batch.obs.shape, indices.shape, weights.shape
    ((4, 3), (4,), (4,))
    >>> per.update_priorities(indices, td_errors=[0.5, -2.0, 0.0, 1.0])
    """

    def __init__(
        self,
        capacity: int,
        obs_shape: int | tuple[int, ...],
        *,
        alpha: float = 0.6,
        beta_start: float = 0.4,
        beta_steps: int = 100_000,
        eps: float = 1e-6,
        normalize: str = "batch",
        fanout: int = DEFAULT_FANOUT,
        root_width: int = DEFAULT_ROOT_WIDTH,
        dtype: type | np.dtype = np.float64,
        seed: int | None = None,
        rng: np.random.Generator | None = None,
        tree: object | None = None,
    ):
        self.alpha = _unit(alpha, "alpha")
        self.beta_start = _unit(beta_start, "beta_start")
        self.beta_steps = positive_int(beta_steps, "beta_steps")
        self.eps = _positive(eps, "eps")
        self.normalize = one_of(normalize, "normalize", NORMALIZE)
        self.buffer = ReplayBuffer(capacity, obs_shape, dtype=dtype, seed=seed, rng=rng)
        if tree is None:
            self.tree = WideSumTree(
                self.buffer.capacity, fanout, root_width, track_min=normalize == "buffer"
            )
        else:
            self.tree = TreeAdapter(tree, self.buffer.capacity, fanout, root_width)
        self.max_priority = 1.0
        self.step = 0

    # ------------------------------------------------------------ properties
    def __len__(self) -> int:
        return len(self.buffer)

    @property
    def capacity(self) -> int:
        return self.buffer.capacity

    @property
    def rng(self) -> np.random.Generator:
        return self.buffer.rng

    @property
    def beta(self) -> float:
        """The ``beta`` the next :meth:`sample` will use."""
        return annealed_beta(self.step, self.beta_start, self.beta_steps)

    def __repr__(self) -> str:
        return (
            f"PrioritizedReplay(capacity={self.capacity}, len={len(self)}, alpha={self.alpha}, "
            f"beta={self.beta:.3f}, normalize={self.normalize!r})"
        )

    def probabilities(self) -> np.ndarray:
        """``P(i) = p_i / sum p`` of the stored transitions, shape (len,) float64."""
        p = np.array(self.tree.leaves[: len(self)])
        return p / self.tree.total if p.size else p

    # ---------------------------------------------------------------- adding
    def add(self, obs, action, reward, next_obs, terminated) -> int:
        """Store one transition with priority :attr:`max_priority`; return its slot.

        Same arguments and errors as :meth:`ReplayBuffer.add`.
        """
        i = self.buffer.add(obs, action, reward, next_obs, terminated)
        self.tree.update_unchecked(np.array([i]), np.array([self.max_priority]))
        return i

    def add_unchecked(self, obs, action, reward, next_obs, terminated) -> int:
        """:meth:`add` without its checks (see :meth:`ReplayBuffer.add_unchecked`)."""
        i = self.buffer.add_unchecked(obs, action, reward, next_obs, terminated)
        self.tree.update_unchecked(np.array([i]), np.array([self.max_priority]))
        return i

    def add_batch(self, obs, action, reward, next_obs, terminated) -> np.ndarray:
        """Store ``n`` transitions with priority :attr:`max_priority`; return their slots.

        Same arguments and errors as :meth:`ReplayBuffer.add_batch`.
        """
        slots = self.buffer.add_batch(obs, action, reward, next_obs, terminated)
        self.tree.update_unchecked(slots, np.full(slots.shape, self.max_priority))
        return slots

    # -------------------------------------------------------------- sampling
    def sample(
        self, batch_size: int, rng: np.random.Generator | None = None
    ) -> tuple[Batch, np.ndarray, np.ndarray]:
        """Draw a stratified prioritized batch and its importance weights.

        Segment ``b`` of ``B`` equal segments of the total priority gets one
        query ``q_b = (b + U_b) * total / B``, ``U_b ~ U[0, 1)``, and the sum
        tree returns the slot whose prefix-sum interval contains it. Then
        :attr:`step` advances by one (annealing ``beta``).

        Parameters
        ----------
        batch_size : int
            ``B >= 1``. Slots can repeat (sampling is with replacement).
        rng : numpy.random.Generator, optional
            Used instead of the buffer's own generator.

        Returns
        -------
        batch : Batch
        indices : ndarray of int64, shape (B,)
            Slots drawn, in non-decreasing order; pass them to
            :meth:`update_priorities`.
        weights : ndarray, shape (B,), of the buffer's dtype
            Importance-sampling weights, to multiply the per-sample loss.

        Raises
        ------
        ValueError
            The buffer is empty.
        """
        # a gathered transition, its slot, probability, weight and query
        batch_size = check_batch_size(batch_size, self.buffer.transition_bytes + 32)
        n = len(self)
        if n == 0:
            raise ValueError("cannot sample from an empty PrioritizedReplay")
        rng = self.buffer.rng if rng is None else rng
        idx = self.tree.sample(batch_size, rng)  # stratified
        total = self.tree.total
        probs = self.tree.leaves[idx] / total
        min_prob = self.tree.min / total if self.normalize == "buffer" else None
        weights = _weights(probs, n, self.beta, self.normalize, min_prob)
        self.step += 1
        return self.buffer.gather(idx), idx, weights.astype(self.buffer.dtype, copy=False)

    def update_priorities(self, indices: object, td_errors: object) -> None:
        """Set ``p_i = (|delta_i| + eps) ** alpha`` for the given slots.

        Parameters
        ----------
        indices : array_like of int, shape (B,)
            Filled slots, usually those :meth:`sample` returned. If a slot
            repeats, its last TD error wins.
        td_errors : array_like of float, shape (B,)
            Finite TD errors of those transitions (either sign).

        Raises
        ------
        TypeError, ValueError
            Indices outside ``[0, len(self))`` or not integers; TD errors NaN,
            infinite or of another shape. Nothing is changed.

        Notes
        -----
        If new transitions overwrote a slot between ``sample`` and this call,
        the new transition gets the old one's priority; with ``capacity`` much
        larger than the number of adds per update this is rare and harmless.
        """
        idx = index_array(indices, "indices", len(self))
        if np.ndim(td_errors) == 0 and idx.shape == (1,):
            td_errors = [td_errors]
        td = float_array(td_errors, "td_errors")
        if td.shape != idx.shape:
            raise ValueError(
                f"td_errors must have the shape of indices {idx.shape}, got {td.shape}"
            )
        self.update_priorities_unchecked(idx, td)

    def update_priorities_unchecked(self, indices: np.ndarray, td_errors: np.ndarray) -> None:
        """:meth:`update_priorities` without its checks, for a learner's inner loop.

        ``indices`` must be the int64 array :meth:`sample` returned (filled
        slots) and ``td_errors`` a finite float array of its shape, as a
        learning step that checked its loss has. Nothing is checked: other
        input corrupts the priorities silently. Same result, bit for bit, as
        :meth:`update_priorities` on the same input.
        """
        p = _priority(td_errors, self.alpha, self.eps)
        self.tree.update_unchecked(indices, p)
        if p.size:
            self.max_priority = max(self.max_priority, float(p.max()))

    # ----------------------------------------------------------- checkpoints
    def state_dict(self) -> dict[str, np.ndarray]:
        """The buffer's :meth:`ReplayBuffer.state_dict` plus priorities and settings.

        Extra keys: ``priorities`` (len,), ``max_priority``, ``step``, and the
        settings ``alpha``, ``beta_start``, ``beta_steps``, ``eps``,
        ``normalize``, ``fanout``, ``root_width`` (checked on load). Plain
        arrays only: ``np.savez`` / ``np.load(allow_pickle=False)`` round-trip it.
        """
        state = self.buffer.state_dict()
        state.update(
            priorities=np.array(self.tree.leaves[: len(self)]),
            max_priority=np.array(self.max_priority),
            step=np.array(self.step, dtype=np.int64),
            **self._settings(),
        )
        return state

    def _settings(self) -> dict[str, np.ndarray]:
        return {
            "alpha": np.array(self.alpha),
            "beta_start": np.array(self.beta_start),
            "beta_steps": np.array(self.beta_steps, dtype=np.int64),
            "eps": np.array(self.eps),
            "normalize": np.array(self.normalize),
            "fanout": np.array(self.tree.fanout, dtype=np.int64),
            "root_width": np.array(self.tree.root_width, dtype=np.int64),
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore a :meth:`state_dict`; the settings must match this object's.

        Raises
        ------
        ValueError
            A key is missing, a setting differs, or the priorities do not fit;
            nothing is changed.
        TypeError
            The buffer was built with your own ``tree`` (it cannot be rebuilt).
        """
        if isinstance(self.tree, TreeAdapter):
            raise TypeError("load_state_dict needs the default tree (this buffer has tree=...)")
        for key, mine in self._settings().items():
            if key not in state:
                raise ValueError(f"state is missing key {key!r}")
            if np.asarray(state[key]).tolist() != mine.tolist():
                raise ValueError(
                    f"state has {key}={np.asarray(state[key]).tolist()!r}, "
                    f"this buffer has {mine.tolist()!r}"
                )
        for key in ("priorities", "max_priority", "step", "size"):
            if key not in state:
                raise ValueError(f"state is missing key {key!r}")
        size = int(state["size"])
        prios = np.asarray(state["priorities"])
        if prios.shape != (size,) or prios.dtype != np.float64:
            raise ValueError(f"state['priorities'] must be float64 of shape ({size},)")
        if not (np.all(np.isfinite(prios)) and np.all(prios > 0)):
            raise ValueError("state['priorities'] must be finite and > 0")
        max_priority, step = float(state["max_priority"]), int(state["step"])
        if not (math.isfinite(max_priority) and max_priority > 0) or step < 0:
            raise ValueError(f"state has max_priority={max_priority}, step={step}")
        tree = WideSumTree(
            self.capacity, self.tree.fanout, self.tree.root_width, self.tree.track_min
        )
        tree.update(np.arange(size), prios)
        self.buffer.load_state_dict(state)  # validates the rest, then writes
        self.tree, self.max_priority, self.step = tree, max_priority, step
