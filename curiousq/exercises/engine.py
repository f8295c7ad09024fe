"""The checking engine behind the notebooks' exercises.

Three kinds of exercise, one entry point, :func:`check`:

``"write"`` (write it)
    The student writes a function; :func:`check` calls it and the library's
    reference on the exercise's fixed ``edge_cases`` first (x = 0 for a ReLU,
    logits of order 1e3 for a softmax, exact ties where a tie rule is stated),
    then on ``n_cases`` seeded random ``cases``, and compares the answers.
``"build"`` (build it)
    The student passes a component (a function, a class, an object). Its
    cases are run as above, through the exercise's ``apply`` (how to use a
    component on one case, e.g. drive a sum tree through a list of updates),
    and then its ``outcome`` plugs the component into the library's real
    pipeline through a documented seam and judges the result (the greedy path
    reaches the goal, the sampled frequencies pass a chi-square test, ...).
``"bug"`` (find the bug)
    The exercise holds a correct implementation (``reference``) and a subtly
    buggy one (``buggy``). The student writes a test, a function of one
    implementation that raises ``AssertionError`` when it is wrong; :func:`check`
    runs it on both: it must pass on the correct one and fail on the buggy one.

Every result is one of three:

- **passed**: a tick is printed and ``True`` returned (the solution notebooks
  ``assert`` it);
- **not done**: the answer (or the test) raises ``NotImplementedError``, as
  the stubs do; "not done yet" is printed and ``False`` returned, so that an
  exercise notebook runs top to bottom unfilled;
- **failed**: ``AssertionError`` with the case, both answers, and a diagnosis
  where one is known (the answer equals one of the exercise's named
  ``mistakes``, "off by the factor 1/2", a wrong sign, a wrong shape). A
  function that does not take the exercise's arguments is a ``TypeError``; an
  answer that raises anything else raises it, with a note naming the case.

:func:`hint` prints an exercise's hints one rung at a time; :func:`reveal`
judges a predict-then-run answer against the scale of the measured value.

The grade log: when the environment variable ``CURIOUSQ_GRADE_LOG`` names a
file, every result of :func:`check` is appended to it as one JSON line,
``{"exercise", "notebook", "kind", "status", "message"}`` with ``status`` one
of ``"passed"``, ``"failed"``, ``"not-done"``; every :func:`hint` read adds a
line with ``status`` ``"hint"``. ``curiousq grade`` reads it.
"""

from __future__ import annotations

import copy
import inspect
import json
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from curiousq.validate import positive_int

Cases = Callable[[np.random.Generator], dict]
"""Draws one case's keyword arguments from a generator."""

Apply = Callable[[Any, dict], Any]
"""How to use an answer (or the reference, or a mistake) on one case's keyword arguments."""

Outcome = Callable[[Any], tuple[bool, str]]
"""Plugs an answer into the library's pipeline; returns (passed, what was measured)."""

KINDS = ("write", "build", "bug")

GRADE_LOG = "CURIOUSQ_GRADE_LOG"
"""The environment variable that names the grade log (a JSON-lines file)."""


def call_with_case(answer: Callable[..., Any], case: dict) -> Any:
    """The default ``apply``: ``answer(**case)``."""
    return answer(**case)


