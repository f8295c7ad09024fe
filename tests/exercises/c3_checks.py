"""Checks shared by the tests of notebooks 06-11's exercises (test_nb06.py ... test_nb11.py)."""

from __future__ import annotations

import inspect
import re

import pytest

from curiousq.exercises import EXERCISES, check


def names(notebook: str) -> list[str]:
    """The exercises of one notebook, in order."""
    return [name for name, ex in EXERCISES.items() if ex.notebook == notebook]


def assert_hint_ladder(name: str) -> None:
    """Two or three non-empty hints, none holding a line of the reference's code."""
    ex = EXERCISES[name]
    assert 2 <= len(ex.hints) <= 3 and all(isinstance(h, str) and h.strip() for h in ex.hints)
    try:
        body = inspect.getsource(ex.reference).splitlines()[1:]
    except (OSError, TypeError):
        body = []
    code = [line.strip() for line in body if line.strip() and not line.strip().startswith("#")]
    for hint in ex.hints:
        assert not any(len(line) > 25 and line in hint for line in code), hint


def assert_reference_passes_and_mistakes_named(name: str) -> None:
    """The reference passes; every named mistake (at least two) fails with its own diagnosis."""
    ex = EXERCISES[name]
    assert check(name, ex.reference)
    assert len(ex.mistakes) >= 2
    for label, wrong in ex.mistakes.items():
        with pytest.raises(AssertionError, match="likely mistake: " + re.escape(label)):
            check(name, wrong)
