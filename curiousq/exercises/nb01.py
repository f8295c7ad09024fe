"""Notebook 01 (Q-learning): the exercises.

- ``q_learning_update`` and ``state_value`` (write it);
- ``q_learning_loop`` (build it): the whole tabular Q-learning loop, episodes,
  epsilon-greedy and eq. 1. The check hands the student's loop a recording
  wrapper of a real :class:`~curiousq.envs.GridWorld`, replays eq. 1 on the
  very transitions the loop saw (so the table it returns must be exactly what
  eq. 1 makes of them, whatever the random draws), and then follows the
  table's greedy policy with :func:`curiousq.agents.greedy_path`: it must
  reach the goal by a shortest route.
"""

from __future__ import annotations

import numpy as np

from curiousq import equations
from curiousq.agents import greedy_path
from curiousq.envs import GridWorld, random_map
from curiousq.exercises.cases import batch, q_table_case
from curiousq.exercises.engine import Exercise

# ------------------------------------------------------------------ eq. 1


def _q_learning_case(rng):
    b, case = batch(rng)
    case.update(
        q_sa=rng.normal(size=b), q_next=rng.normal(size=(b, 4)), alpha=float(rng.uniform(0.1, 1))
    )
    return case


def _no_mask(q_sa, reward, q_next, alpha, gamma, terminated):
    return q_sa + alpha * (reward + gamma * q_next.max(axis=1) - q_sa)


def _argmax_for_max(q_sa, reward, q_next, alpha, gamma, terminated):
    best = np.where(terminated, 0.0, q_next.argmax(axis=1))
    return q_sa + alpha * (reward + gamma * best - q_sa)


def _no_gamma(q_sa, reward, q_next, alpha, gamma, terminated):
    return q_sa + alpha * (reward + np.where(terminated, 0.0, q_next.max(axis=1)) - q_sa)


def _no_alpha(q_sa, reward, q_next, alpha, gamma, terminated):
    return reward + gamma * np.where(terminated, 0.0, q_next.max(axis=1))


def _mean_for_max(q_sa, reward, q_next, alpha, gamma, terminated):
    return q_sa + alpha * (reward + gamma * np.where(terminated, 0.0, q_next.mean(axis=1)) - q_sa)


UPDATE_MISTAKES = {
    "the target without the terminal mask (a terminal step must not bootstrap)": _no_mask,
    "argmax for max (the index of the best action instead of its value)": _argmax_for_max,
    "the target without gamma": _no_gamma,
    "the target itself, without the step of size alpha from the old value": _no_alpha,
    "the mean over next actions instead of the max": _mean_for_max,
}

UPDATE_EDGES = [
    {  # every step terminal: no bootstrap anywhere
        "q_sa": np.array([1.0, -1.0]),
        "reward": np.array([2.0, 0.5]),
        "q_next": np.array([[5.0, 1.0, 0.0, 0.0], [0.0, 0.0, 3.0, 0.0]]),
        "alpha": 0.5,
        "gamma": 0.9,
        "terminated": np.array([True, True]),
    },
    {  # the best next action is not action 0, and a tie at the max
        "q_sa": np.array([0.0, 0.0]),
        "reward": np.array([1.0, 1.0]),
        "q_next": np.array([[0.0, 2.0, 2.0, -1.0], [-3.0, -1.0, -2.0, -1.0]]),
        "alpha": 0.3,
        "gamma": 0.8,
        "terminated": np.array([False, False]),
    },
]


def _max_over_states(q):
    return q.max(axis=0)


def _argmax_value(q):
    return q.argmax(axis=1)


STATE_VALUE_MISTAKES = {
    "the best action (argmax) instead of its value (max)": _argmax_value,
    "the max over states (axis 0) instead of over actions (axis 1)": _max_over_states,
    "the mean over actions instead of the max": lambda q: q.mean(axis=1),
}

STATE_VALUE_EDGES = [
    {"q": np.array([[1.0, 3.0, 3.0], [-2.0, -1.0, -5.0], [0.0, 0.0, 0.0]])},  # square, ties
]

# ------------------------------------------------------------------ the loop (build it)


def q_learning_loop(env, episodes, alpha, gamma, epsilon, rng):
    """The reference loop: ``episodes`` episodes of epsilon-greedy Q-learning (eq. 1).

    ``env`` has Gymnasium's API with integer observations (a GridWorld with
    ``observation="index"``); returns the table, shape (n_states, n_actions).
    Ties in the greedy choice are broken at random.
    """
    n_states, n_actions = env.observation_space.n, env.action_space.n
    q = np.zeros((n_states, n_actions))
    for _ in range(episodes):
        state, _ = env.reset()
        done = False
        while not done:
            if rng.random() < epsilon:
                action = int(rng.integers(n_actions))
            else:
                best = np.flatnonzero(q[state] == q[state].max())
                action = int(rng.choice(best))
            next_state, reward, terminated, truncated, _ = env.step(action)
            target = reward + (0.0 if terminated else gamma * q[next_state].max())
            q[state, action] += alpha * (target - q[state, action])
            state, done = next_state, terminated or truncated
    return q


