"""``curiousq.exercises``: the checker accepts the right answer, rejects wrong ones, and
lets a stub through as "not done yet"."""

from __future__ import annotations

import numpy as np
import pytest

from curiousq.exercises import EXERCISES, check, reveal

NAMES = sorted(EXERCISES)
# the exercises whose reference is an answer (a bug exercise's reference is the implementation
# the student's test runs on); the compared ones have cases to compare on
ANSWERED = sorted(n for n, ex in EXERCISES.items() if ex.kind != "bug")
COMPARED = sorted(n for n, ex in EXERCISES.items() if ex.kind == "write" and ex.cases is not None)


def perturbed(value):
    """The value, slightly wrong: +1e-3 on floats, +1 on integers (first entry of a tuple)."""
    if isinstance(value, tuple):
        return (perturbed(value[0]), *value[1:])
    arr = np.asarray(value)
    if arr.dtype.kind in "biu":
        return arr + 1
    return arr + 1e-3


@pytest.mark.parametrize("name", ANSWERED)
def test_the_reference_passes(name, capsys):
    assert check(name, EXERCISES[name].reference) is True
    assert f"✓ {name}" in capsys.readouterr().out


@pytest.mark.parametrize("name", COMPARED)
def test_a_wrong_answer_fails(name):
    reference = EXERCISES[name].reference
    with pytest.raises(AssertionError, match=f"{name}: (edge|random) case 0 differs"):
        check(name, lambda **kw: perturbed(reference(**kw)))


# a build exercise's stub is a component of its own shape (a class, a subclass of a seam):
# its notebook's stub is run unfilled by the notebook tests
@pytest.mark.parametrize("name", sorted(n for n, ex in EXERCISES.items() if ex.kind != "build"))
def test_a_stub_is_not_done_yet(name, capsys):
    def stub(*args, **kwargs):
        raise NotImplementedError

    assert check(name, stub) is False
    assert "not done yet" in capsys.readouterr().out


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


def test_every_notebook_has_exercises():
    # 00-10 since the first course; 11's exercises join as they are written
    assert {ex.notebook for ex in EXERCISES.values()} >= {f"{i:02d}" for i in range(11)}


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


# every typical wrong answer an exercise names is rejected, and named in the message
MISTAKES = [(n, label) for n, ex in EXERCISES.items() if ex.kind != "bug" for label in ex.mistakes]


@pytest.mark.parametrize(("name", "label"), MISTAKES)
def test_every_named_mistake_is_rejected_with_its_diagnosis(name, label):
    with pytest.raises(AssertionError) as err:
        check(name, EXERCISES[name].mistakes[label])
    assert label in str(err.value)


@pytest.mark.parametrize("name", NAMES)
def test_every_exercise_has_a_hint_ladder_and_two_mistakes(name):
    ex = EXERCISES[name]
    assert 2 <= len(ex.hints) <= 3
    assert all(isinstance(h, str) and h.strip() for h in ex.hints)
    assert len(set(ex.hints)) == len(ex.hints)
    if ex.kind != "bug":  # a bug exercise's wrong variant is its buggy implementation
        assert len(ex.mistakes) >= 2
