"""GridWorld: the paper's ground robot on a grid map, with Gymnasium's API.

The robot occupies one free cell of a :class:`~curiousq.envs.gridmap.GridMap`
and moves one cell per step (4 or 8 moves, the rules of
:mod:`curiousq.envs.moves`). The episode *terminates* at the goal (and, with
``collision="end"``, on a collision) and is *truncated* after ``max_steps``.
Truncation is never termination. How the world behaves besides the map is one
:class:`~curiousq.envs.settings.WorldSettings`.

Cells are ``(row, col)``, row 0 the northern edge. Angles are compass angles:
from north, clockwise, in ``(-pi, pi]`` (east = +pi/2, west = -pi/2). The
``"paper"`` observation has every entry in ``[-1, 1]``::

    x     = 2 (col + 0.5) / cols - 1      # west edge -1, east edge +1
    y     = 1 - 2 (row + 0.5) / rows      # south edge -1, north edge +1
    angle = theta / pi                    # theta a compass angle

where ``theta`` is the bearing from the robot to the goal (``angle="goal"``,
0 at the goal itself) or the direction of the robot's last attempted move
(``angle="heading"``, 0 = north after ``reset``). The reward is in
:mod:`curiousq.envs.settings`.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from curiousq.envs.gridmap import Cell, GridMap
from curiousq.envs.moves import MOVE_NAMES, MOVES_4, bfs_steps, can_move, move_cost, moves
from curiousq.envs.settings import Rewards, WorldSettings
from curiousq.envs.spaces import Box, Discrete
from curiousq.validate import integer, non_negative_int

CELL_PIXELS = 8  # side of one cell in render()'s image


def compass_angle(d_row: float, d_col: float) -> float:
    """Compass angle (from north, clockwise, in ``(-pi, pi]``) of a ``(d_row, d_col)`` offset.

    Row 0 is north, so "north" is ``d_row < 0``. A zero offset gives 0.

    Examples
    --------
    >>> [round(compass_angle(*m) / math.pi, 2) for m in [(-1, 0), (0, 1), (1, 0), (0, -1)]]
    [0.0, 0.5, 1.0, -0.5]
    """
    return math.atan2(d_col, -d_row)


def preset_max_steps(grid_map: GridMap) -> int:
    """Episode length of :meth:`GridWorld.paper` and :meth:`.improved`: ``4 (rows + cols)``.

    About four times a shortest path (160 steps on 20x20): long enough to
    detour, short enough that random early episodes do not dominate.
    """
    if not isinstance(grid_map, GridMap):
        raise TypeError(f"grid_map must be a GridMap, got {type(grid_map).__name__}")
    rows, cols = grid_map.shape
    return 4 * (rows + cols)


class CellPath(Sequence):
    """A read-only view of the first ``n`` cells of an episode's path.

    ``info["visited"]`` is one of these: it behaves like a tuple of
    ``(row, col)`` cells, costs O(1) to hand out on every step (the env only
    appends to the list during an episode and starts a new list at ``reset``),
    and does not change when the episode goes on.
    """

    def __init__(self, cells: list[Cell], n: int) -> None:
        self._cells = cells
        self._n = n

    def __len__(self) -> int:
        return self._n

    def __getitem__(self, i):  # type: ignore[override]
        if isinstance(i, slice):
            return tuple(self._cells[: self._n][i])
        if not -self._n <= i < self._n:
            raise IndexError("CellPath index out of range")
        return self._cells[i % self._n]

    def __iter__(self) -> Iterator[Cell]:
        return iter(self._cells[: self._n])

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Sequence) and not isinstance(other, str):
            return len(other) == self._n and all(
                tuple(a) == tuple(b) for a, b in zip(self, other, strict=False)
            )
        return NotImplemented

    def __repr__(self) -> str:
        return f"CellPath({list(self)})"


class GridWorld:
    """The grid world of the paper's experiments, with Gymnasium's API.

    The settings, with ``max_steps`` filled in, are ``env.settings``; each
    field is also an attribute (``env.connectivity``, ``env.rewards``, ...).
    They are fixed when the world is made (``env.settings`` is frozen; make a
    new GridWorld to change them): the world remembers how each move it took
    on the static map ended instead of working it out again.
    :meth:`paper` and :meth:`improved` build the two named set-ups.

    Parameters
    ----------
    grid_map : GridMap
        Static obstacles, start, goal and the start cells of moving obstacles.
    settings : WorldSettings, optional
        Everything else (default ``WorldSettings()``).
    **changes
        Fields of :class:`~curiousq.envs.settings.WorldSettings` to change,
        e.g. ``GridWorld(m, sensing="flags", slip=0.1)``.

    Examples
    --------
    >>> m = GridMap.from_text("S..\\n.#.\\n..G\\n")
    >>> env = GridWorld(m, observation="index")
    >>> obs, info = env.reset(seed=0)
    >>> int(obs), info["cell"]
    (0, (0, 0))
    >>> obs, r, terminated, truncated, info = env.step(1)  # east
    >>> info["cell"], r, terminated
    ((0, 1), 0.0, False)
    >>> env.transition((1, 2), 2)  # south from (1, 2) reaches the goal
    ((2, 2), 500.0, True, False)
    >>> GridWorld.improved(m).observation_space.shape  # (x, y, angle) + 4 blocked flags
    (7,)
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self, grid_map: GridMap, settings: WorldSettings | None = None, **changes: Any
    ) -> None:
        if not isinstance(grid_map, GridMap):
            raise TypeError(f"grid_map must be a GridMap, got {type(grid_map).__name__}")
        if settings is None:
            settings = WorldSettings()
        elif not isinstance(settings, WorldSettings):
            raise TypeError(f"settings must be a WorldSettings, got {type(settings).__name__}")
        settings = settings.replace(**changes)
        rows, cols = grid_map.shape
        if settings.max_steps is None:
            settings = settings.replace(max_steps=4 * rows * cols)
        self.settings: WorldSettings = settings
        self.grid_map = grid_map
        self.connectivity: int = settings.connectivity
        self.observation: str = settings.observation
        self.angle: str = settings.angle
        self.sensing: str | None = settings.sensing
        self.window_radius: int = settings.window_radius
        self.rewards: Rewards = settings.rewards
        self.collision: str = settings.collision
        self.max_steps: int = settings.max_steps  # type: ignore[assignment]
        self.random_start: float = settings.random_start
        self.move_every: int = settings.move_every
        self.slip: float = settings.slip
        self.render_mode: str | None = settings.render_mode
        self.dtype: np.dtype = settings.dtype
        self._moves = moves(self.connectivity)
        self._headings = [compass_angle(*move) for move in self._moves]  # of each action

        # Moves to the goal from every cell (-1: the goal is unreachable).
        self._goal_steps = bfs_steps(grid_map.obstacles, grid_map.goal, self.connectivity)
        reachable = self._goal_steps >= 0
        if self.rewards.shaping != 0.0 and not reachable[grid_map.start]:
            raise ValueError("shaping needs a map on which the goal is reachable from the start")
        self._start_cells = [
            (int(r), int(c)) for r, c in np.argwhere(reachable) if (r, c) != grid_map.goal
        ]
        self._fixed_moving, self._n_random_moving = self._place_moving(settings.moving_obstacles)
        fixed = set(self._fixed_moving)  # the random starts: not on a fixed moving obstacle
        self._random_starts = [cell for cell in self._start_cells if cell not in fixed]

        self.action_space = Discrete(len(self._moves))
        self.observation_space = self._make_observation_space()
        self._cols = cols
        # the "index" observation of every cell, made once (a numpy.int64 never changes)
        self._indices = (
            [np.int64(i) for i in range(rows * cols)] if self.observation == "index" else []
        )
        self._rng: np.random.Generator | None = None
        self._cell: Cell | None = None
        self._heading = 0.0
        self._steps = 0
        self._done = False
        self._applied, self._slipped = 0, False  # the last step's action and slip, for info
        # (next cell, reward, terminated, collided) of the moves taken so far on the static map
        self._static_moves: dict[tuple[Cell, int], tuple[Cell, float, bool, bool]] = {}
        # the observation of each cell reached so far, where it depends on the cell alone
        # (the angle to the goal or coordinates, blocked flags or window on the static map)
        self._static_observations: dict[Cell, np.ndarray] = {}
        self._cell_only = self.observation == "coords" or self.angle == "goal"
        self._path: list[Cell] = []
        self._moving: list[Cell] = []
        self._occupied = grid_map.obstacles.copy()  # static + moving obstacles

    @classmethod
    def paper(cls, grid_map: GridMap, **changes: Any) -> GridWorld:
        """The paper's environment on ``grid_map`` (:meth:`WorldSettings.paper`).

        Episodes are truncated after ``4 (rows + cols)`` steps, as in the
        agents' presets; ``changes`` change any field.
        """
        return cls(grid_map, WorldSettings.paper(max_steps=preset_max_steps(grid_map)), **changes)

    @classmethod
    def improved(cls, grid_map: GridMap, **changes: Any) -> GridWorld:
        """The ``improved`` preset's environment on ``grid_map`` (:meth:`WorldSettings.improved`).

        Episodes are truncated after ``4 (rows + cols)`` steps; ``changes``
        change any field.
        """
        return cls(
            grid_map, WorldSettings.improved(max_steps=preset_max_steps(grid_map)), **changes
        )

    # -- set-up helpers -----------------------------------------------------
    def _place_moving(self, spec: int | tuple[Cell, ...] | None) -> tuple[tuple[Cell, ...], int]:
        """Split ``moving_obstacles`` into fixed start cells and a count of random ones."""
        m = self.grid_map
        if spec is None:
            return m.moving, 0
        if isinstance(spec, int):
            room = len(m.free_cells()) - 2
            if spec > room:
                raise ValueError(f"moving_obstacles must be between 0 and {room}, got {spec}")
            fixed = m.moving[:spec]
            return fixed, spec - len(fixed)
        # GridMap checks the cells (on the map, free, not start/goal, distinct).
        return GridMap(m.obstacles, m.start, m.goal, spec).moving, 0

    def _make_observation_space(self) -> Box | Discrete:
        rows, cols = self.grid_map.shape
        if self.observation == "index":
            return Discrete(rows * cols)
        if self.observation == "paper":
            low, high = [-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]
        else:
            low, high = [0.0, 0.0], [rows - 1.0, cols - 1.0]
        n_extra = 0
        if self.sensing == "flags":
            n_extra = len(self._moves)
        elif self.sensing == "window":
            n_extra = (2 * self.window_radius + 1) ** 2
        low += [0.0] * n_extra
        high += [1.0] * n_extra
        return Box(np.array(low), np.array(high), (len(low),), self.dtype)

    # -- small public helpers ----------------------------------------------
    @property
    def n_cells(self) -> int:
        """``rows * cols`` (obstacle cells included), the size of the index space."""
        return self.grid_map.obstacles.size

    @property
    def n_actions(self) -> int:
        """4 or 8."""
        return len(self._moves)

    @property
    def cell(self) -> Cell:
        """The robot's current ``(row, col)``."""
        if self._cell is None:
            raise RuntimeError("call reset() first")
        return self._cell

    @property
    def moving(self) -> tuple[Cell, ...]:
        """Current cells of the moving obstacles."""
        return tuple(self._moving)

    @property
    def steps(self) -> int:
        """Steps taken in the current episode."""
        return self._steps

    @property
    def feature_names(self) -> list[str]:
        """Names of the entries of a vector observation (``["index"]`` for ``"index"``)."""
        if self.observation == "index":
            return ["index"]
        names = ["x", "y", "angle"] if self.observation == "paper" else ["row", "col"]
        if self.sensing == "flags":
            names += [f"blocked_{n}" for n in MOVE_NAMES[: self.n_actions]]
        elif self.sensing == "window":
            rad = self.window_radius
            names += [
                f"occ[{dr:+d},{dc:+d}]"
                for dr in range(-rad, rad + 1)
                for dc in range(-rad, rad + 1)
            ]
        return names

    @property
    def np_random(self) -> np.random.Generator:
        """The environment's generator (made unseeded on first use, as in Gymnasium)."""
        if self._rng is None:
            self._rng = np.random.default_rng()
        return self._rng

    @np_random.setter
    def np_random(self, rng: np.random.Generator) -> None:
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"np_random must be a numpy.random.Generator, got {type(rng).__name__}")
        self._rng = rng

    def _action(self, action: object) -> int:
        if type(action) is int and 0 <= action < len(self._moves):  # the usual case
            return action
        if isinstance(action, np.ndarray) and action.shape == ():
            action = action[()]
        return integer(action, "action", minimum=0, maximum=len(self._moves) - 1)

    def cell_index(self, cell: Sequence[int]) -> int:
        """Index ``row * cols + col`` of a cell (the ``"index"`` observation)."""
        r, c = self.grid_map.as_cell(cell)
        return r * self.grid_map.shape[1] + c

    def index_cell(self, index: int) -> Cell:
        """The cell of an index: the inverse of :meth:`cell_index`."""
        index = integer(index, "index", minimum=0, maximum=self.n_cells - 1)
        return divmod(index, self.grid_map.shape[1])

    def goal_distance(self, cell: Sequence[int]) -> int:
        """Moves from ``cell`` to the goal on the static map (-1 if unreachable)."""
        return int(self._goal_steps[self.grid_map.as_cell(cell)])

    # -- the model ------------------------------------------------------------
    def _potential(self, cell: Cell) -> float:
        return -float(self._goal_steps[cell])

    def transition(
        self, cell: Sequence[int], action: int, *, obstacles: np.ndarray | None = None
    ) -> tuple[Cell, float, bool, bool]:
        """One deterministic step: ``(next_cell, reward, terminated, collided)``.

        The model of the static map (no slip, no moving obstacles), used by
        value iteration and by :meth:`step` itself, which passes the current
        ``obstacles`` grid including the moving obstacles.

        Parameters
        ----------
        cell : (row, col)
            A free cell.
        action : int in [0, n_actions)
        obstacles : bool array of the map's shape, optional
            Occupancy to move on; default the static map.
        """
        cell = self.grid_map.as_cell(cell)
        if self.grid_map.obstacles[cell]:
            raise ValueError(f"cell {cell} is a static obstacle")
        grid = self.grid_map.obstacles if obstacles is None else obstacles
        return self._transition(cell, self._action(action), grid)

    def _transition(self, cell: Cell, a: int, grid: np.ndarray) -> tuple[Cell, float, bool, bool]:
        move = self._moves[a]
        collided = not can_move(grid, cell, move)
        nxt = cell if collided else (cell[0] + move[0], cell[1] + move[1])
        reached = nxt == self.grid_map.goal
        terminated = reached or (collided and self.collision == "end")
        rw = self.rewards
        reward = rw.step * move_cost(move)
        if reached:
            reward += rw.goal
        if collided:
            reward += rw.collision
        if rw.shaping != 0.0:
            phi_next = 0.0 if terminated else self._potential(nxt)
            reward += rw.shaping * (rw.shaping_gamma * phi_next - self._potential(cell))
        return nxt, float(reward), terminated, collided

    # -- observations ---------------------------------------------------------
    def observe(self, cell: Sequence[int], heading: float | None = None) -> np.ndarray:
        """The observation the env would return with the robot at ``cell``.

        Uses the current moving obstacles (for the sensing part) and the
        current heading unless ``heading`` (radians, compass) is given.
        Always a new array.
        """
        return self._observe(self.grid_map.as_cell(cell), heading)

    def _observe(self, cell: Cell, heading: float | None = None) -> np.ndarray:
        r, c = cell
        if self.observation == "index":
            return self._indices[r * self._cols + c]  # type: ignore[return-value]
        if self._cell_only and not self._moving:  # the same cell, the same observation
            obs = self._static_observations.get(cell)
            if obs is None:
                obs = self._static_observations[cell] = self._make_observation(cell, heading)
            return obs.copy()  # a new array each time: the caller may write into it
        return self._make_observation(cell, heading)

    def _make_observation(self, cell: Cell, heading: float | None) -> np.ndarray:
        r, c = cell
        rows, cols = self.grid_map.shape
        if self.observation == "paper":
            if self.angle == "goal":
                gr, gc = self.grid_map.goal
                theta = compass_angle(gr - r, gc - c)
            else:
                theta = self._heading if heading is None else float(heading)
            parts = [2.0 * (c + 0.5) / cols - 1.0, 1.0 - 2.0 * (r + 0.5) / rows, theta / math.pi]
        else:
            parts = [float(r), float(c)]
        obs = np.array(parts, dtype=self.dtype)
        if self.sensing == "flags":
            blocked = [not can_move(self._occupied, (r, c), m) for m in self._moves]
            obs = np.concatenate([obs, np.array(blocked, dtype=self.dtype)])
        elif self.sensing == "window":
            obs = np.concatenate([obs, self._window((r, c)).ravel().astype(self.dtype)])
        return obs

    def _window(self, cell: Cell) -> np.ndarray:
        rad = self.window_radius
        rows, cols = self.grid_map.shape
        win = np.ones((2 * rad + 1, 2 * rad + 1), dtype=bool)  # off the map = obstacle
        r0, c0 = cell[0] - rad, cell[1] - rad
        rs, re = max(r0, 0), min(cell[0] + rad + 1, rows)
        cs, ce = max(c0, 0), min(cell[1] + rad + 1, cols)
        win[rs - r0 : re - r0, cs - c0 : ce - c0] = self._occupied[rs:re, cs:ce]
        return win

    # -- episode ----------------------------------------------------------------
    def _info(self) -> dict[str, Any]:
        return {
            "cell": self._cell,
            "collided": False,
            "visited": CellPath(self._path, len(self._path)),
            "moving": tuple(self._moving),
            "steps": self._steps,
        }

    def reset(
        self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode: ``(observation, info)``.

        Parameters
        ----------
        seed : int or None
            Restart the environment's generator from this seed.
        options : dict, optional
            ``{"start": (row, col)}`` forces the start cell;
            ``{"random_start": True}`` forces a random start and ``False``
            the map's start (otherwise ``random_start`` decides).
        """
        if seed is not None:
            self._rng = np.random.default_rng(non_negative_int(seed, "seed"))
        rng = self.np_random
        options = {} if options is None else options
        if not isinstance(options, Mapping):
            raise TypeError(f"options must be a dict or None, got {type(options).__name__}")
        unknown = set(options) - {"start", "random_start"}
        if unknown:
            raise ValueError(
                f"unknown reset options {sorted(unknown)}; known: 'start', 'random_start'"
            )
        fixed = set(self._fixed_moving)
        if "start" in options:
            start = self.grid_map.as_cell(options["start"], "options['start']")
            if self.grid_map.obstacles[start] or start == self.grid_map.goal or start in fixed:
                raise ValueError(
                    f"options['start'] {start} must be a free cell, not the goal "
                    "or a moving obstacle"
                )
            if self.rewards.shaping != 0.0 and self._goal_steps[start] < 0:
                raise ValueError(f"options['start'] {start}: the goal is unreachable from it")
        else:
            forced = options.get("random_start")
            if forced is not None and not isinstance(forced, bool | np.bool_):
                raise TypeError(f"options['random_start'] must be a bool, got {forced!r}")
            if forced is not None:
                use_random = bool(forced)
            else:  # draw only when random starts are on, so seeds stay comparable
                use_random = self.random_start > 0.0 and rng.random() < self.random_start
            if use_random:
                candidates = self._random_starts
                if not candidates:
                    raise ValueError("no free cell from which the goal is reachable")
                start = candidates[int(rng.integers(len(candidates)))]
            else:
                start = self.grid_map.start
        self._moving = list(self._fixed_moving)
        if self._n_random_moving:
            taken = fixed | {start, self.grid_map.goal}
            free = [cell for cell in self.grid_map.free_cells() if cell not in taken]
            picks = rng.choice(len(free), size=self._n_random_moving, replace=False)
            self._moving += [free[int(i)] for i in picks]
        self._occupied = self.grid_map.obstacles.copy()
        for cell in self._moving:
            self._occupied[cell] = True
        self._cell = start
        self._heading = 0.0
        self._steps = 0
        self._done = False
        self._path = [start]
        return self._observe(start), self._info()

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Take one action: ``(observation, reward, terminated, truncated, info)``.

        ``info`` holds ``"cell"``, ``"collided"``, ``"visited"`` (the cells
        so far, start first, a :class:`CellPath`), ``"moving"`` (cells of the
        moving obstacles after this step), ``"action"`` (the action actually
        applied), ``"slipped"`` and ``"steps"``.
        """
        obs, reward, terminated, truncated, collided = self.step_no_info(action)
        info = {
            "cell": self._cell,
            "collided": collided,
            "visited": CellPath(self._path, len(self._path)),
            "moving": tuple(self._moving),
            "steps": self._steps,
            "action": self._applied,
            "slipped": self._slipped,
        }
        return obs, reward, terminated, truncated, info

    def step_no_info(self, action: int) -> tuple[np.ndarray, float, bool, bool, bool]:
        """:meth:`step` without the ``info`` dict: ``(observation, reward, terminated,
        truncated, collided)``.

        The same move, the same random draws, the same observation; for a
        training loop that needs nothing else of ``info`` (the cell is
        :attr:`cell`). :func:`curiousq.agents.train` uses it on a GridWorld
        whose ``step`` is this class's own.
        """
        if self._cell is None:
            raise RuntimeError("call reset() before step()")
        if self._done:
            raise RuntimeError("the episode has ended; call reset()")
        a = self._action(action)
        self._slipped = False
        if self.slip > 0.0 and self.np_random.random() < self.slip:
            self._slipped = True
            a = int(self.np_random.integers(self.n_actions))
        self._applied = a
        if self._moving:  # the occupancy changes as the obstacles move
            outcome = self._transition(self._cell, a, self._occupied)
        else:  # on the static map a move from a cell always ends the same way
            outcome = self._static_moves.get((self._cell, a))
            if outcome is None:
                outcome = self._transition(self._cell, a, self._occupied)
                self._static_moves[self._cell, a] = outcome
        nxt, reward, terminated, collided = outcome
        self._heading = self._headings[a]
        self._cell = nxt
        self._steps += 1
        self._path.append(nxt)
        if self._moving and not terminated and self._steps % self.move_every == 0:
            self._move_obstacles(self.np_random)
        truncated = not terminated and self._steps >= self.max_steps
        self._done = terminated or truncated
        return self._observe(nxt), reward, terminated, truncated, collided

    def _move_obstacles(self, rng: np.random.Generator) -> None:
        """Each moving obstacle in turn makes one random legal N/E/S/W move."""
        rows, cols = self.grid_map.shape
        for i, (r, c) in enumerate(self._moving):
            legal = []
            for dr, dc in MOVES_4:
                cell = (r + dr, c + dc)
                if (
                    0 <= cell[0] < rows
                    and 0 <= cell[1] < cols
                    and not self._occupied[cell]  # static obstacles and the others
                    and cell != self._cell
                    and cell != self.grid_map.goal
                ):
                    legal.append(cell)
            if legal:
                new = legal[int(rng.integers(len(legal)))]
                self._occupied[r, c] = False
                self._occupied[new] = True
                self._moving[i] = new

    # -- picture --------------------------------------------------------------
    def render(self) -> np.ndarray | None:
        """With ``render_mode="rgb_array"``: an ``(rows * 8, cols * 8, 3)`` uint8 image.

        White free, black obstacle, light blue visited, green start, red goal,
        grey moving obstacles, blue robot; north up. ``None`` when
        ``render_mode`` is ``None`` (as in Gymnasium).
        """
        if self.render_mode is None:
            return None
        m = self.grid_map
        img = np.full((*m.shape, 3), 255, dtype=np.uint8)
        img[m.obstacles] = (0, 0, 0)
        for cell in self._path:
            img[cell] = (180, 210, 255)
        img[m.start] = (40, 170, 60)
        img[m.goal] = (220, 40, 40)
        for cell in self._moving:
            img[cell] = (140, 140, 140)
        if self._cell is not None:
            img[self._cell] = (30, 60, 230)
        return np.repeat(np.repeat(img, CELL_PIXELS, axis=0), CELL_PIXELS, axis=1)

    def close(self) -> None:
        """Nothing to release; present for Gymnasium compatibility."""

    def __repr__(self) -> str:
        return (
            f"GridWorld({self.grid_map.name or 'map'} {self.grid_map.shape}, "
            f"connectivity={self.connectivity}, observation={self.observation!r}, "
            f"sensing={self.sensing!r}, collision={self.collision!r})"
        )