@dataclass(frozen=True)
class Exercise:
    """One checkable exercise.

    Attributes
    ----------
    name : str
        The key of :data:`EXERCISES`, passed to :func:`check` and :func:`hint`.
    notebook : str
        The notebook that asks for it, e.g. ``"01"``.
    signature : str
        The arguments the student's function takes, in order (a build
        exercise: what the component is, e.g. ``"class SumTree(capacity)"``;
        a bug exercise: ``"impl"``, the implementation the test receives).
    reference : object
        The right answer: for ``"write"``, a function called with the case's
        keyword arguments; for ``"build"``, the library's own component
        (used through ``apply``); for ``"bug"``, the correct implementation.
    cases : callable rng -> dict, optional
        Draws one random case's keyword arguments (``None``: no random cases;
        a build exercise judged by its ``outcome`` alone, or a bug exercise).
    rtol, atol : float
        Tolerances of :func:`numpy.allclose`.
    kind : {"write", "build", "bug"}
    edge_cases : sequence of dict
        Fixed cases (keyword arguments) that always run first, before the
        random ones: the edges the exercise's text states.
    mistakes : mapping str -> object
        The typical wrong answers, each the same kind of thing as
        ``reference`` (same signature), keyed by the diagnosis printed when a
        student's answer equals it on the failing case, written to follow
        "likely mistake:", e.g. ``"the target without the terminal mask"``.
    hints : sequence of str
        The hint ladder, two or three rungs: the concept, the shapes, the
        formula line; never the whole solution.
    apply : callable (answer, case) -> result, optional
        How to use an answer on one case; default ``answer(**case)``.
    outcome : callable answer -> (bool, str), optional
        A build exercise's judgment: plugs the answer into the library's
        pipeline and returns whether it worked and what was measured.
    buggy : object, optional
        A bug exercise's subtly wrong implementation.
    """

    name: str
    notebook: str
    signature: str
    reference: Any
    cases: Cases | None = None
    rtol: float = 1e-7
    atol: float = 1e-9
    kind: str = "write"
    edge_cases: Sequence[dict] = ()
    mistakes: Mapping[str, Any] = field(default_factory=dict)
    hints: Sequence[str] = ()
    apply: Apply | None = None
    outcome: Outcome | None = None
    buggy: Any = None

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"kind: expected one of {KINDS}, got {self.kind!r}")
        if self.kind == "bug" and self.buggy is None:
            raise ValueError(f"exercise {self.name!r}: a bug exercise needs its buggy version")
        if not isinstance(self.notebook, str) or len(self.notebook) != 2:
            raise ValueError(f"notebook: expected two digits like '01', got {self.notebook!r}")

    def run(self, answer: Any, case: dict) -> Any:
        """``answer`` used on (a deep copy of) one case, through ``apply``."""
        use = self.apply if self.apply is not None else call_with_case
        return use(answer, copy.deepcopy(case))

    def all_cases(self, n_cases: int = 5, seed: int = 0) -> list[tuple[str, dict]]:
        """The cases :func:`check` runs, labelled: the edge cases, then the random ones.

        Random case ``i`` is drawn from ``numpy.random.default_rng([seed, i])``.
        """
        labelled = [(f"edge case {i}", dict(c)) for i, c in enumerate(self.edge_cases)]
        if self.cases is not None:
            labelled += [
                (f"random case {i}", self.cases(np.random.default_rng([seed, i])))
                for i in range(n_cases)
            ]
        return labelled


class UnknownExercise(KeyError):
    """An exercise name that is not in the registry; the message lists the known ones."""

    def __str__(self) -> str:  # KeyError would show the message in quotes
        return str(self.args[0])


class NotDone(Exception):
    """Internal: the answer raised ``NotImplementedError`` (a stub)."""


# ------------------------------------------------------------------ the registry

_REGISTRY: dict[str, Exercise] = {}


def register(exercises: Sequence[Exercise]) -> None:
    """Add ``exercises`` to the registry :func:`check` and :func:`hint` look names up in."""
    for ex in exercises:
        if not isinstance(ex, Exercise):
            raise TypeError(f"exercises: expected Exercise objects, got {type(ex).__name__}")
        if ex.name in _REGISTRY and _REGISTRY[ex.name] is not ex:
            raise ValueError(f"exercise {ex.name!r} is defined twice")
        _REGISTRY[ex.name] = ex


def registry() -> dict[str, Exercise]:
    """Exercise name -> :class:`Exercise`, in the order they were registered."""
    return _REGISTRY


def lookup(name: str) -> Exercise:
    """The exercise called ``name``; :class:`UnknownExercise` lists the known ones."""
    if not isinstance(name, str) or name not in _REGISTRY:
        by_notebook: dict[str, list[str]] = {}
        for ex in _REGISTRY.values():
            by_notebook.setdefault(ex.notebook, []).append(ex.name)
        known = "; ".join(f"{nb}: {', '.join(names)}" for nb, names in by_notebook.items())
        raise UnknownExercise(f"no exercise {name!r}; the exercises are (by notebook) {known}")
    return _REGISTRY[name]


# ------------------------------------------------------------------ the grade log


