"""Notebook 02 (Double Q-learning): the exercises.

- ``double_q_update`` (eq. 2) and ``double_q_target`` (eq. 4) (write it);
- ``double_q_learner`` (build it): a :class:`~curiousq.tabular.DoubleQLearning`
  subclass whose ``update`` the student writes. The check first drives it
  through fixed transitions (the coin comes from the agent's seeded generator,
  so the right tables are known), then trains it with the library's
  :func:`curiousq.agents.train` on Sutton & Barto's Example 6.7
  (:class:`MaximizationBiasMDP`): its share of "left" from A must fall inside
  :data:`BAND`, where the library's Double Q-learning is and Q-learning is not.
"""

from __future__ import annotations

import numpy as np

from curiousq import equations
from curiousq.agents import train
from curiousq.exercises.cases import batch
from curiousq.exercises.engine import Exercise
from curiousq.explore import EpsilonGreedy
from curiousq.tabular import DoubleQLearning, QLearning

# ------------------------------------------------------------------ eq. 2 and eq. 4


def _double_q_case(rng):
    b, case = batch(rng)
    case.update(
        qa_sa=rng.normal(size=b),
        qa_next=rng.normal(size=(b, 4)),
        qb_next=rng.normal(size=(b, 4)),
        alpha=float(rng.uniform(0.1, 1)),
    )
    return case


def _targets_case(rng):
    b, case = batch(rng)
    case.update(q_online_next=rng.normal(size=(b, 4)), q_target_next=rng.normal(size=(b, 4)))
    return case


def _rows(x):
    return np.arange(len(x))


def _step(qa_sa, reward, value, alpha, gamma, terminated):
    return qa_sa + alpha * (reward + gamma * np.where(terminated, 0.0, value) - qa_sa)


def _swapped(qa_sa, reward, qa_next, qb_next, alpha, gamma, terminated):
    value = qa_next[_rows(qa_next), qb_next.argmax(axis=1)]  # B selects, A evaluates
    return _step(qa_sa, reward, value, alpha, gamma, terminated)


def _single(qa_sa, reward, qa_next, qb_next, alpha, gamma, terminated):
    return _step(qa_sa, reward, qa_next.max(axis=1), alpha, gamma, terminated)


def _max_of_b(qa_sa, reward, qa_next, qb_next, alpha, gamma, terminated):
    return _step(qa_sa, reward, qb_next.max(axis=1), alpha, gamma, terminated)


def _last_tie(qa_sa, reward, qa_next, qb_next, alpha, gamma, terminated):
    n = qa_next.shape[1]
    last = n - 1 - qa_next[:, ::-1].argmax(axis=1)
    return _step(qa_sa, reward, qb_next[_rows(qb_next), last], alpha, gamma, terminated)


def _update_no_mask(qa_sa, reward, qa_next, qb_next, alpha, gamma, terminated):
    value = qb_next[_rows(qb_next), qa_next.argmax(axis=1)]
    return qa_sa + alpha * (reward + gamma * value - qa_sa)


UPDATE_MISTAKES = {
    "swapped roles: B selects and A evaluates (A must select, B evaluate)": _swapped,
    "the single estimator max Q_A(s', .) (Q-learning's target, not Double Q's)": _single,
    "the max of B (B must value A's choice, not its own best)": _max_of_b,
    "the last maximal action on a tie (the text says the first)": _last_tie,
    "the target without the terminal mask": _update_no_mask,
}

UPDATE_EDGES = [
    {  # a tie in A's row: the first maximal action (1) is valued, not the last (2)
        "qa_sa": np.array([0.0, 1.0]),
        "reward": np.array([1.0, -1.0]),
        "qa_next": np.array([[0.0, 2.0, 2.0, -1.0], [1.0, 3.0, 0.0, 0.0]]),
        "qb_next": np.array([[5.0, -1.0, 4.0, 0.0], [2.0, 0.5, -2.0, 7.0]]),
        "alpha": 0.5,
        "gamma": 0.9,
        "terminated": np.array([False, True]),
    },
]


