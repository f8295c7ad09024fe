"""Checks the exercise tests share (test_every_exercise.py, test_nb00.py ... test_nb11.py).

- :func:`exercises_of`: one notebook's exercises, in order;
- :func:`assert_reference_passes`, :func:`assert_mistake_named`: the reference
  passes ``check``; a named mistake fails with its own diagnosis after
  "likely mistake:";
- :func:`assert_stub_not_done`: a stub (``NotImplementedError``) is "not done", not a failure;
- :func:`held_reference_lines`: the lines of the reference's code a hint gives away.
"""

from __future__ import annotations

import inspect
import re

import pytest

from curiousq.exercises import EXERCISES, check


def exercises_of(notebook: str) -> list[str]:
    """The exercises of one notebook, in order."""
    return [name for name, ex in EXERCISES.items() if ex.notebook == notebook]


def assert_reference_passes(name: str) -> None:
    assert check(name, EXERCISES[name].reference) is True


def assert_mistake_named(name: str, label: str) -> None:
    """The mistake ``label`` fails ``check`` and the message names it as the likely mistake.

    The label follows "likely mistake: " directly, or (a build exercise's outcome)
    after what the outcome measured, e.g. "likely mistake: only 67% ...: <label>".
    """
    with pytest.raises(AssertionError) as info:
        check(name, EXERCISES[name].mistakes[label])
    pattern = r"likely mistake: (?:[^\n]*: )?" + re.escape(label)
    assert re.search(pattern, str(info.value)), f"{name}: {label!r} not named in\n{info.value}"


def assert_stub_not_done(name: str, stub) -> None:
    assert check(name, stub) is False


def _code_lines(obj) -> list[str]:
    """The lines of ``obj``'s source longer than 25 characters, but for comments and
    its ``def``/``class`` line (a hint may spell out the signature)."""
    try:
        lines = [line.strip() for line in inspect.getsource(obj).splitlines()]
    except (TypeError, OSError):
        return []
    while lines and lines[0].startswith("@"):
        lines = lines[1:]  # decorators
    if lines and lines[0].startswith(("def ", "class ")):
        lines = lines[1:]
    return [line for line in lines if len(line) > 25 and not line.startswith("#")]


def held_reference_lines(name: str, rung: str) -> list[str]:
    """The lines of the reference's code that hint ``rung`` holds (whitespace ignored)."""
    squashed = re.sub(r"\s+", "", rung)
    return [
        line
        for line in _code_lines(EXERCISES[name].reference)
        if re.sub(r"\s+", "", line) in squashed
    ]
