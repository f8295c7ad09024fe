"""Notebook 06 (from DQN to dueling Double DQN): the exercises.

Besides the "write it" exercises of eq. 4 (the DQN target) and eq. 24 (the
TD loss and its gradient), three that work inside the agent:

``double_dqn_target`` (build it)
    The student's Double DQN target (eq. 3-4) replaces the agent's own:
    :class:`TargetFunctionAgent` is an :class:`~curiousq.agents.Agent` whose
    :meth:`~curiousq.agents.Agent.td_target` (a public method, the seam) calls
    the function given to it with the two networks' values of ``s'``. The
    outcome: that agent learns a 6 x 6 map.
``terminal_mask_bug`` (find the bug)
    A Double DQN target with the terminal mask on the reward instead of the
    bootstrap term. It runs, and on the 6 x 6 map it learns worse.
``target_sync_bug`` (find the bug)
    An agent whose target copy has its arguments swapped: every
    ``target_replace_iter`` steps the *online* network is overwritten by the
    target network, which is never synchronised.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from curiousq import equations
from curiousq.agents import Agent, make_agent, make_env, train
from curiousq.agents.agent import env_sizes
from curiousq.envs import random_map
from curiousq.exercises.cases import batch, learned_the_map
from curiousq.exercises.engine import Exercise
from curiousq.nn import clip_grad_norm, hard_update, numerical_gradient

# ------------------------------------------------------------------ eq. 4 and eq. 24


def _td_loss_grad(q, y, weights):
    q = q.copy()
    return numerical_gradient(lambda: float(equations.td_loss(q, y, weights)), q)


def _max_target_case(rng):
    b, case = batch(rng)
    case["q_target_next"] = rng.normal(size=(b, 4))
    return case


def _td_loss_case(rng):
    b = int(rng.integers(1, 9))
    return {"q": rng.normal(size=b), "y": rng.normal(size=b), "weights": rng.uniform(0, 1, b)}


_MIXED = np.array([False, True, False])  # one terminal transition among three
_MAX_EDGES = (
    {  # a terminal transition among live ones; negative values, so a max of |Q| shows
        "reward": np.array([0.5, 1.0, -0.1]),
        "q_target_next": np.array(
            [[-1.0, -2.0, -0.5, -3.0], [2.0, 1.0, 0.0, 4.0], [0.3, 0.1, 0.2, -1.0]]
        ),
        "gamma": 0.9,
        "terminated": _MIXED,
    },
)


def _max_no_mask(reward, q_target_next, gamma, terminated):
    return reward + gamma * q_target_next.max(axis=1)


def _max_argmax(reward, q_target_next, gamma, terminated):
    return reward + gamma * ~terminated * q_target_next.argmax(axis=1)


def _max_no_gamma(reward, q_target_next, gamma, terminated):
    return reward + ~terminated * q_target_next.max(axis=1)


def _max_mask_on_reward(reward, q_target_next, gamma, terminated):
    return ~terminated * reward + gamma * q_target_next.max(axis=1)


def _max_mean(reward, q_target_next, gamma, terminated):
    return reward + gamma * ~terminated * q_target_next.mean(axis=1)


def _loss_no_half(q, y, weights):
    return float(np.mean(weights * (q - y) ** 2))


def _loss_sum(q, y, weights):
    return float(np.sum(weights * 0.5 * (q - y) ** 2))


def _loss_unweighted(q, y, weights):
    return float(np.mean(0.5 * (q - y) ** 2))


def _grad_no_mean(q, y, weights):
    return weights * (q - y)


def _grad_sign(q, y, weights):
    return weights * (y - q) / q.size


def _grad_unweighted(q, y, weights):
    return (q - y) / q.size


# ------------------------------------------------------------------ the Double DQN target, built


class TargetFunctionAgent(Agent):
    """An :class:`~curiousq.agents.Agent` whose TD target is a function you give it.

    ``target_fn(reward, q_online_next, q_target_next, gamma, terminated)``
    gets the batch's total rewards ``R`` (B,), ``Q(s', .; w)`` and
    ``Q(s', .; w^-)`` (B, n_actions), the discount and the terminal flags
    (B,), and returns the targets ``y`` (B,). Everything else is the agent's
    own update (:meth:`~curiousq.agents.Agent.update`): only the public method
    :meth:`td_target` is overridden.
    """

    def __init__(self, target_fn: Any, obs_dim: int, n_actions: int, config: Any = None) -> None:
        if not callable(target_fn):
            raise TypeError(f"target_fn must be a function, got {type(target_fn).__name__}")
        super().__init__(obs_dim, n_actions, config)
        self.target_fn = target_fn

    def td_target(
        self, reward: np.ndarray, next_obs: np.ndarray, terminated: np.ndarray
    ) -> np.ndarray:
        q_online_next = self.online.forward(next_obs)  # before the pass on s (see Agent.td_target)
        q_target_next = self.target.forward(next_obs)
        y = self.target_fn(
            reward=reward.copy(),
            q_online_next=q_online_next.copy(),
            q_target_next=q_target_next.copy(),
            gamma=self.config.gamma,
            terminated=terminated.copy(),
        )
        y = np.asarray(y, dtype=np.float64)
        if y.shape != reward.shape:
            raise ValueError(
                f"the target function returned shape {y.shape}, expected {reward.shape}"
            )
        return y.astype(reward.dtype, copy=False)

    # Agent.update calls td_target_unchecked on the batch it sampled: the same seam.
    td_target_unchecked = td_target


LEARN_MAP = dict(size=6, obstacle_ratio=0.2, seed=0)
"""The 6 x 6 map the outcome trains on (``random_map(6, 0.2, seed=0)``)."""
LEARN_EPISODES, LEARN_EVERY = 40, 4


def learning_run(target_fn: Any, seed: int = 0) -> tuple[Agent, Any]:
    """Train a Double DQN agent whose TD target is ``target_fn`` on the 6 x 6 map (about 1 s).

    The ``double_dqn`` preset (MLP head, uniform replay, no intrinsic reward)
    with Adam's step ``1e-3``, 40 episodes, a greedy evaluation every 4.
    Returns ``(agent, log)``.
    """
    grid_map = random_map(LEARN_MAP["size"], LEARN_MAP["obstacle_ratio"], seed=LEARN_MAP["seed"])
    env = make_env("double_dqn", grid_map)
    config = make_agent("double_dqn", env, seed=seed, lr=1e-3, episodes=LEARN_EPISODES).config
    agent = TargetFunctionAgent(target_fn, *env_sizes(env), config)
    agent.name = "your target"
    log = train(agent, env, LEARN_EPISODES, eval_every=LEARN_EVERY, progress=False)
    return agent, log


def _learns(target_fn: Any) -> tuple[bool, str]:
    _, log = learning_run(target_fn)
    return learned_the_map(
        log, "your target", "the agent", "the library's target", LEARN_MAP["size"]
    )


def _double_case(rng):
    b, case = batch(rng)
    case.update(q_online_next=rng.normal(size=(b, 4)), q_target_next=rng.normal(size=(b, 4)))
    return case


_DOUBLE_EDGES = (
    {  # online and target disagree on the best action; one terminal transition
        "reward": np.array([0.5, 1.0, -0.1]),
        "q_online_next": np.array(
            [[0.0, 2.0, 1.0, -1.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 3.0, 0.0]]
        ),
        "q_target_next": np.array(
            [[1.0, -0.5, 2.0, 0.0], [5.0, 4.0, 3.0, 2.0], [-1.0, 2.0, 0.5, 1.0]]
        ),
        "gamma": 0.9,
        "terminated": _MIXED,
    },
    {  # exact ties in the online network: the first maximal action is a*
        "reward": np.array([0.0, 0.0]),
        "q_online_next": np.array([[1.0, 1.0, 0.0, 1.0], [0.0, 0.0, 0.0, 0.0]]),
        "q_target_next": np.array([[0.25, -1.0, 3.0, 2.0], [-2.0, 1.0, 0.5, 0.0]]),
        "gamma": 0.5,
        "terminated": np.array([False, False]),
    },
)


def _rows(q):
    return np.arange(q.shape[0])


def _dd_max(reward, q_online_next, q_target_next, gamma, terminated):
    return reward + gamma * ~terminated * q_target_next.max(axis=1)


def _dd_swapped(reward, q_online_next, q_target_next, gamma, terminated):
    a = q_target_next.argmax(axis=1)
    return reward + gamma * ~terminated * q_online_next[_rows(a), a]


def _dd_no_mask(reward, q_online_next, q_target_next, gamma, terminated):
    a = q_online_next.argmax(axis=1)
    return reward + gamma * q_target_next[_rows(a), a]


def _dd_mask_on_reward(reward, q_online_next, q_target_next, gamma, terminated):
    a = q_online_next.argmax(axis=1)
    return ~terminated * reward + gamma * q_target_next[_rows(a), a]


def _dd_online_only(reward, q_online_next, q_target_next, gamma, terminated):
    return reward + gamma * ~terminated * q_online_next.max(axis=1)


def _dd_no_gamma(reward, q_online_next, q_target_next, gamma, terminated):
    a = q_online_next.argmax(axis=1)
    return reward + ~terminated * q_target_next[_rows(a), a]


def _dd_last_tie(reward, q_online_next, q_target_next, gamma, terminated):
    n = q_online_next.shape[1]
    a = n - 1 - q_online_next[:, ::-1].argmax(axis=1)
    return reward + gamma * ~terminated * q_target_next[_rows(a), a]


# ------------------------------------------------------------------ find the bug: the terminal mask


def buggy_double_dqn_target(reward, q_online_next, q_target_next, gamma, terminated):
    """The Double DQN target (eq. 3-4) ... with a bug. It runs, and it learns worse."""
    not_done = ~terminated
    a_star = q_online_next.argmax(axis=1)
    return not_done * reward + gamma * q_target_next[np.arange(len(a_star)), a_star]


# ------------------------------------------------------------------ find the bug: the target copy


class SwappedCopyAgent(Agent):
    """:meth:`Agent.update` written out with public methods ... with a bug in step 9."""

    def update(self) -> dict[str, float]:
        cfg = self.config
        batch_, indices, weights = self.sample()  # 1
        r_int, icm_losses = self.intrinsic_reward(batch_, indices)  # 2
        reward = equations.total_reward(batch_.reward, r_int, cfg.e_scale, cfg.i_scale)  # 3
        y = self.td_target(reward, batch_.next_obs, batch_.terminated)  # 4
        loss, td_error, q = self.td_backward(batch_.obs, batch_.action, y, weights)  # 5
        if cfg.grad_clip is not None:
            clip_grad_norm(self.online, cfg.grad_clip)
        self.optimizer.step()  # 6
        if cfg.prioritized:
            self.replay.update_priorities(indices, td_error)  # 7
        self.learn_steps += 1
        if self.learn_steps % cfg.target_replace_iter == 0:
            hard_update(self.online, self.target)  # 9: the target copy
        out = {
            "td_loss": loss,
            "q_max": float(q.max(axis=1).mean()),
            "intrinsic": float(np.mean(r_int)),
        }
        if icm_losses is not None:
            out["icm_forward"], out["icm_inverse"] = icm_losses["forward"], icm_losses["inverse"]
        return out


# ------------------------------------------------------------------ the exercises

EXERCISES: list[Exercise] = [
    Exercise(
        "max_q_target",
        "06",
        "reward, q_target_next, gamma, terminated",
        equations.max_q_target,
        _max_target_case,
        edge_cases=_MAX_EDGES,
        mistakes={
            "the target without the terminal mask": _max_no_mask,
            "the terminal mask on the reward instead of the bootstrap term": _max_mask_on_reward,
            "argmax (an action index) where the max (a value) belongs": _max_argmax,
            "the discount gamma is missing": _max_no_gamma,
            "the mean over actions instead of the max": _max_mean,
        },
        hints=(
            "The target is the reward plus the discounted value of the best next action, "
            "as the target network sees it; a terminal transition has no next state.",
            "q_target_next is (B, n_actions): reduce it over axis 1 to one value per "
            "transition, shape (B,), like reward and terminated.",
            "Multiply the bootstrap term, not the reward, by (1 - terminated) "
            "(or use np.where on terminated).",
        ),
    ),
    Exercise(
        "td_loss",
        "06",
        "q, y, weights",
        equations.td_loss,
        _td_loss_case,
        mistakes={
            "the factor 1/2 is missing": _loss_no_half,
            "the sum over the batch instead of the mean (the 1/B is missing)": _loss_sum,
            "the importance weights are missing": _loss_unweighted,
        },
        hints=(
            "Eq. 24 is a weighted mean squared error; each sample counts with its weight w_i.",
            "q, y and weights are all (B,); the answer is one float.",
            "Average w_i * (1/2) (q_i - y_i)^2 over the batch.",
        ),
    ),
    Exercise(
        "td_loss_grad",
        "06",
        "q, y, weights",
        _td_loss_grad,
        _td_loss_case,
        1e-5,
        1e-8,
        mistakes={
            "the 1/B of the mean is missing": _grad_no_mean,
            "the wrong sign (the gradient of y - q points the other way)": _grad_sign,
            "the importance weights are missing": _grad_unweighted,
        },
        hints=(
            "Differentiate the loss with respect to each q_i; y is a constant "
            "(no gradient flows into the target).",
            "The gradient has the shape of q, (B,); each entry depends only on its own sample.",
            "d/dq_i of (1/B) sum_j w_j (1/2)(q_j - y_j)^2 is w_i (q_i - y_i) / B.",
        ),
    ),
    Exercise(
        "double_dqn_target",
        "06",
        "reward, q_online_next, q_target_next, gamma, terminated",
        equations.double_q_target,
        _double_case,
        kind="build",
        edge_cases=_DOUBLE_EDGES,
        mistakes={
            "the DQN max target (eq. 24 as printed): the target network picks and values": _dd_max,
            "the roles swapped: the target network picks, the online network values": _dd_swapped,
            "the online network both picks and values the action": _dd_online_only,
            "the target without the terminal mask": _dd_no_mask,
            "the terminal mask on the reward instead of the bootstrap term": _dd_mask_on_reward,
            "the discount gamma is missing": _dd_no_gamma,
            "a tie broken towards the last maximal action, not the first": _dd_last_tie,
        },
        hints=(
            "Double DQN splits the max in two: one network chooses the next action, the "
            "other says what it is worth. Which network is which is the whole point (eq. 3).",
            "a* = argmax over axis 1 of q_online_next, shape (B,); then pick one entry per "
            "row of q_target_next with fancy indexing [np.arange(B), a*].",
            "y = reward + gamma * (not terminated) * Q_target(s', a*); "
            "ties: the first maximal action.",
        ),
        outcome=_learns,
    ),
    Exercise(
        "terminal_mask_bug",
        "06",
        "impl",
        equations.double_q_target,
        kind="bug",
        buggy=buggy_double_dqn_target,
        hints=(
            "What should the target be for a transition that ended the episode at the goal?",
            "Build a batch of one terminal transition with a reward you choose and next-state "
            "values that are not zero; call impl(reward=..., q_online_next=..., "
            "q_target_next=..., gamma=..., terminated=...).",
            "assert np.allclose(impl(...), reward) for the terminal transition.",
        ),
    ),
    Exercise(
        "target_sync_bug",
        "06",
        "impl",
        Agent,
        kind="bug",
        buggy=SwappedCopyAgent,
        hints=(
            "After target_replace_iter learning steps, which network should have changed, "
            "and to what? A test that only compares the two networks misses half of it.",
            "Make a small agent with impl.for_env(env, config) and a config with small "
            "learning_starts, batch_size and target_replace_iter; store random transitions "
            "with agent.observe(...) until agent.learn_steps reaches target_replace_iter.",
            "Keep a copy of agent.target.flat_params from before; afterwards the target "
            "must equal the online network and differ from that copy.",
        ),
    ),
]
