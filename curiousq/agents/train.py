"""Training loop, greedy rollouts and checkpoints for the agents.

- :func:`train` runs episodes of act -> env.step -> observe (which stores the
  transition and makes one learning step per environment step by default),
  logs every episode in a :class:`TrainLog`, evaluates the greedy policy
  every ``eval_every`` episodes, calls callbacks (for live plots), shows a
  tqdm progress bar, writes checkpoints and resumes from them bit-identically.
- :func:`greedy_path` rolls the greedy policy out on a grid world's
  deterministic model from the map's start, with loop detection.
- :func:`save_checkpoint` / :func:`load_checkpoint`: one ``.npz`` file (no
  pickle, written atomically) with the networks, optimisers, replay memory,
  count-bonus table, the random states of the agent and of the environment,
  and the log so far.

Bit-identical resumption rests on two facts: the agent's whole state is in
its :meth:`~curiousq.agents.Agent.state_dict`, and an environment between
episodes is determined by its random generator (``env.np_random``), whose
state the checkpoint keeps. Checkpoints are written between episodes only.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from curiousq.agents.agent import NonFiniteError
from curiousq.envs import compass_angle, moves, path_length
from curiousq.files import atomic_write
from curiousq.nn.io import load_arrays
from curiousq.rng import rng_state_array, set_rng_state
from curiousq.tabular import reached_goal
from curiousq.validate import finite_number

CHECKPOINT_VERSION = 2
"""Version 2 adds the identity of the run (environment, preset, dtype) to the file."""

DIVERGENCE_FACTOR = 1e4
"""Default of ``train(divergence_factor=...)``: how far past the reward scale is absurd.