def log_result(ex: Exercise, status: str, message: str) -> None:
    """Append one result to the grade log, when ``CURIOUSQ_GRADE_LOG`` names one.

    ``status``: ``"passed"``, ``"failed"``, ``"not-done"`` (a check), or
    ``"hint"`` (a hint was read; ``message`` says which rung).
    """
    path = os.environ.get(GRADE_LOG)
    if not path:
        return
    line = json.dumps(
        {
            "exercise": ex.name,
            "notebook": ex.notebook,
            "kind": ex.kind,
            "status": status,
            "message": message,
        }
    )
    with open(path, "a", encoding="utf-8") as log:  # one write per line: lines never interleave
        log.write(line + "\n")


# ------------------------------------------------------------------ comparing answers


def same(expected: object, got: object, rtol: float = 1e-7, atol: float = 1e-9) -> bool:
    """Whether ``got`` equals ``expected``: tuples entry by entry, arrays by shape and values.

    Integers (and booleans) must be equal; floats within ``numpy.allclose``
    (NaN equal to NaN).
    """
    if isinstance(expected, tuple):
        return (
            isinstance(got, tuple | list)
            and len(got) == len(expected)
            and all(same(e, g, rtol, atol) for e, g in zip(expected, got, strict=True))
        )
    if expected is None or got is None:
        return expected is got
    try:
        e, g = np.asarray(expected), np.asarray(got)
    except (TypeError, ValueError):  # a ragged list
        return False
    if e.shape != g.shape:
        return False
    if e.dtype.kind in "biu" and g.dtype.kind in "biu":
        return bool(np.array_equal(e, g))
    try:
        return bool(np.allclose(g, e, rtol=rtol, atol=atol, equal_nan=True))
    except TypeError:  # not numbers at all
        return bool(e.shape == () and expected == got)


def show(value: object) -> str:
    """A short printable form of a case or an answer (arrays to 4 decimals)."""
    with np.printoptions(precision=4, suppress=True, threshold=40):
        return repr(value)


_NICE_FACTORS = {
    0.5: "1/2",
    2.0: "2",
    0.25: "1/4",
    4.0: "4",
    -1.0: "-1 (the wrong sign)",
    -0.5: "-1/2",
    -2.0: "-2",
}


def _numeric(value: object) -> np.ndarray | None:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    return arr


def generic_diagnosis(expected: object, got: object) -> str:
    """What is visibly wrong with ``got`` when no named mistake matches ("" if nothing)."""
    if got is None:
        return "your function returned None: is a `return` missing?"
    if isinstance(expected, tuple):
        if not isinstance(got, tuple | list):
            return f"expected a tuple of {len(expected)}, got a {type(got).__name__}"
        if len(got) != len(expected):
            return f"expected a tuple of {len(expected)}, got {len(got)} values"
        wrong = [i for i, (e, g) in enumerate(zip(expected, got, strict=True)) if not same(e, g)]
        parts = []
        for i in wrong:
            why = generic_diagnosis(expected[i], got[i])
            parts.append(f"entry {i} differs" + (f" ({why})" if why else ""))
        return "; ".join(parts)
    e, g = _numeric(expected), _numeric(got)
    if e is None or g is None:
        return ""
    if e.shape != g.shape:
        return f"shape {g.shape} where {e.shape} was expected"
    if e.size == 0 or not (np.all(np.isfinite(e)) and np.all(np.isfinite(g))):
        if np.any(~np.isfinite(g)) and np.all(np.isfinite(e)):
            return "your answer has inf or nan where the right one is finite (an overflow?)"
        return ""
    big = np.abs(e) > 1e-12
    if np.any(big) and np.all(np.abs(g[~big]) < 1e-12):
        ratios = g[big] / e[big]
        k = float(np.median(ratios))
        if np.allclose(ratios, k, rtol=1e-6) and not np.isclose(k, 1.0):
            nice = next((s for f, s in _NICE_FACTORS.items() if np.isclose(k, f)), f"{k:.6g}")
            return f"off by the factor {nice}"
    d = g - e
    c = float(np.median(d))
    if e.size > 1 and np.allclose(d, c, rtol=0, atol=1e-9) and abs(c) > 1e-9:
        return f"off by the constant {c:.4g} everywhere"
    return ""