def _target_swapped(reward, q_online_next, q_target_next, gamma, terminated):
    value = q_online_next[_rows(q_online_next), q_target_next.argmax(axis=1)]
    return reward + gamma * np.where(terminated, 0.0, value)


def _target_dqn(reward, q_online_next, q_target_next, gamma, terminated):
    return equations.max_q_target(reward, q_target_next, gamma, terminated)


def _target_online_max(reward, q_online_next, q_target_next, gamma, terminated):
    return reward + gamma * np.where(terminated, 0.0, q_online_next.max(axis=1))


def _target_no_mask(reward, q_online_next, q_target_next, gamma, terminated):
    return reward + gamma * q_target_next[_rows(q_target_next), q_online_next.argmax(axis=1)]


TARGET_MISTAKES = {
    "swapped roles: the target network selects and the online network evaluates": (_target_swapped),
    "the DQN target max_a Q(s', a; w-) (eq. 4's right-hand side, not the Double DQN target)": (
        _target_dqn
    ),
    "the online network's own max (it must only select)": _target_online_max,
    "the target without the terminal mask": _target_no_mask,
}

TARGET_EDGES = [
    {
        "reward": np.array([1.0, 0.0, 2.0]),
        "q_online_next": np.array(
            [[0.0, 3.0, 3.0, 1.0], [4.0, 0.0, 0.0, 0.0], [1.0, 2.0, 0.0, 0.0]]
        ),
        "q_target_next": np.array(
            [[2.0, -1.0, 5.0, 0.0], [0.5, 3.0, 0.0, 1.0], [7.0, 1.0, 0.0, 0.0]]
        ),
        "gamma": 0.9,
        "terminated": np.array([False, False, True]),
    },
]

# ------------------------------------------------------------------ the learner (build it)


class Space:
    """A discrete space: ``n`` elements (what the tabular agents read of an environment)."""

    def __init__(self, n: int) -> None:
        self.n = n


class MaximizationBiasMDP:
    """Sutton & Barto's Example 6.7 with Gymnasium's API, for :func:`curiousq.agents.train`.

    States ``0`` (A), ``1`` (B) and ``2`` (the end, terminal). A tabular
    agent has one action count for every state, so A has ``n_actions``
    actions too: action 0 is *left* (to B, reward 0), every other action is
    *right* (the end, reward 0). Every action in B ends the episode with a
    reward drawn from ``N(mean, std**2)``. The best policy goes right; with
    epsilon-greedy it still goes left ``epsilon / n_actions`` of the time.
    """

    A, B, END = 0, 1, 2

    def __init__(self, n_actions: int = 10, mean: float = -0.1, std: float = 1.0, seed=None):
        self.n_actions = n_actions
        self.observation_space, self.action_space = Space(3), Space(n_actions)
        self.mean, self.std = mean, std
        self.rng = np.random.default_rng(seed)
        self.state = self.A

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        self.state = self.A
        return self.A, {}

    def step(self, action):
        if self.state == self.A and action == 0:
            self.state = self.B
            return self.B, 0.0, False, False, {}
        reward = float(self.rng.normal(self.mean, self.std)) if self.state == self.B else 0.0
        self.state = self.END
        return self.END, reward, True, False, {}


BIAS_RUNS, BIAS_EPISODES = 200, 100
BAND = (0.0, 0.2)
"""Where the mean share of "left" over episodes 1-100 (200 runs) must fall (notebook 02, sec. 4)."""


