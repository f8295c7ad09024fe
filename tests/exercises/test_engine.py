"""The exercise engine: cases and edge cases, named diagnoses, hints, build and bug
exercises, reveal's judgments, the grade log, and bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from curiousq.exercises import EXERCISES, UnknownExercise, check, close_enough, hint, reveal
from curiousq.exercises.engine import (
    GRADE_LOG,
    Exercise,
    generic_diagnosis,
    register,
    registry,
    same,
)


def relu_grad(x, grad_out):
    return grad_out * (x > 0)


def relu_case(rng):
    x = rng.normal(size=(2, 3))
    return {"x": x, "grad_out": rng.normal(size=x.shape)}


RELU = Exercise(
    "test_relu",
    "03",
    "x, grad_out",
    relu_grad,
    relu_case,
    edge_cases=[{"x": np.array([[0.0, -1.0, 2.0]]), "grad_out": np.array([[1.0, 2.0, 3.0]])}],
    mistakes={
        "the mask x >= 0 (the subgradient at 0 is 0)": lambda x, grad_out: grad_out * (x >= 0),
        "the input in place of the gradient": lambda x, grad_out: x * (x > 0),
    },
    hints=["the concept", "the shapes", "the formula line"],
)


class Counter:
    """A 'component': counts, like a tiny buffer."""

    def __init__(self, size):
        self.counts = np.zeros(size, dtype=int)

    def add(self, i):
        self.counts[i] += 1

    def total(self):
        return int(self.counts.sum())


def drive(cls, size, adds):
    c = cls(size)
    for i in adds:
        c.add(i)
    return c.counts.copy()


def counter_outcome(cls):
    c = cls(3)
    for i in [0, 1, 1, 2]:
        c.add(i)
    return c.total() == 4, f"total {c.total()} after 4 adds (4 expected)"


COUNTER = Exercise(
    "test_counter",
    "05",
    "class Counter(size): add(i), total()",
    Counter,
    lambda rng: {"size": 4, "adds": [int(i) for i in rng.integers(0, 4, size=6)]},
    kind="build",
    apply=lambda cls, case: drive(cls, **case),
    outcome=counter_outcome,
)


def masked_target(reward, q_next, gamma, terminated):
    return reward + gamma * np.where(terminated, 0.0, q_next.max(axis=1))


def late_mask_target(reward, q_next, gamma, terminated):
    return np.where(terminated, 0.0, reward + gamma * q_next.max(axis=1))  # the reward is lost


BUG = Exercise("test_mask_bug", "06", "impl", masked_target, kind="bug", buggy=late_mask_target)


@pytest.fixture
def exercises():
    """The test exercises, registered for one test and removed after it."""
    register([RELU, COUNTER, BUG])
    yield
    for ex in (RELU, COUNTER, BUG):
        del registry()[ex.name]


@pytest.fixture
def grade_log(tmp_path, monkeypatch):
    path = tmp_path / "grades.jsonl"
    monkeypatch.setenv(GRADE_LOG, str(path))

    def lines():
        return [json.loads(line) for line in path.read_text().splitlines()] if path.exists() else []

    return lines


# ------------------------------------------------------------------ write it


def test_the_right_answer_passes_on_edge_and_random_cases(exercises, capsys):
    assert check("test_relu", relu_grad, n_cases=4) is True
    assert "✓ test_relu: agrees with curiousq on 5 cases" in capsys.readouterr().out


def test_edge_cases_run_first(exercises):
    seen = []

    def spy(x, grad_out):
        seen.append(x.copy())
        return relu_grad(x, grad_out)

    check("test_relu", spy, n_cases=2)
    assert len(seen) == 3
    assert np.array_equal(seen[0], RELU.edge_cases[0]["x"])
    labels = [label for label, _ in RELU.all_cases(2)]
    assert labels == ["edge case 0", "random case 0", "random case 1"]


def test_a_mistake_only_the_edge_case_shows_is_caught_and_named(exercises):
    wrong = RELU.mistakes["the mask x >= 0 (the subgradient at 0 is 0)"]
    # on random normal inputs no entry is exactly 0: only the edge case tells them apart
    for _, case in RELU.all_cases(5)[1:]:
        assert same(relu_grad(**case), wrong(**case))
    with pytest.raises(AssertionError) as err:
        check("test_relu", lambda x, grad_out: grad_out * (x >= 0))
    message = str(err.value)
    assert message.startswith("test_relu: edge case 0 differs from curiousq")
    assert "likely mistake: the mask x >= 0 (the subgradient at 0 is 0)" in message
    assert "hint('test_relu')" in message


def test_the_second_named_mistake_is_named(exercises):
    with pytest.raises(AssertionError, match="likely mistake: the input in place of the gradient"):
        check("test_relu", lambda x, grad_out: np.maximum(x, 0.0))


def test_an_unnamed_mistake_gets_a_generic_diagnosis(exercises):
    with pytest.raises(AssertionError, match="off by the factor 1/2"):
        check("test_relu", lambda x, grad_out: 0.5 * relu_grad(x, grad_out))
    with pytest.raises(AssertionError, match=r"off by the factor -1 \(the wrong sign\)"):
        check("test_relu", lambda x, grad_out: -relu_grad(x, grad_out))
    with pytest.raises(AssertionError, match=r"shape \(3,\) where \(1, 3\) was expected"):
        check("test_relu", lambda x, grad_out: relu_grad(x, grad_out)[0])
    with pytest.raises(AssertionError, match="returned None"):
        check("test_relu", lambda x, grad_out: None)


def test_generic_diagnoses():
    e = np.array([1.0, 2.0, 3.0])
    assert generic_diagnosis(e, e / 2) == "off by the factor 1/2"
    assert generic_diagnosis(e, e * 1.5) == "off by the factor 1.5"
    assert generic_diagnosis(e, e + 0.25) == "off by the constant 0.25 everywhere"
    assert generic_diagnosis(e, np.array([1.0, 5.0, 3.0])) == ""  # nothing recognisable
    assert "inf or nan" in generic_diagnosis(e, np.array([1.0, np.inf, 3.0]))
    assert generic_diagnosis((e, e), (e, 2 * e)) == "entry 1 differs (off by the factor 2)"
    assert generic_diagnosis((e, e), [e]) == "expected a tuple of 2, got 1 values"
    assert generic_diagnosis((e, e), e) == "expected a tuple of 2, got a ndarray"


def test_a_variant_equal_to_the_reference_is_not_blamed():
    # the mistake agrees with the reference on this case: the diagnosis must not name it
    ex = Exercise(
        "t", "03", "x", lambda x: x * 2, mistakes={"the square": lambda x: x**2}, edge_cases=[]
    )
    case = {"x": np.array([2.0])}  # x * 2 == x ** 2 here
    from curiousq.exercises.engine import diagnose

    assert "the square" not in diagnose(ex, case, np.array([4.0]), np.array([5.0]))


def test_same_compares_integers_exactly_and_tuples_entrywise():
    assert same(np.array([1, 2]), np.array([1, 2]))
    assert not same(np.array([1, 2]), np.array([1, 3]))
    assert same((1.0, np.zeros(2)), [1.0 + 1e-12, np.zeros(2)])
    assert not same((1.0, np.zeros(2)), (1.0,))
    assert not same(np.zeros(2), np.zeros(3))
    assert same(None, None) and not same(np.zeros(1), None)
    assert same("left", "left") and not same("left", "right")


def test_a_stub_is_not_done(exercises, capsys):
    def stub(x, grad_out):
        raise NotImplementedError

    assert check("test_relu", stub) is False
    assert "test_relu: not done yet" in capsys.readouterr().out


def test_the_inputs_are_copies(exercises):
    def vandal(x, grad_out):
        out = relu_grad(x, grad_out)
        x[...] = np.nan
        return out

    assert check("test_relu", vandal) is True
    assert RELU.edge_cases[0]["x"][0, 2] == 2.0


# ------------------------------------------------------------------ bad input


def test_a_wrong_signature_names_both(exercises):
    with pytest.raises(TypeError, match=r"test_relu: <lambda>\(x\) cannot take .*\(x, grad_out\)"):
        check("test_relu", lambda x: x)
    # keyword-only catch-alls are fine
    assert check("test_relu", lambda **kw: relu_grad(**kw)) is True


def test_an_answer_that_raises_raises_with_the_case_named(exercises):
    def broken(x, grad_out):
        raise ZeroDivisionError("mine")

    with pytest.raises(ZeroDivisionError, match="mine") as err:
        check("test_relu", broken)
    assert any("on its edge case 0" in note for note in err.value.__notes__)


def test_unknown_names_list_the_known_ones(exercises):
    with pytest.raises(UnknownExercise) as err:
        check("nope", relu_grad)
    message = str(err.value)
    assert message.startswith("no exercise 'nope'; the exercises are (by notebook)")
    for name in EXERCISES:
        assert name in message
    assert isinstance(err.value, KeyError)
    with pytest.raises(KeyError, match="no exercise 'nope'"):
        hint("nope")
    with pytest.raises(KeyError, match="no exercise 3"):
        hint(3)


def test_other_bad_arguments(exercises):
    with pytest.raises(TypeError, match="fn must be a function, got int"):
        check("test_relu", 3)
    with pytest.raises(TypeError, match="your test must be a function"):
        check("test_mask_bug", "assert")
    with pytest.raises(ValueError, match="n_cases must be a positive int"):
        check("test_relu", relu_grad, n_cases=0)
    with pytest.raises(ValueError, match="level must be a positive int"):
        hint("test_relu", 0)


def test_exercise_definitions_are_validated():
    with pytest.raises(ValueError, match="kind: expected one of"):
        Exercise("x", "01", "a", abs, kind="guess")
    with pytest.raises(ValueError, match="needs its buggy version"):
        Exercise("x", "01", "impl", abs, kind="bug")
    with pytest.raises(ValueError, match="two digits"):
        Exercise("x", "1", "a", abs)
    with pytest.raises(ValueError, match="defined twice"):
        register([Exercise("state_value", "01", "q", abs)])
    with pytest.raises(TypeError, match="expected Exercise objects"):
        register(["state_value"])


# ------------------------------------------------------------------ build it


def test_a_built_component_passes_its_cases_and_its_outcome(exercises, capsys):
    assert check("test_counter", Counter) is True
    out = capsys.readouterr().out
    assert "✓ test_counter: agrees with curiousq on 5 cases; total 4 after 4 adds" in out


def test_a_component_that_fails_its_cases(exercises):
    class OffByOne(Counter):
        def add(self, i):
            self.counts[min(i + 1, len(self.counts) - 1)] += 1

    with pytest.raises(AssertionError, match="test_counter: random case 0 differs"):
        check("test_counter", OffByOne)


def test_a_component_that_fails_its_outcome(exercises):
    class WrongTotal(Counter):
        def total(self):
            return int(self.counts.sum()) - 1

    with pytest.raises(AssertionError, match=r"the outcome fails: total 3 after 4 adds"):
        check("test_counter", WrongTotal)


def test_an_unfinished_component_is_not_done(exercises, capsys):
    class Stub:
        def __init__(self, size):
            raise NotImplementedError

    assert check("test_counter", Stub) is False
    assert "not done yet" in capsys.readouterr().out


def test_an_outcome_must_return_a_verdict():
    ex = Exercise("t_bad_outcome", "05", "f", abs, kind="build", outcome=lambda f: True)
    register([ex])
    try:
        with pytest.raises(TypeError, match="must return \\(passed, message\\)"):
            check("t_bad_outcome", abs)
    finally:
        del registry()["t_bad_outcome"]


# ------------------------------------------------------------------ find the bug


def exposing_test(impl):
    y = impl(np.array([1.0]), np.array([[2.0, 3.0]]), 0.5, np.array([True]))
    assert np.allclose(y, [1.0]), f"a terminal transition's target is its reward, got {y}"


def test_a_test_that_exposes_the_bug_passes(exercises, capsys):
    assert check("test_mask_bug", exposing_test) is True
    out = capsys.readouterr().out
    assert "passes on the correct implementation and fails on the buggy one" in out
    assert "a terminal transition's target is its reward" in out


def test_a_test_that_misses_the_bug_fails(exercises):
    def weak(impl):  # only non-terminal transitions: both agree there
        y = impl(np.array([1.0]), np.array([[2.0, 3.0]]), 0.5, np.array([False]))
        assert np.allclose(y, [2.5])

    with pytest.raises(AssertionError, match="passes on the buggy implementation too"):
        check("test_mask_bug", weak)


def test_a_test_that_fails_the_correct_version_fails(exercises):
    def too_strict(impl):
        assert np.allclose(impl(np.array([1.0]), np.array([[2.0]]), 0.5, np.array([True])), [0])

    with pytest.raises(AssertionError, match="fails on the correct implementation"):
        check("test_mask_bug", too_strict)


def test_an_unwritten_test_is_not_done(exercises):
    def stub(impl):
        raise NotImplementedError

    assert check("test_mask_bug", stub) is False


# ------------------------------------------------------------------ hints


def test_the_hint_ladder(exercises, capsys):
    hint("test_relu")
    out = capsys.readouterr().out
    assert "hint 1/3 for test_relu: the concept" in out and "hint('test_relu', 2)" in out
    hint("test_relu", 2)
    assert "hint 2/3 for test_relu: the shapes" in capsys.readouterr().out
    hint("test_relu", 3)
    out = capsys.readouterr().out
    assert "the formula line" in out and "that was the last hint" in out
    hint("test_relu", 9)  # past the end: the last rung again
    assert "hint 3/3" in capsys.readouterr().out
    hint("test_counter")  # no ladder
    assert "no hints for this exercise" in capsys.readouterr().out


# ------------------------------------------------------------------ reveal


@pytest.mark.parametrize(
    ("prediction", "measured", "right"),
    [
        (0.5, 0.52, True),
        (0.5, 0.9, False),
        (0.1, 1 / 12, False),  # 20 % off
        (0.08, 1 / 12, True),
        (0, 0.0038, False),  # small values: the order of magnitude, and 0 is not one
        (0.003, 0.0038, True),
        (0.001, 0.0038, False),  # a factor 3.8: another order of magnitude
        (-0.003, 0.0038, False),
        (0, 0.0, True),
        (1e-3, 0.0, False),
        (37, 40, True),
        (30, 40, False),
        ("False", False, True),
        ("false", np.bool_(False), True),
        ("no", False, True),
        ("yes", True, True),
        ("True", False, False),
        (False, "False", True),
        (True, np.bool_(True), True),
        (1, True, True),
        ("maybe", True, False),
        (True, 0.9, False),
        ("Left", "left ", True),
        ("up", "left", False),
        ("up", 0.9, False),
        ("0.5", 0.5, True),
        ([0, 0, 0.5, 0.5], np.array([0.0, 0.001, 0.499, 0.5]), True),  # the array's scale
        ([1, 0], np.array([0.5, 0.5, 0.0]), False),
        ([0.25] * 4, np.full(4, 0.25), True),
    ],
)
def test_reveal_judges_against_the_scale_of_the_answer(prediction, measured, right, capsys):
    assert close_enough(prediction, measured) is right
    assert reveal(prediction, measured) is right
    assert ("right" if right else "not quite") in capsys.readouterr().out


def test_reveal_waits_for_a_prediction(capsys):
    assert reveal(None, 3.0, "the answer") is None
    assert "write your prediction of the answer first" in capsys.readouterr().out
    with pytest.raises(ValueError, match="rtol"):
        reveal(1.0, 1.0, rtol=-1)


# ------------------------------------------------------------------ the grade log


def test_every_result_is_logged(exercises, grade_log):
    def stub(x, grad_out):
        raise NotImplementedError

    check("test_relu", stub)
    check("test_relu", relu_grad)
    with pytest.raises(AssertionError):
        check("test_relu", lambda x, grad_out: -relu_grad(x, grad_out))
    with pytest.raises(TypeError):
        check("test_relu", lambda y: y)
    check("test_counter", Counter)
    check("test_mask_bug", exposing_test)
    hint("test_relu", 2)
    lines = grade_log()
    assert lines.pop() == {
        "exercise": "test_relu",
        "notebook": "03",
        "kind": "write",
        "status": "hint",
        "message": "hint 2 of 3",
    }
    assert [(d["exercise"], d["status"]) for d in lines] == [
        ("test_relu", "not-done"),
        ("test_relu", "passed"),
        ("test_relu", "failed"),
        ("test_relu", "failed"),
        ("test_counter", "passed"),
        ("test_mask_bug", "passed"),
    ]
    assert lines[2]["notebook"] == "03" and lines[2]["kind"] == "write"
    assert "the wrong sign" in lines[2]["message"]
    assert lines[3]["message"].startswith("TypeError: test_relu:")
    assert [d["kind"] for d in lines[4:]] == ["build", "bug"]


def test_nothing_is_logged_without_the_variable(exercises, tmp_path, monkeypatch):
    monkeypatch.delenv(GRADE_LOG, raising=False)
    monkeypatch.chdir(tmp_path)
    check("test_relu", relu_grad)
    assert list(tmp_path.iterdir()) == []