def diagnose(
    ex: Exercise,
    case: dict,
    expected: object,
    got: object,
    rtol: float | None = None,
    atol: float | None = None,
) -> str:
    """The likely mistake behind ``got`` on ``case``: a named one of ``ex``, else a generic one.

    ``rtol``, ``atol``: the tolerances of the comparison (default the exercise's own).
    """
    rtol = ex.rtol if rtol is None else rtol
    atol = ex.atol if atol is None else atol
    for label, variant in ex.mistakes.items():
        try:
            with np.errstate(all="ignore"):
                wrong = ex.run(variant, case)
        except Exception:  # a variant that cannot run on this case explains nothing
            continue
        if not same(expected, wrong, rtol, atol) and same(wrong, got, rtol, atol):
            return f"likely mistake: {label}"
    return generic_diagnosis(expected, got)


@dataclass(frozen=True)
class Mismatch:
    """The first case on which an answer and the reference disagree (:func:`first_mismatch`)."""

    label: str
    """Which case, e.g. ``"edge case 0"`` or ``"random case 3"``."""
    case: dict
    expected: Any
    got: Any
    diagnosis: str
    """``"likely mistake: ..."``, a generic diagnosis, or ``""`` when none is known."""


def first_mismatch(
    ex: Exercise,
    answer: Any,
    labelled_cases: Sequence[tuple[str, dict]] | None = None,
    *,
    n_cases: int = 5,
    seed: int = 0,
    rtol: float | None = None,
    atol: float | None = None,
) -> Mismatch | None:
    """Compare ``answer`` with ``ex.reference`` case by case; the first disagreement, or ``None``.

    The structured form of what :func:`check` does for a "write" or "build"
    exercise's cases (``curiousq.testing`` builds its reports on it): nothing
    is printed or logged, and exceptions of the answer (``NotImplementedError``
    too) propagate. ``labelled_cases`` default to ``ex.all_cases(n_cases, seed)``;
    ``rtol``, ``atol`` to the exercise's own.
    """
    rtol = ex.rtol if rtol is None else rtol
    atol = ex.atol if atol is None else atol
    if labelled_cases is None:
        labelled_cases = ex.all_cases(n_cases, seed)
    for label, case in labelled_cases:
        expected = ex.run(ex.reference, case)
        got = ex.run(answer, case)
        if not same(expected, got, rtol, atol):
            why = diagnose(ex, case, expected, got, rtol, atol)
            return Mismatch(label, case, expected, got, why)
    return None


def _check_signature(ex: Exercise, answer: Callable[..., Any], case: dict) -> None:
    if ex.apply is not None:
        return
    try:
        sig = inspect.signature(answer)
    except (TypeError, ValueError):  # a builtin without a signature: let the call decide
        return
    try:
        sig.bind(**case)
    except TypeError as err:
        name = getattr(answer, "__name__", "your function")
        raise TypeError(
            f"{ex.name}: {name}{sig} cannot take the exercise's arguments "
            f"({ex.signature}) by name: {err}"
        ) from None


# ------------------------------------------------------------------ checking


def _run_answer(ex: Exercise, answer: Any, label: str, case: dict) -> Any:
    try:
        return ex.run(answer, case)
    except NotImplementedError:
        raise NotDone from None
    except Exception as err:
        err.add_note(f"(raised by your answer to {ex.name!r} on its {label}: {show(case)})")
        raise


def _check_cases(ex: Exercise, answer: Any, n_cases: int, seed: int) -> int:
    """Run every case; raise AssertionError on the first disagreement; return how many ran."""
    labelled = ex.all_cases(n_cases, seed)
    if labelled and callable(answer) and not inspect.isclass(answer):
        _check_signature(ex, answer, labelled[0][1])
    for label, case in labelled:
        expected = ex.run(ex.reference, case)
        got = _run_answer(ex, answer, label, case)
        if not same(expected, got, ex.rtol, ex.atol):
            why = diagnose(ex, case, expected, got)
            raise AssertionError(
                f"{ex.name}: {label} differs from curiousq"
                + (f": {why}" if why else "")
                + f".\n  inputs:   {show(case)}\n"
                f"  expected: {show(expected)}\n"
                f"  got:      {show(got)}"
                + (f"\n  stuck? hint({ex.name!r}) gives a hint." if ex.hints else "")
            )
    return len(labelled)


