"""ReplayBuffer: a ring buffer of transitions over preallocated arrays.

Experience replay (Lin 1992; Mnih et al. 2015) stores the transitions
``(s, a, r, s', terminated)`` the agent has seen and trains on random batches
of them, which breaks the correlation between consecutive updates. This is
the "memory" of the paper's Double DQN (Table 1: ``MEMORY_CAPACITY = 2000``,
``BATCH_SIZE = 64``).

Conventions
-----------
- Five preallocated arrays of length ``capacity``: ``obs`` and ``next_obs``
  ``(capacity, *obs_shape)`` of ``dtype`` (float64 by default, float32 as an
  option), ``action`` int64, ``reward`` of ``dtype``, ``terminated`` bool.
- ``terminated`` means the episode ended in a terminal state (goal reached,
  or a collision when collisions end the episode), so the target is ``r``
  alone. A time-limit *truncation* is not termination: store
  ``terminated=False`` for it, so that the target still bootstraps from
  ``s'``.
- Ring buffer: slot ``pointer`` is written next; when the buffer is full the
  oldest transition is overwritten. ``len(buffer)`` is the number of filled
  slots, at most ``capacity``; the filled slots are always ``0 .. len - 1``.
- Sampling is uniform over the filled slots, with replacement by default
  (as ``np.random.choice(MEMORY_CAPACITY, BATCH_SIZE)`` in the DQN the paper
  builds on), with the buffer's own ``numpy.random.Generator`` unless one is
  passed in.

Return convention shared with :class:`~curiousq.replay.PrioritizedReplay`:
``ReplayBuffer.sample(B)`` returns a :class:`Batch`;
``PrioritizedReplay.sample(B)`` returns ``(batch, indices, weights)``. For
one code path in an agent use :meth:`ReplayBuffer.sample_indices` and
:meth:`ReplayBuffer.gather`, or treat uniform weights as ones.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from curiousq.rng import make_rng, rng_state_array, set_rng_state
from curiousq.validate import (
    check_nbytes,
    finite_number,
    index_array,
    integer,
    is_int,
    positive_int,
)

_DTYPES = (np.dtype(np.float32), np.dtype(np.float64))
_FIELDS = ("obs", "action", "reward", "next_obs", "terminated")


class Batch(NamedTuple):
    """A batch of transitions, batch first.

    Attributes
    ----------
    obs : ndarray, shape (B, *obs_shape), float
    action : ndarray, shape (B,), int64
    reward : ndarray, shape (B,), float
    next_obs : ndarray, shape (B, *obs_shape), float
    terminated : ndarray, shape (B,), bool
        True where ``next_obs`` is terminal (truncation is not termination).
    """

    obs: np.ndarray
    action: np.ndarray
    reward: np.ndarray
    next_obs: np.ndarray
    terminated: np.ndarray


LARGE_BATCH = 2**16
"""Batches up to this size are not checked against the memory (they fit, and the check
would cost time on every learning step)."""


def check_batch_size(batch_size: object, row_bytes: int = 64) -> int:
    """``batch_size`` as an int ``>= 1``, or a clear error.

    A batch larger than :data:`LARGE_BATCH` is also checked against the
    memory (:func:`curiousq.validate.check_nbytes`), at ``row_bytes`` per row.
    """
    batch_size = positive_int(batch_size, "batch_size")
    if batch_size > LARGE_BATCH:
        check_nbytes(batch_size * row_bytes, f"a batch of batch_size={batch_size}")
    return batch_size


class ReplayBuffer:
    """A ring buffer of ``capacity`` transitions with seeded uniform sampling.

    Parameters
    ----------
    capacity : int
        Most transitions kept, ``>= 1`` (the paper: 2000).
    obs_shape : int or tuple of int
        Shape of one observation, e.g. ``(3,)`` for the paper's (x, y, angle);
        ``()`` for a scalar.
    dtype : numpy float dtype, default float64
        Storage type of observations and rewards: float64 or float32.
    seed : int, optional
        Seed of the buffer's own generator.
    rng : numpy.random.Generator, optional
        Use this generator instead (not with ``seed``).

    Attributes
    ----------
    transition_bytes : int
        Bytes of one stored transition (the memory estimate of sizes).

    Examples
    --------
    >>> buf = ReplayBuffer(3, obs_shape=2, seed=0)
    >>> for t in range(4):  # the 4th add overwrites slot 0
    ...     i = buf.add([t, t], action=t % 2, reward=1.0, next_obs=[t + 1, t + 1], terminated=False)
    >>> len(buf), buf.capacity, i
    (3, 3, 0)
    >>> batch = buf.sample(5)
    >>> batch.obs.shape, batch.action.dtype, batch.terminated.dtype
    ((5, 2), dtype('int64'), dtype('bool'))
    """

    def __init__(
        self,
        capacity: int,
        obs_shape: int | tuple[int, ...],
        *,
        dtype: type | np.dtype = np.float64,
        seed: int | None = None,
        rng: np.random.Generator | None = None,
    ):
        self.capacity = positive_int(capacity, "capacity")
        self.obs_shape = _as_shape(obs_shape)
        try:
            self.dtype = np.dtype(dtype)
        except TypeError:
            raise TypeError(f"dtype must be float32 or float64, got {dtype!r}") from None
        if self.dtype not in _DTYPES:
            raise TypeError(f"dtype must be float32 or float64, got {self.dtype}")
        self.rng = make_rng(seed, rng)
        per_obs = math.prod(self.obs_shape) * self.dtype.itemsize
        self.transition_bytes = 2 * per_obs + 8 + self.dtype.itemsize + 1  # one transition
        check_nbytes(
            self.capacity * self.transition_bytes,
            f"ReplayBuffer(capacity={self.capacity}, obs_shape={self.obs_shape})",
        )

        self._obs = np.zeros((self.capacity, *self.obs_shape), dtype=self.dtype)
        self._action = np.zeros(self.capacity, dtype=np.int64)
        self._reward = np.zeros(self.capacity, dtype=self.dtype)
        self._next_obs = np.zeros((self.capacity, *self.obs_shape), dtype=self.dtype)
        self._terminated = np.zeros(self.capacity, dtype=bool)
        self._pointer = 0  # the slot written next
        self._size = 0

    def __len__(self) -> int:
        return self._size

    @property
    def pointer(self) -> int:
        """Index of the slot the next :meth:`add` writes (the oldest once full)."""
        return self._pointer

    def __repr__(self) -> str:
        return (
            f"ReplayBuffer(capacity={self.capacity}, obs_shape={self.obs_shape}, "
            f"dtype={self.dtype.name}, len={self._size})"
        )

    # ---------------------------------------------------------------- adding
    def add(
        self,
        obs: object,
        action: int,
        reward: float,
        next_obs: object,
        terminated: bool,
    ) -> int:
        """Store one transition; return the slot it was written to.

        Parameters
        ----------
        obs, next_obs : array_like, shape obs_shape
            Finite observations before and after the step.
        action : int
            The action taken, ``>= 0``.
        reward : float
            Finite reward of the step.
        terminated : bool
            True if ``next_obs`` is terminal; False for a time-limit truncation.

        Raises
        ------
        TypeError, ValueError
            A field has the wrong type or shape, or is not finite; the buffer
            is unchanged.
        """
        o = _as_obs(obs, "obs", self.obs_shape, self.dtype, batch=False)
        o2 = _as_obs(next_obs, "next_obs", self.obs_shape, self.dtype, batch=False)
        if isinstance(action, np.ndarray) and action.ndim == 0:
            action = action[()]
        integer(action, "action", minimum=0)
        if isinstance(reward, np.ndarray) and reward.ndim == 0:
            reward = reward[()]
        finite_number(reward, "reward")  # the value stored is reward itself
        if not isinstance(terminated, bool | np.bool_):
            raise TypeError(f"terminated must be a bool, got {terminated!r}")
        return self.add_unchecked(o, action, reward, o2, terminated)

    def add_unchecked(
        self, obs: np.ndarray, action: int, reward: float, next_obs: np.ndarray, terminated: bool
    ) -> int:
        """:meth:`add` without its checks, for a caller that checked the transition itself.

        ``obs`` and ``next_obs`` must be finite arrays of ``obs_shape``,
        ``action`` an int ``>= 0``, ``reward`` a finite number and
        ``terminated`` a bool, as :meth:`curiousq.agents.Agent.observe`
        checks them. Nothing is checked; same result as :meth:`add`.
        """
        i = self._pointer
        self._obs[i] = obs
        self._action[i] = action
        self._reward[i] = reward
        self._next_obs[i] = next_obs
        self._terminated[i] = terminated
        self._pointer = (i + 1) % self.capacity
        self._size = min(self._size + 1, self.capacity)
        return i

    def add_batch(
        self,
        obs: object,
        action: object,
        reward: object,
        next_obs: object,
        terminated: object,
    ) -> np.ndarray:
        """Store ``n`` transitions at once, as ``n`` calls of :meth:`add` would.

        Parameters
        ----------
        obs, next_obs : array_like, shape (n, *obs_shape)
        action : array_like of int, shape (n,)
        reward : array_like of float, shape (n,)
        terminated : array_like of bool, shape (n,)

        Returns
        -------
        ndarray of int64, shape (n,)
            The slot each transition was written to. If ``n > capacity`` the
            first ``n - capacity`` are overwritten by later ones in the same
            call, as with ``n`` single adds.

        Raises
        ------
        TypeError, ValueError
            As for :meth:`add`, or the fields disagree on ``n``; the buffer is
            unchanged.
        """
        o = _as_obs(obs, "obs", self.obs_shape, self.dtype, batch=True)
        n = o.shape[0]
        o2 = _as_obs(next_obs, "next_obs", self.obs_shape, self.dtype, batch=True)
        a = np.asarray(action)
        if a.size and (a.dtype == np.bool_ or not np.issubdtype(a.dtype, np.integer)):
            raise TypeError(f"action must hold integers, got dtype {a.dtype}")
        r = np.asarray(reward)
        if r.size and not (
            np.issubdtype(r.dtype, np.integer) or np.issubdtype(r.dtype, np.floating)
        ):
            raise TypeError(f"reward must hold real numbers, got dtype {r.dtype}")
        d = np.asarray(terminated)
        if d.size and d.dtype != np.bool_:
            raise TypeError(f"terminated must hold bools, got dtype {d.dtype}")
        for name, arr in (("next_obs", o2), ("action", a), ("reward", r), ("terminated", d)):
            if arr.shape[:1] != (n,) or (name != "next_obs" and arr.ndim != 1):
                raise ValueError(f"{name} must have {n} rows like obs, got shape {arr.shape}")
        if n and a.min() < 0:
            raise ValueError(f"action must be >= 0, got {a.min()}")
        if not np.all(np.isfinite(r)):
            raise ValueError("reward must be finite, got NaN or inf")

        slots = (self._pointer + np.arange(n)) % self.capacity
        keep = slice(max(0, n - self.capacity), n)  # earlier ones would be overwritten
        for store, value in (
            (self._obs, o),
            (self._action, a),
            (self._reward, r),
            (self._next_obs, o2),
            (self._terminated, d),
        ):
            store[slots[keep]] = value[keep]
        self._pointer = (self._pointer + n) % self.capacity
        self._size = min(self._size + n, self.capacity)
        return slots

    # -------------------------------------------------------------- sampling
    def sample_indices(
        self,
        batch_size: int,
        rng: np.random.Generator | None = None,
        replace: bool = True,
    ) -> np.ndarray:
        """Uniformly drawn slots in ``[0, len(self))``, shape (batch_size,) int64.

        ``replace=False`` draws distinct slots and needs ``batch_size <= len(self)``.
        ``rng`` (optional) is used instead of the buffer's own generator.

        Raises
        ------
        ValueError
            The buffer is empty, or ``replace=False`` and ``batch_size`` exceeds
            ``len(self)``.
        """
        batch_size = check_batch_size(batch_size, self.transition_bytes)
        if self._size == 0:
            raise ValueError("cannot sample from an empty ReplayBuffer")
        if not replace and batch_size > self._size:
            raise ValueError(
                f"batch_size {batch_size} > {self._size} stored transitions, "
                "and replace=False was asked"
            )
        rng = self.rng if rng is None else rng
        if replace:
            return rng.integers(0, self._size, size=batch_size, dtype=np.int64)
        return rng.choice(self._size, size=batch_size, replace=False).astype(np.int64)

    def gather(self, indices: object) -> Batch:
        """The transitions in the given filled slots, as a :class:`Batch` (copies)."""
        return self._gather(index_array(indices, "indices", self._size))

    def _gather(self, idx: np.ndarray) -> Batch:
        # take(axis=0) copies the same rows as self._obs[idx], about three times faster
        return Batch(
            self._obs.take(idx, axis=0),
            self._action.take(idx),
            self._reward.take(idx),
            self._next_obs.take(idx, axis=0),
            self._terminated.take(idx),
        )

    def sample(
        self,
        batch_size: int,
        rng: np.random.Generator | None = None,
        replace: bool = True,
    ) -> Batch:
        """A uniformly drawn :class:`Batch` of ``batch_size`` transitions.

        Equivalent to ``gather(sample_indices(batch_size, rng, replace))``.

        Raises
        ------
        ValueError
            The buffer is empty, or ``replace=False`` and ``batch_size`` exceeds
            ``len(self)``.
        """
        return self._gather(self.sample_indices(batch_size, rng, replace))

    # ----------------------------------------------------------- checkpoints
    def state_dict(self) -> dict[str, np.ndarray]:
        """Everything needed to resume bit-identically, as plain arrays.

        Keys: ``capacity``, ``obs_shape``, ``dtype``, ``pointer``, ``size``,
        the five fields (filled slots only) and ``rng_state`` (the generator's
        state as a JSON string). Save with ``np.savez(path, **state)`` and load
        with ``np.load(path, allow_pickle=False)``.
        """
        n = self._size
        return {
            "capacity": np.array(self.capacity, dtype=np.int64),
            "obs_shape": np.array(self.obs_shape, dtype=np.int64),
            "dtype": np.array(self.dtype.name),
            "pointer": np.array(self._pointer, dtype=np.int64),
            "size": np.array(n, dtype=np.int64),
            "obs": self._obs[:n].copy(),
            "action": self._action[:n].copy(),
            "reward": self._reward[:n].copy(),
            "next_obs": self._next_obs[:n].copy(),
            "terminated": self._terminated[:n].copy(),
            "rng_state": rng_state_array(self.rng),
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore a :meth:`state_dict` into this buffer (same capacity, shape, dtype).

        Accepts the dict itself or the mapping ``np.load`` returns.

        Raises
        ------
        ValueError
            A key is missing, or the state does not fit this buffer; the
            buffer is unchanged.
        """
        missing = [
            k
            for k in (*_FIELDS, "capacity", "obs_shape", "dtype", "pointer", "size", "rng_state")
            if k not in state
        ]
        if missing:
            raise ValueError(f"state is missing keys {missing}")
        for key, mine in (
            ("capacity", self.capacity),
            ("obs_shape", self.obs_shape),
            ("dtype", self.dtype.name),
        ):
            theirs = np.asarray(state[key]).tolist()
            theirs = tuple(theirs) if key == "obs_shape" else theirs
            if theirs != mine:
                raise ValueError(f"state has {key}={theirs!r}, this buffer has {mine!r}")
        size, pointer = int(state["size"]), int(state["pointer"])
        if not 0 <= size <= self.capacity or not 0 <= pointer < self.capacity:
            raise ValueError(
                f"state has size={size}, pointer={pointer} for capacity {self.capacity}"
            )
        if size < self.capacity and pointer != size:
            raise ValueError(
                f"state has pointer={pointer} != size={size} before the buffer is full"
            )
        expected = {
            "obs": ((size, *self.obs_shape), self.dtype),
            "action": ((size,), np.dtype(np.int64)),
            "reward": ((size,), self.dtype),
            "next_obs": ((size, *self.obs_shape), self.dtype),
            "terminated": ((size,), np.dtype(bool)),
        }
        arrays = {}
        for key, (shape, dtype) in expected.items():
            arr = np.asarray(state[key])
            if arr.shape != shape or arr.dtype != dtype:
                raise ValueError(
                    f"state[{key!r}] must be {dtype} of shape {shape}, got {arr.dtype} {arr.shape}"
                )
            arrays[key] = arr
        probe = np.random.Generator(type(self.rng.bit_generator)())
        set_rng_state(probe, state["rng_state"])  # validates before touching self

        for key, store in zip(
            _FIELDS,
            (self._obs, self._action, self._reward, self._next_obs, self._terminated),
            strict=True,
        ):
            store[:size] = arrays[key]
            store[size:] = 0
        self._size, self._pointer = size, pointer
        self.rng.bit_generator.state = probe.bit_generator.state


def _as_shape(obs_shape: object) -> tuple[int, ...]:
    shape = (obs_shape,) if is_int(obs_shape) else obs_shape
    try:
        shape = tuple(shape)  # type: ignore[arg-type]
    except TypeError:
        raise TypeError(f"obs_shape must be an int or a tuple of ints, got {obs_shape!r}") from None
    return tuple(positive_int(s, "obs_shape entry") for s in shape)


def _as_obs(
    value: object, name: str, shape: tuple[int, ...], dtype: np.dtype, batch: bool
) -> np.ndarray:
    """``value`` as an array of ``dtype`` and shape ``shape`` (after a batch axis)."""
    try:
        arr = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of numbers, got {value!r}") from None
    if batch:
        if arr.ndim != len(shape) + 1 or arr.shape[1:] != shape:
            raise ValueError(f"{name} must have shape (n, *{shape}), got {arr.shape}")
    elif arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got NaN or inf")
    return arr
