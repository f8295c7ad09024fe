"""Small validators for the public entry points: one idiom, one message style.

Every public function of curiousq refuses bad input with a ``TypeError``
(wrong kind of value) or a ``ValueError`` (right kind, wrong value) whose
message names the argument and says what was expected. The checks that
recur are written once here:

- :func:`is_int` / :func:`integer` / :func:`positive_int` /
  :func:`non_negative_int`: Python or NumPy integers, ``bool`` refused
  (``True`` is an ``int`` in Python, but never a size or an index here);
- :func:`is_real` / :func:`finite_number`: a real number (``bool`` refused)
  in a range, finite unless ``allow_inf``;
- :func:`float_array`: a finite float array of a given shape;
- :func:`index_array`: integer indices in ``[0, high)``;
- :func:`one_of`: one of a few allowed values;
- :func:`check_nbytes`: an allocation that fits in memory
  (:func:`memory_limit`), checked *before* NumPy tries it.

This module is at the bottom of the import order (like :mod:`curiousq.rng`
and :mod:`curiousq.files`): it imports only NumPy, and any layer may use it.

Examples
--------
>>> positive_int(3, "capacity")
3
>>> positive_int(True, "capacity")
Traceback (most recent call last):
...
TypeError: capacity must be an int, got bool True
>>> finite_number(0.5, "tau", low=0.0, high=1.0)
0.5
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

__all__ = [
    "MEMORY_LIMIT_ENV",
    "check_nbytes",
    "finite_number",
    "float_array",
    "index_array",
    "integer",
    "is_int",
    "is_real",
    "memory_limit",
    "non_negative_int",
    "one_of",
    "positive_int",
]

MEMORY_LIMIT_ENV = "CURIOUSQ_MEMORY_LIMIT"
"""Environment variable: a cap in bytes on any one allocation (default: the machine's RAM)."""

_FALLBACK_LIMIT = 64 * 2**30  # where the operating system does not report its memory


def _describe(value: object) -> str:
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{type(value).__name__} {text}"


def is_int(value: object) -> bool:
    """Whether ``value`` is a Python or NumPy integer and not a ``bool``.

    >>> is_int(3), is_int(np.int8(3)), is_int(True), is_int(3.0)
    (True, True, False, False)
    """
    return not isinstance(value, bool | np.bool_) and isinstance(value, int | np.integer)


def integer(
    value: object, name: str, *, minimum: int | None = None, maximum: int | None = None
) -> int:
    """``value`` as an ``int`` in ``[minimum, maximum]`` (either bound optional).

    Raises
    ------
    TypeError
        ``value`` is not an integer (a ``bool`` or a float such as ``1.0`` included).
    ValueError
        ``value`` is outside the bounds.
    """
    if not is_int(value):
        raise TypeError(f"{name} must be an int, got {_describe(value)}")
    v = int(value)  # type: ignore[call-overload]
    if (minimum is not None and v < minimum) or (maximum is not None and v > maximum):
        lo = "-inf" if minimum is None else minimum
        hi = "inf" if maximum is None else maximum
        raise ValueError(f"{name} must be an int in [{lo}, {hi}], got {v}")
    return v


def positive_int(value: object, name: str) -> int:
    """``value`` as an ``int >= 1`` (``TypeError`` for a non-integer, ``ValueError`` below 1)."""
    return _int_at_least(value, name, 1, "positive")


def non_negative_int(value: object, name: str) -> int:
    """``value`` as an ``int >= 0`` (``TypeError`` for a non-integer, ``ValueError`` below 0)."""
    return _int_at_least(value, name, 0, "non-negative")


def _int_at_least(value: object, name: str, minimum: int, what: str) -> int:
    if not is_int(value):
        raise TypeError(f"{name} must be an int, got {_describe(value)}")
    if value < minimum:  # type: ignore[operator]
        raise ValueError(f"{name} must be a {what} int (>= {minimum}), got {value!r}")
    return int(value)  # type: ignore[call-overload]


def is_real(value: object) -> bool:
    """Whether ``value`` is a Python or NumPy real number (an int or a float), not a ``bool``.

    >>> is_real(0.5), is_real(np.float32(1)), is_real(3), is_real(True), is_real("1")
    (True, True, True, False, False)
    """
    return type(value) is float or (
        not isinstance(value, bool | np.bool_)
        and isinstance(value, int | float | np.integer | np.floating)
    )


def finite_number(
    value: object,
    name: str,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    allow_inf: bool = False,
) -> float:
    """``value`` as a finite ``float`` in the interval from ``low`` to ``high``.

    The bounds are closed unless ``low_open`` / ``high_open``; either may be
    None (no bound). A 0-d array counts as its element. With ``allow_inf``
    an infinite value inside the interval is accepted too, for parameters
    whose infinite limit means something (a temperature ``tau = inf`` is the
    uniform distribution); NaN never is.

    Raises
    ------
    TypeError
        ``value`` is not a real number (``bool``, ``str``, ``None``, a complex, ...).
    ValueError
        ``value`` is NaN, infinite (without ``allow_inf``), or outside the interval.
    """
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if not is_real(value):
        raise TypeError(f"{name} must be a real number, got {_describe(value)}")
    v = float(value)  # type: ignore[arg-type]
    if v != v or (math.isinf(v) and not allow_inf):  # v != v: NaN
        raise ValueError(f"{name} must be finite, got {value!r}")
    below = low is not None and (v <= low if low_open else v < low)
    above = high is not None and (v >= high if high_open else v > high)
    if below or above:
        left = "(" if low_open or low is None else "["
        right = ")" if high_open or high is None else "]"
        lo = "-inf" if low is None else low
        hi = "inf" if high is None else high
        raise ValueError(f"{name} must be in {left}{lo}, {hi}{right}, got {value!r}")
    return v


def float_array(
    value: object,
    name: str,
    shape: Sequence[int | None] | None = None,
    *,
    dtype: object = np.float64,
    finite: bool = True,
) -> np.ndarray:
    """``value`` as an array of ``dtype``, of ``shape`` (``None`` entries: any length), finite.

    Raises
    ------
    TypeError
        ``value`` cannot be read as numbers (strings, objects, complex), or holds bools.
    ValueError
        The shape is wrong, or (with ``finite``) a value is NaN or infinite.

    Examples
    --------
    >>> float_array([[1, 2, 3]], "obs", (None, 3)).shape
    (1, 3)
    """
    raw = np.asarray(value) if not isinstance(value, np.ndarray) else value
    if raw.dtype.kind not in "iuf":
        raise TypeError(f"{name} must hold real numbers, got dtype {raw.dtype}")
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow shows as inf below
        arr = raw.astype(dtype, copy=False)
    if shape is not None:
        expected = tuple(shape)
        if arr.ndim != len(expected) or any(
            e is not None and n != e for n, e in zip(arr.shape, expected, strict=True)
        ):
            want = "(" + ", ".join("n" if e is None else str(e) for e in expected)
            want += ",)" if len(expected) == 1 else ")"
            raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    if finite and arr.size and not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite, got NaN or inf")
    return arr


def index_array(value: object, name: str, high: int) -> np.ndarray:
    """``value`` as a 1-D int64 array of indices in ``[0, high)`` (a scalar becomes length 1).

    Raises
    ------
    TypeError
        The values are not integers (bools and floats refused).
    ValueError
        Not 0-D or 1-D, or an index outside ``[0, high)``.
    """
    idx = np.asarray(value)
    if idx.ndim == 0:
        idx = idx.reshape(1)
    if idx.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {idx.shape}")
    # Signed or unsigned integers (bools refused); an empty list is float64, let it pass.
    if idx.dtype.kind not in "iu" and (idx.size or idx.dtype.kind != "f"):
        raise TypeError(f"{name} must hold integers, got dtype {idx.dtype}")
    idx = idx.astype(np.int64, copy=False)
    if idx.size and (idx.min() < 0 or idx.max() >= high):
        raise ValueError(
            f"{name} must lie in [0, {high}), got values from {idx.min()} to {idx.max()}"
        )
    return idx


def one_of(value: Any, name: str, choices: Iterable[Any]) -> Any:
    """``value`` if it is one of ``choices`` (same type and ``==``), else ``ValueError``.

    >>> one_of("max", "how", ("mean", "max"))
    'max'
    """
    choices = tuple(choices)
    for c in choices:
        if type(value) is type(c) and value == c:
            return value
    raise ValueError(f"{name} must be one of {', '.join(map(repr, choices))}; got {value!r}")


def memory_limit() -> int:
    """Bytes one allocation may take: ``$CURIOUSQ_MEMORY_LIMIT`` if set, else the machine's RAM.

    The RAM is ``os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")``;
    where the system does not report it, 64 GiB.
    """
    text = os.environ.get(MEMORY_LIMIT_ENV)
    if text:
        try:
            limit = int(text)
        except ValueError:
            raise ValueError(
                f"${MEMORY_LIMIT_ENV} must be a number of bytes, got {text!r}"
            ) from None
        if limit < 1:
            raise ValueError(f"${MEMORY_LIMIT_ENV} must be positive, got {limit}")
        return limit
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        return _FALLBACK_LIMIT


def check_nbytes(nbytes: int | float, what: str) -> None:
    """Refuse (``ValueError``) an allocation of ``nbytes`` larger than :func:`memory_limit`.

    ``what`` names the request in the message, e.g. ``"ReplayBuffer(capacity=...)"``.
    Call it with the estimate *before* allocating, so that an impossible size
    gives this message instead of NumPy's ``MemoryError`` (or minutes of swapping).
    """
    limit = memory_limit()
    if nbytes > limit:
        raise ValueError(
            f"{what} needs about {_human(nbytes)}, more than the memory available "
            f"({_human(limit)}; set ${MEMORY_LIMIT_ENV} to change the cap)"
        )


def _human(nbytes: int | float) -> str:
    value = float(nbytes)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if value < 1024 or unit == "PiB":
            return f"{value:.3g} {unit}"
        value /= 1024
    return f"{value:.3g} PiB"  # pragma: no cover
