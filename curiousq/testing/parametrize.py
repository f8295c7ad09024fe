"""The pytest helper: each sub-check of each check as its own test.

>>> from curiousq.testing import parametrize_with_checks  # doctest: +SKIP
>>> @parametrize_with_checks({"double_dqn_target": my_target, "sum_tree": MySumTree})
... def test_against_curiousq(check):
...     check()

pytest is imported only when :func:`parametrize_with_checks` is called. A
check runs once per answer (its report is cached), however many of its
sub-checks are collected.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from curiousq.testing.functions import CHECKS
from curiousq.testing.report import Report

_REPORTS: dict[tuple, tuple[Any, Report]] = {}


def _split(value: Any) -> tuple[Any, dict]:
    if isinstance(value, tuple) and len(value) == 2 and isinstance(value[1], Mapping):
        return value[0], dict(value[1])
    return value, {}


def run(name: str, answer: Any, **kwargs: Any) -> Report:
    """The report of check ``name`` on ``answer`` (computed once per answer and arguments)."""
    key = (name, id(answer), repr(sorted(kwargs.items())))
    if key not in _REPORTS or _REPORTS[key][0] is not answer:
        _REPORTS[key] = (answer, CHECKS[name](answer, **kwargs))
    return _REPORTS[key][1]


class SubCheckTest:
    """One sub-check as a test: calling it raises ``AssertionError`` unless it passed."""

    def __init__(self, check: str, answer: Any, kwargs: Mapping[str, Any], subcheck: str) -> None:
        self.check, self.answer, self.kwargs, self.subcheck = check, answer, dict(kwargs), subcheck

    def __call__(self) -> None:
        report = run(self.check, self.answer, **self.kwargs)
        sub = report.subcheck(self.subcheck)
        if sub is None:  # the check could not run (bad input): show the whole report
            raise AssertionError(str(report))
        if not sub.passed:
            rtol, atol = report.tolerance
            raise AssertionError(
                f"{self.check} ({report.dtype}, rtol={rtol:g}, atol={atol:g}):\n{sub.describe()}"
            )

    def __repr__(self) -> str:
        return f"{self.check}[{self.subcheck}]"


def parametrize_with_checks(answers: Mapping[str, Any]) -> Any:
    """A ``pytest.mark.parametrize`` over every sub-check of the checks named in ``answers``.

    The decorated test takes one argument, ``check``: calling it runs that
    sub-check (each appears as its own test, ``check_name[sub-check]``).

    Parameters
    ----------
    answers : dict
        Check name (a key of :data:`~curiousq.testing.CHECKS`, e.g.
        ``"double_dqn_target"``) -> your implementation, or ->
        ``(implementation, keyword arguments of the check)``, e.g.
        ``{"improved_step": (my_step, {"copy_in": ..., "copy_out": ...})}``.
    """
    import pytest

    if not isinstance(answers, Mapping) or not answers:
        raise TypeError("answers must be a non-empty dict: check name -> your implementation")
    params = []
    for name, value in answers.items():
        if name not in CHECKS:
            raise ValueError(f"no check {name!r}; the checks are {sorted(CHECKS)}")
        answer, kwargs = _split(value)
        for sub in CHECKS[name].subchecks:
            test = SubCheckTest(name, answer, kwargs, sub)
            params.append(pytest.param(test, id=f"{name}[{sub}]"))
    return pytest.mark.parametrize("check", params)
