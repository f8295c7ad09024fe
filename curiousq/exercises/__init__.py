"""Checked exercises: the notebooks' "write it", "build it" and "find the bug" exercises.

Every notebook ends with exercises. A "write it" exercise gives a stub,

>>> def my_q_learning_update(q_sa, reward, q_next, alpha, gamma, terminated):
...     raise NotImplementedError

and a call ``check("q_learning_update", my_q_learning_update)``. :func:`check`
runs the exercise's fixed edge cases, then a few seeded random inputs, calls
the student's function and the library's reference on each, and compares
(a stub reports "not done yet"; a wrong answer raises ``AssertionError`` with
the likely mistake). A "build it" exercise passes a component that the check
plugs into the library's pipeline and judges by its outcome; a "find the bug"
exercise passes a test that must pass on a correct implementation and fail on
a buggy one. :func:`hint` gives an exercise's hints one rung at a time,
:func:`reveal` judges a predict-then-run answer. The engine is
:mod:`curiousq.exercises.engine`; each notebook's exercises are in
``curiousq.exercises.nb00`` ... ``nb11``.

The references are curiousq's public functions (or a small composition of
them), so the exercises test the same equations the library is tested on.
:data:`EXERCISES` lists them by name, in the notebooks' order.
"""

from __future__ import annotations

from curiousq.exercises import (
    nb00,
    nb01,
    nb02,
    nb03,
    nb04,
    nb05,
    nb06,
    nb07,
    nb08,
    nb09,
    nb10,
    nb11,
)
from curiousq.exercises.engine import (
    GRADE_LOG,
    Exercise,
    UnknownExercise,
    check,
    close_enough,
    hint,
    register,
    registry,
    reveal,
)

NOTEBOOK_MODULES = (nb00, nb01, nb02, nb03, nb04, nb05, nb06, nb07, nb08, nb09, nb10, nb11)

for _module in NOTEBOOK_MODULES:
    register(_module.EXERCISES)

EXERCISES: dict[str, Exercise] = registry()
"""Exercise name -> :class:`Exercise`, in the notebooks' order."""

__all__ = [
    "EXERCISES",
    "GRADE_LOG",
    "NOTEBOOK_MODULES",
    "Exercise",
    "UnknownExercise",
    "check",
    "close_enough",
    "hint",
    "reveal",
]