def left_share(agent_class, runs: int = BIAS_RUNS, episodes: int = BIAS_EPISODES, **kwargs):
    """Share of runs that went left from A in each episode, for ``agent_class`` on Example 6.7.

    Each run is a fresh agent (seed ``r``; alpha 0.1, gamma 1, epsilon-greedy
    0.1, as the book) trained by :func:`curiousq.agents.train` on a fresh
    :class:`MaximizationBiasMDP` (seed ``1000 + r``). Returns shape (episodes,).
    """
    share = np.zeros(episodes)
    for r in range(runs):
        agent = agent_class(
            3, 10, alpha=0.1, gamma=1.0, strategy=EpsilonGreedy(0.1), seed=r, **kwargs
        )
        log = train(
            agent, MaximizationBiasMDP(seed=1000 + r), episodes, eval_every=None, progress=False
        )
        share += np.asarray(log["length"]) == 2  # left: two steps, A then B
    return share / runs


def _drive(agent_class, case):
    """Eq. 2 through ``agent_class.update`` on fixed transitions; returns (Q_A, Q_B)."""
    agent = agent_class(
        case["n_states"], 4, alpha=case["alpha"], gamma=case["gamma"], seed=case["seed"]
    )
    agent.q_a[...] = case["q_a"]
    agent.q_b[...] = case["q_b"]
    for s, a, r, s2, terminated in case["transitions"]:
        agent.update(s, a, r, s2, terminated)
    return agent.q_a.copy(), agent.q_b.copy()


def _learner_case(rng):
    n = int(rng.integers(3, 7))
    transitions = [
        (
            int(rng.integers(n)),
            int(rng.integers(4)),
            float(rng.normal()),
            int(rng.integers(n)),
            bool(rng.random() < 0.25),
        )
        for _ in range(int(rng.integers(4, 12)))
    ]
    return {
        "n_states": n,
        "q_a": rng.normal(size=(n, 4)),
        "q_b": rng.normal(size=(n, 4)),
        "alpha": float(rng.uniform(0.1, 1.0)),
        "gamma": float(rng.uniform(0.5, 1.0)),
        "seed": int(rng.integers(1000)),
        "transitions": transitions,
    }


