"""Two tiny action/observation spaces with Gymnasium's interface.

``GridWorld`` follows Gymnasium's API without depending on it, so it needs its
own ``Discrete`` and ``Box``: each has the attributes agents read (``n``, or
``shape``, ``low``, ``high``, ``dtype``), ``sample()`` drawing from the space's
own ``numpy.random.Generator`` (reseed it with ``seed(seed)``) and
``contains(x)``. The Gymnasium adapter (:mod:`curiousq.envs.gym_adapter`)
converts them to ``gymnasium.spaces`` one-to-one.
"""

from __future__ import annotations

import numpy as np

from curiousq.validate import is_int, positive_int


class Discrete:
    """The integers ``0, 1, ..., n - 1``.

    Parameters
    ----------
    n : int
        Number of elements, at least 1.
    seed : int or None
        Seed of the generator behind :meth:`sample`.

    Examples
    --------
    >>> space = Discrete(4, seed=0)
    >>> space.n, space.contains(3), space.contains(4)
    (4, True, False)
    >>> bool(0 <= space.sample() < 4)
    True
    """

    def __init__(self, n: int, seed: int | None = None) -> None:
        self.n = positive_int(n, "n")
        self.shape: tuple[int, ...] = ()
        self.dtype = np.dtype(np.int64)
        self.np_random = np.random.default_rng(seed)

    def seed(self, seed: int | None = None) -> None:
        """Restart the generator behind :meth:`sample` from ``seed``."""
        self.np_random = np.random.default_rng(seed)

    def sample(self) -> np.int64:
        """A uniformly random element, as ``numpy.int64``."""
        return np.int64(self.np_random.integers(self.n))

    def contains(self, x: object) -> bool:
        """True for an integer (Python or NumPy, not bool) in ``[0, n)``."""
        if isinstance(x, np.ndarray) and x.shape == ():
            x = x[()]
        return is_int(x) and 0 <= int(x) < self.n  # type: ignore[call-overload]

    def __contains__(self, x: object) -> bool:
        return self.contains(x)

    def __repr__(self) -> str:
        return f"Discrete({self.n})"


class Box:
    """A box ``low <= x <= high`` of arrays with a fixed shape and dtype.

    Parameters
    ----------
    low, high : array_like, broadcastable to ``shape``
        Finite bounds, ``low <= high``.
    shape : tuple of int
    dtype : numpy float dtype, default float64
    seed : int or None
        Seed of the generator behind :meth:`sample`.

    Examples
    --------
    >>> box = Box(-1.0, 1.0, (3,), seed=0)
    >>> box.contains(np.zeros(3)), box.contains(np.full(3, 2.0))
    (True, False)
    """

    def __init__(
        self,
        low: float | np.ndarray,
        high: float | np.ndarray,
        shape: tuple[int, ...],
        dtype: type | np.dtype = np.float64,
        seed: int | None = None,
    ) -> None:
        self.dtype = np.dtype(dtype)
        if self.dtype.kind != "f":
            raise ValueError(f"dtype must be a float dtype, got {self.dtype}")
        self.shape = tuple(int(s) for s in shape)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
        if not (np.all(np.isfinite(self.low)) and np.all(np.isfinite(self.high))):
            raise ValueError("low and high must be finite")
        if np.any(self.low > self.high):
            raise ValueError("low must not exceed high")
        self.np_random = np.random.default_rng(seed)

    def seed(self, seed: int | None = None) -> None:
        """Restart the generator behind :meth:`sample` from ``seed``."""
        self.np_random = np.random.default_rng(seed)

    def sample(self) -> np.ndarray:
        """A uniformly random point of the box."""
        return self.np_random.uniform(self.low, self.high).astype(self.dtype)

    def contains(self, x: object) -> bool:
        """True for an array of this shape and dtype inside the bounds."""
        if not isinstance(x, np.ndarray) or x.shape != self.shape or x.dtype != self.dtype:
            return False
        return bool(np.all(x >= self.low) and np.all(x <= self.high))

    def __contains__(self, x: object) -> bool:
        return self.contains(x)

    def __repr__(self) -> str:
        return f"Box(shape={self.shape}, dtype={self.dtype})"
