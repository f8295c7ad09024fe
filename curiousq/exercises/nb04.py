"""Notebook 04 (exploration): the exercises.

- ``boltzmann_probabilities`` (eq. 12), ``hoeffding_probability`` (eq. 13),
  ``hoeffding_uncertainty`` (eq. 14), ``ucb_uncertainty`` (eq. 15),
  ``greedy_action`` (eq. 16), ``ucb_action`` (eq. 17), ``count_bonus``
  (eq. 18) (write it);
- ``ucb_strategy`` (build it): an exploration strategy class (``select``,
  ``update``, ``begin_episode``, the protocol of :mod:`curiousq.explore`)
  implementing UCB with per-state counts. Its choices are compared with
  :class:`curiousq.explore.UCB` on fixed sequences of states and values, then
  it is plugged into :class:`~curiousq.tabular.QLearning` (``strategy=``) on
  the map ``20x20-1`` and judged by the share of free cells it visits.
"""

from __future__ import annotations

import numpy as np

from curiousq import equations
from curiousq.agents import train
from curiousq.envs import GridWorld, Rewards, load_map
from curiousq.exercises.engine import Exercise
from curiousq.explore import UCB
from curiousq.tabular import QLearning

# ------------------------------------------------------------------ eq. 12-18


def _boltzmann_case(rng):
    return {"mu": rng.normal(size=(3, 4)) * 3, "tau": float(rng.uniform(0.1, 3))}


def _naive_softmax(mu, tau):
    with np.errstate(over="ignore", invalid="ignore"):
        e = np.exp(mu / tau)
        return e / e.sum(axis=-1, keepdims=True)


def _times_tau(mu, tau):
    e = np.exp((mu - mu.max(axis=-1, keepdims=True)) * tau)
    return e / e.sum(axis=-1, keepdims=True)


def _over_batch(mu, tau):
    with np.errstate(invalid="ignore"):  # a column of underflows: 0 / 0
        e = np.exp((mu - mu.max()) / tau)
        return e / e.sum(axis=0)


BOLTZMANN_MISTAKES = {
    "exp(mu / tau) without subtracting the max first (it overflows for large mu / tau)": (
        _naive_softmax
    ),
    "mu * tau instead of mu / tau (a small temperature must be greedy)": _times_tau,
    "normalised over the batch (axis 0) instead of over the actions": _over_batch,
}

BOLTZMANN_EDGES = [
    {"mu": np.array([[1000.0, 999.0, 0.0, -5.0], [3.0, 3.0, 1.0, 3.0]]), "tau": 1.0},  # 1e3
    {"mu": np.array([[1.0, 2.0, 3.0, 3.0], [0.5, 0.5, 0.5, 0.5]]), "tau": 1e-3},  # ties
]


def _hoeffding_case(rng):
    return {"counts": rng.integers(0, 30, size=5), "u": rng.uniform(0, 1, size=5)}


HOEFFDING_P_MISTAKES = {
    "the 2 left out: exp(-N U^2)": lambda counts, u: np.exp(-counts * u**2),
    "U not squared: exp(-2 N U)": lambda counts, u: np.exp(-2 * counts * u),
    "the wrong sign: exp(+2 N U^2) is not a probability": lambda counts, u: np.exp(
        2 * counts * u**2
    ),
}

HOEFFDING_P_EDGES = [{"counts": np.array([0, 1, 4]), "u": np.array([0.7, 0.0, 0.5])}]


def _uncertainty_case(rng):
    return {"p": rng.uniform(0.01, 1.0, size=4), "counts": rng.integers(1, 40, size=4)}


HOEFFDING_U_MISTAKES = {
    "the square root left out": lambda p, counts: -np.log(p) / (2 * counts),
    "log p without the minus sign (its log is negative: the root of a negative number)": (
        lambda p, counts: np.sqrt(np.abs(np.log(p)) / 2 / counts) * -1
    ),
    "the 2 left out: sqrt(-log p / N)": lambda p, counts: np.sqrt(-np.log(p) / counts),
}

HOEFFDING_U_EDGES = [{"p": np.array([1.0, np.exp(-2.0), 0.5]), "counts": np.array([3, 4, 1])}]


def _ucb_case(rng):
    return {"t": int(rng.integers(1, 1000)), "counts": rng.integers(0, 50, size=(3, 4))}


def _ucb_no_plus_one(t, counts):
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.sqrt(np.log(t) / (2.0 * counts))