class Recorder:
    """A GridWorld that records every transition the loop under test makes.

    Forwards ``reset``, ``step`` and the spaces; refuses a step after the
    episode ended without a ``reset``.
    """

    def __init__(self, env: GridWorld) -> None:
        self.env = env
        self.observation_space, self.action_space = env.observation_space, env.action_space
        self.n_actions = env.n_actions
        self.transitions: list[tuple[int, int, float, int, bool, bool]] = []
        self.resets = 0
        self._ended = True
        self._state = None

    def reset(self, *, seed=None, options=None):
        obs, info = self.env.reset(seed=seed, options=options)
        self.resets += 1
        self._ended = False
        self._state = int(obs)
        return obs, info

    def step(self, action):
        if self._ended:
            raise AssertionError(
                "the loop steps on after an episode ended (terminated or truncated) "
                "without calling env.reset()"
            )
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.transitions.append(
            (self._state, int(action), float(reward), int(obs), bool(terminated), bool(truncated))
        )
        self._state = int(obs)
        self._ended = terminated or truncated
        return obs, reward, terminated, truncated, info


def _replay(transitions, shape, alpha, gamma, variant="right"):
    """Eq. 1 (or a named wrong variant of it) on the recorded transitions, in order."""
    q = np.zeros(shape)
    for i, (s, a, r, s2, terminated, truncated) in enumerate(transitions):
        stop = terminated or (variant == "truncation" and truncated)
        if variant == "sarsa":  # the value of the action taken next (if any)
            later = transitions[i + 1] if i + 1 < len(transitions) else None
            nxt = q[s2, later[1]] if later is not None and not (terminated or truncated) else 0.0
        elif variant == "state":
            nxt = q[s].max()
        else:
            nxt = q[s2].max()
        g = 1.0 if variant == "gamma" else gamma
        target = r + (0.0 if stop else g * nxt)
        q[s, a] += alpha * (target - q[s, a])
    return q


LOOP_DIAGNOSES = {
    "truncation": "a truncated step (the time limit) treated as terminal: it must still bootstrap",
    "gamma": "the target without gamma",
    "sarsa": "bootstraps from the action taken next (SARSA) instead of the max (Q-learning)",
    "state": "bootstraps from the current state's values instead of the next state's",
}

LOOP_ENV_SETTINGS = dict(size=6, density=0.2, map_seed=3, max_steps=40)
LOOP_BUDGET = dict(episodes=150, alpha=0.5, gamma=0.9, epsilon=0.2, seed=0)


def loop_env() -> GridWorld:
    """The small map the loop is judged on (6 x 6, 20 % obstacles, 40 steps per episode)."""
    s = LOOP_ENV_SETTINGS
    grid_map = random_map(s["size"], s["density"], seed=s["map_seed"], fill_unreachable=True)
    return GridWorld(grid_map, observation="index", max_steps=s["max_steps"])


def _greedy_share(transitions, shape, alpha, gamma):
    """The share of actions that were among the maximal ones of the table at the time."""
    q = np.zeros(shape)
    greedy = 0
    for s, a, r, s2, terminated, _ in transitions:
        greedy += q[s, a] == q[s].max()
        target = r + (0.0 if terminated else gamma * q[s2].max())
        q[s, a] += alpha * (target - q[s, a])
    return greedy / max(len(transitions), 1)


def _loop_outcome(answer):
    b = LOOP_BUDGET
    env = loop_env()
    rec = Recorder(env)
    q = answer(
        rec, b["episodes"], b["alpha"], b["gamma"], b["epsilon"], np.random.default_rng(b["seed"])
    )
    shape = (env.observation_space.n, env.action_space.n)
    if q is None:
        return False, "your loop returned None: return the Q table"
    q = np.asarray(q, dtype=float)
    if q.shape != shape:
        return False, f"the table has shape {q.shape}, expected (n_states, n_actions) = {shape}"
    if rec.resets != b["episodes"]:
        return False, (
            f"{rec.resets} calls of env.reset() for {b['episodes']} episodes: "
            "reset the environment at the start of every episode"
        )
    if not rec.transitions or not np.any(q):
        return False, "the table is still all zeros: the update is never applied"
    expected = _replay(rec.transitions, shape, b["alpha"], b["gamma"])
    if not np.allclose(q, expected, rtol=1e-9, atol=1e-9):
        for variant, diagnosis in LOOP_DIAGNOSES.items():
            wrong = _replay(rec.transitions, shape, b["alpha"], b["gamma"], variant)
            if np.allclose(q, wrong, rtol=1e-9, atol=1e-9):
                return False, f"likely mistake: {diagnosis}"
        worst = np.unravel_index(np.argmax(np.abs(q - expected)), shape)
        return False, (
            f"your table is not what eq. 1 makes of the transitions your loop saw "
            f"(Q{tuple(int(i) for i in worst)} = {q[worst]:.4g}, eq. 1 gives "
            f"{expected[worst]:.4g}); update once per step, right after env.step"
        )
    share = _greedy_share(rec.transitions, shape, b["alpha"], b["gamma"])
    if share > 0.995:
        return False, "likely mistake: the loop never explores (every action was a greedy one)"
    if share < 0.7:
        return False, (
            f"likely mistake: only {share:.0%} of the actions were greedy with epsilon = "
            f"{b['epsilon']}: epsilon is the probability of a *random* action"
        )
    path = greedy_path(q, env)
    if not path.reached:
        return False, f"the greedy path of your table does not reach the goal ({path.steps} moves)"
    if path.length > path.optimal_length + 1e-9:
        return False, (
            f"the greedy path reaches the goal in {path.steps} moves, "
            f"the shortest route has {path.optimal_length:.0f}"
        )
    return True, (
        f"your table is eq. 1 on the {len(rec.transitions)} steps it saw; "
        f"{share:.0%} greedy actions; its greedy path reaches the goal in "
        f"{path.steps} moves, the shortest"
    )