The largest |Q| any policy can have with rewards bounded by ``R`` is
``R / (1 - gamma)``. Training stops with :class:`DivergenceError` when the
batch mean of ``max_a Q`` exceeds ``DIVERGENCE_FACTOR`` times that bound, or
the TD loss exceeds its square (the squared error of such a TD error).
"""

EPISODE_KEYS = (
    "episode",  # 0-based index of the episode
    "return",  # sum of R = e_scale r_e + i_scale r_i over the episode (eq. 20)
    "extrinsic",  # sum of the environment's rewards r_e
    "intrinsic",  # sum of r_i: curiosity (ICM at the episode's end) + count bonus at each visit
    "length",  # steps
    "success",  # reached the goal (tabular.reached_goal)
    "collisions",  # steps with info["collided"]
    "td_loss",  # mean TD loss of the episode's updates (NaN if none)
    "icm_forward",  # mean ICM forward loss (NaN without ICM or updates)
    "icm_inverse",  # mean ICM inverse loss
    "q_max",  # mean over the updates of the batch mean of max_a Q(s, a)
    "epsilon",  # exploration probability of the episode
    "env_steps",  # environment steps so far (cumulative)
    "learn_steps",  # learning steps so far (cumulative)
    "wall_time",  # seconds of training so far (cumulative; not reproducible)
)

EVAL_KEYS = (
    "episode",  # episodes trained when the evaluation ran
    "reached",  # greedy rollout reached the goal without a collision
    "length",  # path length under the motion model (Euclidean: 1 or sqrt 2 per move)
    "optimal_length",  # shortest possible length from the start (BFS / Dijkstra)
    "optimal",  # reached and length == optimal_length
    "collisions",  # collisions of the greedy rollout
    "steps",  # moves of the greedy rollout
    "return",  # greedy episode return (non-grid environments; NaN on grid worlds)
)


class TrainLog:
    """Per-episode records and periodic greedy evaluations of a training run.

    ``log["return"]`` is the array of one episode column (keys
    :data:`EPISODE_KEYS`); ``log.eval("optimal")`` one evaluation column
    (keys :data:`EVAL_KEYS`). Lists are kept internally so that appending is
    cheap; every accessor returns a new array.

    Examples
    --------
    >>> log = TrainLog()
    >>> len(log), log.keys()[:3]
    (0, ('episode', 'return', 'extrinsic'))
    """

    def __init__(self) -> None:
        self.episodes: dict[str, list] = {k: [] for k in EPISODE_KEYS}
        self.evals: dict[str, list] = {k: [] for k in EVAL_KEYS}
        self.paths: list[list[tuple[int, int]]] = []  # greedy cells of each evaluation

    def keys(self) -> tuple[str, ...]:
        return EPISODE_KEYS

    def __len__(self) -> int:
        return len(self.episodes["episode"])

    def __getitem__(self, key: str) -> np.ndarray:
        if key not in self.episodes:
            raise KeyError(f"unknown log column {key!r}; columns: {', '.join(EPISODE_KEYS)}")
        return np.asarray(self.episodes[key])

    def eval(self, key: str) -> np.ndarray:
        """One column of the greedy evaluations (see :data:`EVAL_KEYS`)."""
        if key not in self.evals:
            raise KeyError(f"unknown evaluation column {key!r}; columns: {', '.join(EVAL_KEYS)}")
        return np.asarray(self.evals[key])

    def append(self, row: dict[str, float]) -> None:
        for k in EPISODE_KEYS:
            self.episodes[k].append(row[k])

    def append_eval(self, row: dict[str, float], path: Sequence[tuple[int, int]] = ()) -> None:
        for k in EVAL_KEYS:
            self.evals[k].append(row[k])
        self.paths.append([tuple(c) for c in path])

    @property
    def n_evals(self) -> int:
        return len(self.evals["episode"])

    def to_arrays(self) -> dict[str, np.ndarray]:
        """The log as named arrays (``episode.<key>``, ``eval.<key>``, ``paths``), for ``.npz``."""
        arrays = {f"episode.{k}": np.asarray(v, dtype=np.float64) for k, v in self.episodes.items()}
        arrays.update({f"eval.{k}": np.asarray(v, dtype=np.float64) for k, v in self.evals.items()})
        arrays["paths"] = np.array(json.dumps(self.paths))
        return arrays

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray]) -> TrainLog:
        """Inverse of :meth:`to_arrays`."""
        log = cls()
        ints = {"episode", "length", "collisions", "env_steps", "learn_steps", "steps"}
        bools = {"success", "reached", "optimal"}

        def column(key: str, values: np.ndarray) -> list:
            if key in ints:
                return [int(v) for v in values]
            if key in bools:
                return [bool(v) for v in values]
            return [float(v) for v in values]

        for k in EPISODE_KEYS:
            log.episodes[k] = column(k, arrays[f"episode.{k}"])
        for k in EVAL_KEYS:
            log.evals[k] = column(k, arrays[f"eval.{k}"])
        log.paths = [[tuple(c) for c in p] for p in json.loads(str(arrays["paths"]))]
        return log

    def to_dict(self) -> dict[str, Any]:
        """JSON-able dict ``{"episodes": {...}, "evals": {...}}`` (NaN becomes None)."""

        def clean(values: list) -> list:
            return [None if isinstance(v, float) and not math.isfinite(v) else v for v in values]

        return {
            "episodes": {k: clean(v) for k, v in self.episodes.items()},
            "evals": {k: clean(v) for k, v in self.evals.items()},
        }

    def __repr__(self) -> str:
        return f"TrainLog({len(self)} episodes, {self.n_evals} evaluations)"


@dataclass(frozen=True)
class GreedyPath:
    """The greedy policy's rollout on a grid world (see :func:`greedy_path`).

    Attributes
    ----------
    cells : list of (row, col)
        From the start; a collision (robot stays) adds no cell.
    length : float
        Euclidean length of ``cells`` (1 per orthogonal move, sqrt 2 per diagonal).
    reached : bool
        The rollout ended on the goal.
    collisions : int
    loop : bool
        Stopped because an observation repeated: the deterministic greedy
        policy would cycle forever.
    steps : int
        Actions taken.
    optimal_length : float
        Shortest length from the start in the env's motion model (inf if unreachable).
    """

    cells: list[tuple[int, int]]
    length: float
    reached: bool
    collisions: int
    loop: bool
    steps: int
    optimal_length: float

    @property
    def optimal(self) -> bool:
        """Reached the goal without a collision along a shortest path."""
        return (
            self.reached
            and self.collisions == 0
            and math.isclose(self.length, self.optimal_length, rel_tol=0.0, abs_tol=1e-9)
        )


class DivergenceError(NonFiniteError):
    """Q-values or the TD loss grew absurdly large, or the optimiser's state stopped being finite.

    A :class:`~curiousq.agents.NonFiniteError` (code that catches that one
    catches this one too): the values are still finite, but training has
    diverged and would only go on to overflow.
    """


def optimal_length(env: Any, start: Sequence[int] | None = None) -> float:
    """Shortest length from ``start`` (default the map's) to the goal in the env's motion model.

    4-connected: the breadth-first distance (every move has length 1);
    8-connected: Dijkstra with sqrt 2 diagonals (``curiousq.planners``).
    """
    start = tuple(env.grid_map.start if start is None else start)
    if env.connectivity == 4:
        d = env.goal_distance(start)
        return float(d) if d >= 0 else math.inf
    from curiousq.planners import dijkstra

    return float(dijkstra(env.grid_map, env.connectivity, start=start).length)


def greedy_path(
    agent: Any, env: Any, *, start: Sequence[int] | None = None, max_steps: int | None = None
) -> GreedyPath:
    """Roll out the greedy policy on a grid world's static map, from the map's start.

    Each step observes the cell as the environment would (``env.observe``,
    with the heading of the last move for ``angle="heading"``), takes
    ``agent.act(obs, explore=False)`` and moves with ``env.transition`` (the
    deterministic model: no slip, no moving obstacles). The environment
    itself is not stepped or reset. Stops at a terminal step (the goal, or a
    collision with ``collision="end"``), when an observation repeats (a loop:
    the policy is deterministic, so it would cycle forever), or after
    ``max_steps`` (default ``env.n_cells``).

    Returns
    -------
    GreedyPath

    Examples
    --------
    >>> from curiousq.agents import make_agent, make_env
    >>> from curiousq.envs import GridMap
    >>> env = make_env("improved", GridMap.from_text("S.G\\n"))
    >>> path = greedy_path(make_agent("improved", env, seed=0), env)
    >>> path.cells[0], path.optimal_length
    ((0, 0), 2.0)
    """
    for attr in ("transition", "observe", "grid_map"):
        if not hasattr(env, attr):
            raise TypeError(f"greedy_path needs a GridWorld-like env with .{attr}, got {env!r}")
    cell = tuple(env.grid_map.start if start is None else start)
    max_steps = env.n_cells if max_steps is None else int(max_steps)
    offsets = moves(env.connectivity)
    heading = 0.0
    cells, seen = [cell], set()
    collisions, steps, reached, loop = 0, 0, False, False
    for _ in range(max_steps):
        obs = env.observe(cell, heading=heading)
        key = np.asarray(obs).tobytes()
        if key in seen:
            loop = True
            break
        seen.add(key)
        action = agent.act(obs, explore=False)
        nxt, _, terminated, collided = env.transition(cell, action)
        heading = compass_angle(*offsets[action])
        steps += 1
        if collided:
            collisions += 1
        else:
            cells.append(nxt)
        cell = nxt
        if terminated:
            reached = nxt == tuple(env.grid_map.goal)
            break
    return GreedyPath(
        cells=cells,
        length=path_length(cells),
        reached=reached,
        collisions=collisions,
        loop=loop,
        steps=steps,
        optimal_length=optimal_length(env, cells[0]),
    )


def _is_grid(env: Any) -> bool:
    return all(hasattr(env, a) for a in ("transition", "observe", "grid_map"))


def evaluate(agent: Any, env: Any, max_steps: int | None = None) -> tuple[dict[str, Any], list]:
    """One greedy evaluation: a :func:`greedy_path` on a grid world, else one greedy episode.

    Returns the row of :data:`EVAL_KEYS` (without ``"episode"``) and the cells.
    A non-grid environment is reset and stepped (its random state moves on).
    """
    if _is_grid(env):
        path = greedy_path(agent, env, max_steps=max_steps)
        row = {
            "reached": path.reached and path.collisions == 0,
            "length": path.length,
            "optimal_length": path.optimal_length,
            "optimal": path.optimal,
            "collisions": path.collisions,
            "steps": path.steps,
            "return": math.nan,
        }
        return row, path.cells
    obs, info = env.reset()
    total, steps, collisions, terminated = 0.0, 0, 0, False
    while True:
        obs, reward, terminated, truncated, info = env.step(agent.act(obs, explore=False))
        total += float(reward)
        steps += 1
        collisions += bool(info.get("collided", False))
        if terminated or truncated or (max_steps is not None and steps >= max_steps):
            break
    success = reached_goal(env, terminated, info)
    row = {
        "reached": success,
        "length": float(steps),
        "optimal_length": math.nan,
        "optimal": False,
        "collisions": collisions,
        "steps": steps,
        "return": total,
    }
    return row, []


def _mean(values: list[float]) -> float:
    return float(np.mean(values)) if values else math.nan


def train(
    agent: Any,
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
) -> TrainLog:
    """Train ``agent`` on ``env`` until it has run ``episodes`` episodes in total.

    Each episode: ``agent.begin_episode(episode, episodes)`` (the exploration
    schedule sees the progress ``episode / episodes``), ``env.reset()``
    (seeded with ``agent.env_seed`` at the very first episode), then
    ``act -> env.step -> agent.observe`` until the episode terminates or is
    truncated. ``observe`` stores the transition and makes one learning step
    per environment step (``config.train_every``). After the episode: one
    row of the log, then every ``eval_every`` episodes (and after the last)
    a greedy evaluation, then the callbacks, then a checkpoint every
    ``checkpoint_every`` episodes (and after the last).

    Training continues from ``agent.episode``: calling ``train`` again with a
    larger ``episodes`` goes on where the last call stopped. Ctrl-C stops
    after the current step and returns the log so far.

    Parameters
    ----------
    agent : Agent or TabularAgentAdapter
    env : Gymnasium-style environment (vector observations for deep agents)
    episodes : int, optional
        Total episodes; default ``agent.config.episodes``.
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
        ``|e_scale r_e| + |i_scale r_i|`` seen so far in this call, at least 1),
        training stops when an update's batch mean of ``max_a Q`` exceeds
        ``limit = divergence_factor * R / max(1 - gamma, 0.001)`` in absolute value or
        its TD loss exceeds ``limit ** 2``; and, after every episode, when a
        parameter or the Adam state (moments) of the Q network or the ICM is
        not finite. None turns the size checks off (the finiteness checks stay).

    Returns
    -------
    TrainLog

    Raises
    ------
    NonFiniteError
        A reward, TD loss or Q-value became NaN or infinite; the message
        names the episode and step.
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
    episodes = agent.config.episodes if episodes is None else episodes
    if isinstance(episodes, bool) or not isinstance(episodes, int | np.integer) or episodes < 1:
        raise ValueError(f"episodes must be a positive int, got {episodes!r}")
    for name, value in (
        ("eval_every", eval_every),
        ("checkpoint_every", checkpoint_every),
        ("max_episode_steps", max_episode_steps),
        ("eval_max_steps", eval_max_steps),
    ):
        if value is not None and (
            isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1
        ):
            raise ValueError(f"{name} must be None or a positive int, got {value!r}")
    if divergence_factor is not None:
        divergence_factor = finite_number(divergence_factor, "divergence_factor", low=1.0)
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
        desc=getattr(agent, "name", type(agent).__name__),
    )
    interrupted = False
    guard = _Guard(agent, divergence_factor)
    try:
        for episode in bar:
            agent.begin_episode(episode, episodes)
            obs, _ = env.reset(seed=agent.env_seed if episode == 0 else None)
            row = _run_episode(agent, env, obs, episode, max_episode_steps, guard)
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


