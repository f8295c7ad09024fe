"""The training log: one row per episode and one per greedy evaluation.

:class:`TrainLog` is what :func:`~curiousq.agents.train` returns and what a
checkpoint stores: the columns :data:`EPISODE_KEYS` (one entry per episode)
and :data:`EVAL_KEYS` (one entry per greedy evaluation), and the greedy cells
of every evaluation.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

EPISODE_KEYS = (
    "episode",  # 0-based index of the episode
    "return",  # sum of R = e_scale r_e + i_scale r_i over the episode (eq. 20)
    "extrinsic",  # sum of the environment's rewards r_e
    "intrinsic",  # sum of r_i: curiosity (ICM at the episode's end) + count bonus at each visit
    "length",  # steps
    "success",  # reached the goal (agents.reached_goal)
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
