"""How a check runs: the exercise engine's cases, references and diagnoses, per sub-check.

A function check is an :class:`~curiousq.exercises.engine.Exercise` (the
reference, its named mistakes, how to call an answer on a case) and a list of
:class:`Part` objects, the named sub-checks: each a list of labelled cases,
or a property of the answer (a :class:`Property`). :func:`run_check` casts the
cases to the dtype, runs the engine's :func:`~curiousq.exercises.engine.first_mismatch`
per part, and turns the result into a :class:`~curiousq.testing.report.Report`.
"""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from curiousq.exercises.engine import Exercise, first_mismatch
from curiousq.testing.report import DTYPES, Report, SubCheck, bad_input, show, tolerance

Labelled = list[tuple[str, dict]]


class AnswerRaised(Exception):
    """Internal: the user's code raised; ``self.error`` is what it raised."""

    def __init__(self, error: BaseException, where: str = "") -> None:
        super().__init__(str(error))
        self.error, self.where = error, where


def to_numpy(value: Any) -> Any:
    """``value`` with tensors (anything with ``.detach()``) turned into NumPy arrays."""
    if isinstance(value, tuple | list) and not isinstance(value, np.ndarray):
        return tuple(to_numpy(v) for v in value)
    if hasattr(value, "detach") and hasattr(value, "cpu"):
        return value.detach().cpu().numpy()
    return value


def cast(case: Mapping[str, Any], dtype: str) -> dict:
    """``case`` with its floating-point arrays cast to ``dtype`` (other values unchanged)."""
    out = {}
    for k, v in case.items():
        if isinstance(v, np.ndarray) and v.dtype.kind == "f":
            v = v.astype(dtype)
        out[k] = v
    return out


def guarded(answer: Callable[..., Any]) -> Callable[..., Any]:
    """``answer`` whose exceptions are marked as the user's (:class:`AnswerRaised`)."""

    def call(*args: Any, **kwargs: Any) -> Any:
        try:
            return answer(*args, **kwargs)
        except AnswerRaised:
            raise
        except Exception as err:
            raise AnswerRaised(err) from err

    return call


def raised_message(err: AnswerRaised, label: str, case: dict | None) -> str:
    """What to say when the user's code raised on a case."""
    e = err.error
    if isinstance(e, NotImplementedError):
        return f"not implemented yet (NotImplementedError on the {label})"
    where = f" ({err.where})" if err.where else ""
    inputs = f"; inputs {show(case)}" if case is not None else ""
    return f"your code raised {type(e).__name__}: {e}{where} on the {label}{inputs}"


def call_by_name(answer: Callable[..., Any], case: dict) -> Any:
    """The apply of the function checks: ``answer(**case)``, tensors back to NumPy."""
    return to_numpy(answer(**case))


@dataclass(frozen=True)
class Property:
    """A sub-check that is a property of the answer, not a comparison with the reference.

    ``test(answer, dtype, rtol, atol)`` returns ``None`` when it holds, else
    ``(message, case, expected, got)``.
    """

    test: Callable[..., tuple[str, dict | None, Any, Any] | None]


@dataclass(frozen=True)
class Part:
    """One named sub-check: cases ``(n_cases, seed) -> labelled cases``, or a :class:`Property`."""

    name: str
    cases: Callable[[int, int], Labelled] | None = None
    prop: Property | None = None
    message: str = ""


def fixed(*cases: dict, label: str = "case") -> Callable[[int, int], Labelled]:
    """Cases that do not depend on the seed, labelled ``"<label> 0"``, ``"<label> 1"``, ..."""
    frozen = [dict(c) for c in cases]
    return lambda n_cases, seed: [(f"{label} {i}", dict(c)) for i, c in enumerate(frozen)]


def drawn(draw: Callable[[np.random.Generator], dict]) -> Callable[[int, int], Labelled]:
    """``n_cases`` cases from ``draw``, case ``i`` from ``default_rng([seed, i])``."""
    return lambda n_cases, seed: [
        (f"random case {i}", draw(np.random.default_rng([seed, i]))) for i in range(n_cases)
    ]


def registered(name: str) -> Exercise:
    """The exercise ``name`` of :mod:`curiousq.exercises` (imported on first use)."""
    from curiousq.exercises import EXERCISES

    return EXERCISES[name]