class _Guard:
    """The divergence guard of :func:`train` (see its ``divergence_factor``)."""

    def __init__(self, agent: Any, factor: float | None) -> None:
        cfg = agent.config
        self.agent, self.factor = agent, factor
        self.horizon = 1.0 / max(1.0 - float(cfg.gamma), 1e-3)  # R / (1 - gamma) bounds |Q|
        self.e_scale, self.i_scale = abs(float(cfg.e_scale)), abs(float(cfg.i_scale))
        self.reward_scale = 1.0

    def see_reward(self, extrinsic: float, intrinsic: float) -> None:
        r = self.e_scale * abs(extrinsic) + self.i_scale * abs(intrinsic)
        if r > self.reward_scale:
            self.reward_scale = r

    def check_update(self, out: dict[str, float], episode: int, step: int) -> None:
        """Scalars of one update against the limit (two comparisons: nothing per batch)."""
        if self.factor is None:
            return
        self.see_reward(0.0, out.get("intrinsic", 0.0))
        limit = self.factor * self.reward_scale * self.horizon
        if abs(out["q_max"]) > limit or out["td_loss"] > limit * limit:
            raise DivergenceError(
                f"training diverged in episode {episode} at step {step}: batch mean max Q "
                f"{out['q_max']:.3g}, TD loss {out['td_loss']:.3g}, beyond the limit |Q| <= "
                f"{limit:.3g} (divergence_factor {self.factor:g} x reward scale "
                f"{self.reward_scale:.3g} / (1 - gamma)); lower lr or turn on grad_clip"
            )

    def check_state(self, episode: int) -> None:
        """After an episode: the networks' parameters and optimiser moments are finite."""
        for name, array in _float_state(self.agent):
            if not np.isfinite(array).all():
                raise DivergenceError(
                    f"training diverged in episode {episode}: {name} holds NaN or inf"
                )