UCB_MISTAKES = {
    "the +1 left out: an untried action divides by zero": _ucb_no_plus_one,
    "the +1 on 2 N(a) (the literal print, 2 N + 1): this exercise puts it on the count": (
        lambda t, counts: equations.ucb_uncertainty(t, counts, plus_one="denominator")
    ),
    "the square root left out": lambda t, counts: np.log(t) / (2.0 * (counts + 1)),
}

UCB_EDGES = [
    {"t": 1, "counts": np.array([0, 2, 5, 0])},  # log 1 = 0: no bonus at the first step
    {"t": 20, "counts": np.array([0, 0, 3, 12])},
]


def _q_case(rng):
    return {"q": rng.normal(size=(int(rng.integers(1, 5)), int(rng.integers(2, 6))))}


def _greedy(q):
    return equations.argmax_ties(q)


GREEDY_MISTAKES = {
    "the last maximal action on a tie (the rule is the first)": lambda q: (
        q.shape[-1] - 1 - np.argmax(q[..., ::-1], axis=-1)
    ),
    "the largest value instead of its action": lambda q: q.max(axis=-1),
    "the arg-max over the batch (axis 0) instead of over the actions": lambda q: q.argmax(axis=0),
}

GREEDY_EDGES = [{"q": np.array([[1.0, 3.0, 3.0], [0.0, 0.0, 0.0], [2.0, -1.0, 2.0]])}]


def _ucb_action_case(rng):
    return {
        "q": rng.normal(size=4),
        "counts": rng.integers(0, 10, size=4),
        "t": int(rng.integers(1, 60)),
        "c": float(rng.uniform(0, 2)),
    }


def _ucb_action(q, counts, t, c):
    return equations.ucb_select(q, counts, t, c)


UCB_ACTION_MISTAKES = {
    "the bonus subtracted instead of added (UCB is optimistic)": lambda q, counts, t, c: int(
        np.argmax(q - c * equations.ucb_uncertainty(t, counts))
    ),
    "the bonus without c": lambda q, counts, t, c: int(
        np.argmax(q + equations.ucb_uncertainty(t, counts))
    ),
    "the arg-max of the bonus alone (Q left out)": lambda q, counts, t, c: int(
        np.argmax(equations.ucb_uncertainty(t, counts))
    ),
}

UCB_ACTION_EDGES = [
    # each named mistake picks its own action here: right 0, without c 1, bonus alone 2
    {"q": np.array([0.3, 0.25, -1.0, -1.0]), "counts": np.array([9, 5, 1, 9]), "t": 16, "c": 0.2},
    # an untried action wins with the bonus added; subtracting it keeps action 0
    {"q": np.array([1.0, 0.9, 0.2, 0.0]), "counts": np.array([10, 0, 3, 1]), "t": 15, "c": 1.0},
    {"q": np.array([0.5, 0.5, 0.1, 0.5]), "counts": np.array([2, 2, 1, 2]), "t": 8, "c": 0.0},
    {"q": np.array([0.5, 0.9, 0.1, 0.5]), "counts": np.array([1, 3, 9, 1]), "t": 1, "c": 2.0},
]


def _count_case(rng):
    return {"counts": rng.integers(1, 100, size=6)}


COUNT_MISTAKES = {
    "the pseudo-code's 1 / sqrt(N): this exercise is eq. 18 as printed, 1 / N": lambda counts: (
        1.0 / np.sqrt(counts)
    ),
    "1 / (N + 1): the current visit is already counted": lambda counts: 1.0 / (counts + 1),
    "N itself instead of 1 / N (the bonus must shrink with visits)": lambda counts: counts * 1.0,
}

COUNT_EDGES = [{"counts": np.array([1, 2, 4, 100])}]

# ------------------------------------------------------------------ the UCB strategy (build it)


def _ucb_steps_case(rng):
    n_keys = int(rng.integers(1, 4))
    return {
        "n_actions": 4,
        "c": float(rng.uniform(0.2, 2.0)),
        "seed": int(rng.integers(1000)),
        "steps": [
            (int(rng.integers(n_keys)), rng.normal(size=4).tolist())
            for _ in range(int(rng.integers(6, 25)))
        ],
    }


UCB_STEPS_EDGES = [
    {  # one state, equal values: every action tried once first, then the bonus decides
        "n_actions": 4,
        "c": 1.0,
        "seed": 0,
        "steps": [(0, [0.0, 0.0, 0.0, 0.0])] * 10,
    },
    {  # two states that must keep their own counts
        "n_actions": 3,
        "c": 0.5,
        "seed": 1,
        "steps": [(0, [1.0, 0.0, 0.5])] * 4
        + [(1, [0.0, 1.0, 0.2])] * 4
        + [(0, [1.0, 0.0, 0.5])] * 4,
    },
    {  # a busy state 0, then state 1: its t counts its own selections only
        "n_actions": 2,
        "c": 1.0,
        "seed": 2,
        "steps": [(0, [0.0, 0.0])] * 30 + [(1, [1.0, 0.6])] * 12,
    },
]


