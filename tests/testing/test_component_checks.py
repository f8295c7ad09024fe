"""Mutation tests of the component checks, bad input, the pytest helper, import hygiene."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from learners import (
    AddingTree,
    ArrayReplay,
    BoundaryLeftTree,
    CumsumTree,
    EpsAfterPowerReplay,
    FirstWinsTree,
    MinNormalisedReplay,
    NeverUpdatedReplay,
    NumpyDueling,
    PlainErrorReplay,
    ReferenceLearner,
    RunsOffTree,
    UnnormalisedReplay,
)

from curiousq import nn, testing
from curiousq.replay import SumTree

# ------------------------------------------------------------------ the sum tree


@pytest.mark.parametrize("tree", [SumTree, CumsumTree])
def test_correct_sum_trees_pass(tree):
    report = testing.check_sum_tree(tree)
    assert report.passed, str(report)
    assert [s.name for s in report.subchecks] == list(testing.check_sum_tree.subchecks)


@pytest.mark.parametrize(
    ("tree", "diagnosis"),
    [
        (BoundaryLeftTree, "a query on a boundary"),
        (AddingTree, "adds the new priority"),
        (FirstWinsTree, "keeps its first value"),
        (RunsOffTree, "runs past the last leaf"),
    ],
)
def test_wrong_sum_trees_fail_with_their_diagnosis(tree, diagnosis):
    report = testing.check_sum_tree(tree)
    assert not report.passed
    assert diagnosis in report.diagnosis, str(report)
    assert report.first_failure.case is not None


class ScalarTree:
    """The textbook tree: one leaf per update, one query per find (a list, no heap)."""

    def __init__(self, capacity):
        self.p = [0.0] * capacity

    def total(self):
        return sum(self.p)

    def update(self, i, value):
        self.p[i] = value

    def find(self, q):
        run = 0.0
        last = max(i for i, p in enumerate(self.p) if p > 0)
        for i, p in enumerate(self.p):
            if p > 0 and q < run + p:
                return i
            run += p
        return last


def test_a_scalar_tree_is_checked_through_vectorized_tree():
    assert testing.check_sum_tree(testing.vectorized_tree(ScalarTree)).passed

    class Adds(ScalarTree):
        def update(self, i, value):
            self.p[i] += value

    report = testing.check_sum_tree(testing.vectorized_tree(Adds))
    assert "adds the new priority" in report.diagnosis


def test_a_tree_without_find_or_that_raises_gets_a_clear_report():
    class NoFind:
        def __init__(self, capacity):
            self.total = 0.0

        def update(self, indices, values):
            pass

    report = testing.check_sum_tree(NoFind)
    assert not report.passed
    assert "AttributeError" in report.first_failure.message
    assert "your tree.find" in report.first_failure.message

    class Broken(CumsumTree):
        def __init__(self, capacity):
            raise RuntimeError("boom")

    message = testing.check_sum_tree(Broken).first_failure.message
    assert "RuntimeError: boom" in message and "constructing your tree" in message
    assert testing.check_sum_tree(3).subchecks[0].name == "input"


# ------------------------------------------------------------------ prioritized replay


@pytest.mark.parametrize("replay", [testing.ReferenceReplay, ArrayReplay])
def test_correct_replays_pass(replay):
    report = testing.check_prioritized_replay(replay)
    assert report.passed, str(report)


@pytest.mark.parametrize(
    ("replay", "diagnosis"),
    [
        (UnnormalisedReplay, "not normalised by their max"),
        (MinNormalisedReplay, "smallest weight"),
        (EpsAfterPowerReplay, "eps added after the power"),
        (PlainErrorReplay, "without eps and alpha"),
        (NeverUpdatedReplay, "still uniform"),
    ],
)
def test_wrong_replays_fail_with_their_diagnosis(replay, diagnosis):
    report = testing.check_prioritized_replay(replay)
    assert not report.passed
    assert diagnosis in report.diagnosis, str(report)


def test_a_replay_returning_the_wrong_shapes_is_named():
    class Short(ArrayReplay):
        def sample(self, batch_size, rng):
            idx, w = super().sample(batch_size, rng)
            return idx[:-1], w

    message = testing.check_prioritized_replay(Short).first_failure.message
    assert "sample(32, rng) returned indices (31,)" in message


# ------------------------------------------------------------------ the dueling network


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_correct_networks_pass(dtype):
    net = nn.DuelingNetwork(3, 4, (64, 32), seed=0, dtype=np.dtype(dtype))
    assert testing.check_dueling_network(testing.curiousq_network(net), dtype=dtype).passed
    report = testing.check_dueling_network(NumpyDueling(), dtype=dtype)
    assert report.passed, str(report)
    assert testing.check_dueling_network(NumpyDueling("mean"), how="mean", dtype=dtype).passed


@pytest.mark.parametrize(
    ("network", "diagnosis"),
    [
        (NumpyDueling("mean"), "advantage mean where the max was asked"),
        (NumpyDueling(swap=True), "columns swapped"),
        (NumpyDueling(aggregate=False), "no aggregation"),
    ],
)
def test_wrong_networks_fail_with_their_diagnosis(network, diagnosis):
    report = testing.check_dueling_network(network)
    assert not report.passed
    assert diagnosis in report.diagnosis, str(report)


def test_a_network_of_other_shapes_or_without_backward_gets_a_clear_report():
    report = testing.check_dueling_network(NumpyDueling(), n_actions=5, hidden=(64, 16))
    assert report.passed  # the numpy network takes any shapes: it reads them from params
    small = nn.DuelingNetwork(3, 4, (8,), seed=0)
    report = testing.check_dueling_network(testing.curiousq_network(small))
    assert not report.passed
    assert "in copy_in; curiousq's parameters are" in report.first_failure.message
    forward_only = testing.NetworkFunctions(NumpyDueling().copy_in, NumpyDueling().forward)
    assert testing.check_dueling_network(object()).subchecks[0].name == "input"
    net = NumpyDueling()
    report = testing.check_dueling_network(testing.NetworkFunctions(net.copy_in, net.forward))
    assert report.passed
    assert "no backward" in report.subcheck("backward: parameter gradients").message
    assert forward_only.backward is None

    class MissingGrad(NumpyDueling):
        def backward(self, x, grad_q):
            grads = super().backward(x, grad_q)
            del grads["trunk.0.b"]
            return grads

    report = testing.check_dueling_network(MissingGrad())
    assert "lacks ['trunk.0.b']" in report.subcheck("backward: parameter gradients").message


# ------------------------------------------------------------------ the whole step


def _check_step(learner, **kwargs):
    return testing.check_improved_step(
        learner.step, copy_in=learner.copy_in, copy_out=learner.copy_out, **kwargs
    )


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_the_reference_step_passes(dtype):
    report = _check_step(ReferenceLearner(), dtype=dtype)
    assert report.passed, str(report)
    assert report.tolerance == testing.TOLERANCES["training"][dtype]


def _live(batch, w):
    return batch._replace(terminated=np.zeros_like(batch.terminated)), w


@pytest.mark.parametrize(
    ("learner", "diagnosis"),
    [
        (ReferenceLearner(transform=_live), "no terminal mask"),
        (ReferenceLearner(transform=lambda b, w: (b, np.ones_like(w))), "importance weights"),
        (ReferenceLearner({"i_scale": 0.0}), "curiosity reward left out"),
        (ReferenceLearner({"target_replace_iter": 1000}), "never copied"),
        (ReferenceLearner({"target_replace_iter": 1}), "copied after every update"),
        (ReferenceLearner({"gamma": 1.0}), "no discount"),
    ],
)
def test_wrong_steps_fail_with_their_diagnosis(learner, diagnosis):
    report = _check_step(learner)
    assert not report.passed
    assert diagnosis in report.diagnosis, str(report)
    assert "after update" in report.first_failure.message


def test_a_step_that_raises_or_loses_weights_gets_a_clear_report():
    learner = ReferenceLearner()

    def broken(batch):
        raise ValueError("shapes (32, 7) and (3, 64) not aligned")

    report = testing.check_improved_step(broken, copy_in=learner.copy_in, copy_out=learner.copy_out)
    assert not report.passed
    assert "ValueError: shapes (32, 7)" in report.first_failure.message
    assert "update 1" in report.first_failure.message

    def partial():
        out = learner.copy_out()
        del out["icm"]["inverse.2.b"]
        return out

    report = testing.check_improved_step(learner.step, copy_in=learner.copy_in, copy_out=partial)
    assert "lacks ['inverse.2.b']" in report.first_failure.message
    report = testing.check_improved_step(learner.step, copy_in=None, copy_out=partial)
    assert report.subchecks[0].name == "input"
    assert "copy_in must be a function" in report.subchecks[0].message


# ------------------------------------------------------------------ reports, asserts, the helper


def test_assert_forms_raise_with_the_report():
    testing.assert_sum_tree(CumsumTree)
    with pytest.raises(AssertionError, match="likely mistake: a repeated index keeps"):
        testing.assert_sum_tree(FirstWinsTree)
    assert testing.assert_sum_tree.__name__ == "assert_sum_tree"
    assert "AssertionError" in testing.assert_sum_tree.__doc__


def test_bad_input_to_function_checks_is_a_report_not_a_traceback():
    def wrong_signature(r, q, g, t):
        return r

    report = testing.check_dqn_target(wrong_signature)
    assert report.subchecks[0].name == "input" and not report.passed
    assert "cannot take (reward, q_target_next, gamma, terminated) by name" in str(report)

    def raises(reward, q_target_next, gamma, terminated):
        raise RuntimeError("cuda not available")

    report = testing.check_dqn_target(raises)
    assert "your code raised RuntimeError: cuda not available on the case 0" in str(report)

    def stub(reward, q_target_next, gamma, terminated):
        raise NotImplementedError

    assert "not implemented yet" in str(testing.check_dqn_target(stub))
    assert "dtype must be one of" in str(testing.check_dqn_target(stub, dtype="float16"))
    assert "how must be" in str(testing.check_dueling_aggregation(stub, how="min"))
    report = testing.check_double_dqn_target(lambda **kw: np.zeros(2))
    assert "shape (2,) where (3,) was expected" in report.first_failure.diagnosis


def test_the_report_text_shows_the_case_and_the_tolerance():
    def no_mask(reward, q_target_next, gamma, terminated):
        return reward + gamma * q_target_next.max(axis=1)

    text = str(testing.check_dqn_target(no_mask, dtype="float32"))
    assert text.startswith("dqn_target (float32, rtol=1e-05, atol=1e-06): 2 of 3 failed")
    assert "[passed] live transitions" in text
    assert "[FAILED] terminal masking" in text
    for word in ("inputs:", "expected:", "got:", "largest |got - expected|"):
        assert word in text


def _double(reward, q_online_next, q_target_next, gamma, terminated):
    a = q_online_next.argmax(axis=1)
    return reward + gamma * ~terminated * q_target_next[np.arange(len(a)), a]


@testing.parametrize_with_checks({"double_dqn_target": _double, "sum_tree": CumsumTree})
def test_the_helper_parametrizes_a_users_test(check):
    check()


def test_the_helper_makes_one_test_per_subcheck_and_failing_ones_fail():
    mark = testing.parametrize_with_checks(
        {"double_dqn_target": lambda **kw: _double(**kw) * 1.0, "sum_tree": FirstWinsTree}
    )
    params = mark.args[1]
    names = testing.check_double_dqn_target.subchecks + testing.check_sum_tree.subchecks
    assert [p.id for p in params][:2] == [
        "double_dqn_target[online picks, target values]",
        "double_dqn_target[terminal masking]",
    ]
    assert len(params) == len(names)
    outcomes = {}
    for p in params:
        try:
            p.values[0]()
            outcomes[p.id] = "passed"
        except AssertionError as err:
            outcomes[p.id] = str(err)
    assert outcomes["double_dqn_target[terminal masking]"] == "passed"
    assert "keeps its first value" in outcomes["sum_tree[repeated indices: the last value wins]"]
    with pytest.raises(ValueError, match="no check 'nope'"):
        testing.parametrize_with_checks({"nope": _double})


def test_importing_the_kit_imports_neither_torch_nor_pytest():
    code = (
        "import sys, curiousq.testing, curiousq.testing.torch_adapter\n"
        "assert 'torch' not in sys.modules and 'pytest' not in sys.modules, "
        "[m for m in ('torch', 'pytest') if m in sys.modules]\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_every_check_is_documented_with_its_subchecks_and_tolerance():
    assert len(testing.CHECKS) >= 10
    for name, check in testing.CHECKS.items():
        doc = check.__doc__ or ""
        assert "Sub-checks" in doc, name
        assert "olerance" in doc, name
        assert check.subchecks, name
        assert hasattr(testing, f"assert_{name}"), name
