"""What every exercise of notebooks 00-05 must satisfy (used by test_nb00.py ... test_nb05.py).

- the reference passes ``check``;
- every named mistake is rejected, with its own diagnosis in the message;
- a stub (``NotImplementedError``) is "not done", not a failure;
- the hint ladder has 2-3 non-empty rungs, none holding more than one line of the
  reference's code (the formula line).
"""

from __future__ import annotations

import inspect
import re

import pytest

from curiousq.exercises import EXERCISES, check


def exercises_of(notebook: str) -> list[str]:
    return [name for name, ex in EXERCISES.items() if ex.notebook == notebook]


def assert_reference_passes(name: str, answer=None) -> None:
    ex = EXERCISES[name]
    assert check(name, ex.reference if answer is None else answer) is True


def assert_mistakes_named(name: str, minimum: int = 2) -> None:
    ex = EXERCISES[name]
    assert len(ex.mistakes) >= minimum, f"{name} names {len(ex.mistakes)} mistakes"
    for label, wrong in ex.mistakes.items():
        with pytest.raises(AssertionError) as info:
            check(name, wrong)
        assert label in str(info.value), f"{name}: {label!r} not named in\n{info.value}"


def assert_stub_not_done(name: str, stub) -> None:
    assert check(name, stub) is False


def _code_lines(obj) -> list[str]:
    try:
        source = inspect.getsource(obj)
    except (TypeError, OSError):
        return []
    lines = [line.strip() for line in source.splitlines()]
    # the lines that do the work (not the def line, docstrings, comments or one-word lines)
    return [
        line
        for line in lines
        if len(line) > 25 and not line.startswith(("def ", "class ", "#", '"', "'", "return", "@"))
    ]


def assert_hint_ladder(name: str) -> None:
    ex = EXERCISES[name]
    assert 2 <= len(ex.hints) <= 3, f"{name} has {len(ex.hints)} hints"
    assert all(isinstance(h, str) and h.strip() for h in ex.hints)
    reference_code = _code_lines(ex.reference)
    for rung in ex.hints:
        squashed = re.sub(r"\s+", "", rung)
        held = [line for line in reference_code if re.sub(r"\s+", "", line) in squashed]
        # the last rung may give the formula line, never the reference's code as a whole
        assert len(held) <= 1, f"{name}: a hint holds the reference's lines {held}"
