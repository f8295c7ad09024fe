"""What a check returns: a :class:`Report` of named :class:`SubCheck` results.

A report says which sub-checks passed and which failed; for the first failure
it shows the case (the inputs), what curiousq computes (expected), what your
code returned (got), the tolerance used for the dtype, and, where the failure
matches a known mistake, its name ("likely mistake: the target without the
terminal mask"). ``str(report)`` prints all of it; :meth:`Report.raise_if_failed`
raises ``AssertionError`` with that text (the ``assert_*`` forms call it).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

DTYPES = ("float64", "float32")
"""The dtypes the checks run in: the cases' floating-point arrays are cast to it."""

TOLERANCES: dict[str, dict[str, tuple[float, float]]] = {
    "value": {"float64": (1e-12, 1e-12), "float32": (1e-5, 1e-6)},
    "gradient": {"float64": (1e-10, 1e-12), "float32": (1e-4, 1e-6)},
    "training": {"float64": (0.0, 1e-10), "float32": (0.0, 1e-4)},
}
"""``(rtol, atol)`` of :func:`numpy.allclose` by kind of quantity and dtype.

``"value"``: one forward pass, a target, a loss, a probability; ``"gradient"``:
a gradient (a few more operations between the inputs and the number);
``"training"``: parameters after a few Adam steps (Adam divides by the root of
tiny second moments, which amplifies rounding; compare float64 first). Two
correct float64 implementations differ by about 1e-15; far above that is a bug.
"""


def tolerance(kind: str, dtype: str) -> tuple[float, float]:
    """``(rtol, atol)`` of ``kind`` (a key of :data:`TOLERANCES`) in ``dtype``."""
    return TOLERANCES[kind][dtype]


def show(value: object) -> str:
    """A short printable form of a case or a result (arrays to 6 significant digits)."""
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}={show(v)}" for k, v in value.items()) + "}"
    if isinstance(value, tuple):
        return "(" + ", ".join(show(v) for v in value) + ("," if len(value) == 1 else "") + ")"
    if isinstance(value, np.ndarray) and value.size > 24:  # too big to read: its shape
        return f"<array of shape {value.shape}, {value.dtype}>"
    with np.printoptions(precision=6, suppress=True, threshold=30, edgeitems=3):
        return repr(value)


def largest_difference(expected: object, got: object) -> str:
    """Where two same-shape arrays (or tuples of them) differ most, as text ("" if not arrays)."""
    if isinstance(expected, Mapping) and isinstance(got, Mapping):
        parts = [(k, largest_difference(expected[k], got[k])) for k in expected if k in got]
        return "; ".join(f"{k}: {p}" for k, p in parts if p)
    if isinstance(expected, tuple) and isinstance(got, tuple) and len(expected) == len(got):
        parts = [largest_difference(e, g) for e, g in zip(expected, got, strict=True)]
        return "; ".join(f"entry {i}: {p}" for i, p in enumerate(parts) if p)
    try:
        e = np.asarray(expected, dtype=float)
        g = np.asarray(got, dtype=float)
    except (TypeError, ValueError):
        return ""
    if e.shape != g.shape or e.size == 0:
        return ""
    with np.errstate(invalid="ignore"):
        diff = np.abs(g - e)
    if not np.any(diff > 0) and not np.any(np.isnan(diff)):
        return ""
    where = np.unravel_index(int(np.nanargmax(np.where(np.isnan(diff), np.inf, diff))), e.shape)
    at = where if e.ndim else ()
    return f"largest |got - expected| = {float(diff[at]):.3g} at index {tuple(int(i) for i in at)}"


@dataclass(frozen=True)
class SubCheck:
    """One named sub-check of a check, passed or failed.

    Attributes
    ----------
    name : str
        E.g. ``"terminal masking"``.
    passed : bool
    message : str
        What was compared (passed) or what went wrong (failed).
    case : dict or None
        The first failing case's inputs.
    expected, got : object
        curiousq's result and yours on that case.
    diagnosis : str
        The likely mistake, ``""`` when none is known.
    """

    name: str
    passed: bool
    message: str = ""
    case: dict | None = None
    expected: Any = None
    got: Any = None
    diagnosis: str = ""

    def describe(self) -> str:
        """The sub-check as text: one line when passed, the failing case below it when not."""
        mark = "passed" if self.passed else "FAILED"
        lines = [f"[{mark}] {self.name}" + (f": {self.message}" if self.message else "")]
        if not self.passed:
            if self.diagnosis:
                lines.append(f"    {self.diagnosis}")
            if self.case is not None:
                lines.append(f"    inputs:   {show(self.case)}")
                lines.append(f"    expected: {show(self.expected)}")
                lines.append(f"    got:      {show(self.got)}")
                worst = largest_difference(self.expected, self.got)
                if worst:
                    lines.append(f"    {worst}")
        return "\n".join(lines)


@dataclass(frozen=True)
class Report:
    """The result of one check: its sub-checks, the dtype and the tolerance used.

    ``report.passed`` is true when every sub-check passed; ``report.failed``
    lists the failures, ``report.first_failure`` is the first of them (or
    ``None``); ``report.diagnosis`` is the first failure's diagnosis.
    """

    check: str
    subchecks: Sequence[SubCheck] = field(default_factory=tuple)
    dtype: str = "float64"
    tolerance: tuple[float, float] = (0.0, 0.0)

    @property
    def passed(self) -> bool:
        return bool(self.subchecks) and all(s.passed for s in self.subchecks)

    @property
    def failed(self) -> list[SubCheck]:
        return [s for s in self.subchecks if not s.passed]

    @property
    def first_failure(self) -> SubCheck | None:
        failed = self.failed
        return failed[0] if failed else None

    @property
    def diagnosis(self) -> str:
        first = self.first_failure
        return first.diagnosis if first is not None else ""

    def subcheck(self, name: str) -> SubCheck | None:
        """The sub-check called ``name`` (``None`` when the check did not get that far)."""
        return next((s for s in self.subchecks if s.name == name), None)

    def __str__(self) -> str:
        n_failed = len(self.failed)
        verdict = "passed" if self.passed else f"{n_failed} of {len(self.subchecks)} failed"
        rtol, atol = self.tolerance
        head = f"{self.check} ({self.dtype}, rtol={rtol:g}, atol={atol:g}): {verdict}"
        return "\n".join([head, *(s.describe() for s in self.subchecks)])

    def raise_if_failed(self) -> Report:
        """``AssertionError`` with the report's text unless it passed; else the report."""
        if not self.passed:
            raise AssertionError(str(self))
        return self


def bad_input(check: str, message: str, dtype: str = "float64") -> Report:
    """The report of a check that could not run: one failed sub-check ``"input"``."""
    return Report(check, (SubCheck("input", False, message),), dtype)
