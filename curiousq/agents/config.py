"""AgentConfig: every setting of the deep agents in one checked, frozen dataclass.

The defaults are the paper's Table 1 and its exploration schedule (Section
4.2); each component of the improved agent is a switch, so that every variant
(DQN, Double DQN, dueling, prioritized replay, curiosity, count bonus) is one
field away. :mod:`curiousq.agents.presets` names the useful combinations.

==========================  ==============  ===========================
Table 1                     value           field
==========================  ==============  ===========================
epsilon                     0.9 (greedy)    ``epsilon = 0.1`` (random)
beta (forward-loss share)   0.8             ``beta``
alpha (learning rate)       0.0001          ``lr``
gamma                       0.9             ``gamma``
i_scale, e_scale            0.6, 0.4        ``i_scale``, ``e_scale``
TOTAL                       15,000          ``episodes``
MEMORY_CAPACITY             2,000           ``memory``
TARGET_REPLACE_ITER         200             ``target_replace_iter``
BATCH_SIZE                  64              ``batch_size``
network 3 x 64 x 32 x 4     (64, 32)        ``hidden``
==========================  ==============  ===========================

``epsilon`` is used with ``schedule="constant"``; the default
``schedule="paper"`` is 0.7, then 0.3 once ``episode / episodes > 0.4``, then
0.05 once it is ``> 0.8``. The values the paper does not give (``eta``, the
PER exponents, ``learning_starts``, ...) are our choices, explained in the
agents guide (``docs/guide/agents.md``).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from curiousq.explore import ConstantSchedule, LinearSchedule, Schedule, paper_schedule
from curiousq.validate import finite_number, integer, is_int, one_of

SCHEDULES = ("paper", "constant", "linear")
DUELING = (None, "max", "mean")
COUNT_BONUS = (None, "inverse", "sqrt")
DTYPES = ("float64", "float32")


@dataclass(frozen=True)
class AgentConfig:
    """Settings of :class:`curiousq.agents.Agent`; validated on construction.

    Every field is checked when the object is made: a wrong type raises
    ``TypeError``, a value out of range ``ValueError``, both naming the field.
    Make a changed copy with :meth:`replace`.

    Parameters
    ----------
    gamma : float in [0, 1], default 0.9
        Discount factor (Table 1).
    lr : float > 0, default 1e-4
        Adam's learning rate of the Q network (Table 1's alpha). For the
        tabular ``double_q`` preset it is the tabular step size alpha.
    batch_size : int >= 1, default 64
    memory : int >= 1, default 2000
        Replay capacity (Table 1's MEMORY_CAPACITY).
    target_replace_iter : int >= 1, default 200
        Copy the online network into the target network every this many
        *learning steps* (updates), not environment steps.
    hidden : tuple of int, default (64, 32)
        Hidden widths of the Q network (Section 4.1).
    episodes : int >= 1, default 15000
        Training episodes (Table 1's TOTAL); :func:`~curiousq.agents.train`
        uses it when not told otherwise, and the exploration schedule
        measures progress as ``episode / episodes``.
    schedule : {"paper", "constant", "linear"}, default "paper"
        Exploration: the paper's 0.7 / 0.3 / 0.05 steps; ``epsilon`` throughout;
        or linear from ``epsilon_start`` to ``epsilon`` over the first
        ``epsilon_fraction`` of the episodes.
    epsilon : float in [0, 1], default 0.1
        Probability of a random action (Table 1's greedy probability 0.9).
    epsilon_start : float in [0, 1], default 1.0
        Start of the ``"linear"`` schedule.
    epsilon_fraction : float in (0, 1], default 0.5
        Share of the episodes over which the ``"linear"`` schedule decays.
    double : bool, default True
        Double DQN target (eq. 3-4): the online network selects the next
        action, the target network evaluates it. False: the DQN target
        ``r + gamma max_a Q_target(s', a)`` (eq. 24).
    dueling : {None, "max", "mean"}, default "max"
        Dueling head with the paper's max aggregation (eq. 11), Wang et al.'s
        mean, or a plain MLP head (None).
    prioritized : bool, default True
        Proportional prioritized replay (Schaul et al. 2016).
    per_alpha, per_beta, per_beta_steps, per_eps
        Priority exponent, initial importance-sampling exponent, learning
        steps over which it is annealed to 1, and the priority offset.
    icm : bool, default True
        Intrinsic curiosity module (eq. 19-26) adding its reward to ``r_i``.
    eta : float >= 0, default 0.001
        Weight of the curiosity reward (eq. 23); our choice (the agents guide).
    beta : float in [0, 1], default 0.8
        Share of the forward loss in the ICM loss (Table 1).
    icm_hidden : int, default 64
        Hidden width of the forward and inverse models (the paper's 64).
    icm_encoder : tuple of int or None, default None
        ``None``: identity feature map (the paper); widths of a learned encoder otherwise.
    icm_train_encoder_with_forward : bool, default False
    icm_lr : float or None, default None
        Learning rate of the ICM's Adam; ``None`` uses ``lr``.
    count_bonus : {None, "inverse", "sqrt"}, default None
        Count-based intrinsic reward added to ``r_i``: ``1 / N(s')`` (eq. 18)
        or ``1 / sqrt(N(s'))`` (the paper's pseudo-code). States are counted
        by their exact observation, so it suits discrete-valued observations
        (the grid world); on continuous ones every state is new.
    e_scale, i_scale : float >= 0, default 0.4 and 0.6
        Reward mix of eq. 20: ``R = e_scale r_e + i_scale r_i``.
    learning_starts : int >= 1, default 64
        Environment steps stored before the first update (at least one batch).
    train_every : int >= 1, default 1
        One update every this many environment steps.
    huber : float > 0 or None, default None
        Huber threshold of the TD loss; None is the squared error of eq. 24.
    grad_clip : float > 0 or None, default None
        Clip the Q gradient's global norm to this.
    dtype : {"float64", "float32"}, default "float64"
    seed : int or None, default 0
        Seeds everything the agent draws: initial weights, replay sampling,
        actions, and the environment's first reset in ``train``.

    Examples
    --------
    >>> cfg = AgentConfig()
    >>> cfg.gamma, cfg.memory, cfg.epsilon_at(0, 100), cfg.epsilon_at(90, 100)
    (0.9, 2000, 0.7, 0.05)
    >>> cfg.replace(double=False).double
    False
    >>> AgentConfig(gamma=1.5)
    Traceback (most recent call last):
    ...
    ValueError: AgentConfig.gamma must be in [0, 1], got 1.5
    """

    # --- learning (Table 1) ----------------------------------------------------
    gamma: float = 0.9
    lr: float = 1e-4
    batch_size: int = 64
    memory: int = 2000
    target_replace_iter: int = 200
    hidden: tuple[int, ...] = (64, 32)
    episodes: int = 15_000
    # --- exploration (Section 4.2) -----------------------------------------------
    schedule: str = "paper"
    epsilon: float = 0.1
    epsilon_start: float = 1.0
    epsilon_fraction: float = 0.5
    # --- components -------------------------------------------------------------
    double: bool = True
    dueling: str | None = "max"
    prioritized: bool = True
    per_alpha: float = 0.6
    per_beta: float = 0.4
    per_beta_steps: int = 100_000
    per_eps: float = 1e-6
    icm: bool = True
    eta: float = 0.001
    beta: float = 0.8
    icm_hidden: int = 64
    icm_encoder: tuple[int, ...] | None = None
    icm_train_encoder_with_forward: bool = False
    icm_lr: float | None = None
    count_bonus: str | None = None
    e_scale: float = 0.4
    i_scale: float = 0.6
    # --- practicalities ------------------------------------------------------------
    learning_starts: int = 64
    train_every: int = 1
    huber: float | None = None
    grad_clip: float | None = None
    dtype: str = "float64"
    seed: int | None = 0

    def __post_init__(self) -> None:
        def number(name: str, low: float, high: float | None = None, open_low=False) -> None:
            value = getattr(self, name)
            value = finite_number(
                value, f"AgentConfig.{name}", low=low, high=high, low_open=open_low
            )
            object.__setattr__(self, name, value)

        def whole(name: str, minimum: int) -> None:
            value = integer(getattr(self, name), f"AgentConfig.{name}", minimum=minimum)
            object.__setattr__(self, name, value)

        for name in ("gamma", "epsilon", "epsilon_start", "per_alpha", "per_beta", "beta"):
            number(name, 0, 1)
        number("epsilon_fraction", 0, 1, open_low=True)
        for name in ("lr", "per_eps"):
            number(name, 0, open_low=True)
        for name in ("eta", "e_scale", "i_scale"):
            number(name, 0)
        for name in ("huber", "grad_clip", "icm_lr"):
            if getattr(self, name) is not None:
                number(name, 0, open_low=True)
        for name in ("batch_size", "memory", "target_replace_iter", "episodes", "per_beta_steps"):
            whole(name, 1)
        for name in ("learning_starts", "train_every", "icm_hidden"):
            whole(name, 1)
        if self.seed is not None:
            whole("seed", 0)
        object.__setattr__(self, "hidden", _widths(self.hidden, "hidden", allow_empty=True))
        if self.icm_encoder is not None:
            object.__setattr__(self, "icm_encoder", _widths(self.icm_encoder, "icm_encoder"))
        for name, choices in (
            ("schedule", SCHEDULES),
            ("dueling", DUELING),
            ("count_bonus", COUNT_BONUS),
            ("dtype", DTYPES),
        ):
            one_of(getattr(self, name), f"AgentConfig.{name}", choices)
        for name in ("double", "prioritized", "icm", "icm_train_encoder_with_forward"):
            if not isinstance(getattr(self, name), bool):
                raise TypeError(f"AgentConfig.{name} must be a bool, got {getattr(self, name)!r}")
        if self.learning_starts < self.batch_size:
            raise ValueError(
                f"AgentConfig.learning_starts ({self.learning_starts}) must be >= batch_size "
                f"({self.batch_size}): the first update needs a full batch"
            )

    # ------------------------------------------------------------------ helpers
    def replace(self, **changes: Any) -> AgentConfig:
        """A copy with some fields changed (validated again); unknown names raise TypeError."""
        unknown = set(changes) - set(field_names())
        if unknown:
            raise TypeError(
                f"AgentConfig has no field(s) {sorted(unknown)}; fields: {', '.join(field_names())}"
            )
        return dataclasses.replace(self, **changes)

    def epsilon_schedule(self) -> Schedule:
        """The schedule ``(episode, episodes) -> epsilon`` (from :mod:`curiousq.explore`)."""
        if self.schedule == "paper":
            return paper_schedule()
        if self.schedule == "constant":
            return ConstantSchedule(self.epsilon)
        return LinearSchedule(self.epsilon_start, self.epsilon, self.epsilon_fraction)

    def epsilon_at(self, episode: int, episodes: int | None = None) -> float:
        """Probability of a random action in ``episode`` (0-based) of ``episodes``.

        ``episodes`` defaults to ``self.episodes``.
        """
        return float(
            self.epsilon_schedule()(episode, self.episodes if episodes is None else episodes)
        )

    @property
    def dtype_np(self) -> np.dtype:
        """``dtype`` as a numpy dtype."""
        return np.dtype(self.dtype)

    @property
    def intrinsic(self) -> bool:
        """Whether any intrinsic reward (curiosity or count bonus) is on."""
        return self.icm or self.count_bonus is not None

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able values (tuples become lists)."""
        return {
            f.name: (list(v) if isinstance(v := getattr(self, f.name), tuple) else v)
            for f in dataclasses.fields(self)
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True)

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> AgentConfig:
        """Inverse of :meth:`to_dict` (lists become tuples); unknown keys raise TypeError."""
        unknown = set(values) - set(field_names())
        if unknown:
            raise TypeError(f"AgentConfig has no field(s) {sorted(unknown)}")
        fixed = {k: (tuple(v) if isinstance(v, list) else v) for k, v in values.items()}
        return cls(**fixed)


def field_names() -> list[str]:
    """Names of the fields of :class:`AgentConfig`, in order."""
    return [f.name for f in dataclasses.fields(AgentConfig)]


# ---------------------------------------------------------------- validation
def _widths(value: object, name: str, allow_empty: bool = False) -> tuple[int, ...]:
    """Layer widths: a tuple (or list) of ints >= 1."""
    if isinstance(value, str) or not isinstance(value, tuple | list):
        raise TypeError(f"AgentConfig.{name} must be a tuple of ints, got {value!r}")
    if not value and not allow_empty:
        raise ValueError(f"AgentConfig.{name} must list at least one width")
    if not all(is_int(w) and w >= 1 for w in value):
        raise ValueError(f"AgentConfig.{name} must hold positive ints, got {value!r}")
    return tuple(int(w) for w in value)
