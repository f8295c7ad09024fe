"""Every entry of ``curiousq.equations.EQUATIONS`` against hand-computed values.

The cases are keyed by equation number and the test is parametrised from the
registry, so a new equation without a case here fails
(``test_every_equation_has_cases``). Below them: properties (eq. 3's
inequality, Boltzmann limits, UCB monotonicity, ...) and the bad inputs.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from curiousq import equations as eq
from curiousq.equations import EQUATIONS

F, T = False, True


def case(*args, expected, **kwargs):
    return args, kwargs, expected


# Each value on the right was worked out by hand; the working is in the comment.
CASES: dict[str, list] = {
    "1": [
        # 0 + 0.5 * (1 + 0.9 * 2 - 0) = 1.4
        case(0.0, 1.0, np.array([0.0, 2.0]), 0.5, 0.9, expected=1.4),
        # batch: targets 0 + 0.5*3 = 1.5 and 1 (terminal); 1 + 0.1*0.5, 2 + 0.1*(-1)
        case(
            np.array([1.0, 2.0]),
            np.array([0.0, 1.0]),
            np.array([[1.0, 3.0], [5.0, 0.0]]),
            0.1,
            0.5,
            np.array([F, T]),
            expected=np.array([1.05, 1.9]),
        ),
        # alpha = 1 replaces the value by the target: 2 + 1 * max(-1, -3) = 1
        case(7.0, 2.0, np.array([-1.0, -3.0]), 1.0, 1.0, expected=1.0),
    ],
    "2": [
        # A picks action 1 (2 > 0), B evaluates it: 0 + 0.5 (1 + 0.9 * 1) = 0.95
        case(0.0, 1.0, np.array([0.0, 2.0]), np.array([5.0, 1.0]), 0.5, 0.9, expected=0.95),
        # batch with a terminal row: [1 + 0.5 (0 + 1*4 - 1), 2 + 0.5 (3 - 2)]
        case(
            np.array([1.0, 2.0]),
            np.array([0.0, 3.0]),
            np.array([[0.0, 9.0], [1.0, 0.0]]),
            np.array([[7.0, 4.0], [8.0, 8.0]]),
            0.5,
            1.0,
            np.array([F, T]),
            expected=np.array([2.5, 2.5]),
        ),
    ],
    "3": [
        # evaluated value Q(s', a*; w-) with r = 0, gamma = 1: a* = 1, Q_target = 1 <= max 5
        case(0.0, np.array([0.0, 2.0]), np.array([5.0, 1.0]), 1.0, expected=1.0),
        # online and target agree on the arg-max: equality, 6
        case(0.0, np.array([1.0, 3.0]), np.array([2.0, 6.0]), 1.0, expected=6.0),
    ],
    "4": [
        # 1 + 0.5 * Q_target(s', 1) = 1 + 0.5 * 1 = 1.5
        case(1.0, np.array([0.0, 2.0]), np.array([5.0, 1.0]), 0.5, expected=1.5),
        # batch, second row terminal: [2 + 0.9 * 10, -1]; ties -> first action
        case(
            np.array([2.0, -1.0]),
            np.array([[3.0, 3.0], [0.0, 1.0]]),
            np.array([[10.0, 20.0], [5.0, 5.0]]),
            0.9,
            np.array([F, T]),
            expected=np.array([11.0, -1.0]),
        ),
    ],
    "5": [case(np.array([1.0, 3.0, 2.0]), expected=np.array([-2.0, 0.0, -1.0]))],
    "6": [
        # two policies, two states: the better of (1, 3) and of (5, 2)
        case(np.array([[1.0, 5.0], [3.0, 2.0]]), expected=np.array([3.0, 5.0])),
        case(np.array([-4.0, -1.5, -2.0]), expected=-1.5),  # one state, three policies
        case(np.array([[2, 7]]), expected=np.array([2.0, 7.0])),  # one policy: its own values
    ],
    "7": [
        # [1 + 0, 1 - 1], [2 - 3, 2 + 0]
        case(
            np.array([1.0, 2.0]),
            np.array([[0.0, -1.0], [-3.0, 0.0]]),
            expected=np.array([[1.0, 0.0], [-1.0, 2.0]]),
        ),
        case(0.5, np.array([0.0, -0.5, 2.0]), expected=np.array([0.5, 0.0, 2.5])),
    ],
    "8": [
        case(np.array([[1.0, 3.0], [4.0, 0.0]]), expected=np.array([3.0, 4.0])),
        case(np.array([-2.0, -5.0]), expected=-2.0),
    ],
    "9": [
        # the greedy action's advantage is 0, the others are below
        case(np.array([[1.0, 3.0], [-2.0, -7.0]]), expected=np.array([[-2.0, 0.0], [0.0, -5.0]])),
    ],
    "10": [
        # 1 + [0, 2] - 2
        case(np.array([1.0]), np.array([[0.0, 2.0]]), expected=np.array([[-1.0, 1.0]])),
    ],
    "11": [
        case(np.array([1.0]), np.array([[0.0, 2.0]]), expected=np.array([[-1.0, 1.0]])),
        # mean: 1 + [0, 2] - 1;  v given as (B, 1)
        case(
            np.array([[1.0]]),
            np.array([[0.0, 2.0]]),
            how="mean",
            expected=np.array([[0.0, 2.0]]),
        ),
    ],
    "12": [
        # e^0 : e^{ln 3} = 1 : 3
        case(np.array([0.0, math.log(3.0)]), 1.0, expected=np.array([0.25, 0.75])),
        # tau = 2 halves the exponents: 1 : e^{ln 9 / 2} = 1 : 3
        case(np.array([0.0, math.log(9.0)]), 2.0, expected=np.array([0.25, 0.75])),
        # tau = 0: greedy, shared between the two maxima
        case(np.array([1.0, 0.0, 1.0]), 0.0, expected=np.array([0.5, 0.0, 0.5])),
    ],
    "13": [
        # exp(-2 * 2 * 0.5^2) = e^-1
        case(2, 0.5, expected=math.exp(-1.0)),
        case(np.array([0, 1]), 1.0, expected=np.array([1.0, math.exp(-2.0)])),
    ],
    "14": [
        # sqrt(-ln e^-2 / (2 * 4)) = sqrt(2 / 8) = 1/2
        case(math.exp(-2.0), 4, expected=0.5),
        # p = 1 is certainty: no width at all; p = e^-8, N = 1 and 4: sqrt(4), sqrt(1)
        case(1.0, np.array([1, 7]), expected=np.array([0.0, 0.0])),
        case(math.exp(-8.0), np.array([1, 4]), expected=np.array([2.0, 1.0])),
    ],
    "15": [
        # p = 1/t = 1/4: sqrt(ln 4 / (2 (N + 1))) = sqrt(1.386294/2), sqrt(1.386294/4)
        case(4, np.array([0, 1]), expected=np.array([0.8325546111576977, 0.5887050112577373])),
        case(1, np.array([0, 3]), expected=np.array([0.0, 0.0])),  # log 1 = 0
        case(3, 2, expected=math.sqrt(math.log(3.0) / 6.0)),
    ],
    "16": [
        # c = 0 is greedy whatever the counts
        case(np.array([1.0, 3.0, 2.0]), np.array([5, 0, 9]), 10, c=0.0, expected=1),
    ],
    "17": [
        # 1 + sqrt(ln 100 / 22) = 1.458 < 0.9 + sqrt(ln 100 / 2) = 2.417
        case(np.array([1.0, 0.9]), np.array([10, 0]), 100, expected=1),
        # c = 0.01: 1.0046 > 0.9152
        case(np.array([1.0, 0.9]), np.array([10, 0]), 100, c=0.01, expected=0),
        # batch
        case(
            np.array([[1.0, 0.9], [0.0, 5.0]]),
            np.array([[10, 0], [0, 0]]),
            100,
            expected=np.array([1, 1]),
        ),
    ],
    "18": [
        case(np.array([1, 4]), expected=np.array([1.0, 0.25])),
        case(np.array([1, 4]), kind="sqrt", expected=np.array([1.0, 0.5])),
        case(5, expected=0.2),
    ],
    "19": [
        # f reads the input [phi | one_hot(a)]: phi + 10 * (the action's column)
        case(
            lambda x: x[:, :2] + 10.0 * x[:, 2:4],
            np.array([[1.0, 2.0], [3.0, 4.0]]),
            np.array([1, 0]),
            2,
            expected=np.array([[1.0, 12.0], [13.0, 4.0]]),
        ),
    ],
    "20": [
        case(500.0, 1.0, expected=200.6),  # Table 1: 0.4 * 500 + 0.6 * 1
        case(
            np.array([500.0, -50.0]),
            np.array([1.0, 2.0]),
            0.5,
            1.0,
            expected=np.array([251.0, -23.0]),
        ),
    ],
    "21": [
        # logits phi' - phi = (0, ln 3): softmax (1/4, 3/4); (0, 0): (1/2, 1/2)
        case(
            lambda x: x[:, 2:] - x[:, :2],
            np.array([[1.0, 1.0], [0.0, 2.0]]),
            np.array([[1.0, 1.0 + math.log(3.0)], [0.0, 2.0]]),
            expected=np.array([[0.25, 0.75], [0.5, 0.5]]),
        ),
    ],
    "22": [
        # the objective's value at the current weights: -log(3/4)
        case(np.array([[math.log(3.0), 0.0]]), np.array([0]), expected=math.log(4.0 / 3.0)),
    ],
    "23": [
        # eta / 2 * (1 + 4) with eta = 2
        case(np.array([[1.0, 2.0]]), np.array([[0.0, 0.0]]), 2.0, expected=np.array([5.0])),
        case(np.array([3.0, 0.0]), np.array([0.0, 4.0]), expected=12.5),  # 1/2 * 25
    ],
    "24": [
        case(np.array([1.0, 3.0]), np.array([0.0, 0.0]), expected=2.5),  # (0.5 + 4.5) / 2
        case(np.array([1.0, 3.0]), np.array([0.0, 0.0]), np.array([2.0, 0.0]), expected=0.5),
        # Huber, delta 1: [0.5, 1 * (3 - 0.5)] -> mean 1.5
        case(np.array([1.0, 3.0]), np.array([0.0, 0.0]), huber_delta=1.0, expected=1.5),
        case(
            np.array([1.0, 3.0]),
            np.array([0.0, 1.0]),
            reduction="none",
            expected=np.array([0.5, 2.0]),
        ),
    ],
    "25": [
        # rows: 1/2 (1 + 1) = 1, 1/2 * 4 = 2; mean 1.5, sum 3
        case(np.array([[1.0, 1.0], [0.0, 2.0]]), np.zeros((2, 2)), expected=1.5),
        case(np.array([[1.0, 1.0], [0.0, 2.0]]), np.zeros((2, 2)), reduction="sum", expected=3.0),
    ],
    "26": [
        case(np.array([[0.0, 0.0]]), np.array([1]), expected=math.log(2.0)),
        # softmax(ln 3, 0) = (3/4, 1/4): -log(3/4) and -log(1/4), mean
        case(
            np.array([[math.log(3.0), 0.0], [math.log(3.0), 0.0]]),
            np.array([0, 1]),
            expected=(math.log(4.0 / 3.0) + math.log(4.0)) / 2,
        ),
    ],
    "ICM": [
        case(1.0, 2.0, expected=1.8),  # 0.2 * 1 + 0.8 * 2
        case(1.0, 2.0, beta=0.2, expected=1.2),  # Pathak et al.'s beta
    ],
}


def test_every_equation_has_cases():
    assert set(CASES) == set(EQUATIONS), "add hand-computed cases for every registry entry"


def _numbers_in_docstring(doc: str) -> set[str]:
    """Equation numbers a docstring cites: "Eq. 12", "Eq. 3-4", "eq. 8"."""
    found = set()
    for lo, hi in re.findall(r"[Ee]q\. (\d+)(?:-(\d+))?", doc):
        found.update(str(n) for n in range(int(lo), int(hi or lo) + 1))
    return found


def test_registry_entries_are_consistent():
    for number, entry in EQUATIONS.items():
        assert entry.number == number
        assert callable(entry.function)
        assert entry.title and entry.latex
        doc = entry.function.__doc__ or ""
        # the function's docstring states the equation it implements
        assert number in _numbers_in_docstring(doc) or number in doc.split("\n")[0], number


@pytest.mark.parametrize("number", sorted(EQUATIONS, key=lambda n: (len(n), n)))
def test_equation_against_hand_computed_values(number):
    cases = CASES[number]
    assert cases, f"equation {number} has no case"
    function = EQUATIONS[number].function
    for args, kwargs, expected in cases:
        got = function(*args, **kwargs)
        assert np.shape(got) == np.shape(expected), (number, args, kwargs)
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12, err_msg=number)


# ----------------------------------------------------------------------------
# properties
# ----------------------------------------------------------------------------

finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


@settings(max_examples=200, deadline=None)
@given(
    q_online=arrays(np.float64, (5, 4), elements=finite),
    q_target=arrays(np.float64, (5, 4), elements=finite),
    reward=arrays(np.float64, (5,), elements=finite),
    gamma=st.floats(0.0, 1.0),
)
def test_eq3_double_target_never_exceeds_max_target(q_online, q_target, reward, gamma):
    double = eq.double_q_target(reward, q_online, q_target, gamma)
    single = eq.max_q_target(reward, q_target, gamma)
    assert np.all(double <= single + 1e-9 * (1 + np.abs(single)))


def test_eq3_equality_when_online_and_target_agree():
    q = np.array([[1.0, 5.0, 2.0], [0.0, -1.0, 3.0]])
    r = np.array([1.0, 2.0])
    np.testing.assert_allclose(eq.double_q_target(r, q, q, 0.9), eq.max_q_target(r, q, 0.9))


def test_q_learning_batch_equals_loop():
    rng = np.random.default_rng(1)
    q_sa, r = rng.normal(size=6), rng.normal(size=6)
    q_next, done = rng.normal(size=(6, 3)), rng.random(6) < 0.5
    batch = eq.q_learning_update(q_sa, r, q_next, 0.3, 0.8, done)
    loop = [eq.q_learning_update(q_sa[i], r[i], q_next[i], 0.3, 0.8, done[i]) for i in range(6)]
    np.testing.assert_allclose(batch, loop)
    batch2 = eq.double_q_update(q_sa, r, q_next, q_next[::-1], 0.3, 0.8, done)
    loop2 = [
        eq.double_q_update(q_sa[i], r[i], q_next[i], q_next[5 - i], 0.3, 0.8, done[i])
        for i in range(6)
    ]
    np.testing.assert_allclose(batch2, loop2)


def test_q_learning_fixed_point_is_the_target():
    # at Q(s,a) = r + gamma max Q(s') the update changes nothing, for any alpha
    for alpha in (0.1, 0.5, 1.0):
        assert eq.q_learning_update(3.8, 2.0, np.array([1.0, 2.0]), alpha, 0.9) == pytest.approx(
            3.8
        )


@settings(max_examples=200, deadline=None)
@given(
    mu=arrays(np.float64, (3, 5), elements=finite),
    tau=st.floats(1e-3, 1e3),
    shift=st.floats(-1e3, 1e3),
)
def test_eq12_boltzmann_normalised_and_shift_invariant(mu, tau, shift):
    p = eq.boltzmann_probabilities(mu, tau)
    assert np.all(p >= 0) and np.all(np.isfinite(p))
    np.testing.assert_allclose(p.sum(axis=-1), 1.0)
    np.testing.assert_allclose(eq.boltzmann_probabilities(mu + shift, tau), p, atol=1e-9)
    # a larger value never gets a smaller probability
    order = np.argsort(mu, axis=-1)
    assert np.all(np.diff(np.take_along_axis(p, order, axis=-1), axis=-1) >= -1e-12)


def test_eq12_boltzmann_limits():
    mu = np.array([1.0, 2.0, 0.5, 2.0])
    greedy = np.array([0.0, 0.5, 0.0, 0.5])
    np.testing.assert_allclose(eq.boltzmann_probabilities(mu, 1e-4), greedy, atol=1e-12)
    np.testing.assert_allclose(eq.boltzmann_probabilities(mu, 0.0), greedy)
    np.testing.assert_allclose(eq.boltzmann_probabilities(mu, 1e8), 0.25, atol=1e-7)
    np.testing.assert_allclose(eq.boltzmann_probabilities(mu, np.inf), 0.25)
    # huge values do not overflow
    np.testing.assert_allclose(eq.boltzmann_probabilities(np.array([1e5, 0.0]), 1.0), [1, 0])
    # entropy grows with the temperature
    taus = [0.1, 0.5, 1.0, 5.0]
    ent = [-(p * np.log(p)).sum() for p in (eq.boltzmann_probabilities(mu, t) for t in taus)]
    assert np.all(np.diff(ent) > 0)


def test_eq13_15_ucb_uncertainty_inverts_hoeffding():
    # eq. 14 solves eq. 13 for U; with p = 1/t and the +1 on the count (eq. 15),
    # hoeffding(N + 1, U) = 1 / t
    t, counts = 50, np.array([0, 1, 4, 20])
    u = eq.ucb_uncertainty(t, counts)
    np.testing.assert_allclose(eq.hoeffding_probability(counts + 1, u), 1.0 / t)


def test_eq14_hoeffding_uncertainty_inverts_eq13():
    counts = np.array([1, 2, 5, 40])
    for p in (1e-6, 0.05, 0.5, 1.0):
        u = eq.hoeffding_uncertainty(p, counts)
        np.testing.assert_allclose(eq.hoeffding_probability(counts, u), p, rtol=1e-12)


def test_eq15_is_eq14_with_p_one_over_t_and_one_more_count():
    t, counts = 37, np.array([0, 1, 6])
    np.testing.assert_array_equal(
        eq.ucb_uncertainty(t, counts), eq.hoeffding_uncertainty(1.0 / t, counts + 1)
    )


def test_eq6_optimal_value_is_eq8_for_the_greedy_policies_of_a_q_table():
    # the deterministic policies of a one-step problem: V_pi(s) = Q(s, pi(s));
    # the best of them is max_a Q(s, a), eq. 8
    q = np.random.default_rng(4).normal(size=(5, 3))
    policy_values = np.stack([q[:, a] for a in range(3)])  # policy "always a"
    np.testing.assert_array_equal(eq.optimal_state_value(policy_values), eq.state_value(q))


def test_eq7_inverts_eq5_and_eq9_holds():
    q = np.random.default_rng(5).normal(size=(6, 4))
    v, a = eq.state_value(q), eq.advantage(q)
    np.testing.assert_allclose(eq.q_from_value_and_advantage(v, a), q, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(a.max(axis=-1), np.zeros(6))  # eq. 9


def test_eq7_is_not_identifiable_unlike_eq10():
    # a constant moved from A to V leaves eq. 7's Q unchanged: V and A cannot be told apart
    v, a = np.array([1.0, -2.0]), np.array([[0.5, -1.0], [0.0, 3.0]])
    np.testing.assert_allclose(
        eq.q_from_value_and_advantage(v + 2.0, a - 2.0), eq.q_from_value_and_advantage(v, a)
    )
    # eq. 10 forces max_a A = 0 instead, so its Q does not depend on A's offset
    np.testing.assert_array_equal(eq.dueling_aggregate(v, a), eq.dueling_aggregate(v, a + 5.0))


def test_eq19_21_models_see_the_papers_input_layouts():
    seen = {}

    def f(x):
        seen["f"] = x
        return x[:, :3]

    def g(x):
        seen["g"] = x
        return np.zeros((x.shape[0], 4))

    phi = np.arange(6, dtype=np.float32).reshape(2, 3)
    eq.forward_model(f, phi, np.array([3, 0]), 4)
    assert seen["f"].shape == (2, 7) and seen["f"].dtype == np.float32  # "7 x 64 x 3"
    np.testing.assert_array_equal(seen["f"][:, 3:], [[0, 0, 0, 1], [1, 0, 0, 0]])
    probs = eq.inverse_model(g, phi, phi + 1)
    assert seen["g"].shape == (2, 6)  # "6 x 64 x 4"
    np.testing.assert_array_equal(seen["g"][:, 3:], phi + 1)
    np.testing.assert_allclose(probs, 0.25)


def test_eq22_inverse_objective_falls_along_its_gradient():
    # minimising L_I over the logits (a linear g's output): the gradient is softmax - one_hot
    logits, actions = np.array([[0.3, -1.0, 2.0]]), np.array([1])
    step = np.exp(eq.log_softmax(logits)) - np.eye(3)[actions]
    assert eq.inverse_loss(logits - 0.1 * step, actions) < eq.inverse_loss(logits, actions)


def test_ucb_uncertainty_monotone():
    u = eq.ucb_uncertainty(100, np.arange(10))
    assert np.all(np.diff(u) < 0)  # more tries, less uncertainty
    grow = [eq.ucb_uncertainty(t, 3) for t in (1, 2, 10, 1000)]
    assert grow[0] == 0.0 and np.all(np.diff(grow) > 0)  # more time, more uncertainty


def test_ucb_select_ties_at_random_with_a_generator():
    rng = np.random.default_rng(0)
    picks = {eq.ucb_select(np.zeros(3), np.ones(3, dtype=int), 5, rng=rng) for _ in range(60)}
    assert picks == {0, 1, 2}
    assert eq.ucb_select(np.zeros(3), np.ones(3, dtype=int), 5) == 0  # no rng: first


def test_argmax_ties_uniform_over_maxima():
    rng = np.random.default_rng(3)
    values = np.array([1.0, 4.0, 4.0, 0.0, 4.0])
    picks = np.array([eq.argmax_ties(values, rng) for _ in range(3000)])
    counts = np.bincount(picks, minlength=5)
    assert counts[0] == counts[3] == 0
    np.testing.assert_allclose(counts[[1, 2, 4]] / 3000, 1 / 3, atol=0.04)
    batch = eq.argmax_ties(np.array([[0.0, 1.0], [2.0, 1.0]]), rng)
    assert batch.dtype == np.int64 and batch.tolist() == [1, 0]


def test_count_bonus_decreasing():
    n = np.arange(1, 50)
    for kind in ("inverse", "sqrt"):
        assert np.all(np.diff(eq.count_bonus(n, kind)) < 0)
    assert np.all(eq.count_bonus(n, "sqrt") >= eq.count_bonus(n, "inverse"))


def test_dueling_identifiable():
    rng = np.random.default_rng(2)
    v, a = rng.normal(size=4), rng.normal(size=(4, 3))
    for how in ("max", "mean"):
        q = eq.dueling_aggregate(v, a, how)
        np.testing.assert_allclose(eq.dueling_aggregate(v, a + 7.0, how), q)
    # with the max the greedy value is V itself (eq. 8-9)
    np.testing.assert_allclose(eq.state_value(eq.dueling_aggregate(v, a)), v)
    np.testing.assert_allclose(eq.advantage(eq.dueling_aggregate(v, a)).max(axis=-1), 0.0)


def test_curiosity_reward_is_eta_times_forward_loss():
    rng = np.random.default_rng(4)
    a, b = rng.normal(size=(5, 3)), rng.normal(size=(5, 3))
    np.testing.assert_allclose(
        eq.curiosity_reward(a, b, 0.3), 0.3 * eq.forward_loss(b, a, reduction="none")
    )


def test_total_reward_is_the_weighted_sum():
    rng = np.random.default_rng(5)
    r_e, r_i = rng.normal(size=7), rng.normal(size=7)
    np.testing.assert_allclose(eq.total_reward(r_e, r_i), 0.4 * r_e + 0.6 * r_i)
    np.testing.assert_allclose(eq.total_reward(r_e, r_i, 1.0, 0.0), r_e)


def test_icm_loss_interpolates_between_the_two_losses():
    assert eq.icm_loss(3.0, 7.0, beta=0.0) == 3.0  # inverse loss only
    assert eq.icm_loss(3.0, 7.0, beta=1.0) == 7.0  # forward loss only
    betas = np.linspace(0, 1, 5)
    np.testing.assert_allclose([eq.icm_loss(3.0, 7.0, b) for b in betas], 3.0 + 4.0 * betas)


def test_inverse_loss_stable_for_large_logits():
    loss = eq.inverse_loss(np.array([[1000.0, 0.0]]), np.array([1]))
    assert loss == pytest.approx(1000.0)


def test_td_loss_reductions_agree():
    q, y = np.array([1.0, -2.0, 0.5]), np.array([0.0, 1.0, 0.5])
    per = eq.td_loss(q, y, reduction="none")
    assert eq.td_loss(q, y, reduction="sum") == pytest.approx(per.sum())
    assert eq.td_loss(q, y) == pytest.approx(per.mean())
    # Huber equals the square inside the band
    assert eq.td_loss(q, y, huber_delta=10.0) == pytest.approx(eq.td_loss(q, y))


# ----------------------------------------------------------------------------
# bad inputs
# ----------------------------------------------------------------------------

Q2 = np.array([0.0, 1.0])


def _f(phi, actions, n_actions=2):
    """Eq. 19 with the identity as the forward network."""
    return eq.forward_model(lambda x: x, phi, actions, n_actions)


def _g(phi, phi_next):
    """Eq. 21 with the identity as the inverse network."""
    return eq.inverse_model(lambda x: x, phi, phi_next)


Z12 = np.zeros((1, 2))
BAD = [
    # alpha outside (0, 1]
    (lambda: eq.q_learning_update(0.0, 1.0, Q2, 0.0, 0.9), ValueError, "alpha"),
    (lambda: eq.q_learning_update(0.0, 1.0, Q2, 1.5, 0.9), ValueError, "alpha"),
    (lambda: eq.q_learning_update(0.0, 1.0, Q2, -0.1, 0.9), ValueError, "alpha"),
    (lambda: eq.q_learning_update(0.0, 1.0, Q2, float("nan"), 0.9), ValueError, "alpha"),
    (lambda: eq.q_learning_update(0.0, 1.0, Q2, True, 0.9), TypeError, "alpha"),
    (lambda: eq.double_q_update(0.0, 1.0, Q2, Q2, 2.0, 0.9), ValueError, "alpha"),
    # gamma outside [0, 1]
    (lambda: eq.q_learning_update(0.0, 1.0, Q2, 0.5, -0.1), ValueError, "gamma"),
    (lambda: eq.q_learning_update(0.0, 1.0, Q2, 0.5, 1.01), ValueError, "gamma"),
    (lambda: eq.max_q_target(1.0, Q2, 2.0), ValueError, "gamma"),
    (lambda: eq.double_q_target(1.0, Q2, Q2, -1.0), ValueError, "gamma"),
    (lambda: eq.q_learning_update(0.0, 1.0, Q2, 0.5, "0.9"), TypeError, "gamma"),
    # negative tau
    (lambda: eq.boltzmann_probabilities(Q2, -1.0), ValueError, "tau"),
    (lambda: eq.boltzmann_probabilities(Q2, float("nan")), ValueError, "tau"),
    (lambda: eq.boltzmann_probabilities(np.array([np.inf, 0.0]), 1.0), ValueError, "mu"),
    # empty action set
    (lambda: eq.q_learning_update(0.0, 1.0, np.zeros(0), 0.5, 0.9), ValueError, "q_next"),
    (lambda: eq.max_q_target(1.0, np.zeros((2, 0)), 0.9), ValueError, "q_target_next"),
    (lambda: eq.boltzmann_probabilities(np.zeros(0), 1.0), ValueError, "mu"),
    (lambda: eq.ucb_select(np.zeros(0), np.zeros(0), 1), ValueError, "q"),
    (lambda: eq.argmax_ties(np.zeros((3, 0))), ValueError, "values"),
    (lambda: eq.state_value(np.zeros(0)), ValueError, "q"),
    (lambda: eq.inverse_loss(np.zeros((1, 0)), np.array([0])), ValueError, "logits"),
    # mismatched shapes
    (
        lambda: eq.q_learning_update(np.zeros(3), np.zeros(2), np.zeros((2, 2)), 0.5, 0.9),
        ValueError,
        "q_sa",
    ),
    (lambda: eq.q_learning_update(0.0, np.zeros(2), Q2, 0.5, 0.9), ValueError, "q_sa"),
    (lambda: eq.max_q_target(np.zeros(3), np.zeros((2, 2)), 0.9), ValueError, "reward"),
    (
        lambda: eq.double_q_target(1.0, np.zeros((2, 3)), np.zeros((2, 4)), 0.9),
        ValueError,
        "q_online_next",
    ),
    (
        lambda: eq.q_learning_update(
            np.zeros(2), np.zeros(2), np.zeros((2, 2)), 0.5, 0.9, np.array([T, F, T])
        ),
        ValueError,
        "terminated",
    ),
    (lambda: eq.ucb_select(np.zeros(3), np.zeros(2), 5), ValueError, "counts"),
    (lambda: eq.dueling_aggregate(np.zeros(3), np.zeros((2, 4))), ValueError, "v of shape"),
    (lambda: eq.td_loss(np.zeros(2), np.zeros(3)), ValueError, "q of shape"),
    (lambda: eq.td_loss(np.zeros(2), np.zeros(2), np.ones(3)), ValueError, "weights"),
    (lambda: eq.forward_loss(np.zeros((2, 3)), np.zeros((2, 2))), ValueError, "pred"),
    (lambda: eq.curiosity_reward(np.zeros(3), np.zeros(2)), ValueError, "shape"),
    (lambda: eq.inverse_loss(np.zeros((2, 3)), np.array([0])), ValueError, "actions"),
    # other values
    (lambda: eq.q_learning_update(0.0, 1.0, Q2, 0.5, 0.9, 1), TypeError, "terminated"),
    (lambda: eq.ucb_uncertainty(0, np.zeros(2)), ValueError, "t must"),
    (lambda: eq.ucb_uncertainty(2.5, np.zeros(2)), TypeError, "t must"),
    (lambda: eq.ucb_uncertainty(3, np.array([-1, 0])), ValueError, "counts"),
    (lambda: eq.ucb_select(Q2, np.zeros(2), 3, c=-1.0), ValueError, "c must"),
    (lambda: eq.ucb_select(Q2, np.zeros(2), 3, c=np.inf), ValueError, "c must"),
    (lambda: eq.hoeffding_probability(-1, 0.5), ValueError, "counts"),
    (lambda: eq.hoeffding_uncertainty(0.0, 2), ValueError, "p must"),
    (lambda: eq.hoeffding_uncertainty(1.5, 2), ValueError, "p must"),
    (lambda: eq.hoeffding_uncertainty(0.5, np.array([1, 0])), ValueError, "counts must be finite"),
    (lambda: eq.optimal_state_value(np.zeros((0, 3))), ValueError, "policy_values needs"),
    (lambda: eq.optimal_state_value(np.array([1.0, np.nan])), ValueError, "policy_values must"),
    (lambda: eq.optimal_state_value(np.array([True])), TypeError, "policy_values must be real"),
    (lambda: eq.q_from_value_and_advantage(np.zeros(3), np.zeros((2, 4))), ValueError, "v of"),
    (lambda: _f(np.zeros(3), np.array([0])), ValueError, "phi must"),
    (lambda: _f(Z12, np.array([2])), ValueError, "in \\["),
    (lambda: _f(Z12, np.array([0])), ValueError, "f must"),  # identity: 3 columns, not 2
    (lambda: _f(Z12, np.array([0]), n_actions=0), ValueError, "n_actions"),
    (lambda: _f(Z12, np.array([0.0])), TypeError, "actions"),
    (lambda: _g(Z12, np.zeros((1, 3))), ValueError, "phi of"),
    (lambda: eq.inverse_model(lambda x: x[0], Z12, Z12), ValueError, "g must"),
    (lambda: eq.count_bonus(0), ValueError, "counts"),
    (lambda: eq.count_bonus(np.array([1.0, np.nan])), ValueError, "counts"),
    (lambda: eq.count_bonus(2, kind="log"), ValueError, "kind"),
    (lambda: eq.dueling_aggregate(np.zeros(1), np.zeros((1, 2)), how="min"), ValueError, "how"),
    (lambda: eq.td_loss(np.zeros(2), np.zeros(2), reduction="avg"), ValueError, "reduction"),
    (lambda: eq.td_loss(np.zeros(2), np.zeros(2), np.array([1.0, -1.0])), ValueError, "weights"),
    (lambda: eq.td_loss(np.zeros(2), np.zeros(2), huber_delta=0.0), ValueError, "huber_delta"),
    (lambda: eq.inverse_loss(np.zeros((1, 2)), np.array([2])), ValueError, "actions"),
    (lambda: eq.inverse_loss(np.zeros((1, 2)), np.array([0.0])), TypeError, "actions"),
    (lambda: eq.icm_loss(1.0, 1.0, beta=1.5), ValueError, "beta"),
    (lambda: eq.total_reward(1.0, 1.0, e_scale=-0.4), ValueError, "e_scale"),
    (lambda: eq.curiosity_reward(np.zeros(2), np.zeros(2), eta=-1.0), ValueError, "eta"),
    (lambda: eq.argmax_ties(np.array([np.nan, 1.0])), ValueError, "NaN"),
]


@pytest.mark.parametrize(("call", "error", "match"), BAD, ids=[b[2] for b in BAD])
def test_bad_input_raises_a_clear_error(call, error, match):
    with pytest.raises(error, match=match):
        call()


def test_the_docstring_examples_run():
    import doctest

    result = doctest.testmod(eq)
    assert result.attempted >= 25 and result.failed == 0
