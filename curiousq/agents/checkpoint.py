"""Checkpoints: the agent, the environment's random state and the log in one ``.npz``.

:func:`save_checkpoint` writes one file (no pickle, written atomically) with
everything a run needs to go on bit-identically: the agent's
``state_dict()`` (networks, optimisers, replay memory and count bonus, or a
tabular agent's tables), the random states of the agent and of the
environment, the log so far and the run's identity (:func:`run_identity`);
:func:`load_checkpoint` restores it, all or nothing.

Bit-identical resumption rests on two facts: the agent's whole state is in
its ``state_dict()``, and an environment between episodes is determined by
its random generator (``env.np_random``), whose state the checkpoint keeps.
Checkpoints are written between episodes only.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from curiousq.agents.guard import DivergenceError
from curiousq.agents.log import TrainLog
from curiousq.files import atomic_write
from curiousq.nn.io import load_arrays
from curiousq.rng import rng_state_array, set_rng_state

CHECKPOINT_VERSION = 2
"""Version 2 adds the identity of the run (environment, preset, dtype) to the file."""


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
    part, NaN/inf anywhere in the agent's state, negative counts
    (``state_visits``, visit counts, counters), stored replay actions outside
    the environment's actions, or NaN in a log column that never holds one
    (all but the losses and ``q_max`` of episodes without an update).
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
    problem = _out_of_range(state, env) or _bad_log(arrays)
    if problem:
        raise ValueError(f"{path}: {problem}")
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


COUNTS = ("state_visits", "visit_counts", "bonus_counts", "counters")
"""State entries that count things: never negative."""

LOG_MAY_BE_NAN = ("episode.td_loss", "episode.icm_forward", "episode.icm_inverse", "episode.q_max")
"""Log columns that are NaN by definition sometimes (no update in the episode)."""

LOG_COUNTS = ("episode", "length", "collisions", "env_steps", "learn_steps", "steps")


def _out_of_range(state: dict[str, np.ndarray], env: Any) -> str | None:
    """A count below zero, or a stored action that is not one of the environment's; or None."""
    for key, value in state.items():
        name = key.rsplit(".", 1)[-1]
        if name in COUNTS and value.size and value.dtype.kind in "iuf" and (value < 0).any():
            return f"{key} holds negative counts (down to {value.min()})"
        if name == "action" and value.size:
            if value.dtype.kind not in "iu":
                return f"{key} must hold integer actions, got dtype {value.dtype}"
            n = getattr(getattr(env, "action_space", None), "n", None)
            if value.min() < 0 or (n is not None and value.max() >= int(n)):
                return (
                    f"{key} holds actions from {value.min()} to {value.max()}; "
                    f"the environment's are 0 .. {int(n) - 1 if n is not None else '?'}"
                )
    return None


def _bad_log(arrays: dict[str, np.ndarray]) -> str | None:
    """NaN where the log never has one, or a negative count; or None."""
    for key, value in arrays.items():
        if not key.startswith(("log.episode.", "log.eval.")) or value.dtype.kind != "f":
            continue
        column = key[4:]
        if column not in LOG_MAY_BE_NAN and column != "eval.return" and np.isnan(value).any():
            return f"the training log's {column} holds NaN"
        if column.split(".", 1)[1] in LOG_COUNTS and (value < 0).any():
            return f"the training log's {column} holds negative values"
    return None


def _differences(saved: Any, mine: Any, prefix: str = "") -> list[tuple[str, Any, Any]]:
    """``(key, saved, here)`` of the leaves where two identity dicts differ."""
    if isinstance(saved, dict) and isinstance(mine, dict):
        out = []
        for key in sorted(set(saved) | set(mine)):
            out += _differences(saved.get(key), mine.get(key), f"{prefix}{key}.")
        return out
    return [] if saved == mine else [(prefix.rstrip("."), saved, mine)]
