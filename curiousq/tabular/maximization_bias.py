r"""Maximization bias: Sutton & Barto's Example 6.7 (Figure 6.5).

A small MDP with two non-terminal states. In A the agent goes *right* to a
terminal state (reward 0) or *left* to B (reward 0). From B every one of
``n_b_actions`` actions ends the episode with a reward drawn from
:math:`N(-0.1, 1)`. Going left is worse on average (-0.1 < 0), so with
epsilon-greedy the best possible share of "left" is ``epsilon / 2`` (5 %).

Q-learning's target at A uses :math:`\max_b Q(B, b)`, the maximum of noisy
estimates, which is positive early on although every true value is -0.1: it
goes left far too often (the maximization bias). Double Q-learning (eq. 2)
picks with one table and values with the other, and stays near 5 %.

All runs are simulated at once: the tables have a leading ``runs`` axis, and
each episode is two vectorised steps (A, then B for the runs that went left).
"""

from __future__ import annotations

import numpy as np
from tqdm.auto import tqdm

from curiousq.equations import double_q_update, q_learning_update
from curiousq.explore import EpsilonGreedy
from curiousq.validate import positive_int

LEFT, RIGHT = 0, 1


def _q_learning_runs(rng, n_runs, n_episodes, n_b, policy, alpha, gamma, mean, std, bar):
    q_a = np.zeros((n_runs, 2))  # Q(A, left), Q(A, right)
    q_b = np.zeros((n_runs, n_b))
    runs = np.arange(n_runs)
    left_share = np.empty(n_episodes)
    for episode in range(n_episodes):
        a = policy.select(q_a, rng)
        left = a == LEFT
        left_share[episode] = left.mean()
        # step in A: reward 0; "left" reaches B (bootstrap on max Q(B)), "right" terminates
        q_a[runs, a] = q_learning_update(q_a[runs, a], np.zeros(n_runs), q_b, alpha, gamma, ~left)
        # step in B (runs that went left): a noisy reward and the end
        lr = runs[left]
        b = policy.select(q_b[lr], rng)
        r = rng.normal(mean, std, size=lr.size)
        done = np.ones(lr.size, dtype=bool)
        q_b[lr, b] = q_learning_update(q_b[lr, b], r, np.zeros((lr.size, 1)), alpha, gamma, done)
        bar.update()
    return left_share


def _double_q_runs(rng, n_runs, n_episodes, n_b, policy, alpha, gamma, mean, std, bar):
    q_a = np.zeros((2, n_runs, 2))  # [table, run, action]
    q_b = np.zeros((2, n_runs, n_b))
    runs = np.arange(n_runs)
    left_share = np.empty(n_episodes)
    for episode in range(n_episodes):
        a = policy.select(q_a[0] + q_a[1], rng)  # act on the sum of both tables
        left = a == LEFT
        left_share[episode] = left.mean()
        # a coin per run picks the table to update
        first = (rng.random(n_runs) < 0.5).astype(np.int64)
        second = 1 - first
        # step in A: as in Q-learning, but the updated table selects and the other values
        q_a[first, runs, a] = double_q_update(
            q_a[first, runs, a],
            np.zeros(n_runs),
            q_b[first, runs],
            q_b[second, runs],
            alpha,
            gamma,
            ~left,
        )
        # step in B (runs that went left), with a new coin
        lr = runs[left]
        b = policy.select(q_b[0, lr] + q_b[1, lr], rng)
        r = rng.normal(mean, std, size=lr.size)
        first = (rng.random(lr.size) < 0.5).astype(np.int64)
        unused = np.zeros((lr.size, 1))  # B's actions are terminal: nothing to bootstrap
        done = np.ones(lr.size, dtype=bool)
        q_b[first, lr, b] = double_q_update(
            q_b[first, lr, b], r, unused, unused, alpha, gamma, done
        )
        bar.update()
    return left_share


def maximization_bias(
    n_runs: int = 1000,
    n_episodes: int = 300,
    n_b_actions: int = 10,
    *,
    epsilon: float = 0.1,
    alpha: float = 0.1,
    gamma: float = 1.0,
    mean: float = -0.1,
    std: float = 1.0,
    seed: int | None = 0,
    progress: bool = False,
) -> dict[str, np.ndarray | float]:
    """Share of "left" from A per episode, for Q-learning and Double Q-learning.

    Parameters
    ----------
    n_runs : int
        Independent runs averaged (Sutton & Barto: 10,000).
    n_episodes : int
    n_b_actions : int
        Actions in B (the book: 10).
    epsilon, alpha, gamma : float
        Epsilon-greedy exploration, learning rate, discount (the book: 0.1,
        0.1, 1). Ties between equal values are broken at random.
    mean, std : float
        B's rewards are drawn from N(mean, std**2).
    seed : int, optional
        The two methods use two independent streams spawned from it.
    progress : bool

    Returns
    -------
    dict
        ``"q_learning"`` and ``"double_q"``: arrays of shape (n_episodes,),
        the fraction of runs that went left in each episode;
        ``"optimal"``: ``epsilon / 2``, the share under the optimal policy.

    Examples
    --------
    >>> out = maximization_bias(n_runs=200, n_episodes=50, seed=1)
    >>> bool(out["q_learning"][5:25].mean() > out["double_q"][5:25].mean())
    True
    """
    n_runs = positive_int(n_runs, "n_runs")
    n_episodes = positive_int(n_episodes, "n_episodes")
    n_b = positive_int(n_b_actions, "n_b_actions")
    if not np.isfinite(mean) or not (np.isfinite(std) and std >= 0):
        raise ValueError(f"mean must be finite and std finite and >= 0, got {mean!r}, {std!r}")
    policy = EpsilonGreedy(epsilon)  # validates epsilon; alpha and gamma are checked by eq. 1/2
    rng_q, rng_dq = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
    with tqdm(total=2 * n_episodes, disable=not progress, desc="maximization bias") as bar:
        args = (n_runs, n_episodes, n_b, policy, alpha, gamma, mean, std, bar)
        q = _q_learning_runs(rng_q, *args)
        dq = _double_q_runs(rng_dq, *args)
    return {"q_learning": q, "double_q": dq, "optimal": epsilon / 2}