def _float_state(agent: Any) -> list[tuple[str, np.ndarray]]:
    """The parameter and optimiser vectors of an agent's networks (none for a table)."""
    out = []
    for owner, net, opt in (
        ("Q network", getattr(agent, "online", None), getattr(agent, "optimizer", None)),
        ("ICM", *((agent.icm.networks, agent.icm.optimizer) if agent.icm else (None, None))),
    ):
        if net is not None:
            out.append((f"the {owner}'s parameters", net.flat_params))
        for moment in ("m", "v"):
            if opt is not None and hasattr(opt, moment):
                out.append((f"the {owner}'s Adam state {moment}", getattr(opt, moment)))
    table = getattr(agent, "table", None)
    for name in ("q_a", "q_b"):
        if table is not None and hasattr(table, name):
            out.append((f"the table {name}", getattr(table, name)))
    return out


def _run_episode(
    agent: Any,
    env: Any,
    obs: Any,
    episode: int,
    max_steps: int | None,
    guard: _Guard | None = None,
) -> dict[str, Any]:
    """Act, step and observe until the episode ends; the row of the log (without counters)."""
    cfg = agent.config
    extrinsic, bonus, steps, collisions = 0.0, 0.0, 0, 0
    td, fwd, inv, qmax = [], [], [], []
    states, actions, next_states = [], [], []
    terminated = False
    info: dict = {}
    while True:
        try:
            action = agent.act(obs)
            next_obs, reward, terminated, truncated, info = env.step(action)
            out = agent.observe(obs, action, reward, next_obs, terminated)
        except NonFiniteError as err:
            raise NonFiniteError(
                f"training stopped in episode {episode} at step {steps}: {err}"
            ) from err
        if guard is not None:
            guard.see_reward(float(reward), agent.last_bonus)
            if out is not None:
                guard.check_update(out, episode, steps)
        extrinsic += float(reward)
        bonus += agent.last_bonus
        collisions += bool(info.get("collided", False))
        if agent.icm is not None:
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
    if states:
        curiosity = float(np.sum(agent.curiosity(np.array(states), actions, np.array(next_states))))
    intrinsic = curiosity + bonus
    return {
        "return": cfg.e_scale * extrinsic + cfg.i_scale * intrinsic,
        "extrinsic": extrinsic,
        "intrinsic": intrinsic,
        "length": steps,
        "success": reached_goal(env, terminated, info),
        "collisions": collisions,
        "td_loss": _mean(td),
        "icm_forward": _mean(fwd),
        "icm_inverse": _mean(inv),
        "q_max": _mean(qmax),
    }