def _drive_strategy(strategy_class, case):
    """select then update, step after step; returns the actions chosen (int array)."""
    strategy = strategy_class(case["n_actions"], c=case["c"])
    rng = np.random.default_rng(case["seed"])
    strategy.begin_episode(0, 1)
    actions = []
    for key, q in case["steps"]:
        action = int(strategy.select(np.array(q), rng, key=key))
        strategy.update(action, key=key)
        actions.append(action)
    return np.array(actions, dtype=np.int64)


class _Counts(UCB):
    """UCB's choice written out, for the named mistakes to change one thing each."""

    def __init__(self, n_actions, c=1.0):
        super().__init__(n_actions, c=c)
        self.n = {}

    def counts_of(self, key):
        return self.n.setdefault(key, np.zeros(self.n_actions, dtype=np.int64))

    def t_of(self, key):
        return int(self.counts_of(key).sum()) + 1

    def select(self, q_values, rng, key=None):
        n = self.counts_of(key)
        score = q_values + self.c * equations.ucb_uncertainty(self.t_of(key), n)
        return equations.argmax_ties(np.where(n == 0, np.inf, score), rng)

    def update(self, action, key=None):
        self.counts_of(key)[action] += 1


class _OneCounter(_Counts):
    def counts_of(self, key):
        return super().counts_of(None)  # every state shares one set of counts


class _GlobalT(_Counts):
    def t_of(self, key):
        return int(sum(n.sum() for n in self.n.values())) + 1  # t over all states


class _NoUntriedFirst(_Counts):
    def select(self, q_values, rng, key=None):
        n = self.counts_of(key)
        score = q_values + self.c * equations.ucb_uncertainty(self.t_of(key), n)
        return equations.argmax_ties(score, rng)


class _NeverCounts(_Counts):
    def update(self, action, key=None):
        pass


STRATEGY_MISTAKES = {
    "one set of counts for all states (the counts are per state: use key)": _OneCounter,
    "t counted over all states (t is 1 + the selections made in this state)": _GlobalT,
    "untried actions not taken first (their bonus is finite with the +1)": _NoUntriedFirst,
    "update does not count the action (the bonus never shrinks)": _NeverCounts,
}

COVERAGE_EPISODES, COVERAGE_SHARE = 15, 0.9


def coverage(strategy, episodes: int = COVERAGE_EPISODES, seed: int = 0) -> float:
    """Share of the free cells of ``20x20-1`` that Q-learning with ``strategy`` visits.

    Q-learning (alpha 0.5, gamma 0.95; rewards goal +1, collision -0.1, as
    notebook 04's section 6) for ``episodes`` episodes of at most 400 steps.
    """
    grid_map = load_map("20x20-1")
    env = GridWorld(
        grid_map, observation="index", rewards=Rewards(goal=1.0, collision=-0.1), max_steps=400
    )
    agent = QLearning.for_env(env, alpha=0.5, gamma=0.95, strategy=strategy, seed=seed)
    train(agent, env, episodes, progress=False)
    free = ~grid_map.obstacles.ravel()
    return float(np.mean(agent.state_visits[free] > 0))


def _strategy_outcome(answer):
    mine = coverage(answer(4, c=0.5))
    library = coverage(UCB(4, c=0.5))
    message = (
        f"Q-learning with your strategy (c = 0.5) visits {mine:.0%} of the free cells of "
        f"20x20-1 in {COVERAGE_EPISODES} episodes; with curiousq's UCB {library:.0%} "
        f"(needed: at least {COVERAGE_SHARE:.0%} of that)"
    )
    return mine >= COVERAGE_SHARE * library, message


