"""What every exercise of notebooks 00-11 satisfies, one parametrized test each:

- the reference passes ``check`` (not a bug exercise: its reference is the
  implementation a student's test runs on);
- it names at least two mistakes, and each is rejected with its own diagnosis;
- a stub (a function, or for a class a constructor, raising
  ``NotImplementedError``) is "not done";
- the hint ladder has 2-3 non-empty rungs and gives away no line of the
  reference's code, except the formula line in the last rung of the exercises
  in :data:`FORMULA_IN_LAST_RUNG`.

Each notebook's own tests (build outcomes, seams, bug exercises) are in test_nbNN.py.
"""

from __future__ import annotations

import inspect

import pytest
from exercise_checks import (
    assert_mistake_named,
    assert_reference_passes,
    assert_stub_not_done,
    held_reference_lines,
)

from curiousq.exercises import EXERCISES

ALL = list(EXERCISES)
CHECKED = [name for name, ex in EXERCISES.items() if ex.kind != "bug"]
MISTAKES = [(name, label) for name in CHECKED for label in EXERCISES[name].mistakes]

FORMULA_IN_LAST_RUNG = {"distance_map", "boltzmann_probabilities"}
"""The exercises whose last hint gives the reference's formula line (one line, no more)."""


def test_every_notebook_has_exercises():
    assert sorted({ex.notebook for ex in EXERCISES.values()}) == [f"{i:02d}" for i in range(12)]


@pytest.mark.parametrize("name", CHECKED)
def test_reference_passes(name):
    assert_reference_passes(name)


@pytest.mark.parametrize("name", CHECKED)
def test_at_least_two_mistakes_are_named(name):
    assert len(EXERCISES[name].mistakes) >= 2, EXERCISES[name].mistakes


@pytest.mark.parametrize(("name", "label"), MISTAKES)
def test_a_named_mistake_is_rejected_with_its_diagnosis(name, label):
    assert_mistake_named(name, label)


SUBCLASS_ASKED = {"icm_losses"}
"""The build exercises that take a subclass of their reference (nb07.LossSeamICM)."""


@pytest.mark.parametrize("name", ALL)
def test_a_stub_is_not_done(name):
    ex = EXERCISES[name]
    if inspect.isclass(ex.reference) and ex.kind != "bug":  # a bug exercise takes a test
        bases = (ex.reference,) if name in SUBCLASS_ASKED else ()

        class Stub(*bases):
            def __init__(self, *args, **kwargs):
                raise NotImplementedError

    else:

        def Stub(*args, **kwargs):
            raise NotImplementedError

    assert_stub_not_done(name, Stub)


@pytest.mark.parametrize("name", ALL)
def test_hint_ladder(name):
    hints = EXERCISES[name].hints
    assert 2 <= len(hints) <= 3, f"{name} has {len(hints)} hints"
    assert all(isinstance(h, str) and h.strip() for h in hints)
    *first, last = hints
    for rung in first:
        assert held_reference_lines(name, rung) == [], f"{name}: {rung!r}"
    held = held_reference_lines(name, last)
    assert len(held) <= (1 if name in FORMULA_IN_LAST_RUNG else 0), f"{name}: gives {held}"


def test_the_formula_hints_do_give_the_formula_line():
    # so FORMULA_IN_LAST_RUNG names no exercise that no longer needs it
    for name in FORMULA_IN_LAST_RUNG:
        assert len(held_reference_lines(name, EXERCISES[name].hints[-1])) == 1, name