def _check_outcome(ex: Exercise, answer: Any) -> str:
    try:
        result = ex.outcome(answer)
    except NotImplementedError:
        raise NotDone from None
    except AssertionError as err:
        raise AssertionError(f"{ex.name}: the outcome fails: {err}") from None
    if not (isinstance(result, tuple) and len(result) == 2):
        raise TypeError(f"exercise {ex.name!r}: its outcome must return (passed, message)")
    passed, message = result
    if not passed:
        raise AssertionError(f"{ex.name}: the outcome fails: {message}")
    return str(message)


def _failure_of(test: Callable[[Any], Any], impl: Any) -> str | None:
    """None when ``test(impl)`` passes; else what it raised (NotImplementedError: NotDone)."""
    try:
        test(impl)
    except NotImplementedError:
        raise NotDone from None
    except Exception as err:
        return f"{type(err).__name__}: {err}" if str(err) else type(err).__name__
    return None


def _check_bug(ex: Exercise, test: Callable[[Any], Any]) -> str:
    on_correct = _failure_of(test, ex.reference)
    if on_correct is not None:
        raise AssertionError(
            f"{ex.name}: your test fails on the correct implementation ({on_correct}): "
            "a test must pass on a right one"
        )
    on_buggy = _failure_of(test, ex.buggy)
    if on_buggy is None:
        raise AssertionError(
            f"{ex.name}: your test passes on the buggy implementation too: "
            "it does not expose the bug yet"
        )
    return f"your test passes on the correct implementation and fails on the buggy one ({on_buggy})"


def check(name: str, answer: Any, n_cases: int = 5, seed: int = 0) -> bool:
    """Check a student's ``answer`` to exercise ``name`` (any kind; see the module's text).

    Parameters
    ----------
    name : str
        A key of :data:`EXERCISES`.
    answer : callable or object
        ``"write"``: the function, taking the exercise's ``signature`` as
        keyword arguments (it gets copies: changing them in place does no
        harm). ``"build"``: the component. ``"bug"``: the test, a function of
        one implementation that raises ``AssertionError`` when it is wrong.
    n_cases : int >= 1
        How many random cases, after the edge cases.
    seed : int
        Random case ``i`` is drawn from ``numpy.random.default_rng([seed, i])``.

    Returns
    -------
    bool
        ``True`` when it passes; ``False`` (and a "not done yet" message) when
        the answer raises ``NotImplementedError``.

    Raises
    ------
    AssertionError
        A case disagrees (the message shows the inputs, both answers and the
        likely mistake), an outcome fails, or a test does not tell the correct
        and the buggy implementation apart.
    TypeError
        The answer is not callable where a function is expected, or does not
        take the exercise's arguments.
    UnknownExercise
        ``name`` is not an exercise (the message lists them); a ``KeyError``.
    """
    ex = lookup(name)
    positive_int(n_cases, "n_cases")
    try:
        if ex.kind in ("write", "bug") and not callable(answer):
            what = "your test" if ex.kind == "bug" else "fn"
            raise TypeError(f"{what} must be a function, got {type(answer).__name__}")
        if ex.kind == "bug":
            message = _check_bug(ex, answer)
        else:
            ran = _check_cases(ex, answer, n_cases, seed)
            message = f"agrees with curiousq on {ran} cases" if ran else ""
            if ex.outcome is not None:
                outcome = _check_outcome(ex, answer)
                message = f"{message}; {outcome}" if message else outcome
    except NotDone:
        log_result(ex, "not-done", "not done yet")
        print(f"… {name}: not done yet (fill in your answer, then run this cell again)")
        return False
    except Exception as err:
        log_result(ex, "failed", f"{type(err).__name__}: {err}")
        raise
    log_result(ex, "passed", message)
    print(f"✓ {name}: {message}")
    return True


# ------------------------------------------------------------------ hints