def _loop_variant(variant):
    # the reference loop with one named mistake, for the tests and the diagnoses
    def loop(env, episodes, alpha, gamma, epsilon, rng):
        n_states, n_actions = env.observation_space.n, env.action_space.n
        q = np.zeros((n_states, n_actions))
        p_random = 1 - epsilon if variant == "epsilon" else epsilon
        for _ in range(episodes):
            state, _ = env.reset()
            done = False
            while not done:
                if variant != "greedy" and rng.random() < p_random:
                    action = int(rng.integers(n_actions))
                else:
                    best = np.flatnonzero(q[state] == q[state].max())
                    action = int(rng.choice(best))
                next_state, reward, terminated, truncated, _ = env.step(action)
                stop = terminated or (variant == "truncation" and truncated)
                nxt = q[state].max() if variant == "state" else q[next_state].max()
                g = 1.0 if variant == "gamma" else gamma
                target = reward + (0.0 if stop else g * nxt)
                q[state, action] += alpha * (target - q[state, action])
                state, done = next_state, terminated or truncated
        return q

    return loop


LOOP_MISTAKES = {
    LOOP_DIAGNOSES["truncation"]: _loop_variant("truncation"),
    LOOP_DIAGNOSES["gamma"]: _loop_variant("gamma"),
    LOOP_DIAGNOSES["state"]: _loop_variant("state"),
    "the loop never explores (every action was a greedy one)": _loop_variant("greedy"),
    "epsilon is the probability of a *random* action": _loop_variant("epsilon"),
}


EXERCISES: list[Exercise] = [
    Exercise(
        "q_learning_update",
        "01",
        "q_sa, reward, q_next, alpha, gamma, terminated",
        equations.q_learning_update,
        _q_learning_case,
        edge_cases=UPDATE_EDGES,
        mistakes=UPDATE_MISTAKES,
        hints=(
            "Eq. 1 moves Q(s, a) a fraction alpha of the way to the target "
            "r + gamma max_a' Q(s', a'); a terminated step has no next state to bootstrap from.",
            "q_sa, reward, terminated: shape (B,); q_next: (B, 4). The max runs over the "
            "actions (axis=1); np.where(terminated, 0.0, ...) masks the terminal rows.",
            "target = reward + gamma * np.where(terminated, 0.0, q_next.max(axis=1)); "
            "new = q_sa + alpha * (target - q_sa).",
        ),
    ),
    Exercise(
        "state_value",
        "01",
        "q",
        equations.state_value,
        q_table_case,
        edge_cases=STATE_VALUE_EDGES,
        mistakes=STATE_VALUE_MISTAKES,
        hints=(
            "The greedy policy takes the best action, so a state is worth its best action's value.",
            "q has shape (n_states, n_actions); the answer has shape (n_states,): "
            "one number per row.",
            "the maximum of each row: q.max(axis=1).",
        ),
    ),
    Exercise(
        "q_learning_loop",
        "01",
        "def my_q_learning(env, episodes, alpha, gamma, epsilon, rng) -> Q table",
        q_learning_loop,
        kind="build",
        mistakes=LOOP_MISTAKES,
        outcome=_loop_outcome,
        hints=(
            "Two loops: over episodes (env.reset() at the start of each) and over the steps of "
            "one episode, until it is terminated or truncated. Each step: choose "
            "epsilon-greedy, env.step, then eq. 1 on the table entry of (state, action).",
            "Q = np.zeros((env.observation_space.n, env.action_space.n)); reset returns "
            "(state, info), step returns (next_state, reward, terminated, truncated, info). "
            "Explore with rng.random() < epsilon and rng.integers(n_actions); break ties of the "
            "greedy choice at random (a table of zeros is all ties).",
            "target = reward if terminated else reward + gamma * Q[next_state].max() "
            "(a truncated step still bootstraps); Q[state, action] += alpha * "
            "(target - Q[state, action]); then state = next_state.",
        ),
    ),
]
