"""``curiousq.exercises``: the checker rejects a slightly wrong answer, draws seeded cases, and
handles bad arguments; ``reveal`` judges predictions.

What every exercise must satisfy (the reference passes, each named mistake is rejected
with its diagnosis, a stub is not done, the hint ladder) is tests/exercises/
test_every_exercise.py; the engine's own behaviour is tests/exercises/test_engine.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from curiousq.exercises import EXERCISES, check, reveal

NAMES = sorted(EXERCISES)
# the exercises whose reference is an answer (a bug exercise's reference is the implementation
# the student's test runs on); the compared ones have cases to compare on
COMPARED = sorted(n for n, ex in EXERCISES.items() if ex.kind == "write" and ex.cases is not None)


def perturbed(value):
    """The value, slightly wrong: +1e-3 on floats, +1 on integers (first entry of a tuple)."""
    if isinstance(value, tuple):
        return (perturbed(value[0]), *value[1:])
    arr = np.asarray(value)
    if arr.dtype.kind in "biu":
        return arr + 1
    return arr + 1e-3


@pytest.mark.parametrize("name", COMPARED)
def test_a_wrong_answer_fails(name):
    reference = EXERCISES[name].reference
    with pytest.raises(AssertionError, match=f"{name}: (edge|random) case 0 differs"):
        check(name, lambda **kw: perturbed(reference(**kw)))


def equal(a, b) -> bool:
    """Deep equality of two drawn cases: arrays by value, lists and dicts entrywise, objects
    by their attributes."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(equal(a[k], b[k]) for k in a)
    if isinstance(a, list | tuple):
        return type(a) is type(b) and len(a) == len(b) and all(map(equal, a, b))
    if isinstance(a, np.random.Generator):
        return isinstance(b, np.random.Generator) and equal(
            a.bit_generator.state, b.bit_generator.state
        )
    if isinstance(a, np.ndarray) or np.isscalar(a):
        try:
            return bool(np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True))
        except TypeError:  # not numbers: no NaN to worry about
            return bool(np.array_equal(np.asarray(a), np.asarray(b)))
    if type(a).__eq__ is not object.__eq__:  # the object's own idea of equal
        return bool(a == b)
    if hasattr(a, "__dict__"):  # an object's own generator (a space's) is not the case's draw
        own = {k: v for k, v in vars(a).items() if not isinstance(v, np.random.Generator)}
        theirs = {k: v for k, v in vars(b).items() if not isinstance(v, np.random.Generator)}
        return type(a) is type(b) and equal(own, theirs)
    return a == b


@pytest.mark.parametrize("name", NAMES)
def test_cases_are_seeded(name):
    ex = EXERCISES[name]
    if ex.cases is None:
        pytest.skip("no random cases")
    a = ex.cases(np.random.default_rng([0, 3]))
    b = ex.cases(np.random.default_rng([0, 3]))
    assert equal(a, b)
    assert not equal(a, ex.cases(np.random.default_rng([1, 3])))  # the seed matters
    if ex.kind == "write":  # the signature lists the arguments the student's function receives
        assert set(a) == {s.strip() for s in ex.signature.split(",")}


def test_wrong_shape_fails():
    with pytest.raises(AssertionError, match="differs"):
        check("state_value", lambda q: q.max(axis=-1, keepdims=True))


def test_changing_the_inputs_in_place_does_no_harm():
    def vandal(q_sa, reward, q_next, alpha, gamma, terminated):
        out = q_sa + alpha * (reward + gamma * np.where(terminated, 0, q_next.max(1)) - q_sa)
        q_sa[...] = np.nan  # the checker passed a copy
        return out

    assert check("q_learning_update", vandal) is True


def test_other_errors_propagate():
    def broken(q):
        raise ZeroDivisionError("mine")

    with pytest.raises(ZeroDivisionError, match="mine"):
        check("state_value", broken)


def test_bad_arguments():
    with pytest.raises(KeyError, match="no exercise 'nope'"):
        check("nope", lambda: None)
    with pytest.raises(TypeError, match="fn must be a function"):
        check("state_value", 3)
    with pytest.raises(ValueError, match="n_cases must be a positive int"):
        check("state_value", np.max, n_cases=0)


def test_reveal(capsys):
    assert reveal(None, 3.0) is None
    assert "write your prediction" in capsys.readouterr().out
    assert reveal(0.5, 0.52) is True
    assert reveal(0.5, 0.9) is False
    assert reveal("left", "left") is True
    assert reveal("up", 0.9) is False
    assert reveal([0, 0, 0.5, 0.5], np.array([0.0, 0.001, 0.499, 0.5])) is True
    assert reveal([1, 0], np.array([0.5, 0.5, 0.0])) is False
    assert reveal(True, np.bool_(True)) is True