# ------------------------------------------------------------------ checkpoints
def _env_rng(env: Any) -> np.random.Generator:
    rng = getattr(env, "np_random", None)
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"the environment has no numpy Generator np_random, got {rng!r}")
    return rng


_ENV_SETTINGS = (
    "connectivity",
    "observation",
    "angle",
    "sensing",
    "window_radius",
    "collision",
    "max_steps",
    "random_start",
    "move_every",
    "slip",
)


def _plain(value: Any) -> Any:
    """A JSON-able, comparable form of a setting."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {k: _plain(v) for k, v in dataclasses.asdict(value).items()}
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.dtype | type):
        return np.dtype(value).name if isinstance(value, np.dtype) else value.__name__
    if isinstance(value, str | int | float | bool) or value is None:
        return value
    return repr(value)


def run_identity(agent: Any, env: Any) -> dict[str, Any]:
    """What a checkpoint belongs to: the environment (map and settings), the preset, the dtype.

    For a grid world: a SHA-256 of the map's cells, start and goal, and its
    settings (connectivity, observation, rewards, ...). For another
    environment: its class, Gymnasium id and spaces. The agent's config is
    compared separately (:meth:`~curiousq.agents.Agent.load_state_dict`).

    Examples
    --------
    >>> from curiousq.agents import make_agent, make_env
    >>> env = make_env("improved", "20x20-1")
    >>> ident = run_identity(make_agent("improved", env), env)
    >>> ident["preset"], ident["dtype"], ident["env"]["shape"]
    ('improved', 'float64', [20, 20])
    """
    env_id: dict[str, Any] = {"class": type(env).__name__}
    grid_map = getattr(env, "grid_map", None)
    if grid_map is not None:
        digest = hashlib.sha256(np.ascontiguousarray(grid_map.obstacles).tobytes())
        digest.update(json.dumps([list(grid_map.shape), grid_map.start, grid_map.goal]).encode())
        env_id["map"] = digest.hexdigest()
        env_id["shape"] = [int(n) for n in grid_map.shape]
        for name in _ENV_SETTINGS:
            if hasattr(env, name):
                env_id[name] = _plain(getattr(env, name))
        env_id["rewards"] = _plain(getattr(env, "rewards", None))
        env_id["dtype"] = _plain(getattr(env, "dtype", None))
    else:
        spec = getattr(env, "spec", None)
        env_id["id"] = getattr(spec, "id", None)
        env_id["observation_space"] = repr(getattr(env, "observation_space", None))
        env_id["action_space"] = repr(getattr(env, "action_space", None))
    dtype = getattr(agent, "dtype", None)
    return {
        "env": env_id,
        "preset": str(getattr(agent, "name", type(agent).__name__)),
        "dtype": np.dtype(dtype).name if dtype is not None else "float64",
    }


def _non_finite(arrays: dict[str, np.ndarray]) -> list[str]:
    """Keys of the floating arrays that hold NaN or inf."""
    return sorted(
        k
        for k, v in arrays.items()
        if isinstance(v, np.ndarray) and v.dtype.kind == "f" and not np.isfinite(v).all()
    )


def save_checkpoint(
    path: str | os.PathLike, agent: Any, env: Any, log: TrainLog | None = None
) -> Path:
    """Write the agent, the environment's random state and the log to one ``.npz`` (atomically).

    Everything is a plain array (strings as 0-d unicode arrays): the file
    loads with ``np.load(path, allow_pickle=False)``. The file also records
    :func:`run_identity`, so that it is only ever resumed into the same run.

    Raises
    ------
    DivergenceError
        The agent's state holds NaN or inf (a diverged state is not saved; the
        previous checkpoint stays).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    state = agent.state_dict()
    bad = _non_finite(state)
    if bad:
        raise DivergenceError(
            f"not saving {path}: the agent's state holds NaN or inf in {', '.join(bad[:5])}"
        )
    arrays = {f"agent.{k}": v for k, v in state.items()}
    arrays["env_rng"] = rng_state_array(_env_rng(env))
    arrays["version"] = np.array(CHECKPOINT_VERSION)
    arrays["identity"] = np.array(json.dumps(run_identity(agent, env), sort_keys=True))
    for k, v in (log or TrainLog()).to_arrays().items():
        arrays[f"log.{k}"] = v
    with atomic_write(path) as f:
        np.savez(f, **arrays)
    return path