def hint(name: str, level: int = 1) -> None:
    """Print rung ``level`` (1, 2, ...) of exercise ``name``'s hint ladder.

    ``hint(name)`` gives the first (the concept); ``hint(name, 2)`` the next
    (the shapes), and so on up to the formula line. An unknown name raises
    :class:`UnknownExercise` listing the known ones.
    """
    ex = lookup(name)
    positive_int(level, "level")
    if not ex.hints:
        print(f"{name}: no hints for this exercise; the solution is in notebooks/solutions/")
        return
    n = len(ex.hints)
    rung = min(level, n)
    more = (
        f"(more: hint({name!r}, {rung + 1}))"
        if rung < n
        else "(that was the last hint; the solution is in notebooks/solutions/)"
    )
    print(f"hint {rung}/{n} for {name}: {ex.hints[rung - 1]}\n{more}")
    log_result(ex, "hint", f"hint {rung} of {n}")  # the grade report says how many were read


# ------------------------------------------------------------------ predict, then run

_TRUE = {"true", "yes", "y", "1", "t"}
_FALSE = {"false", "no", "n", "0", "f"}

SMALL = 0.01
"""Below this size, :func:`reveal` asks for the order of magnitude instead of 10 %."""


def _as_bool(value: object) -> bool | None:
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, str):
        word = value.strip().lower()
        if word in _TRUE:
            return True
        if word in _FALSE:
            return False
        return None
    if isinstance(value, int | np.integer) and value in (0, 1):
        return bool(value)
    return None


def _as_number(value: object) -> np.ndarray | None:
    if isinstance(value, str):
        try:
            return np.asarray(float(value.strip()))
        except ValueError:
            return None
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    return arr


def close_enough(prediction: object, measured: object, rtol: float = 0.1) -> bool:
    """Whether a prediction is right, judged against the scale of the measured value.

    - Booleans: ``True``/``False``, ``"True"``/``"False"``, ``"yes"``/``"no"``,
      ``1``/``0`` are the same answers.
    - Numbers and arrays: the same shape, and each entry within ``rtol`` of
      the scale ``s = max|measured|`` (10 %: 0.1 is not right for 1/12). Where
      the scale is small (``s < 0.01``), a nonzero entry may instead be of the
      same order of magnitude (same sign, within a factor sqrt(10)): 0.003 is
      right for 0.0038, and 0 is not. An exact zero must be predicted as 0.
    - Words: equal, ignoring case and surrounding spaces.
    """
    if isinstance(measured, bool | np.bool_):
        p = _as_bool(prediction)
        return p is not None and p == bool(measured)
    if isinstance(measured, str):
        if isinstance(prediction, str):
            return prediction.strip().lower() == measured.strip().lower()
        m_bool = _as_bool(measured)
        if m_bool is not None:
            return _as_bool(prediction) == m_bool
        return False
    p, m = _as_number(prediction), _as_number(measured)
    if p is None or m is None or p.shape != m.shape:
        return False
    if isinstance(prediction, bool | np.bool_):  # True for 0.9 is not a prediction of 0.9
        return False
    if m.size == 0:
        return True
    if not np.all(np.isfinite(m)):
        return bool(np.array_equal(p, m, equal_nan=True))
    scale = float(np.max(np.abs(m)))
    if scale == 0.0:
        return bool(np.all(p == 0.0))
    ok = np.abs(p - m) <= rtol * scale
    if scale < SMALL:
        with np.errstate(divide="ignore", invalid="ignore"):
            same_order = (np.sign(p) == np.sign(m)) & (
                np.abs(np.log10(np.abs(p) / np.abs(m))) <= 0.5
            )
        ok |= (m != 0) & same_order
    return bool(np.all(ok))


def reveal(
    prediction: object, measured: object, what: str = "the result", rtol: float = 0.1
) -> bool | None:
    """Print a predict-then-run exercise's ``prediction`` beside the ``measured`` value.

    Returns ``None`` (and asks for a prediction) while ``prediction`` is
    ``None``; otherwise whether the prediction is right by
    :func:`close_enough` (10 % of the scale of the answer; the order of
    magnitude for small values; booleans and words compared as answers).
    """
    if prediction is None:
        print(f"… write your prediction of {what} first (replace the None), then run this cell")
        return None
    if not (isinstance(rtol, float | int) and math.isfinite(rtol) and rtol >= 0):
        raise ValueError(f"rtol: expected a finite number >= 0, got {rtol!r}")
    right = close_enough(prediction, measured, rtol)
    verdict = "right" if right else "not quite"
    print(f"you predicted {prediction!r}; measured {show(measured)}: {verdict}")
    return right
