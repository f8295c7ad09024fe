r"""Value iteration on a GridWorld: the exact Q* and its greedy path.

Q-value iteration applies the Bellman optimality backup to every state-action
pair at once until nothing changes:

.. math:: Q_{k+1}(s,a) = r(s,a) + \gamma\,[\text{not terminal}]\,\max_{a'} Q_k(s'(s,a), a')

which is the target of eq. 1 and eq. 24 (:func:`curiousq.equations.max_q_target`)
with the model in place of a sample. The model ``s'(s, a)``, ``r(s, a)`` and
termination come from the environment's own ``env.transition(cell, action)``
(the static map: no slip, no moving obstacles), so rewards, collisions and
shaping are never written a second time. For ``gamma < 1`` the backup is a
contraction and converges from any start; this Q* is what the tabular agents
should converge to, and the ground truth for measuring overestimation. Its
greedy path: ``curiousq.agents.greedy_path(q_star, env)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from curiousq.equations import max_q_target
from curiousq.validate import finite_number


def transition_model(env: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Tabulate ``env.transition`` for every free, non-goal cell and action.

    Returns
    -------
    next_index : int64 array, shape (n_cells, n_actions)
        Cell index of the next cell (the cell itself where not a state).
    reward : float array, shape (n_cells, n_actions)
    terminated : bool array, shape (n_cells, n_actions)
        True at the goal's row too, and at obstacle rows (nothing follows them).
    is_state : bool array, shape (n_cells,)
        Free cells other than the goal: the cells where the agent acts.
    """
    grid_map = env.grid_map
    n, n_actions = env.n_cells, env.n_actions
    next_index = np.repeat(np.arange(n, dtype=np.int64)[:, None], n_actions, axis=1)
    reward = np.zeros((n, n_actions))
    terminated = np.ones((n, n_actions), dtype=bool)
    is_state = np.zeros(n, dtype=bool)
    for cell in grid_map.free_cells():
        if cell == grid_map.goal:
            continue
        i = env.cell_index(cell)
        is_state[i] = True
        for a in range(n_actions):
            nxt, r, done, _ = env.transition(cell, a)
            next_index[i, a], reward[i, a], terminated[i, a] = env.cell_index(nxt), r, done
    return next_index, reward, terminated, is_state


def value_iteration(
    env: Any, gamma: float = 0.9, tol: float = 1e-10, max_iter: int = 100_000
) -> np.ndarray:
    """The optimal action values Q* of a GridWorld's static map.

    Parameters
    ----------
    env : GridWorld
        Any environment with ``grid_map``, ``n_cells``, ``n_actions``,
        ``cell_index`` and ``transition(cell, action)``.
    gamma : float in [0, 1]
    tol : float > 0
        Stop when no entry changes by more than ``tol``.
    max_iter : int

    Returns
    -------
    array, shape (n_cells, n_actions)
        Indexed by ``env.cell_index(cell)``: Q* on free cells, 0 on the goal
        (terminal: no action is taken there), NaN on obstacles.

    Raises
    ------
    RuntimeError
        No convergence within ``max_iter`` sweeps (e.g. ``gamma = 1`` with a
        positive reward on a loop).

    Examples
    --------
    >>> from curiousq.envs import GridMap, GridWorld, Rewards
    >>> env = GridWorld(GridMap.from_text("S.G\\n"), observation="index",
    ...                 rewards=Rewards(goal=1.0, collision=0.0))
    >>> value_iteration(env, gamma=0.5)[0]  # N E S W from the start
    array([0.25, 0.5 , 0.25, 0.25])
    """
    gamma = finite_number(gamma, "gamma", low=0.0, high=1.0)
    if not tol > 0:
        raise ValueError(f"tol must be > 0, got {tol!r}")
    next_index, reward, terminated, is_state = transition_model(env)
    q = np.zeros_like(reward)
    for _ in range(max_iter):
        new = max_q_target(reward, q[next_index], gamma, terminated)
        change = np.max(np.abs(new - q))
        q = new
        if change <= tol:
            break
    else:
        raise RuntimeError(f"value iteration did not converge in {max_iter} sweeps")
    q[~is_state] = 0.0
    q[env.grid_map.obstacles.ravel()] = np.nan
    return q