def derived(
    base: Exercise | None,
    name: str,
    signature: str,
    reference: Any,
    mistakes: Mapping[str, Any] = (),
    apply: Callable[[Any, dict], Any] = call_by_name,
) -> Exercise:
    """An exercise for the kit: ``base``'s named mistakes (same signature) and ``mistakes``.

    The reference is given explicitly (it may be ``base.reference`` or a more
    exact form of it, e.g. an analytic gradient where the exercise uses finite
    differences).
    """
    merged: dict[str, Any] = dict(mistakes)  # the kit's own names first
    if base is not None and base.signature == signature:
        merged.update({k: v for k, v in base.mistakes.items() if k not in merged})
    ex = Exercise(name, "00", signature, reference, mistakes=merged, apply=apply)
    return dataclasses.replace(ex, kind="write")


def signature_problem(answer: Any, case: dict, signature: str, args: tuple = ()) -> str:
    """Why ``answer`` cannot be called as ``answer(*args, **case)`` ("" if it can)."""
    if not callable(answer):
        return f"expected a function of ({signature}), got {type(answer).__name__}"
    try:
        sig = inspect.signature(answer)
    except (TypeError, ValueError):
        return ""
    try:
        sig.bind(*args, **case)
    except TypeError as err:
        name = getattr(answer, "__name__", "your function")
        how = "" if args else " by name"
        return f"{name}{sig} cannot take ({signature}){how}: {err}"
    return ""


def run_check(
    check: str,
    ex: Exercise,
    parts: Sequence[Part],
    answer: Any,
    dtype: str,
    n_cases: int,
    seed: int,
    kind: str = "value",
    guard: bool = True,
) -> Report:
    """Run every part of a check on ``answer``; the :class:`Report`.

    ``guard=False``: ``answer`` marks its own exceptions (an adapter object).
    """
    if dtype not in DTYPES:
        return bad_input(check, f"dtype must be one of {DTYPES}, got {dtype!r}")
    if not (isinstance(n_cases, int) and n_cases >= 1):
        return bad_input(check, f"n_cases must be an int >= 1, got {n_cases!r}", dtype)
    rtol, atol = tolerance(kind, dtype)
    first = next((p.cases(n_cases, seed) for p in parts if p.cases is not None), [])
    if first and ex.apply is call_by_name:
        problem = signature_problem(answer, cast(first[0][1], dtype), ex.signature)
        if problem:
            return bad_input(check, problem, dtype)
    mine = guarded(answer) if guard else answer
    results = []
    for part in parts:
        if part.prop is not None:
            results.append(_run_property(part, mine, dtype, rtol, atol))
            continue
        labelled = [(label, cast(c, dtype)) for label, c in part.cases(n_cases, seed)]
        try:
            with np.errstate(all="ignore"):
                mm = first_mismatch(ex, mine, labelled, rtol=rtol, atol=atol)
        except AnswerRaised as err:
            results.append(SubCheck(part.name, False, _raised_on(err, labelled, ex, mine)))
            continue
        if mm is None:
            what = part.message or f"agrees with curiousq on {len(labelled)} cases"
            results.append(SubCheck(part.name, True, what))
        else:
            results.append(
                SubCheck(
                    part.name,
                    False,
                    f"the {mm.label} differs from curiousq",
                    mm.case,
                    mm.expected,
                    mm.got,
                    mm.diagnosis,
                )
            )
    return Report(check, tuple(results), dtype, (rtol, atol))


def _raised_on(err: AnswerRaised, labelled: Labelled, ex: Exercise, mine: Any) -> str:
    # find the case it raised on (the engine ran them in order)
    for label, case in labelled:
        try:
            with np.errstate(all="ignore"):
                ex.run(mine, case)
        except AnswerRaised as again:
            return raised_message(again, label, case)
    return raised_message(err, "cases", None)


def _run_property(part: Part, mine: Any, dtype: str, rtol: float, atol: float) -> SubCheck:
    try:
        with np.errstate(all="ignore"):
            failure = part.prop.test(mine, dtype, rtol, atol)
    except AnswerRaised as err:
        return SubCheck(part.name, False, raised_message(err, "property's case", None))
    if failure is None:
        return SubCheck(part.name, True, part.message)
    message, case, expected, got = failure
    return SubCheck(part.name, False, message, case, expected, got)
