"""Mutation tests of the function checks: every check rejects seeded wrong implementations.

For each check, the correct implementation (written here, not curiousq's)
passes in float64 and float32, and at least three wrong ones fail with the
named diagnosis of their mistake.
"""

from __future__ import annotations

import numpy as np
import pytest

from curiousq import testing
from curiousq.explore import LinearSchedule

rows = np.arange


# ------------------------------------------------------------------ correct implementations


def dqn(reward, q_target_next, gamma, terminated):
    return reward + gamma * (1.0 - terminated) * q_target_next.max(axis=1)


def double(reward, q_online_next, q_target_next, gamma, terminated):
    a = q_online_next.argmax(axis=1)
    return reward + gamma * (1.0 - terminated) * q_target_next[rows(len(a)), a]


def agg_max(v, a):
    return v[:, None] + a - a.max(axis=1, keepdims=True)


def agg_mean(v, a):
    return v[:, None] + a - a.mean(axis=1, keepdims=True)


def grad_max(v, a, grad_q):
    s = grad_q.sum(axis=1)
    da = grad_q.copy()
    da[rows(len(a)), a.argmax(axis=1)] -= s
    return s, da


def td_loss(q, y, weights):
    return float(np.mean(weights * 0.5 * (q - y) ** 2))


def td_grad(q, y, weights):
    return weights * (q - y) / len(q)


def priorities(td_errors, alpha, eps):
    return (np.abs(td_errors) + eps) ** alpha


def weights(probabilities, size, beta):
    w = (size * probabilities) ** -beta
    return w / w.max()


def forward_loss(pred, target):
    return float(np.mean(0.5 * ((pred - target) ** 2).sum(axis=1)))


def log_softmax(z):
    z = z - z.max(axis=1, keepdims=True)
    return z - np.log(np.exp(z).sum(axis=1, keepdims=True))


def inverse_loss(logits, actions):
    return float(-np.mean(log_softmax(logits)[rows(len(actions)), actions]))


def curiosity(phi_next, phi_next_hat, eta):
    return eta * 0.5 * ((phi_next_hat - phi_next) ** 2).sum(axis=1)


def schedule(episode, total):
    p = episode / total
    return 0.05 if p > 0.8 else 0.3 if p > 0.4 else 0.7


def boltzmann(mu, tau):
    return np.exp(log_softmax(mu / tau))


def ucb(t, counts):
    return np.sqrt(np.log(t) / (2.0 * (counts + 1.0)))


CORRECT = {
    "dqn_target": dqn,
    "double_dqn_target": double,
    "dueling_aggregation": agg_max,
    "dueling_gradient": grad_max,
    "td_loss": td_loss,
    "td_loss_gradient": td_grad,
    "priorities": priorities,
    "importance_weights": weights,
    "forward_loss": forward_loss,
    "inverse_loss": inverse_loss,
    "curiosity_reward": curiosity,
    "epsilon_schedule": schedule,
    "boltzmann_probabilities": boltzmann,
    "ucb_uncertainty": ucb,
}


# ------------------------------------------------------------------ seeded mistakes


def _last_tie(q):
    return q.shape[1] - 1 - q[:, ::-1].argmax(axis=1)


def _naive_softmax(z):
    e = np.exp(z)
    return e / e.sum(axis=1, keepdims=True)