LEARNER_EDGES = [
    {  # ties in the selecting rows; a terminal step in the middle
        "n_states": 3,
        "q_a": np.array([[0.0, 1.0, 1.0, 0.0], [2.0, 2.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]),
        "q_b": np.array([[1.0, 0.0, 3.0, 0.0], [0.0, 5.0, 0.0, 1.0], [0.0, 1.0, 2.0, 3.0]]),
        "alpha": 0.5,
        "gamma": 0.9,
        "seed": 0,
        "transitions": [
            (2, 1, 1.0, 0, False),
            (0, 3, -1.0, 1, True),
            (1, 0, 0.5, 1, False),
            (2, 2, 0.0, 0, False),
            (0, 0, 1.0, 2, False),
            (1, 1, 2.0, 0, False),
        ],
    },
]


class _SingleTable(DoubleQLearning):
    # the updated table selects and values: two Q-learners, no double estimate
    def update(self, state, action, reward, next_state, terminated):
        first = self.q_a if self.rng.random() < 0.5 else self.q_b
        target = reward + (0.0 if terminated else self.gamma * first[next_state].max())
        first[state, action] += self.alpha * (target - first[state, action])


class _Swapped(DoubleQLearning):
    def update(self, state, action, reward, next_state, terminated):
        first, second = (self.q_a, self.q_b) if self.rng.random() < 0.5 else (self.q_b, self.q_a)
        best = int(np.argmax(second[next_state]))  # the other table selects ...
        value = first[next_state, best]  # ... and the updated one values
        target = reward + (0.0 if terminated else self.gamma * value)
        first[state, action] += self.alpha * (target - first[state, action])


class _BothTables(DoubleQLearning):
    # both tables updated every step, each valued by the other: no coin
    def update(self, state, action, reward, next_state, terminated):
        self.rng.random()
        for first, second in ((self.q_a, self.q_b), (self.q_b, self.q_a)):
            best = int(np.argmax(first[next_state]))
            target = reward + (0.0 if terminated else self.gamma * second[next_state, best])
            first[state, action] += self.alpha * (target - first[state, action])


class _NoMask(DoubleQLearning):
    def update(self, state, action, reward, next_state, terminated):
        first, second = (self.q_a, self.q_b) if self.rng.random() < 0.5 else (self.q_b, self.q_a)
        best = int(np.argmax(first[next_state]))
        target = reward + self.gamma * second[next_state, best]
        first[state, action] += self.alpha * (target - first[state, action])


LEARNER_MISTAKES = {
    "the updated table both selects and values (two Q-learners: the bias stays)": _SingleTable,
    "swapped roles: the other table selects and the updated one values": _Swapped,
    "both tables updated at every step (one coin per step picks the one table to update)": (
        _BothTables
    ),
    "the target without the terminal mask": _NoMask,
}


def _learner_outcome(answer):
    lo, hi = BAND
    mine = float(left_share(answer).mean())
    q = float(left_share(QLearning).mean())
    message = (
        f"on Example 6.7 ({BIAS_RUNS} runs, episodes 1-{BIAS_EPISODES}) your learner goes left "
        f"{mine:.1%} of the time (band {lo:.0%}-{hi:.0%}); Q-learning {q:.1%}"
    )
    return lo <= mine <= hi, message


EXERCISES: list[Exercise] = [
    Exercise(
        "double_q_update",
        "02",
        "qa_sa, reward, qa_next, qb_next, alpha, gamma, terminated",
        equations.double_q_update,
        _double_q_case,
        edge_cases=UPDATE_EDGES,
        mistakes=UPDATE_MISTAKES,
        hints=(
            "Double Q-learning splits the max of eq. 1 in two: the table being updated (A) "
            "chooses the next action, the other table (B) says what it is worth.",
            "qa_next and qb_next have shape (B, 4); A's choice is one index per row "
            "(np.argmax(..., axis=1), which takes the first maximal one); pick B's value of it "
            "with qb_next[np.arange(B), choice].",
            "target = reward + gamma * np.where(terminated, 0.0, B's value of A's choice); "
            "new = qa_sa + alpha * (target - qa_sa).",
        ),
    ),
    Exercise(
        "double_q_target",
        "02",
        "reward, q_online_next, q_target_next, gamma, terminated",
        equations.double_q_target,
        _targets_case,
        edge_cases=TARGET_EDGES,
        mistakes=TARGET_MISTAKES,
        hints=(
            "Eq. 3-4: the online network (w) picks a* = argmax_a Q(s', a; w), the target "
            "network (w-) values it; only the value enters the target.",
            "Both arrays are (B, n_actions); a* has shape (B,); the value is "
            "q_target_next[np.arange(B), a_star].",
            "y = reward + gamma * np.where(terminated, 0.0, value of a* under w-).",
        ),
    ),
    Exercise(
        "double_q_learner",
        "02",
        "class MyDoubleQ(DoubleQLearning): def update(self, state, action, reward, next_state, "
        "terminated)",
        DoubleQLearning,
        _learner_case,
        kind="build",
        edge_cases=LEARNER_EDGES,
        mistakes=LEARNER_MISTAKES,
        apply=_drive,
        outcome=_learner_outcome,
        hints=(
            "One transition updates one table, chosen by a fair coin: the updated table chooses "
            "the next action, the other one values it (eq. 2 with the roles drawn at random).",
            "self.q_a and self.q_b have shape (n_states, n_actions); draw the coin as "
            "self.rng.random() < 0.5 (True: update Q_A), exactly once per update; "
            "self.alpha and self.gamma are the step size and the discount.",
            "best = np.argmax(first[next_state]); target = reward (terminated) or "
            "reward + self.gamma * second[next_state, best]; then move first[state, action] "
            "a fraction alpha towards the target.",
        ),
    ),
]
