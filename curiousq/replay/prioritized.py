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

Normalising the weights (``normalize``)
---------------------------------------
``"batch"`` (default): divide by the largest weight in the batch, as Dopamine
does. Every batch then has one weight of exactly 1; the weights only scale
updates down, by an amount that does not depend on transitions outside the
batch, and it costs nothing extra. The price: the normalising factor
depends on the batch drawn, so at ``beta = 1`` the correction is exact only
up to a factor that varies from batch to batch.

``"buffer"``: divide by the largest weight any stored transition could get,
``(N P_min)^-beta``, with ``P_min`` the smallest probability in the buffer
(kept by a min-tree), as OpenAI Baselines does. Each weight is then a fixed
function of its own priority, so at ``beta = 1`` the expected weighted
gradient is the uniform-replay gradient times one constant: the exact
correction. The price: a single transition learned perfectly (``delta = 0``,
so ``p = eps^alpha``) makes ``P_min`` tiny and shrinks every weight. On the
Blind-Cliffwalk chains of ``notebooks/05_prioritized_replay.ipynb``, where
terminal transitions are learned exactly, buffer normalisation with
``eps = 1e-6`` needed 2 to 20 times more updates than batch normalisation,
and more than uniform replay on the shortest chains; ``eps = 1e-2`` helped on
short chains only. That measurement decided the default.

``"none"``: the raw ``(N P(i))^-beta``, whose expectation under ``P`` is 1 at
``beta = 1``.

Return convention: :meth:`PrioritizedReplay.sample` returns
``(batch, indices, weights)``; feed the batch's TD errors back with
``update_priorities(indices, td_errors)``. ``ReplayBuffer.sample`` returns
the batch alone.
"""

from __future__ import annotations

import math

import numpy as np

from curiousq.replay.buffer import Batch, ReplayBuffer, check_batch_size
from curiousq.replay.sumtree import DEFAULT_FANOUT, DEFAULT_ROOT_WIDTH, SumTree, as_indices

NORMALIZE = ("batch", "buffer", "none")


def _check_unit(value: object, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise TypeError(f"{name} must be a real number in [0, 1], got {value!r}")
    if not 0.0 <= value <= 1.0:  # also False for NaN
        raise ValueError(f"{name} must lie in [0, 1], got {value}")
    return float(value)


def _check_eps(eps: object) -> float:
    if isinstance(eps, bool) or not isinstance(eps, int | float | np.integer | np.floating):
        raise TypeError(f"eps must be a positive real number, got {eps!r}")
    if not (math.isfinite(eps) and eps > 0):
        raise ValueError(f"eps must be finite and > 0, got {eps}")
    return float(eps)


def _as_td_errors(td_errors: object, shape: tuple[int, ...]) -> np.ndarray:
    try:
        td = np.asarray(td_errors, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"td_errors must be an array of floats, got {td_errors!r}") from None
    if td.ndim == 0 and shape == (1,):
        td = td.reshape(1)
    if td.shape != shape:
        raise ValueError(f"td_errors must have the shape of indices {shape}, got {td.shape}")
    if not np.all(np.isfinite(td)):
        raise ValueError("td_errors must be finite, got NaN or inf")
    return td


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
    alpha = _check_unit(alpha, "alpha")
    eps = _check_eps(eps)
    td = _as_td_errors(td_errors, np.shape(td_errors))
    return (np.abs(td) + eps) ** alpha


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
        the module docstring for why ``"batch"`` is the default).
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
    beta = _check_unit(beta, "beta")
    if normalize not in NORMALIZE:
        raise ValueError(f"normalize must be one of {NORMALIZE}, got {normalize!r}")
    if isinstance(size, bool) or not isinstance(size, int | np.integer) or size < 1:
        raise ValueError(f"size must be a positive integer, got {size!r}")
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
    return _weights(probs, int(size), beta, normalize, min_probability)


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


class PrioritizedReplay:
    """Proportional prioritized replay over a :class:`ReplayBuffer` and a :class:`SumTree`.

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
        Shape of the sum tree (see :class:`SumTree`).
    dtype : float32 or float64, default float64
        Storage type of observations and rewards, and type of the weights.
    seed : int, optional; rng : numpy.random.Generator, optional
        One generator serves storage and sampling.

    Attributes
    ----------
    buffer : ReplayBuffer
        Owns the transitions.
    tree : SumTree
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
    ):
        self.alpha = _check_unit(alpha, "alpha")
        self.beta_start = _check_unit(beta_start, "beta_start")
        if isinstance(beta_steps, bool) or not isinstance(beta_steps, int | np.integer):
            raise TypeError(f"beta_steps must be an integer, got {beta_steps!r}")
        if beta_steps < 1:
            raise ValueError(f"beta_steps must be >= 1, got {beta_steps}")
        self.beta_steps = int(beta_steps)
        self.eps = _check_eps(eps)
        if normalize not in NORMALIZE:
            raise ValueError(f"normalize must be one of {NORMALIZE}, got {normalize!r}")
        self.normalize = normalize
        self.buffer = ReplayBuffer(capacity, obs_shape, dtype=dtype, seed=seed, rng=rng)
        self.tree = SumTree(
            self.buffer.capacity, fanout, root_width, track_min=normalize == "buffer"
        )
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
        self.tree._update(np.array([i]), np.array([self.max_priority]))
        return i

    def add_batch(self, obs, action, reward, next_obs, terminated) -> np.ndarray:
        """Store ``n`` transitions with priority :attr:`max_priority`; return their slots.

        Same arguments and errors as :meth:`ReplayBuffer.add_batch`.
        """
        slots = self.buffer.add_batch(obs, action, reward, next_obs, terminated)
        self.tree._update(slots, np.full(slots.shape, self.max_priority))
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
        return self.buffer._gather(idx), idx, weights.astype(self.buffer.dtype, copy=False)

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
        idx = as_indices(indices, "indices", len(self))
        self._update_priorities(idx, _as_td_errors(td_errors, idx.shape))

    def _update_priorities(self, idx: np.ndarray, td_errors: np.ndarray) -> None:
        """:meth:`update_priorities` of checked slots (int64) and finite TD errors."""
        p = (np.abs(td_errors) + self.eps) ** self.alpha
        self.tree._update(idx, p)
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
        """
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
        tree = SumTree(self.capacity, self.tree.fanout, self.tree.root_width, self.tree.track_min)
        tree._update(np.arange(size), prios)
        self.buffer.load_state_dict(state)  # validates the rest, then writes
        self.tree, self.max_priority, self.step = tree, max_priority, step
