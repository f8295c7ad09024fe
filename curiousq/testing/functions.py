r"""Function checks: your implementation of one equation against curiousq's.

Each ``check_*`` takes your function, calls it **by keyword** with the
arguments named in its docstring (NumPy arrays; wrap a PyTorch or JAX function
with :func:`curiousq.testing.torch_adapter.numpy_function` or your own
conversion), runs its named sub-checks, and returns a
:class:`~curiousq.testing.Report`. The cases, the references and the named
mistakes are the exercise checker's (:mod:`curiousq.exercises`): one engine.

Tolerances (``rtol``, ``atol`` of :func:`numpy.allclose`), from
:data:`~curiousq.testing.TOLERANCES`: values (targets, losses, probabilities)
``1e-12, 1e-12`` in float64 and ``1e-5, 1e-6`` in float32; gradients
``1e-10, 1e-12`` and ``1e-4, 1e-6``. With ``dtype="float32"`` the cases'
floating-point arrays are cast to float32 before both functions see them.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from curiousq import equations, nn
from curiousq.exercises import mistakes as shared
from curiousq.explore import paper_schedule
from curiousq.testing.report import Report, bad_input
from curiousq.testing.runner import (
    Part,
    Property,
    derived,
    drawn,
    fixed,
    registered,
    run_check,
    signature_problem,
    to_numpy,
)

CHECKS: dict[str, Callable[..., Report]] = {}
"""Check name -> check function (the function checks and the component checks)."""


def register_check(name: str, subchecks: tuple[str, ...]):
    """Decorator: add a check to :data:`CHECKS`; ``check.subchecks`` names its sub-checks."""

    def add(fn):
        fn.check_name, fn.subchecks = name, subchecks
        CHECKS[name] = fn
        return fn

    return add


def _names(parts: list[Part]) -> tuple[str, ...]:
    return tuple(p.name for p in parts)


# ------------------------------------------------------------------ TD targets (eq. 3-4, 24)

_Q_NEG = np.array([[-1.0, -2.0, -0.5, -3.0], [2.0, 1.0, 0.0, 4.0], [0.3, 0.1, 0.2, -1.0]])
_LIVE = {
    "reward": np.array([0.5, 1.0, -0.1]),
    "q_target_next": _Q_NEG,
    "gamma": 0.9,
    "terminated": np.array([False, False, False]),
}
_MIXED = dict(_LIVE, terminated=np.array([False, True, False]))
_ALL_DONE = dict(_LIVE, terminated=np.array([True, True, True]))


def _dqn_parts() -> list[Part]:
    ex = registered("max_q_target")
    return [
        Part("live transitions", fixed(_LIVE)),
        Part("terminal masking", fixed(_MIXED, _ALL_DONE)),
        Part("random batches", drawn(ex.cases)),
    ]


_DQN_SIGNATURE = "reward, q_target_next, gamma, terminated"


@register_check("dqn_target", _names(_dqn_parts()))
def check_dqn_target(
    fn: Any, *, dtype: str = "float64", n_cases: int = 10, seed: int = 0
) -> Report:
    r"""The DQN target, eq. 24: :math:`y = r + \gamma (1 - d) \max_a Q(s', a; w^-)`.

    ``fn(reward, q_target_next, gamma, terminated)``: ``reward`` (B,),
    ``q_target_next`` (B, n_actions) (the target network's values of the next
    states), ``gamma`` a float, ``terminated`` (B,) bool; returns ``y`` (B,).

    Sub-checks: *live transitions* (negative values, so a max of ``|Q|``
    shows), *terminal masking* (one and all transitions terminal: ``y = r``),
    *random batches*. Tolerance: values (``1e-12`` float64, ``1e-5`` float32).
    Named mistakes: the terminal mask missing or on the reward, argmax for
    max, gamma missing, the mean over the actions.
    """
    base = registered("max_q_target")
    ex = derived(base, "dqn_target", _DQN_SIGNATURE, equations.max_q_target)
    return run_check("dqn_target", ex, _dqn_parts(), fn, dtype, n_cases, seed)


_DOUBLE_SIGNATURE = "reward, q_online_next, q_target_next, gamma, terminated"


def _never_above(fn, dtype, rtol, atol):
    draw = registered("double_dqn_target").cases
    for i in range(8):
        case = draw(np.random.default_rng([7, i]))
        case = {
            k: (v.astype(dtype) if isinstance(v, np.ndarray) and v.dtype.kind == "f" else v)
            for k, v in case.items()
        }
        y = np.asarray(to_numpy(fn(**case)), dtype=float)
        bound = equations.max_q_target(
            case["reward"], case["q_target_next"], case["gamma"], case["terminated"]
        )
        if y.shape != np.shape(bound) or np.any(y > bound + atol + rtol * np.abs(bound)):
            return (
                "eq. 3: the Double DQN target must never exceed the DQN max target "
                "(expected: the max target, an upper bound)",
                case,
                bound,
                y,
            )
    return None


def _double_parts() -> list[Part]:
    ex = registered("double_dqn_target")
    picks, ties = ex.edge_cases[0], ex.edge_cases[1]
    return [
        Part("online picks, target values", fixed(dict(picks, terminated=np.zeros(3, bool)))),
        Part("terminal masking", fixed(picks)),
        Part("ties: the first maximal action", fixed(ties)),
        Part("random batches", drawn(ex.cases)),
        Part(
            "never above the DQN target",
            prop=Property(_never_above),
            message="y <= r + gamma max_a Q(s', a; w^-) on 8 random batches (eq. 3)",
        ),
    ]


@register_check("double_dqn_target", _names(_double_parts()))
def check_double_dqn_target(
    fn: Any, *, dtype: str = "float64", n_cases: int = 10, seed: int = 0
) -> Report:
    r"""The Double DQN target, eq. 3-4: the online network picks, the target network values.

    .. math:: a^* = \arg\max_a Q(s', a; w), \quad y = r + \gamma (1 - d) Q(s', a^*; w^-)

    ``fn(reward, q_online_next, q_target_next, gamma, terminated)``: ``reward``
    (B,), both Q arrays (B, n_actions), ``gamma`` a float, ``terminated`` (B,)
    bool; returns ``y`` (B,).

    Sub-checks: *online picks, target values* (the two networks disagree on
    the best action), *terminal masking*, *ties: the first maximal action*
    (exact ties in the online values: ``a*`` is the first, as ``np.argmax``
    and ``torch.argmax``), *random batches*, *never above the DQN target*
    (eq. 3). Tolerance: values. Named mistakes: the max target where the
    Double target was asked, the roles swapped, the online network alone, the
    terminal mask missing or on the reward, gamma missing, a tie broken
    towards the last action.
    """
    base = registered("double_dqn_target")
    ex = derived(base, "double_dqn_target", _DOUBLE_SIGNATURE, equations.double_q_target)
    return run_check("double_dqn_target", ex, _double_parts(), fn, dtype, n_cases, seed)


# ------------------------------------------------------------- the dueling aggregation (eq. 11)


def _dueling_case(rng: np.random.Generator) -> dict:
    b, n = int(rng.integers(1, 6)), int(rng.integers(2, 6))
    return {"v": rng.normal(size=b), "a": rng.normal(size=(b, n)) * 2}


def _dueling_grad_case(rng: np.random.Generator) -> dict:
    case = _dueling_case(rng)
    case["grad_q"] = rng.normal(size=case["a"].shape)
    return case


_DUELING_FIXED = {k: shared.DUELING_TIES[k] for k in ("v", "a")}


def _identifiable(how):
    def test(fn, dtype, rtol, atol):
        rng = np.random.default_rng(11)
        v, a = rng.normal(size=4).astype(dtype), rng.normal(size=(4, 3)).astype(dtype)
        q = np.asarray(to_numpy(fn(v=v, a=a)), dtype=float)
        shifted = np.asarray(to_numpy(fn(v=v, a=a + np.asarray(5.0, dtype))), dtype=float)
        if q.shape != shifted.shape or not np.allclose(shifted, q, rtol=100 * rtol, atol=1e-5):
            case = {"v": v, "a + 5": a + 5}
            return ("adding 5 to every advantage must leave Q unchanged", case, q, shifted)
        summary = q.max(axis=1) if how == "max" else q.mean(axis=1)
        if not np.allclose(summary, v, rtol=100 * rtol, atol=1e-5):
            what = "max_a Q(s, a) must equal V" if how == "max" else "mean_a Q(s, a) must equal V"
            return (what, {"v": v, "a": a}, v, summary)
        return None

    return test


def _dueling_parts(how: str) -> list[Part]:
    return [
        Part("random batches", drawn(_dueling_case)),
        Part("ties among the advantages", fixed(_DUELING_FIXED)),
        Part("a single state (B = 1)", fixed({"v": np.array([0.3]), "a": np.array([[1.0, -2.0]])})),
        Part(
            "identifiability",
            prop=Property(_identifiable(how)),
            message="A + c gives the same Q; " + ("max" if how == "max" else "mean") + "_a Q = V",
        ),
    ]


@register_check("dueling_aggregation", _names(_dueling_parts("max")))
def check_dueling_aggregation(
    fn: Any, *, how: str = "max", dtype: str = "float64", n_cases: int = 10, seed: int = 0
) -> Report:
    r"""The dueling aggregation, eq. 11: :math:`Q = V + A - \max_{a'} A` (``how="max"``).

    ``how="mean"``: :math:`Q = V + A - \frac1n \sum_{a'} A` (Wang et al. 2016).
    ``fn(v, a)``: ``v`` (B,), ``a`` (B, n_actions); returns ``Q`` (B, n_actions).

    Sub-checks: *random batches*, *ties among the advantages*, *a single
    state (B = 1)*, *identifiability* (adding a constant to A leaves Q
    unchanged; the max (mean) of Q over the actions is V). Tolerance: values.
    Named mistakes: the advantage mean where the max was asked (and the
    reverse), V + A without the subtraction, the max over the batch axis, the
    max of V + A.
    """
    if how not in ("max", "mean"):
        return bad_input("dueling_aggregation", f"how must be 'max' or 'mean', got {how!r}")
    base = registered("identifiable_q") if how == "max" else None
    ex = derived(
        base,
        "dueling_aggregation",
        "v, a",
        lambda v, a: equations.dueling_aggregate(v, a, how),
        shared.DUELING_MISTAKES[how],
    )
    return run_check("dueling_aggregation", ex, _dueling_parts(how), fn, dtype, n_cases, seed)


def _dueling_grad_parts() -> list[Part]:
    return [
        Part("random batches", drawn(_dueling_grad_case)),
        Part("ties: the gradient to the first maximal advantage", fixed(shared.DUELING_TIES)),
        Part(
            "a TD-loss gradient (one action per row)",
            fixed(
                {
                    "v": np.array([0.2, -0.4]),
                    "a": np.array([[0.5, -1.0, 1.5], [2.0, 0.0, -1.0]]),
                    "grad_q": np.array([[0.0, 0.0, 0.7], [0.0, -0.3, 0.0]]),
                }
            ),
        ),
    ]


@register_check("dueling_gradient", _names(_dueling_grad_parts()))
def check_dueling_gradient(
    fn: Any, *, how: str = "max", dtype: str = "float64", n_cases: int = 10, seed: int = 0
) -> Report:
    r"""The gradient of eq. 11: ``(dL/dV, dL/dA)`` from ``G = dL/dQ``.

    With :math:`S = \sum_a G_a`: :math:`dL/dV = S`; max:
    :math:`dL/dA = G - S\,\mathrm{onehot}(\arg\max A)` (at a tie the first
    maximal advantage, as ``np.argmax``); mean: :math:`dL/dA = G - S / n`.
    ``fn(v, a, grad_q)``: ``v`` (B,), ``a`` and ``grad_q`` (B, n_actions);
    returns the tuple ``(dv, da)``, shapes (B,) and (B, n_actions).

    Sub-checks: *random batches*, *ties: the gradient to the first maximal
    advantage* (PyTorch's ``max`` at a tie is not specified: test ties only
    if your code states a rule), *a TD-loss gradient* (G nonzero at one action
    per row). Tolerance: gradients (``1e-10`` float64, ``1e-4`` float32).
    Named mistakes: the mean's gradient where the max was asked, no gradient
    through the max, a tie to the last or to every maximal advantage, the
    sign of the max term, dV as a mean.
    """
    if how not in ("max", "mean"):
        return bad_input("dueling_gradient", f"how must be 'max' or 'mean', got {how!r}")
    base = registered("dueling_backward") if how == "max" else None
    ex = derived(
        base,
        "dueling_gradient",
        "v, a, grad_q",
        lambda v, a, grad_q: shared.dueling_backward(v, a, grad_q, how),
        shared.DUELING_GRADIENT_MISTAKES[how],
    )
    parts = _dueling_grad_parts()
    return run_check("dueling_gradient", ex, parts, fn, dtype, n_cases, seed, kind="gradient")


# ------------------------------------------------------------------ the TD loss (eq. 24)


def _td_case(rng: np.random.Generator) -> dict:
    b = int(rng.integers(2, 9))
    return {"q": rng.normal(size=b), "y": rng.normal(size=b), "weights": rng.uniform(0.1, 1, b)}


_TD_FIXED = {
    "q": np.array([1.0, -0.5, 2.0, 0.0]),
    "y": np.array([0.0, 0.5, 1.0, 2.0]),
    "weights": np.array([1.0, 0.25, 0.5, 0.8]),
}


def _td_parts() -> list[Part]:
    return [
        Part("importance weights", fixed(_TD_FIXED)),
        Part("unit and zero weights", fixed(dict(_TD_FIXED, weights=np.array([1.0, 1, 0, 1])))),
        Part("random batches", drawn(_td_case)),
    ]


@register_check("td_loss", _names(_td_parts()))
def check_td_loss(fn: Any, *, dtype: str = "float64", n_cases: int = 10, seed: int = 0) -> Report:
    r"""The weighted TD loss, eq. 24: :math:`L = \frac1B \sum_i w_i \tfrac12 (q_i - y_i)^2`.

    ``fn(q, y, weights)``: ``q`` = ``Q(s_i, a_i)``, ``y``, ``weights`` all
    (B,); returns the loss, a float (``0.5 * F.mse_loss`` times the weights,
    before the mean, in PyTorch). Sub-checks: *importance weights*, *unit and
    zero weights*, *random batches*. Tolerance: values. Named mistakes: the
    1/2 missing, the sum for the mean, the weights missing.
    """
    ex = derived(registered("td_loss"), "td_loss", "q, y, weights", equations.td_loss)
    return run_check("td_loss", ex, _td_parts(), fn, dtype, n_cases, seed)


def _td_grad(q, y, weights):
    return nn.td_loss(q, y, weights=weights)[1]


@register_check("td_loss_gradient", _names(_td_parts()))
def check_td_loss_gradient(
    fn: Any, *, dtype: str = "float64", n_cases: int = 10, seed: int = 0
) -> Report:
    r"""The gradient of eq. 24 with respect to ``q``: :math:`w_i (q_i - y_i) / B`.

    ``fn(q, y, weights)``, all (B,); returns ``dL/dq`` (B,) (in PyTorch:
    ``q.grad`` after ``loss.backward()``; ``y`` is a constant). The reference
    is :func:`curiousq.nn.td_loss`'s gradient. Sub-checks as
    :func:`check_td_loss`. Tolerance: gradients. Named mistakes: the 1/B
    missing, the wrong sign, the weights missing.
    """
    ex = derived(registered("td_loss_grad"), "td_loss_gradient", "q, y, weights", _td_grad)
    parts = _td_parts()
    return run_check("td_loss_gradient", ex, parts, fn, dtype, n_cases, seed, kind="gradient")


# ------------------------------------------------------------------ prioritized replay's formulas


def _priority_parts() -> list[Part]:
    ex = registered("priority")
    return [
        Part("zero and negative TD errors", fixed(*ex.edge_cases)),
        Part("random TD errors", drawn(ex.cases)),
    ]


@register_check("priorities", _names(_priority_parts()))
def check_priorities(
    fn: Any, *, dtype: str = "float64", n_cases: int = 10, seed: int = 0
) -> Report:
    r"""PER priorities (Schaul et al. 2016): :math:`p_i = (\lvert\delta_i\rvert + \epsilon)^\alpha`.

    ``fn(td_errors, alpha, eps)``: ``td_errors`` (B,), two floats; returns
    ``p`` (B,). Sub-checks: *zero and negative TD errors*, *random TD
    errors*. Tolerance: values. Named mistakes: no abs, eps after the power,
    alpha left out.
    """
    from curiousq.replay import priority

    ex = derived(registered("priority"), "priorities", "td_errors, alpha, eps", priority)
    return run_check("priorities", ex, _priority_parts(), fn, dtype, n_cases, seed)


def _largest_is_one(fn, dtype, rtol, atol):
    case = {"probabilities": np.array([0.01, 0.002, 0.03]).astype(dtype), "size": 100, "beta": 0.6}
    w = np.asarray(to_numpy(fn(**case)), dtype=float)
    if w.shape != (3,) or not np.isclose(w.max(), 1.0, rtol=rtol, atol=atol):
        return ("the largest weight of a batch must be 1 (divided by the max)", case, 1.0, w)
    return None


def _weights_parts() -> list[Part]:
    ex = registered("importance_weights")
    return [
        Part("beta = 0 and beta = 1", fixed(*ex.edge_cases)),
        Part("random batches", drawn(ex.cases)),
        Part("the largest weight is 1", prop=Property(_largest_is_one), message="max w = 1"),
    ]


@register_check("importance_weights", _names(_weights_parts()))
def check_importance_weights(
    fn: Any, *, dtype: str = "float64", n_cases: int = 10, seed: int = 0
) -> Report:
    r"""PER importance weights: :math:`w_i = (N P(i))^{-\beta} / \max_j w_j` over the batch.

    ``fn(probabilities, size, beta)``: the sampled ``P(i)`` (B,), the buffer
    size ``N``, ``beta``; returns ``w`` (B,). Sub-checks: *beta = 0 and beta
    = 1*, *random batches*, *the largest weight is 1*. Tolerance: values.
    Named mistakes: weights not normalised by their max, ``+beta``,
    normalised by the min.
    """
    from curiousq.replay import importance_weights

    base = registered("importance_weights")
    ex = derived(base, "importance_weights", "probabilities, size, beta", importance_weights)
    return run_check("importance_weights", ex, _weights_parts(), fn, dtype, n_cases, seed)


# ------------------------------------------------------------------ the ICM (eq. 23, 25, 26)


def _forward_parts() -> list[Part]:
    ex = registered("forward_loss")
    return [
        Part("several samples and features", fixed(*ex.edge_cases)),
        Part("random batches", drawn(ex.cases)),
    ]


@register_check("forward_loss", _names(_forward_parts()))
def check_forward_loss(
    fn: Any, *, dtype: str = "float64", n_cases: int = 10, seed: int = 0
) -> Report:
    r"""The ICM forward loss, eq. 25, summed over features and averaged over the batch.

    .. math:: L_F = \frac1B \sum_i \tfrac12 \lVert \hat s'_i - s'_i \rVert^2


    Summed over features, averaged over the batch (in PyTorch
    ``0.5 * ((pred - target)**2).sum(1).mean()``; *not* ``F.mse_loss``, which
    averages over the features too). ``fn(pred, target)``, both (B, d);
    returns a float. Sub-checks: *several samples and features*, *random
    batches*. Tolerance: values. Named mistakes: the 1/2 missing, the mean
    over features, the sum over the batch.
    """
    ex = derived(registered("forward_loss"), "forward_loss", "pred, target", equations.forward_loss)
    return run_check("forward_loss", ex, _forward_parts(), fn, dtype, n_cases, seed)


def _inverse_parts() -> list[Part]:
    ex = registered("inverse_loss")
    return [
        Part("logits of order 1e3", fixed(*ex.edge_cases)),
        Part("random batches", drawn(ex.cases)),
    ]


@register_check("inverse_loss", _names(_inverse_parts()))
def check_inverse_loss(
    fn: Any, *, dtype: str = "float64", n_cases: int = 10, seed: int = 0
) -> Report:
    r"""The ICM inverse loss, eq. 26: the cross-entropy of the actions under the softmax.

    .. math:: L_I = -\frac1B \sum_i \log \mathrm{softmax}(z_i)_{a_i}


    ``fn(logits, actions)``: ``logits`` (B, n_actions), ``actions`` (B,) int;
    returns a float (``F.cross_entropy`` in PyTorch). Sub-checks: *logits of
    order 1e3* (a softmax without the max subtracted overflows), *random
    batches*. Tolerance: values. Named mistakes: the naive softmax, the sign,
    the sum, the log-sum-exp left out.
    """
    ex = derived(
        registered("inverse_loss"), "inverse_loss", "logits, actions", equations.inverse_loss
    )
    return run_check("inverse_loss", ex, _inverse_parts(), fn, dtype, n_cases, seed)


def _curiosity_parts() -> list[Part]:
    ex = registered("curiosity_reward")
    return [
        Part("several samples and features", fixed(*ex.edge_cases)),
        Part("random batches", drawn(ex.cases)),
    ]


@register_check("curiosity_reward", _names(_curiosity_parts()))
def check_curiosity_reward(
    fn: Any, *, dtype: str = "float64", n_cases: int = 10, seed: int = 0
) -> Report:
    r"""The curiosity reward, eq. 23, one per transition.

    .. math:: r_i = \frac\eta2 \lVert \hat\phi(s'_i) - \phi(s'_i) \rVert^2


    One reward per transition (no batch mean, no gradient). ``fn(phi_next,
    phi_next_hat, eta)``: two (B, d) arrays and a float; returns (B,).
    Sub-checks: *several samples and features*, *random batches*. Tolerance:
    values. Named mistakes: the 1/2 missing, eta missing, the batch mean.
    """
    base = registered("curiosity_reward")
    ex = derived(
        base, "curiosity_reward", "phi_next, phi_next_hat, eta", equations.curiosity_reward
    )
    return run_check("curiosity_reward", ex, _curiosity_parts(), fn, dtype, n_cases, seed)


# ------------------------------------------------------------------ exploration (eq. 12, 15)


def _schedule_apply(schedule, case):
    total = case["total"]
    return np.array([float(to_numpy(schedule(episode, total))) for episode in range(total)])


def _schedule_parts() -> list[Part]:
    return [
        Part("the thresholds at 40 % and 80 % (100 episodes)", fixed({"total": 100})),
        Part("short runs (1, 2, 7, 10 episodes)", fixed(*({"total": t} for t in (1, 2, 7, 10)))),
        Part("a long run (1001 episodes)", fixed({"total": 1001})),
    ]


@register_check("epsilon_schedule", _names(_schedule_parts()))
def check_epsilon_schedule(
    schedule: Any, *, reference: Any = None, dtype: str = "float64", seed: int = 0
) -> Report:
    r"""An epsilon schedule ``schedule(episode, total) -> epsilon``, every episode of a run.

    ``episode`` counts from 0 to ``total - 1``; epsilon is the probability of
    a *random* action. The reference defaults to the paper's
    (:func:`~curiousq.explore.paper_schedule`: 0.7, 0.3 once
    ``episode / total > 0.4``, 0.05 once ``> 0.8``, strict comparisons);
    pass ``reference=`` any curiousq schedule (e.g.
    ``LinearSchedule(1.0, 0.05, 0.5)``) to check against that instead.
    Sub-checks: *the thresholds at 40 % and 80 %*, *short runs*, *a long
    run*. Tolerance: values. Named mistakes (paper schedule): ``>=`` at the
    thresholds, ``1 - epsilon``, the progress counted from 1, a linear decay.
    """
    ref = paper_schedule() if reference is None else reference
    mistakes = shared.PAPER_SCHEDULE_MISTAKES if reference is None else {}
    ex = derived(None, "epsilon_schedule", "episode, total", ref, mistakes, apply=_schedule_apply)
    problem = signature_problem(schedule, {}, "episode, total", args=(0, 1))
    if problem:
        return bad_input("epsilon_schedule", problem, dtype)
    return run_check("epsilon_schedule", ex, _schedule_parts(), schedule, dtype, 1, seed)


def _boltzmann_case(rng: np.random.Generator) -> dict:
    return {
        "mu": rng.normal(size=(int(rng.integers(1, 5)), 4)) * 3,
        "tau": float(rng.uniform(0.1, 3)),
    }


def _boltzmann_parts() -> list[Part]:
    return [
        Part("random values and temperatures", drawn(_boltzmann_case)),
        Part("mu / tau of order 1e3", fixed(shared.BOLTZMANN_LARGE)),
        Part("ties", fixed({"mu": np.array([[1.0, 1.0, 0.0, 1.0]]), "tau": 0.7})),
    ]


@register_check("boltzmann_probabilities", _names(_boltzmann_parts()))
def check_boltzmann_probabilities(
    fn: Any, *, dtype: str = "float64", n_cases: int = 10, seed: int = 0
) -> Report:
    r"""Boltzmann action probabilities, eq. 12: :math:`p = \mathrm{softmax}(\mu / \tau)` per row.

    ``fn(mu, tau)``: ``mu`` (B, n_actions), ``tau > 0``; returns ``p`` (B,
    n_actions), rows summing to 1 (``torch.softmax(mu / tau, dim=1)``).
    Compare distributions, never sampled actions. Sub-checks: *random values
    and temperatures*, *mu / tau of order 1e3* (overflow), *ties*.
    Tolerance: values. Named mistakes: exp without the max subtracted, mu *
    tau, the temperature left out, the softmax over the batch axis.
    """
    base = registered("boltzmann_probabilities")
    ex = derived(
        base,
        "boltzmann_probabilities",
        "mu, tau",
        equations.boltzmann_probabilities,
        shared.BOLTZMANN_MISTAKES,
    )
    return run_check("boltzmann_probabilities", ex, _boltzmann_parts(), fn, dtype, n_cases, seed)


def _ucb_case(rng: np.random.Generator) -> dict:
    return {"t": int(rng.integers(2, 1000)), "counts": rng.integers(0, 50, size=(3, 4))}


def _ucb_parts() -> list[Part]:
    return [
        Part("untried actions (N = 0)", fixed(shared.UCB_UNTRIED)),
        Part("the first step (t = 1: log t = 0)", fixed({"t": 1, "counts": np.array([0, 2, 5])})),
        Part("random counts", drawn(_ucb_case)),
    ]


@register_check("ucb_uncertainty", _names(_ucb_parts()))
def check_ucb_uncertainty(
    fn: Any,
    *,
    plus_one: str = "count",
    dtype: str = "float64",
    n_cases: int = 10,
    seed: int = 0,
) -> Report:
    r"""The UCB bonus, eq. 15: :math:`U(a) = \sqrt{\log t / (2 (N(a) + 1))}`.

    ``plus_one="denominator"`` checks the literal reading
    :math:`\sqrt{\log t / (2 N(a) + 1)}` instead (see
    :func:`curiousq.equations.ucb_uncertainty`). ``fn(t, counts)``: ``t >= 1``
    an int, ``counts`` (n_actions,) or (B, n_actions) ints; returns ``U`` of
    the shape of ``counts``. Sub-checks: *untried actions*, *the first step*,
    *random counts*. Tolerance: values. Named mistakes: the other reading of
    the +1, the root missing, ``log(t + 1)``, the 2 missing, no +1.
    """
    if plus_one not in equations.UCB_PLUS_ONE:
        return bad_input("ucb_uncertainty", f"plus_one must be one of {equations.UCB_PLUS_ONE}")
    ex = derived(
        registered("ucb_uncertainty"),
        "ucb_uncertainty",
        "t, counts",
        lambda t, counts: equations.ucb_uncertainty(t, counts, plus_one),
        shared.UCB_MISTAKES[plus_one],
    )
    return run_check("ucb_uncertainty", ex, _ucb_parts(), fn, dtype, n_cases, seed)