MUTANTS = {
    "dqn_target": [
        (
            lambda reward, q_target_next, gamma, terminated: reward + gamma * q_target_next.max(1),
            "terminal mask",
        ),
        (
            lambda reward, q_target_next, gamma, terminated: (
                reward + gamma * (1.0 - terminated) * q_target_next.argmax(1)
            ),
            "argmax",
        ),
        (
            lambda reward, q_target_next, gamma, terminated: (
                reward + (1.0 - terminated) * q_target_next.max(1)
            ),
            "gamma",
        ),
        (
            lambda reward, q_target_next, gamma, terminated: (
                (1.0 - terminated) * reward + gamma * q_target_next.max(1)
            ),
            "mask on the reward",
        ),
    ],
    "double_dqn_target": [
        (
            lambda reward, q_online_next, q_target_next, gamma, terminated: dqn(
                reward, q_target_next, gamma, terminated
            ),
            "DQN max target",
        ),
        (
            lambda reward, q_online_next, q_target_next, gamma, terminated: double(
                reward, q_online_next, q_target_next, gamma, np.zeros_like(terminated)
            ),
            "without the terminal mask",
        ),
        (
            lambda reward, q_online_next, q_target_next, gamma, terminated: double(
                reward, q_target_next, q_online_next, gamma, terminated
            ),
            "roles swapped",
        ),
        (
            lambda reward, q_online_next, q_target_next, gamma, terminated: (
                reward
                + gamma
                * (1.0 - terminated)
                * q_target_next[rows(len(reward)), _last_tie(q_online_next)]
            ),
            "last maximal",
        ),
    ],
    "dueling_aggregation": [
        (agg_mean, "advantage mean where the max was asked"),
        (lambda v, a: v[:, None] + a, "without subtracting the max"),
        (lambda v, a: v[:, None] + a - a.max(axis=0, keepdims=True), "axis 0"),
    ],
    "dueling_gradient": [
        (
            lambda v, a, grad_q: (
                grad_q.sum(1),
                grad_q - grad_q.sum(1, keepdims=True) / a.shape[1],
            ),
            "G - S/n",
        ),
        (lambda v, a, grad_q: (grad_q.sum(1), grad_q.copy()), "without the -S"),
        (lambda v, a, grad_q: _grad_at(v, a, grad_q, _last_tie(a)), "last maximal"),
        (lambda v, a, grad_q: (grad_q.mean(1), grad_max(v, a, grad_q)[1]), "mean of G"),
    ],
    "td_loss": [
        (lambda q, y, weights: float(np.mean(weights * (q - y) ** 2)), "1/2"),
        (lambda q, y, weights: float(np.sum(weights * 0.5 * (q - y) ** 2)), "sum over the batch"),
        (lambda q, y, weights: float(np.mean(0.5 * (q - y) ** 2)), "importance weights"),
    ],
    "td_loss_gradient": [
        (lambda q, y, weights: weights * (q - y), "1/B"),
        (lambda q, y, weights: weights * (y - q) / len(q), "sign"),
        (lambda q, y, weights: (q - y) / len(q), "importance weights"),
    ],
    "priorities": [
        (lambda td_errors, alpha, eps: (td_errors + eps) ** alpha, "without abs"),
        (lambda td_errors, alpha, eps: np.abs(td_errors) ** alpha + eps, "eps added after"),
        (lambda td_errors, alpha, eps: np.abs(td_errors) + eps, "alpha left out"),
    ],
    "importance_weights": [
        (
            lambda probabilities, size, beta: (size * probabilities) ** -beta,
            "not normalised by their max",
        ),
        (lambda probabilities, size, beta: weights(probabilities, size, -beta), "minus sign"),
        (
            lambda probabilities, size, beta: (
                (size * probabilities) ** -beta / ((size * probabilities) ** -beta).min()
            ),
            "smallest",
        ),
    ],
    "forward_loss": [
        (lambda pred, target: float(np.mean(((pred - target) ** 2).sum(1))), "1/2"),
        (
            lambda pred, target: float(np.mean(0.5 * ((pred - target) ** 2).mean(1))),
            "mean over the features",
        ),
        (
            lambda pred, target: float(np.sum(0.5 * ((pred - target) ** 2).sum(1))),
            "sum over the batch",
        ),
    ],
    "inverse_loss": [
        (
            lambda logits, actions: float(
                -np.mean(np.log(_naive_softmax(logits))[rows(len(actions)), actions])
            ),
            "without subtracting the max",
        ),
        (lambda logits, actions: -inverse_loss(logits, actions), "sign"),
        (
            lambda logits, actions: len(actions) * inverse_loss(logits, actions),
            "sum over the batch",
        ),
    ],
    "curiosity_reward": [
        (lambda phi_next, phi_next_hat, eta: eta * ((phi_next_hat - phi_next) ** 2).sum(1), "1/2"),
        (lambda phi_next, phi_next_hat, eta: 0.5 * ((phi_next_hat - phi_next) ** 2).sum(1), "eta"),
        (
            lambda phi_next, phi_next_hat, eta: float(
                np.mean(curiosity(phi_next, phi_next_hat, eta))
            ),
            "averaged over the batch",
        ),
    ],
    "epsilon_schedule": [
        (
            lambda episode, total: (
                0.05 if episode / total >= 0.8 else 0.3 if episode / total >= 0.4 else 0.7
            ),
            ">=",
        ),
        (lambda episode, total: 1.0 - schedule(episode, total), "greedy action"),
        (LinearSchedule(0.7, 0.05), "linear decay"),
    ],
    "boltzmann_probabilities": [
        (lambda mu, tau: _naive_softmax(mu / tau), "without subtracting the max"),
        (lambda mu, tau: np.exp(log_softmax(mu * tau)), "mu * tau"),
        (lambda mu, tau: np.exp(log_softmax(mu)), "temperature left out"),
    ],
    "ucb_uncertainty": [
        (lambda t, counts: np.sqrt(np.log(t) / (2.0 * counts + 1.0)), "2 N + 1"),
        (lambda t, counts: np.log(t) / (2.0 * (counts + 1.0)), "square root"),
        (lambda t, counts: np.sqrt(np.log(t + 1.0) / (2.0 * (counts + 1.0))), "log(t + 1)"),
        (lambda t, counts: np.sqrt(np.log(t) / (counts + 1.0)), "the 2"),
    ],
}


