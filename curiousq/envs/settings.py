"""The settings of a grid world: rewards and everything else but the map.

A :class:`~curiousq.envs.gridworld.GridWorld` is a :class:`~curiousq.envs.gridmap.GridMap`
plus one frozen :class:`WorldSettings`; every field is checked here, once, when
the settings are made. Three checks need the map and are made by ``GridWorld``:
the default of ``max_steps``, the cells and the number of moving obstacles, and
that the goal is reachable when there is shaping.

Reward of one step from ``s`` with move ``a`` to ``s'`` (:class:`Rewards`)::

    r = step * len(a) + goal * [s' is the goal] + collision * [collided]
        + shaping * (shaping_gamma * Phi(s') - Phi(s))

with ``len(a)`` = 1 or sqrt 2, ``Phi(s)`` = minus the number of moves from
``s`` to the goal on the static map and ``Phi = 0`` at a terminal ``s'``.

Examples
--------
>>> WorldSettings.paper().collision, WorldSettings.improved().sensing
('end', 'flags')
>>> WorldSettings(slip=0.1).replace(connectivity=8).connectivity
8
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from curiousq.envs.gridmap import Cell
from curiousq.validate import (
    check_nbytes,
    finite_number,
    is_int,
    non_negative_int,
    one_of,
    positive_int,
)

OBSERVATIONS = ("paper", "index", "coords")
ANGLES = ("goal", "heading")
SENSING = (None, "flags", "window")
COLLISIONS = ("stay", "end")
RENDER_MODES = (None, "rgb_array")


@dataclass(frozen=True)
class Rewards:
    """Reward of one step (the formula is in the module docstring).

    Parameters
    ----------
    goal : float
        Added when the robot reaches the goal; the paper's +500.
    collision : float
        Added when a move hits an obstacle (static or moving) or the border;
        the paper's -50.
    step : float
        Added on every step, times the move's length (1, or sqrt 2 for a
        diagonal), e.g. ``-1.0`` to make shorter paths pay. Default 0.
    shaping : float
        Weight of the potential-based distance shaping; 0 turns it off.
    shaping_gamma : float in [0, 1]
        The discount inside the shaping term.

    Examples
    --------
    >>> Rewards(step=-1.0).goal
    500.0
    """

    goal: float = 500.0
    collision: float = -50.0
    step: float = 0.0
    shaping: float = 0.0
    shaping_gamma: float = 1.0

    def __post_init__(self) -> None:
        for name in ("goal", "collision", "step", "shaping"):
            object.__setattr__(self, name, finite_number(getattr(self, name), f"Rewards.{name}"))
        gamma = finite_number(self.shaping_gamma, "Rewards.shaping_gamma", low=0, high=1)
        object.__setattr__(self, "shaping_gamma", gamma)


DEFAULT_REWARDS = Rewards()
PAPER_REWARDS = Rewards(goal=500.0, collision=-50.0)
"""The paper's rewards: +500 at the goal, -50 for a collision, no step cost."""
IMPROVED_REWARDS = Rewards(goal=1.0, collision=-0.1, step=-0.01)
"""The ``improved`` preset's rewards: of order 1, with a step cost."""


