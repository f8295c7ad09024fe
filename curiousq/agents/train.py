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
from curiousq.replay.buffer import rng_state_array, set_rng_state
from curiousq.tabular import reached_goal

CHECKPOINT_VERSION = 1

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

    Returns
    -------
    TrainLog

    Raises
    ------
    NonFiniteError
        A reward, TD loss or Q-value became NaN or infinite; the message
        names the episode and step.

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
    try:
        for episode in bar:
            agent.begin_episode(episode, episodes)
            obs, _ = env.reset(seed=agent.env_seed if episode == 0 else None)
            row = _run_episode(agent, env, obs, episode, max_episode_steps)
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


def _run_episode(
    agent: Any, env: Any, obs: Any, episode: int, max_steps: int | None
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


def save_checkpoint(
    path: str | os.PathLike, agent: Any, env: Any, log: TrainLog | None = None
) -> Path:
    """Write the agent, the environment's random state and the log to one ``.npz`` (atomically).

    Everything is a plain array (strings as 0-d unicode arrays): the file
    loads with ``np.load(path, allow_pickle=False)``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {f"agent.{k}": v for k, v in agent.state_dict().items()}
    arrays["env_rng"] = rng_state_array(_env_rng(env))
    arrays["version"] = np.array(CHECKPOINT_VERSION)
    for k, v in (log or TrainLog()).to_arrays().items():
        arrays[f"log.{k}"] = v
    with atomic_write(path) as f:
        np.savez(f, **arrays)
    return path


def load_checkpoint(path: str | os.PathLike, agent: Any, env: Any) -> TrainLog:
    """Restore a :func:`save_checkpoint` file into ``agent`` and ``env``; return its log."""
    arrays = load_arrays(path)
    if int(arrays.get("version", -1)) != CHECKPOINT_VERSION:
        raise ValueError(f"{path} is not a curiousq checkpoint of version {CHECKPOINT_VERSION}")
    agent.load_state_dict({k[6:]: v for k, v in arrays.items() if k.startswith("agent.")})
    set_rng_state(_env_rng(env), arrays["env_rng"])
    return TrainLog.from_arrays({k[4:]: v for k, v in arrays.items() if k.startswith("log.")})