def _grad_at(v, a, grad_q, k):
    s = grad_q.sum(axis=1)
    da = grad_q.copy()
    da[rows(len(a)), k] -= s
    return s, da


MEAN_MUTANTS = [
    ("dueling_aggregation", agg_max, "advantage max where the mean was asked"),
    ("dueling_aggregation", lambda v, a: v[:, None] + a, "without subtracting the mean"),
    ("dueling_gradient", grad_max, "the max's gradient where the mean was asked"),
    ("dueling_gradient", lambda v, a, grad_q: (grad_q.sum(1), grad_q.copy()), "no gradient"),
]


def grad_mean(v, a, grad_q):
    s = grad_q.sum(axis=1)
    return s, grad_q - s[:, None] / a.shape[1]


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_the_mean_aggregation_and_its_gradient_pass(dtype):
    assert testing.check_dueling_aggregation(agg_mean, how="mean", dtype=dtype).passed
    assert testing.check_dueling_gradient(grad_mean, how="mean", dtype=dtype).passed


@pytest.mark.parametrize(("name", "mutant", "diagnosis"), MEAN_MUTANTS)
def test_mean_mutants_fail_with_their_diagnosis(name, mutant, diagnosis):
    report = testing.CHECKS[name](mutant, how="mean")
    assert not report.passed
    assert diagnosis in report.diagnosis, str(report)


def test_the_other_reading_of_ucb_and_another_schedule_can_be_checked():
    def literal(t, counts):
        return np.sqrt(np.log(t) / (2.0 * counts + 1.0))

    assert testing.check_ucb_uncertainty(literal, plus_one="denominator").passed
    report = testing.check_ucb_uncertainty(ucb, plus_one="denominator")
    assert "the +1 on the count" in report.diagnosis
    linear = LinearSchedule(1.0, 0.05, 0.5)
    assert testing.check_epsilon_schedule(linear, reference=linear).passed
    assert not testing.check_epsilon_schedule(schedule, reference=linear).passed


def test_every_function_check_has_mutants():
    function_checks = set(CORRECT)
    assert function_checks <= set(testing.CHECKS)
    assert set(MUTANTS) == function_checks
    assert all(len(m) >= 3 for m in MUTANTS.values())


@pytest.mark.parametrize("name", sorted(CORRECT))
@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_the_correct_implementation_passes(name, dtype):
    report = testing.CHECKS[name](CORRECT[name], dtype=dtype)
    assert report.passed, str(report)
    assert report.dtype == dtype
    assert (
        report.tolerance
        == testing.TOLERANCES[
            "gradient" if name in ("dueling_gradient", "td_loss_gradient") else "value"
        ][dtype]
    )
    assert [s.name for s in report.subchecks] == list(testing.CHECKS[name].subchecks)


CASES = [(name, i) for name, mutants in MUTANTS.items() for i in range(len(mutants))]


@pytest.mark.parametrize(("name", "i"), CASES, ids=[f"{n}-{i}" for n, i in CASES])
def test_a_mutant_fails_with_its_diagnosis(name, i):
    mutant, diagnosis = MUTANTS[name][i]
    report = testing.CHECKS[name](mutant)
    assert not report.passed
    first = report.first_failure
    assert first.case is not None, str(report)
    assert diagnosis in first.diagnosis, str(report)
    assert first.diagnosis.startswith("likely mistake: ")
    with pytest.raises(AssertionError, match="likely mistake"):
        report.raise_if_failed()
