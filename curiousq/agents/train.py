"""The training loop: episodes of act, step, observe, for every agent.

:func:`train` runs an agent of the :class:`~curiousq.agents.TrainableAgent`
protocol (a deep :class:`~curiousq.agents.Agent` or a tabular agent of
:mod:`curiousq.tabular`) on an environment: it logs every episode in a
:class:`~curiousq.agents.TrainLog`, evaluates the greedy policy every
``eval_every`` episodes, calls callbacks (for live plots), shows a tqdm
progress bar, writes checkpoints and resumes from them bit-identically.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits
from tqdm.auto import tqdm

from curiousq.agents.agent import Agent, NonFiniteError
from curiousq.agents.checkpoint import load_checkpoint, save_checkpoint
from curiousq.agents.evaluation import evaluate, reached_goal
from curiousq.agents.guard import DIVERGENCE_FACTOR, DivergenceGuard
from curiousq.agents.log import TrainLog
from curiousq.agents.protocol import TrainableAgent
from curiousq.envs import GridWorld
from curiousq.equations import total_reward
from curiousq.tabular import TabularAgent
from curiousq.validate import finite_number, positive_int


def _mean(values: list[float]) -> float:
    return float(np.mean(values)) if values else math.nan


def train(
    agent: TrainableAgent,
    env: Any,
    episodes: int | None = None,
    *,
    callbacks: Iterable[Callable[[TrainLog, Any], Any]] = (),
    eval_every: int | None = 100,
    eval_max_steps: int | None = None,
    max_episode_steps: int | None = None,
    checkpoint_every: int | None = None,
    checkpoint_path: str | os.PathLike | None = None,
    resume: bool = False,
    progress: bool = True,
    log: TrainLog | None = None,
    divergence_factor: float | None = DIVERGENCE_FACTOR,
    blas_threads: int | None = 1,
) -> TrainLog:
    """Train ``agent`` on ``env`` until it has run ``episodes`` episodes in total.

    Each episode: ``agent.begin_episode(episode, episodes)`` (the exploration
    schedule sees the progress ``episode / episodes``), ``env.reset()``
    (seeded with ``agent.env_seed`` at the very first episode), then
    ``act -> env.step -> agent.observe`` until the episode terminates or is
    truncated. ``observe`` learns from the transition (a deep agent stores
    it and makes one learning step per ``config.train_every`` environment
    steps; a tabular agent updates its table). After the episode: one
    row of the log, then every ``eval_every`` episodes (and after the last)
    a greedy evaluation, then the callbacks, then a checkpoint every
    ``checkpoint_every`` episodes (and after the last).

    Training continues from ``agent.episode``: calling ``train`` again with a
    larger ``episodes`` goes on where the last call stopped (the environment
    is not seeded again), so ``train(a, env, 10)`` then ``train(a, env, 20)``
    gives the bits of ``train(a, env, 20)``. Ctrl-C stops after the current
    step and returns the log so far.

    Parameters
    ----------
    agent : TrainableAgent
        A deep :class:`~curiousq.agents.Agent` or a tabular agent
        (:class:`~curiousq.tabular.QLearning`, :class:`~curiousq.tabular.DoubleQLearning`).
    env : Gymnasium-style environment
        Vector observations for the deep agents, discrete ones for the tabular.
    episodes : int, optional
        Total episodes; default ``agent.config.episodes`` (the deep agents').
    callbacks : iterable of callables ``cb(log, agent)``
        Called after every episode; a truthy return value stops training
        (after the evaluation and checkpoint of that episode).
    eval_every : int or None, default 100
        Episodes between greedy evaluations (None: only after the last).
    eval_max_steps : int, optional
        Cap of the greedy rollout (default ``env.n_cells`` on grid worlds).
    max_episode_steps : int, optional
        Truncate episodes after this many steps (on top of the env's own limit).
    checkpoint_every : int, optional
        Episodes between checkpoints (needs ``checkpoint_path``).
    checkpoint_path : path, optional
        ``.npz`` file for checkpoints; also written after the last episode.
    resume : bool, default False
        Load ``checkpoint_path`` first if it exists, and go on from there.
    progress : bool, default True
        tqdm progress bar (return, success rate, epsilon).
    log : TrainLog, optional
        Log to append to (default a new one, or the checkpoint's when resuming).
    divergence_factor : float > 1 or None, default :data:`DIVERGENCE_FACTOR`
        The divergence guard: with the reward scale ``R`` (the largest
        ``|e_scale r_e| + |i_scale b|`` seen so far in this call, ``b`` the count
        bonus, at least 1), training stops when an update's batch mean of
        ``max_a Q`` exceeds ``limit = divergence_factor * R / max(1 - gamma, 0.001)``
        in absolute value, its TD loss or an ICM loss exceeds ``limit ** 2``, or
        its curiosity reward ``i_scale r_i`` exceeds ``divergence_factor * R``;
        and, after every episode, when a parameter or the Adam state (moments)
        of the Q network or the ICM is not finite. None turns the size checks
        off (the finiteness checks stay).
        A tabular agent reports no update statistics: its table updates refuse
        to overflow instead (so the loop does not show the guard its rewards).
        For every agent, an episode whose return stops
        being finite (rewards too large to add up) stops training.
    blas_threads : int >= 1 or None, default 1
        Threads of the BLAS library (OpenBLAS, MKL) while training, set with
        threadpoolctl and restored on return. The networks here are small:
        with more threads a step spends its time starting threads (the
        improved agent ran 8x slower with OpenBLAS's default on two cores).
        None leaves the threads as they are.

    Returns
    -------
    TrainLog

    Raises
    ------
    NonFiniteError
        A reward, TD loss, Q-value or an episode's return became NaN or
        infinite; the message names the episode and step.
    DivergenceError
        The divergence guard above (a subclass of NonFiniteError).

    Examples
    --------
    >>> from curiousq.agents import make_agent, make_env
    >>> from curiousq.envs import GridMap
    >>> env = make_env("improved", GridMap.from_text("S..\\n...\\n..G\\n"))
    >>> agent = make_agent("improved", env, seed=0)
    >>> log = train(agent, env, 5, eval_every=5, progress=False)
    >>> len(log), log.n_evals
    (5, 1)
    """
    if episodes is None:
        episodes = getattr(agent.config, "episodes", None)
        if episodes is None:
            raise TypeError("episodes is needed: the agent's config has no default")
    episodes = positive_int(episodes, "episodes")
    for name, value in (
        ("eval_every", eval_every),
        ("checkpoint_every", checkpoint_every),
        ("max_episode_steps", max_episode_steps),
        ("eval_max_steps", eval_max_steps),
    ):
        if value is not None:
            positive_int(value, name)
    if divergence_factor is not None:
        divergence_factor = finite_number(divergence_factor, "divergence_factor", low=1.0)
    if blas_threads is not None:
        blas_threads = positive_int(blas_threads, "blas_threads")
    if not isinstance(resume, bool):
        raise TypeError(f"resume must be a bool, got {type(resume).__name__}")
    if (checkpoint_every is not None or resume) and checkpoint_path is None:
        raise ValueError("checkpoint_every and resume need a checkpoint_path")
    callbacks = list(callbacks)
    for cb in callbacks:
        if not callable(cb):
            raise TypeError(f"callbacks must be callables cb(log, agent), got {cb!r}")

    if resume and checkpoint_path is not None and Path(checkpoint_path).exists():
        log = load_checkpoint(checkpoint_path, agent, env)
    log = TrainLog() if log is None else log
    start = agent.episode
    if start >= episodes:
        return log
    clock = time.perf_counter() - (log.episodes["wall_time"][-1] if len(log) else 0.0)
    bar = tqdm(
        range(start, episodes),
        initial=start,
        total=episodes,
        disable=not progress,
        desc=agent.name,
    )
    interrupted = False
    guard = DivergenceGuard(agent, divergence_factor)
    # a tabular agent reports no update statistics (its tables refuse to overflow
    # instead): the guard has no update to bound, so the steps need not show it rewards
    step_guard = None if isinstance(agent, TabularAgent) else guard
    # A GridWorld steps without building the info dict the loop does not need (unless its
    # step was replaced: a subclass's or a wrapper's step is always called).
    lean = (
        isinstance(env, GridWorld) and type(env).step is GridWorld.step and "step" not in vars(env)
    )
    unchecked = lean and _world_fits_agent(agent, env)
    # limits=None leaves the threads as they are
    with threadpool_limits(limits=blas_threads, user_api="blas"):
        try:
            for episode in bar:
                agent.begin_episode(episode, episodes)
                obs, _ = env.reset(seed=agent.env_seed if episode == 0 else None)
                row = _run_episode(
                    agent, env, obs, episode, max_episode_steps, step_guard, lean, unchecked
                )
                guard.check_state(episode)
                agent.episode = episode + 1
                row.update(
                    episode=episode,
                    epsilon=agent.epsilon,
                    env_steps=agent.env_steps,
                    learn_steps=agent.learn_steps,
                    wall_time=time.perf_counter() - clock,
                )
                log.append(row)
                last = episode + 1 == episodes
                if last or (eval_every is not None and (episode + 1) % eval_every == 0):
                    ev, cells = evaluate(agent, env, eval_max_steps)
                    ev["episode"] = episode + 1
                    log.append_eval(ev, cells)
                stop = any([bool(cb(log, agent)) for cb in callbacks])
                if checkpoint_path is not None and (
                    last
                    or stop
                    or (checkpoint_every is not None and (episode + 1) % checkpoint_every == 0)
                ):
                    save_checkpoint(checkpoint_path, agent, env, log)
                if progress:
                    recent = log.episodes["success"][-100:]
                    bar.set_postfix(
                        ret=f"{row['extrinsic']:.2f}",
                        success=f"{np.mean(recent):.2f}",
                        eps=f"{agent.epsilon:.2f}",
                        refresh=False,
                    )
                if stop:
                    break
        except KeyboardInterrupt:
            interrupted = True
        finally:
            bar.close()
    if interrupted:
        where = f"; resume from {checkpoint_path}" if checkpoint_path is not None else ""
        tqdm.write(f"interrupted after {agent.episode} episodes{where}")
    return log


def _world_fits_agent(agent: Any, env: GridWorld) -> bool:
    """Whether the loop may call the agent's ``act_unchecked`` and ``observe_unchecked``.

    A GridWorld gives, by construction, float rewards, bool flags and, for
    ``observation="index"``, state indices (a tabular agent of the table's
    size), otherwise finite float vectors of its ``dtype`` (a deep
    :class:`~curiousq.agents.Agent` of that observation size and dtype):
    checked once here, not at every step. Only for the library's own ``act``
    and ``observe`` (a subclass's or a replaced one is always called).
    """
    if isinstance(agent, TabularAgent):
        own = TabularAgent
        fits = env.observation == "index" and env.n_cells == agent.n_states
    elif isinstance(agent, Agent):
        own = Agent
        fits = (
            env.observation != "index"
            and env.observation_space.shape == (agent.obs_dim,)
            and env.dtype == agent.dtype
        )
    else:
        return False
    return (
        fits
        and env.n_actions == agent.n_actions
        and type(agent).act is own.act
        and type(agent).observe is own.observe
        and not {"act", "observe"} & vars(agent).keys()
    )


def _run_episode(
    agent: TrainableAgent,
    env: Any,
    obs: Any,
    episode: int,
    max_steps: int | None,
    guard: DivergenceGuard | None = None,
    lean: bool = False,
    unchecked: bool = False,
) -> dict[str, Any]:
    """Act, step and observe until the episode ends; the row of the log (without counters).

    ``lean``: step with ``env.step_no_info``; ``unchecked``: the agent's
    ``act_unchecked`` and ``observe_unchecked`` (see :func:`train`). A deep
    agent with an ICM (``agent.icm``) gets the episode's transitions back at
    the end for the curiosity reward of the log; others need not keep them.
    """
    cfg = agent.config
    curious = getattr(agent, "icm", None) is not None
    act, observe = agent.act, agent.observe
    tabular = unchecked and isinstance(agent, TabularAgent)
    if unchecked:
        act, observe = agent.act_unchecked, agent.observe_unchecked  # type: ignore[attr-defined]
    if tabular:
        obs = int(obs)  # the world's numpy.int64 index: a Python int indexes a table faster
    extrinsic, bonus, steps, collisions = 0.0, 0.0, 0, 0
    td, fwd, inv, qmax = [], [], [], []
    states, actions, next_states = [], [], []
    terminated = collided = False
    info: dict = {}
    while True:
        try:
            action = act(obs)
            if lean:
                next_obs, reward, terminated, truncated, collided = env.step_no_info(action)
                if tabular:
                    next_obs = int(next_obs)
            else:
                next_obs, reward, terminated, truncated, info = env.step(action)
                collided = bool(info.get("collided", False))
            out = observe(obs, action, reward, next_obs, terminated)
        except NonFiniteError as err:
            raise NonFiniteError(
                f"training stopped in episode {episode} at step {steps}: {err}"
            ) from err
        reward = float(reward)
        if guard is not None:
            guard.see_reward(reward, agent.last_bonus)
            if out is not None:
                guard.check_update(out, episode, steps)
        extrinsic += reward
        bonus += agent.last_bonus
        if not math.isfinite(extrinsic + bonus):  # finite rewards whose sum overflowed
            raise NonFiniteError(
                f"training stopped in episode {episode} at step {steps}: the episode's return "
                f"is {extrinsic} (rewards) + {bonus} (count bonus), the rewards are too large "
                "to be added up in float64"
            )
        collisions += collided
        if curious:
            states.append(obs)
            actions.append(action)
            next_states.append(next_obs)
        if out is not None:
            td.append(out["td_loss"])
            qmax.append(out["q_max"])
            if "icm_forward" in out:
                fwd.append(out["icm_forward"])
                inv.append(out["icm_inverse"])
        steps += 1
        obs = next_obs
        if terminated or truncated or (max_steps is not None and steps >= max_steps):
            break
    curiosity = 0.0
    if states:  # the curiosity reward of the episode's transitions, for the log
        if unchecked:  # observations and actions of a checked world
            r_i = agent.curiosity_unchecked(  # type: ignore[attr-defined]
                np.array(states), np.array(actions), np.array(next_states)
            )
        else:
            r_i = agent.curiosity(np.array(states), actions, np.array(next_states))
        curiosity = float(np.sum(r_i))
    intrinsic = curiosity + bonus
    return {
        "return": total_reward(extrinsic, intrinsic, cfg.e_scale, cfg.i_scale),
        "extrinsic": extrinsic,
        "intrinsic": intrinsic,
        "length": steps,
        "success": reached_goal(env, terminated, {"cell": env.cell} if lean else info),
        "collisions": collisions,
        "td_loss": _mean(td),
        "icm_forward": _mean(fwd),
        "icm_inverse": _mean(inv),
        "q_max": _mean(qmax),
    }