EXERCISES: list[Exercise] = [
    Exercise(
        "boltzmann_probabilities",
        "04",
        "mu, tau",
        equations.boltzmann_probabilities,
        _boltzmann_case,
        edge_cases=BOLTZMANN_EDGES,
        mistakes=BOLTZMANN_MISTAKES,
        hints=(
            "A softmax of mu / tau over the actions: larger values, larger probabilities; a "
            "small tau sharpens, a large one flattens. Subtracting a constant from every mu "
            "changes nothing, so subtract the largest one and no exponent is above 0.",
            "mu is (B, n): every row is its own distribution; keepdims=True keeps the row "
            "maxima and sums as columns.",
            "z = (mu - mu.max(axis=-1, keepdims=True)) / tau; p = exp(z) / its sum over the "
            "last axis.",
        ),
    ),
    Exercise(
        "hoeffding_probability",
        "04",
        "counts, u",
        equations.hoeffding_probability,
        _hoeffding_case,
        edge_cases=HOEFFDING_P_EDGES,
        mistakes=HOEFFDING_P_MISTAKES,
        hints=(
            "Eq. 13 (Hoeffding): after N samples in [0, 1], the chance that the mean is off by "
            "more than U falls exponentially in N and in U squared.",
            "counts and u have the same shape; so does the answer, every entry in (0, 1].",
            "p = exp(-2 N U^2).",
        ),
    ),
    Exercise(
        "hoeffding_uncertainty",
        "04",
        "p, counts",
        equations.hoeffding_uncertainty,
        _uncertainty_case,
        edge_cases=HOEFFDING_U_EDGES,
        mistakes=HOEFFDING_U_MISTAKES,
        hints=(
            "Eq. 14 solves eq. 13 for U: which width U is exceeded with probability p at most?",
            "p in (0, 1] so log p <= 0; counts >= 1; the answer has their shape and is >= 0.",
            "U = sqrt(-log(p) / (2 N)).",
        ),
    ),
    Exercise(
        "ucb_uncertainty",
        "04",
        "t, counts",
        equations.ucb_uncertainty,
        _ucb_case,
        edge_cases=UCB_EDGES,
        mistakes=UCB_MISTAKES,
        hints=(
            "Eq. 15 is eq. 14 with p = 1/t (the confidence grows with time) and one extra try "
            "added to every count, so that an untried action does not divide by zero.",
            "t is an int >= 1 (log 1 = 0: no bonus yet); counts is an integer array, the answer "
            "a float array of its shape.",
            "U = sqrt(log t / (2 (N + 1))).",
        ),
    ),
    Exercise(
        "greedy_action",
        "04",
        "q",
        _greedy,
        _q_case,
        edge_cases=GREEDY_EDGES,
        mistakes=GREEDY_MISTAKES,
        hints=(
            "Eq. 16: the greedy choice is the action of the largest value; on a tie, the first "
            "maximal action.",
            "q is (B, n): one action index per row, an int array of shape (B,).",
            "np.argmax over the last axis (it returns the first maximal index).",
        ),
    ),
    Exercise(
        "ucb_action",
        "04",
        "q, counts, t, c",
        _ucb_action,
        _ucb_action_case,
        edge_cases=UCB_ACTION_EDGES,
        mistakes=UCB_ACTION_MISTAKES,
        hints=(
            "Eq. 17: act greedily on an optimistic value, Q plus c times the uncertainty of "
            "eq. 15; c = 0 is eq. 16.",
            "q and counts have shape (n,); the answer is one int; ties go to the first maximal "
            "action.",
            "int(np.argmax(q + c * sqrt(log t / (2 (counts + 1))))).",
        ),
    ),
    Exercise(
        "count_bonus",
        "04",
        "counts",
        equations.count_bonus,
        _count_case,
        edge_cases=COUNT_EDGES,
        mistakes=COUNT_MISTAKES,
        hints=(
            "Eq. 18: a reward for rarely seen states that shrinks as they are visited; the "
            "current visit is counted first, so a new state has N = 1.",
            "counts is an int array >= 1; the answer a float array of its shape.",
            "r_i = 1 / N.",
        ),
    ),
    Exercise(
        "ucb_strategy",
        "04",
        "class MyUCB(n_actions, c): select(q_values, rng, key=None) -> int; "
        "update(action, key=None); begin_episode(episode, total)",
        UCB,
        _ucb_steps_case,
        kind="build",
        edge_cases=UCB_STEPS_EDGES,
        mistakes=STRATEGY_MISTAKES,
        apply=_drive_strategy,
        outcome=_strategy_outcome,
        hints=(
            "A strategy remembers, for every state (the key), how often it took each action; "
            "it tries every untried action first, then picks the action of the largest "
            "Q + c U (eq. 17), with U from eq. 15 and t = 1 + the selections made in that "
            "state.",
            "Keep a dict key -> int array of n_actions counts (np.zeros for a new key); select "
            "gets q_values of shape (n_actions,) and must not change the counts (update does). "
            "Break every tie with curiousq.equations.argmax_ties(scores, rng).",
            "scores = q + c * ucb_uncertainty(t, n), set to np.inf where n == 0; return "
            "argmax_ties(scores, rng); update: counts[key][action] += 1.",
        ),
    ),
]
