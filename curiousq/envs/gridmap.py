"""GridMap: an obstacle grid with a start and a goal, and its text format.

Conventions
-----------
- ``obstacles`` is a 2-D boolean array, ``True`` = obstacle, indexed
  ``[row, col]``. Row 0 is the northern edge; maps are drawn with north up.
- Cells are addressed ``(row, col)`` as tuples of Python ints.
- Continuous coordinates (used by the any-angle planner and the
  metaheuristics) are ``(row, col)`` floats in which cell ``(r, c)`` is the
  unit square ``[r, r + 1] x [c, c + 1]``; its centre is ``(r + 0.5, c + 0.5)``.
  One cell is one metre, as in the paper.
- Moving obstacles are kept apart from the static ``obstacles`` array: the
  map records only where each one starts (``moving``), and the environment
  moves them.

Text format
-----------
One line per row, one character per cell::

    #  obstacle        .  free
    S  start (free)    G  goal (free)
    M  start cell of a moving obstacle (free in the static array)

Exactly one ``S`` and one ``G``. Lines starting with ``;`` are comments and are
kept: ``name: ...`` in a comment names the map. ``to_text(from_text(t)) == t``
for every valid ``t`` that ends with a newline and has no other comments.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from curiousq.validate import is_int

Cell = tuple[int, int]

_CHARS = {"#", ".", "S", "G", "M"}


@dataclass(frozen=True, eq=False)
class GridMap:
    """An obstacle grid with a start and a goal cell.

    Parameters
    ----------
    obstacles : ndarray of bool, shape (rows, cols)
        ``True`` marks an obstacle. Copied and made read-only.
    start, goal : (row, col)
        Free, distinct cells on the map.
    moving : sequence of (row, col), optional
        Start cells of moving obstacles; free in ``obstacles``, distinct from
        start and goal. Stored sorted in row-major order (as the text format
        reads them).
    name : str, optional
        A label, e.g. the shipped map's name.

    Raises
    ------
    TypeError
        ``obstacles`` is not a boolean array, or a cell is not a pair of ints.
    ValueError
        ``obstacles`` is not 2-D or is empty; a cell is off the map, on an
        obstacle, or start equals goal.

    Examples
    --------
    >>> m = GridMap.from_text("S.#\\n..G\\n")
    >>> m.shape, m.start, m.goal
    ((2, 3), (0, 0), (1, 2))
    """

    obstacles: np.ndarray
    start: Cell
    goal: Cell
    moving: tuple[Cell, ...] = field(default=())
    name: str = ""

    def __post_init__(self) -> None:
        grid = self.obstacles
        if not isinstance(grid, np.ndarray):
            raise TypeError(f"obstacles must be a numpy array of bool, got {type(grid).__name__}")
        if grid.dtype != np.bool_:
            raise TypeError(f"obstacles must have dtype bool, got {grid.dtype}")
        if grid.ndim != 2 or grid.size == 0:
            raise ValueError(f"obstacles must be a non-empty 2-D array, got shape {grid.shape}")
        grid = grid.copy()
        grid.flags.writeable = False
        object.__setattr__(self, "obstacles", grid)
        start = self.as_cell(self.start, "start")
        goal = self.as_cell(self.goal, "goal")
        if grid[start]:
            raise ValueError(f"start {start} is on an obstacle")
        if grid[goal]:
            raise ValueError(f"goal {goal} is on an obstacle")
        if start == goal:
            raise ValueError(f"start and goal must differ, both are {start}")
        moving = tuple(self.as_cell(m, f"moving[{i}]") for i, m in enumerate(self.moving))
        if len(set(moving)) != len(moving):
            raise ValueError(f"moving obstacles must start on distinct cells, got {moving}")
        for i, m in enumerate(moving):
            if grid[m]:
                raise ValueError(f"moving[{i}] {m} is on a static obstacle")
            if m in (start, goal):
                raise ValueError(f"moving[{i}] {m} is on the start or the goal")
        # Row-major order, the order in which the text format reads them, so
        # that from_text(to_text(m)) == m.
        moving = tuple(sorted(moving))
        if not isinstance(self.name, str):
            raise TypeError(f"name must be a str, got {type(self.name).__name__}")
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "goal", goal)
        object.__setattr__(self, "moving", moving)

    # -- basic properties -------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)``."""
        return self.obstacles.shape  # type: ignore[return-value]

    @property
    def obstacle_ratio(self) -> float:
        """Share of cells that are static obstacles."""
        return float(self.obstacles.mean())

    def as_cell(self, value: object, name: str = "cell") -> Cell:
        """``value`` as a ``(row, col)`` pair of ints on the map (free or not).

        Raises ``TypeError`` (not a pair of integers) or ``ValueError`` (off
        the map), naming the argument ``name``.
        """
        try:
            r, c = value  # type: ignore[misc]
        except (TypeError, ValueError):
            r = c = None
        if not (is_int(r) and is_int(c)):
            raise TypeError(f"{name} must be a (row, col) pair of integers, got {value!r}")
        cell, shape = (int(r), int(c)), self.obstacles.shape  # type: ignore[arg-type]
        if not (0 <= cell[0] < shape[0] and 0 <= cell[1] < shape[1]):
            raise ValueError(f"{name} {cell} is outside the map of shape {shape}")
        return cell

    def free_cells(self) -> list[Cell]:
        """All free cells of the static map, row by row."""
        return [(int(r), int(c)) for r, c in np.argwhere(~self.obstacles)]

    def is_free(self, cell: Sequence[int]) -> bool:
        """True when ``cell`` is on the map and not a static obstacle."""
        r, c = cell
        return 0 <= r < self.shape[0] and 0 <= c < self.shape[1] and not self.obstacles[r, c]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, GridMap):
            return NotImplemented
        return (
            self.start == other.start
            and self.goal == other.goal
            and self.moving == other.moving
            and self.name == other.name
            and np.array_equal(self.obstacles, other.obstacles)
        )

    def __repr__(self) -> str:
        label = f"{self.name!r}, " if self.name else ""
        return (
            f"GridMap({label}shape={self.shape}, obstacles={self.obstacle_ratio:.1%}, "
            f"start={self.start}, goal={self.goal}, moving={list(self.moving)})"
        )

    def summary(self) -> str:
        """One line: name, size, obstacle share, start, goal (and moving obstacles)."""
        rows, cols = self.shape
        line = (
            f"{self.name or '<unnamed>'}: {rows}x{cols}, obstacles {self.obstacle_ratio:.1%}, "
            f"start {self.start}, goal {self.goal}"
        )
        if self.moving:
            line += f", moving obstacles from {', '.join(map(str, self.moving))}"
        return line

    def with_obstacles(self, extra: Iterable[Sequence[int]]) -> GridMap:
        """A copy with the given cells added as static obstacles (e.g. a moving one, frozen)."""
        grid = self.obstacles.copy()
        for r, c in extra:
            grid[r, c] = True
        moving = tuple(m for m in self.moving if not grid[m])
        return GridMap(grid, self.start, self.goal, moving, self.name)

    # -- text format ------------------------------------------------------
    @classmethod
    def from_text(cls, text: str, name: str | None = None) -> GridMap:
        """Parse the text format (see the module docstring).

        Raises
        ------
        ValueError
            Uneven rows, an unknown character, or a missing or repeated ``S``
            or ``G``; the message gives the line and column (1-based).
        """
        if not isinstance(text, str):
            raise TypeError(f"text must be a str, got {type(text).__name__}")
        rows: list[str] = []
        line_numbers: list[int] = []
        found_name = ""
        for number, line in enumerate(text.splitlines(), start=1):
            if line.startswith(";"):
                comment = line[1:].strip()
                if comment.startswith("name:"):
                    found_name = comment[len("name:") :].strip()
                continue
            if not line.strip():
                raise ValueError(f"line {number}: empty line inside the map")
            rows.append(line)
            line_numbers.append(number)
        if not rows:
            raise ValueError("text holds no map rows")
        width = len(rows[0])
        start = goal = None
        moving: list[Cell] = []
        grid = np.zeros((len(rows), width), dtype=bool)
        for r, (row, number) in enumerate(zip(rows, line_numbers, strict=True)):
            if len(row) != width:
                raise ValueError(
                    f"line {number}: row has {len(row)} cells, expected {width} like the first row"
                )
            for c, ch in enumerate(row):
                if ch not in _CHARS:
                    raise ValueError(
                        f"line {number}, column {c + 1}: unknown character {ch!r} "
                        f"(expected one of '#', '.', 'S', 'G', 'M')"
                    )
                if ch == "#":
                    grid[r, c] = True
                elif ch == "S":
                    if start is not None:
                        raise ValueError(f"line {number}, column {c + 1}: a second start 'S'")
                    start = (r, c)
                elif ch == "G":
                    if goal is not None:
                        raise ValueError(f"line {number}, column {c + 1}: a second goal 'G'")
                    goal = (r, c)
                elif ch == "M":
                    moving.append((r, c))
        if start is None:
            raise ValueError("the map has no start 'S'")
        if goal is None:
            raise ValueError("the map has no goal 'G'")
        return cls(grid, start, goal, tuple(moving), found_name if name is None else name)

    def to_text(self) -> str:
        """The text format, one line per row, ending with a newline.

        A non-empty ``name`` is written as a first comment line ``; name: ...``.
        """
        chars = np.where(self.obstacles, "#", ".").astype("<U1")
        chars[self.start] = "S"
        chars[self.goal] = "G"
        for m in self.moving:
            chars[m] = "M"
        lines = ["".join(row) for row in chars]
        if self.name:
            lines.insert(0, f"; name: {self.name}")
        return "\n".join(lines) + "\n"


def path_length(cells: Iterable[Sequence[float]]) -> float:
    """Euclidean length of a path through the given points.

    Works for cell paths (consecutive cells one move apart: 1 per orthogonal
    move, sqrt 2 per diagonal move) and for continuous polylines alike.

    Parameters
    ----------
    cells : sequence of (row, col), length n
        Fewer than two points give 0.

    Examples
    --------
    >>> path_length([(0, 0), (0, 1), (1, 2)])
    2.414213562373095
    """
    pts = np.asarray(list(cells), dtype=np.float64)
    if pts.size == 0:
        return 0.0
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"cells must be a sequence of (row, col) pairs, got shape {pts.shape}")
    return float(np.sum(np.hypot(*np.diff(pts, axis=0).T)))