@dataclass(frozen=True)
class WorldSettings:
    """Everything about a :class:`~curiousq.envs.gridworld.GridWorld` but its map; checked.

    A wrong type raises ``TypeError``, a wrong value ``ValueError``, both
    naming the field. Make a changed copy with :meth:`replace`; the named
    set-ups are :meth:`paper` and :meth:`improved`.

    Parameters
    ----------
    connectivity : {4, 8}
        Actions 0 N, 1 E, 2 S, 3 W (and 4 NE, 5 SE, 6 SW, 7 NW with 8; a
        diagonal may not cut an obstacle's corner).
    observation : {"paper", "index", "coords"}
        ``"paper"``: ``(x, y, angle)`` scaled to ``[-1, 1]``; ``"index"``:
        the cell index ``row * cols + col`` as ``numpy.int64`` (for tabular
        agents); ``"coords"``: ``(row, col)`` as floats.
    angle : {"goal", "heading"}
        The compass angle of the ``"paper"`` observation: the bearing to the
        goal, or the direction of the robot's last (attempted) move.
    sensing : {None, "flags", "window"}
        Appended to a ``"paper"`` or ``"coords"`` observation: ``"flags"``,
        one entry per action, 1 where that move is blocked; ``"window"``, the
        ``(2 R + 1)^2`` occupancy square around the robot, row-major, 1 =
        obstacle or off the map.
    window_radius : int >= 1
        ``R`` of the window.
    rewards : Rewards
    collision : {"stay", "end"}
        On a collision the robot stays where it is and gets
        ``rewards.collision``; ``"stay"`` lets the episode go on, ``"end"``
        terminates it.
    max_steps : int >= 1 or None
        Truncate after this many steps; None: ``4 * rows * cols``.
    random_start : float in [0, 1]
        Probability that ``reset`` starts the robot on a uniformly random
        free cell from which the goal is reachable instead of the map's start.
    moving_obstacles : None, int >= 0 or sequence of (row, col)
        None: one per ``M`` cell of the map. An int ``k``: ``k`` of them, on
        the map's ``M`` cells first and the rest on distinct random free
        cells drawn at each ``reset``. Cells: their start cells.
    move_every : int >= 1
        Every moving obstacle makes one random N/E/S/W move after every
        ``move_every``-th step.
    slip : float in [0, 1]
        Probability that the chosen action is replaced by a uniformly random
        action (possibly the same one).
    render_mode : {None, "rgb_array"}
    dtype : float32 or float64
        Of vector observations; stored as a ``numpy.dtype``.
    """

    connectivity: int = 4
    observation: str = "paper"
    angle: str = "goal"
    sensing: str | None = None
    window_radius: int = 2
    rewards: Rewards = DEFAULT_REWARDS
    collision: str = "stay"
    max_steps: int | None = None
    random_start: float = 0.0
    moving_obstacles: int | tuple[Cell, ...] | None = None
    move_every: int = 1
    slip: float = 0.0
    render_mode: str | None = None
    dtype: Any = np.float64

    def __post_init__(self) -> None:
        def put(name: str, value: object) -> None:
            object.__setattr__(self, name, value)

        if not is_int(self.connectivity) or self.connectivity not in (4, 8):
            raise ValueError(f"connectivity must be 4 or 8, got {self.connectivity!r}")
        put("connectivity", int(self.connectivity))
        for name, choices in (
            ("observation", OBSERVATIONS),
            ("angle", ANGLES),
            ("sensing", SENSING),
            ("collision", COLLISIONS),
            ("render_mode", RENDER_MODES),
        ):
            one_of(getattr(self, name), name, choices)
        if self.observation == "index" and self.sensing is not None:
            # A Discrete cell index cannot carry an appended vector.
            raise ValueError('sensing needs observation "paper" or "coords", not "index"')
        put("window_radius", positive_int(self.window_radius, "window_radius"))
        if self.sensing == "window":  # each observation holds (2 R + 1)^2 floats
            check_nbytes(
                16 * (2 * self.window_radius + 1) ** 2, f"window_radius={self.window_radius}"
            )
        if not isinstance(self.rewards, Rewards):
            raise TypeError(
                f"rewards must be a Rewards instance, got {type(self.rewards).__name__}"
            )
        if self.max_steps is not None:
            put("max_steps", positive_int(self.max_steps, "max_steps"))
        put("random_start", finite_number(self.random_start, "random_start", low=0, high=1))
        put("moving_obstacles", _moving_spec(self.moving_obstacles))
        put("move_every", positive_int(self.move_every, "move_every"))
        put("slip", finite_number(self.slip, "slip", low=0, high=1))
        try:
            dtype = np.dtype(self.dtype)
        except TypeError:
            raise TypeError(f"dtype must be float32 or float64, got {self.dtype!r}") from None
        if dtype not in (np.float32, np.float64):
            raise ValueError(f"dtype must be float32 or float64, got {dtype}")
        put("dtype", dtype)

    @classmethod
    def paper(cls, **changes: Any) -> WorldSettings:
        """The paper's environment: ``(x, y, angle to the goal)``, +500 / -50, the map's start.

        A collision ends the episode (the paper does not say; our reading).
        """
        paper = {
            "observation": "paper",
            "angle": "goal",
            "sensing": None,
            "rewards": PAPER_REWARDS,
            "collision": "end",
            "random_start": 0.0,
        }
        return cls().replace(**{**paper, **changes})

    @classmethod
    def improved(cls, **changes: Any) -> WorldSettings:
        """The ``improved`` preset's environment: :meth:`paper` with four changes.

        Blocked flags appended to the observation, rewards +1 / -0.1 / -0.01 per
        step, half of the episodes from random starts, and a collision leaves
        the robot in place (:data:`curiousq.agents.IMPROVEMENTS` says why).
        """
        improved = {
            "sensing": "flags",
            "rewards": IMPROVED_REWARDS,
            "random_start": 0.5,
            "collision": "stay",
        }
        return cls.paper(**{**improved, **changes})

    def replace(self, **changes: Any) -> WorldSettings:
        """A copy with some fields changed (checked again); an unknown name raises TypeError."""
        unknown = set(changes) - {f.name for f in dataclasses.fields(self)}
        if unknown:
            known = ", ".join(f.name for f in dataclasses.fields(self))
            raise TypeError(f"WorldSettings has no field(s) {sorted(unknown)}; fields: {known}")
        return dataclasses.replace(self, **changes) if changes else self


def _moving_spec(spec: object) -> int | tuple[Cell, ...] | None:
    """``moving_obstacles`` as None, an int >= 0 or a tuple of ``(row, col)`` int pairs."""
    if spec is None:
        return None
    if is_int(spec):
        return non_negative_int(spec, "moving_obstacles")
    message = (
        f"moving_obstacles must be None, an int or a sequence of (row, col) cells, got {spec!r}"
    )
    if isinstance(spec, str) or not isinstance(spec, Sequence | np.ndarray):
        raise TypeError(message)
    cells = []
    for cell in spec:
        if isinstance(cell, str) or not isinstance(cell, Sequence | np.ndarray) or len(cell) != 2:
            raise TypeError(message)
        if not (is_int(cell[0]) and is_int(cell[1])):
            raise TypeError(message)
        cells.append((int(cell[0]), int(cell[1])))
    return tuple(cells)