def load_checkpoint(path: str | os.PathLike, agent: Any, env: Any) -> TrainLog:
    """Restore a :func:`save_checkpoint` file into ``agent`` and ``env``; return its log.

    All or nothing: on any problem the agent and the environment's random
    state are left exactly as they were, and a ``ValueError`` names the file
    and what is wrong: not a readable ``.npz`` (empty, truncated, corrupted),
    another version, made for another environment, preset or dtype
    (:func:`run_identity`) or with another config, a missing or malformed
    part, or NaN/inf anywhere in the agent's state.
    """
    arrays = load_arrays(path)
    version = arrays.get("version")
    if version is None or version.shape != () or version.dtype.kind not in "iu":
        raise ValueError(f"{path} is not a curiousq checkpoint (no version number)")
    if int(version) != CHECKPOINT_VERSION:
        raise ValueError(
            f"{path} is a checkpoint of version {int(version)}; this curiousq reads "
            f"version {CHECKPOINT_VERSION} only"
        )
    try:
        saved = json.loads(str(arrays["identity"]))
    except (KeyError, ValueError) as err:
        raise ValueError(f"{path} has no readable run identity: {err}") from err
    mine = run_identity(agent, env)
    if saved != mine:
        differ = _differences(saved, mine)
        raise ValueError(
            f"{path} belongs to another run; differing: "
            + "; ".join(f"{k} (saved {a!r}, here {b!r})" for k, a, b in differ[:8])
        )
    state = {k[6:]: v for k, v in arrays.items() if k.startswith("agent.")}
    bad = _non_finite(state)
    if bad:
        raise ValueError(f"{path}: the agent's state holds NaN or inf in {', '.join(bad[:5])}")
    rng = _env_rng(env)
    before_agent, before_rng = agent.state_dict(), rng.bit_generator.state
    try:
        log = TrainLog.from_arrays({k[4:]: v for k, v in arrays.items() if k.startswith("log.")})
        agent.load_state_dict(state)
        set_rng_state(rng, arrays["env_rng"])
    except (KeyError, ValueError, TypeError, IndexError) as err:
        agent.load_state_dict(before_agent)  # what was there: it loads back
        rng.bit_generator.state = before_rng
        what = f"missing {err}" if isinstance(err, KeyError) else str(err)
        raise ValueError(f"{path}: {what}") from err
    return log


def _differences(saved: Any, mine: Any, prefix: str = "") -> list[tuple[str, Any, Any]]:
    """``(key, saved, here)`` of the leaves where two identity dicts differ."""
    if isinstance(saved, dict) and isinstance(mine, dict):
        out = []
        for key in sorted(set(saved) | set(mine)):
            out += _differences(saved.get(key), mine.get(key), f"{prefix}{key}.")
        return out
    return [] if saved == mine else [(prefix.rstrip("."), saved, mine)]
