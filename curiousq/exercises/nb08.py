"""Notebook 08 (the improved agent): the exercises.

Besides eq. 20 and the improved agent's target, two that work inside the agent:

``per_td_step`` (build it)
    Step 5 of :meth:`~curiousq.agents.Agent.update` with prioritized replay:
    from ``Q(s, .)``, the actions, the targets and the importance weights,
    the weighted TD loss (eq. 24), its gradient with respect to every entry of
    ``Q(s, .)`` and the TD errors that become the new priorities.
    :class:`TDStepAgent` overrides the public
    :meth:`~curiousq.agents.Agent.td_backward` to call the student's function
    (the seam); the outcome: a prioritized Double DQN learns a 6 x 6 map with it.
``per_weights_bug`` (find the bug)
    Importance-sampling weights that are not divided by their maximum.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from curiousq import equations
from curiousq.agents import Agent, make_agent, make_env, train
from curiousq.agents.agent import env_sizes
from curiousq.envs import random_map
from curiousq.equations import core
from curiousq.exercises.cases import batch, learned_the_map
from curiousq.exercises.engine import Exercise
from curiousq.replay import importance_weights


def _improved_target(r_e, r_i, q_online_next, q_target_next, gamma, terminated):
    reward = equations.total_reward(r_e, r_i)  # eq. 20 with Table 1's scales
    return equations.double_q_target(reward, q_online_next, q_target_next, gamma, terminated)


def _improved_case(rng):
    b, case = batch(rng)
    del case["reward"]
    case.update(
        r_e=rng.choice([0.0, -0.1, 1.0, -0.01], size=b),
        r_i=rng.exponential(0.1, size=b),
        q_online_next=rng.normal(size=(b, 4)),
        q_target_next=rng.normal(size=(b, 4)),
    )
    return case


def _total_case(rng):
    return {
        "r_e": rng.normal(size=5),
        "r_i": rng.exponential(size=5),
        "e_scale": float(rng.uniform(0, 1)),
        "i_scale": float(rng.uniform(0, 1)),
    }


def _tr_swapped(r_e, r_i, e_scale, i_scale):
    return i_scale * r_e + e_scale * r_i


def _tr_extrinsic(r_e, r_i, e_scale, i_scale):
    return e_scale * r_e


def _tr_unweighted(r_e, r_i, e_scale, i_scale):
    return r_e + r_i


_IMPROVED_EDGE = {
    "r_e": np.array([1.0, -0.01, -0.1]),
    "r_i": np.array([0.05, 0.2, 0.0]),
    "q_online_next": np.array([[0.0, 2.0, 1.0, -1.0], [1.0, 0.0, 0.0, 3.0], [0.5, 0.0, 0.0, 0.0]]),
    "q_target_next": np.array([[1.0, -0.5, 2.0, 0.0], [5.0, 4.0, 3.0, 2.0], [-1.0, 2.0, 0.5, 1.0]]),
    "gamma": 0.99,
    "terminated": np.array([True, False, False]),
}


def _it_unscaled(r_e, r_i, q_online_next, q_target_next, gamma, terminated):
    return equations.double_q_target(r_e + r_i, q_online_next, q_target_next, gamma, terminated)


def _it_extrinsic_only(r_e, r_i, q_online_next, q_target_next, gamma, terminated):
    reward = 0.4 * r_e
    return equations.double_q_target(reward, q_online_next, q_target_next, gamma, terminated)


def _it_max(r_e, r_i, q_online_next, q_target_next, gamma, terminated):
    return equations.max_q_target(
        equations.total_reward(r_e, r_i), q_target_next, gamma, terminated
    )


def _it_no_mask(r_e, r_i, q_online_next, q_target_next, gamma, terminated):
    reward = equations.total_reward(r_e, r_i)
    a = q_online_next.argmax(axis=1)
    return reward + gamma * q_target_next[np.arange(len(a)), a]


# ------------------------------------------------------------------ step 5 of the update, built


def _td_step(q, actions, y, weights):
    """The reference: eq. 24 weighted, dL/dQ (zero off the actions taken), Q(s, a) - y."""
    rows = np.arange(q.shape[0])
    td_error = q[rows, actions] - y
    loss = float(core.td_loss(q[rows, actions], y, weights, None, "mean"))
    grad = np.zeros_like(q)
    grad[rows, actions] = core.td_loss_grad(td_error, weights, None)
    return loss, grad, td_error


class TDStepAgent(Agent):
    """An :class:`~curiousq.agents.Agent` whose step 5 (the TD loss and its gradient) is yours.

    ``td_step(q, actions, y, weights) -> (loss, grad_q, td_error)`` gets
    ``Q(s, .)`` of the online network ``(B, n_actions)``, the actions taken
    ``(B,)``, the constant targets ``y`` ``(B,)`` and the importance weights
    ``(B,)`` (all ones without prioritized replay), and returns the loss (a
    float), ``dL/dQ`` ``(B, n_actions)`` and the TD errors ``Q(s, a) - y``
    ``(B,)``, which become the new priorities. Only the public method
    :meth:`td_backward` is overridden; the backward pass through the network,
    Adam and the priorities are the agent's own.
    """

    def __init__(self, td_step: Any, obs_dim: int, n_actions: int, config: Any = None) -> None:
        if not callable(td_step):
            raise TypeError(f"td_step must be a function, got {type(td_step).__name__}")
        super().__init__(obs_dim, n_actions, config)
        if self.config.huber is not None:
            raise ValueError("TDStepAgent computes eq. 24's squared loss: use huber=None")
        self.td_step = td_step

    def td_backward(self, obs, actions, y, weights=None):
        q = self.online.forward(obs)
        w = np.ones(len(y)) if weights is None else np.asarray(weights, dtype=np.float64)
        loss, grad, td_error = self.td_step(
            q=q.astype(np.float64), actions=actions.copy(), y=y.astype(np.float64), weights=w
        )
        grad = np.asarray(grad, dtype=np.float64)
        td_error = np.asarray(td_error, dtype=np.float64)
        if grad.shape != q.shape or td_error.shape != y.shape:
            raise ValueError(
                f"td_step must return grad_q of shape {q.shape} and td_error of shape "
                f"{y.shape}, got {grad.shape} and {td_error.shape}"
            )
        loss = float(loss)
        if not (np.isfinite(loss) and np.all(np.isfinite(grad)) and np.all(np.isfinite(td_error))):
            raise ValueError("td_step returned a non-finite loss, gradient or TD error")
        self.online.zero_grad()
        self.online.backward_params(grad.astype(q.dtype))
        return loss, td_error.astype(q.dtype), q

    # Agent.update calls td_backward_unchecked on its batch: the same seam.
    td_backward_unchecked = td_backward


LEARN_MAP = dict(size=6, obstacle_ratio=0.2, seed=4)
"""The 6 x 6 map the outcome trains on (``random_map(6, 0.2, seed=4)``)."""
LEARN_EPISODES, LEARN_EVERY = 60, 6


def learning_run(td_step: Any, seed: int = 0) -> tuple[Agent, Any]:
    """Train a prioritized Double DQN whose step 5 is ``td_step`` on the 6 x 6 map (about 1 s)."""
    grid_map = random_map(LEARN_MAP["size"], LEARN_MAP["obstacle_ratio"], seed=LEARN_MAP["seed"])
    env = make_env("double_dqn", grid_map)
    config = make_agent(
        "double_dqn", env, seed=seed, lr=1e-3, episodes=LEARN_EPISODES, prioritized=True
    ).config
    agent = TDStepAgent(td_step, *env_sizes(env), config)
    agent.name = "your TD step"
    log = train(agent, env, LEARN_EPISODES, eval_every=LEARN_EVERY, progress=False)
    return agent, log


def _learns(td_step: Any) -> tuple[bool, str]:
    _, log = learning_run(td_step)
    return learned_the_map(
        log, "your TD step", "a prioritized Double DQN", "with curiousq's", LEARN_MAP["size"]
    )


def _step_case(rng):
    b, n = int(rng.integers(2, 9)), int(rng.integers(2, 6))
    return {
        "q": rng.normal(size=(b, n)),
        "actions": rng.integers(0, n, size=b),
        "y": rng.normal(size=b),
        "weights": rng.uniform(0.05, 1.0, size=b),
    }


_STEP_EDGE = {  # weights far from 1 and from each other; a repeated action
    "q": np.array([[0.5, -1.0, 2.0, 0.0], [1.0, 0.0, 0.0, 3.0], [0.0, 0.0, -2.0, 1.0]]),
    "actions": np.array([2, 3, 2]),
    "y": np.array([1.0, 0.0, -1.0]),
    "weights": np.array([1.0, 0.25, 0.5]),
}


def _ts(
    q, actions, y, weights, *, loss_w=None, grad_w=None, scale=None, sign=1.0, all_actions=False
):
    rows = np.arange(q.shape[0])
    b = q.shape[0]
    td = q[rows, actions] - y
    lw = weights if loss_w is None else loss_w(weights)
    gw = weights if grad_w is None else grad_w(weights)
    loss = float(np.sum(lw * 0.5 * td**2) / (b if scale is None else scale(weights, b)))
    grad = np.zeros_like(q)
    g = gw * td / (b if scale is None else scale(weights, b))
    if all_actions:
        grad += g[:, None]
    else:
        grad[rows, actions] = g
    return loss, grad, sign * td


def _ts_variant(**options):
    def wrong(q, actions, y, weights):
        return _ts(q, actions, y, weights, **options)

    return wrong


# ------------------------------------------------------------------ find the bug: the weights


def buggy_importance_weights(probabilities, size, beta):
    """Importance-sampling weights ``(N P(i))^-beta`` of a batch ... with a bug."""
    return (size * np.asarray(probabilities, dtype=np.float64)) ** -beta


def _weights_reference(probabilities, size, beta):
    return importance_weights(probabilities, size, beta)


EXERCISES: list[Exercise] = [
    Exercise(
        "total_reward",
        "08",
        "r_e, r_i, e_scale, i_scale",
        equations.total_reward,
        _total_case,
        edge_cases=[
            {
                "r_e": np.array([1.0, -0.01]),
                "r_i": np.array([0.05, 0.3]),
                "e_scale": 0.4,
                "i_scale": 0.6,
            }
        ],
        mistakes={
            "the two scales swapped (e_scale weighs the extrinsic reward r_e)": _tr_swapped,
            "the intrinsic reward left out": _tr_extrinsic,
            "the two rewards added without their scales": _tr_unweighted,
        },
        hints=(
            "Eq. 20 mixes the environment's reward and the intrinsic one, each with its weight.",
            "Everything broadcasts: r_e and r_i are arrays (B,) or numbers, the scales numbers.",
            "R = e_scale * r_e + i_scale * r_i.",
        ),
    ),
    Exercise(
        "improved_target",
        "08",
        "r_e, r_i, q_online_next, q_target_next, gamma, terminated",
        _improved_target,
        _improved_case,
        edge_cases=[_IMPROVED_EDGE],
        mistakes={
            "the rewards added without Table 1's scales 0.4 and 0.6": _it_unscaled,
            "the intrinsic reward left out of R": _it_extrinsic_only,
            "the DQN max target (eq. 24 as printed) instead of the Double DQN target": _it_max,
            "the target without the terminal mask": _it_no_mask,
        },
        hints=(
            "Two steps of the agent's update in a row: first the total reward of eq. 20, then "
            "the Double DQN target of eq. 4 with that reward.",
            "R has the shape of r_e, (B,); a* = argmax of q_online_next over axis 1, valued "
            "by q_target_next.",
            "y = R + gamma * (not terminated) * Q_target(s', a*), R = 0.4 r_e + 0.6 r_i.",
        ),
    ),
    Exercise(
        "per_td_step",
        "08",
        "q, actions, y, weights -> (loss, grad_q, td_error)",
        _td_step,
        _step_case,
        kind="build",
        edge_cases=[_STEP_EDGE],
        mistakes={
            "the importance weights left out of the gradient (the loss has them)": _ts_variant(
                grad_w=np.ones_like
            ),
            "the importance weights left out of the loss (the gradient has them)": _ts_variant(
                loss_w=np.ones_like
            ),
            "the gradient written into every action's Q, not only the action taken": _ts_variant(
                all_actions=True
            ),
            "the sum over the batch instead of the mean (the 1/B is missing)": _ts_variant(
                scale=lambda w, b: 1.0
            ),
            "a weighted average, divided by the sum of the weights instead of B": _ts_variant(
                scale=lambda w, b: float(np.sum(w))
            ),
            "the weights squared": _ts_variant(loss_w=np.square, grad_w=np.square),
            "the TD error with the wrong sign (y - Q(s, a); eq. 24 uses Q(s, a) - y)": (
                _ts_variant(sign=-1.0)
            ),
        },
        hints=(
            "Only the Q-value of the action taken enters the loss; each sample counts with its "
            "importance weight, and the loss is a mean over the batch. The gradient of every "
            "other Q-value is 0.",
            "q is (B, n): pick q[np.arange(B), actions], shape (B,). grad_q has the shape of q; "
            "fill one entry per row. td_error is (B,).",
            "L = (1/B) sum_i w_i (1/2) delta_i^2 with delta_i = Q(s_i, a_i) - y_i; "
            "dL/dQ(s_i, a_i) = w_i delta_i / B.",
        ),
        outcome=_learns,
    ),
    Exercise(
        "per_weights_bug",
        "08",
        "impl",
        _weights_reference,
        kind="bug",
        buggy=buggy_importance_weights,
        hints=(
            "What does the paper of prioritized replay (Schaul et al. 2016) do with the weights "
            "before they multiply the loss, and why? What bound must every weight respect then?",
            "Call impl(probabilities=np.array([...]), size=..., beta=...) on a batch whose "
            "probabilities differ, with beta > 0.",
            "assert np.isclose(w.max(), 1.0) (and all weights in (0, 1]).",
        ),
    ),
]
