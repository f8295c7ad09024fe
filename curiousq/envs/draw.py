"""Drawing grid maps and paths with matplotlib (imported inside the functions).

Picture conventions
-------------------
- North is up: row 0 is the top row. The axes use the continuous ``(row,
  col)`` coordinates of :mod:`curiousq.envs.gridmap`: a point ``(r, c)`` is
  drawn at ``x = c``, ``y = r`` with the y axis pointing down, so cell
  ``(r, c)`` is the unit square ``[r, r + 1] x [c, c + 1]`` and its centre is
  ``(r + 0.5, c + 0.5)``.
- Obstacles black, free cells white, start a green circle, goal a red star.
- A moving obstacle's start is a grey square; its move (as in the paper's
  figure 16) is a red arrow to the black square it moves to.

Cell paths and continuous paths
-------------------------------
``paths`` maps a label to a sequence of ``(row, col)`` points. By default
each path is read by its number type: **integers** (Python or NumPy ints, or
an integer array) are *cells*, drawn through the cell centres (``+ 0.5``);
**floats** are *continuous* points, drawn exactly as given. Pass
``continuous=True`` or ``False`` to force one reading for all paths (useful
for a float array that holds cells, which would otherwise be drawn half a
cell off).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from curiousq.envs.gridmap import GridMap
from curiousq.envs.moves import MOVES_4
from curiousq.files import atomic_write

START_STYLE = dict(marker="o", color="tab:green", markersize=9, linestyle="none")
GOAL_STYLE = dict(marker="*", color="tab:red", markersize=14, linestyle="none")
MOVING_GREY = "0.6"


def _path_points(label: str, points: object, continuous: bool | None) -> np.ndarray:
    """The points of one path as an ``(n, 2)`` float array in continuous coordinates."""
    arr = np.asarray(points)
    if arr.size == 0:
        return np.zeros((0, 2))
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(
            f"paths[{label!r}] must be a sequence of (row, col) points, got shape {arr.shape}"
        )
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"paths[{label!r}] must hold numbers, got dtype {arr.dtype}")
    is_cells = arr.dtype.kind in "iu" if continuous is None else not continuous
    out = arr.astype(np.float64)
    if not np.all(np.isfinite(out)):
        raise ValueError(f"paths[{label!r}] holds non-finite points")
    return out + 0.5 if is_cells else out


def _moving_items(grid_map: GridMap, moving: object) -> list[tuple[np.ndarray, np.ndarray | None]]:
    """``moving`` as a list of (start cell, end cell or None)."""
    if moving is None:
        return [(np.array(m), None) for m in grid_map.moving]
    items = []
    for i, item in enumerate(moving):  # type: ignore[attr-defined]
        arr = np.asarray(item)
        if arr.shape == (2,) and arr.dtype.kind in "iu":
            items.append((arr, None))
        elif arr.shape == (2, 2) and arr.dtype.kind in "iu":
            start, end = arr
            if int(np.abs(end - start).sum()) != 1:
                raise ValueError(f"moving[{i}]: a move goes to a N/E/S/W neighbour, got {item!r}")
            items.append((start, end))
        else:
            raise ValueError(
                f"moving[{i}] must be a cell (row, col) or a move ((row, col), (row, col)) "
                f"of integers, got {item!r}"
            )
    return items


def draw_map(
    grid_map: GridMap,
    paths: Mapping[str, Sequence[Sequence[float]]] | None = None,
    ax: Any = None,
    moving: Sequence[Any] | None = None,
    title: str | None = None,
    *,
    continuous: bool | None = None,
    styles: Mapping[str, Mapping[str, Any]] | None = None,
    grid_lines: bool = True,
    legend: bool = True,
) -> Any:
    """Draw a map (north up) with its start, goal, moving obstacles and labelled paths.

    Parameters
    ----------
    grid_map : GridMap
    paths : dict label -> sequence of (row, col), optional
        Any number of paths; cells or continuous points (module docstring).
    ax : matplotlib Axes, optional
        Drawn into; default a new figure's axes.
    moving : sequence, optional
        Moving obstacles to show: each item a cell ``(r, c)`` (its start,
        grey) or a move ``((r0, c0), (r1, c1))`` (grey start, red arrow,
        black end). Default: the map's ``M`` cells; ``()`` shows none.
    title : str, optional
    continuous : bool or None
        Force all paths to be read as continuous (True) or as cells
        (False); default by number type.
    styles : dict label -> dict, optional
        Extra ``Axes.plot`` keyword arguments per path label.
    grid_lines : bool
        Thin lines between cells.
    legend : bool
        Legend of start, goal and paths under the map.

    Returns
    -------
    matplotlib.axes.Axes
        So that callers can overlay more.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> m = GridMap.from_text("S.#\\n..G\\n")
    >>> ax = draw_map(m, paths={"cells": [(0, 0), (1, 0), (1, 1), (1, 2)],
    ...                         "straight": [(0.5, 0.5), (1.5, 2.5)]})
    >>> tuple(map(float, ax.get_ylim()))  # y grows downwards: row 0 (north) on top
    (2.0, 0.0)
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch, Rectangle

    if not isinstance(grid_map, GridMap):
        raise TypeError(f"grid_map must be a GridMap, got {type(grid_map).__name__}")
    if paths is not None and not isinstance(paths, Mapping):
        raise TypeError(f"paths must be a dict label -> points, got {type(paths).__name__}")
    if continuous not in (None, True, False):
        raise ValueError(f"continuous must be None, True or False, got {continuous!r}")
    points = {str(k): _path_points(str(k), v, continuous) for k, v in (paths or {}).items()}
    items = _moving_items(grid_map, moving)
    styles = styles or {}

    if ax is None:
        _, ax = plt.subplots(figsize=(5, 5))
    rows, cols = grid_map.shape
    ax.imshow(
        grid_map.obstacles,
        cmap="gray_r",
        vmin=0,
        vmax=1,
        extent=(0, cols, rows, 0),
        interpolation="nearest",
        zorder=0,
    )
    if grid_lines:
        ax.vlines(np.arange(cols + 1), 0, rows, colors="0.85", linewidth=0.4, zorder=1)
        ax.hlines(np.arange(rows + 1), 0, cols, colors="0.85", linewidth=0.4, zorder=1)
    for start, end in items:
        ax.add_patch(Rectangle((start[1], start[0]), 1, 1, color=MOVING_GREY, zorder=2))
        if end is not None:
            ax.add_patch(Rectangle((end[1], end[0]), 1, 1, color="black", zorder=2))
            ax.add_patch(
                FancyArrowPatch(
                    (start[1] + 0.5, start[0] + 0.5),
                    (end[1] + 0.5, end[0] + 0.5),
                    arrowstyle="-|>",
                    mutation_scale=12,
                    color="tab:red",
                    linewidth=1.5,
                    zorder=5,
                )
            )
    if items:
        ax.plot([], [], marker="s", color=MOVING_GREY, linestyle="none", label="moving obstacle")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (label, pts) in enumerate(points.items()):
        style: dict[str, Any] = dict(color=colours[i % len(colours)], linewidth=2, zorder=3)
        style.update(styles.get(label, {}))
        ax.plot(pts[:, 1], pts[:, 0], label=label, **style)
    (sr, sc), (gr, gc) = grid_map.start, grid_map.goal
    ax.plot(sc + 0.5, sr + 0.5, label="start", zorder=4, **START_STYLE)
    ax.plot(gc + 0.5, gr + 0.5, label="goal", zorder=4, **GOAL_STYLE)

    ax.set_xlim(0, cols)
    ax.set_ylim(rows, 0)
    ax.set_aspect("equal")
    step = 5 if max(rows, cols) > 10 else 1
    ax.set_xticks(np.arange(0, cols, step) + 0.5, [str(c) for c in range(0, cols, step)])
    ax.set_yticks(np.arange(0, rows, step) + 0.5, [str(r) for r in range(0, rows, step)])
    ax.tick_params(labelsize=7, length=2)
    ax.set_xlabel("col (east →)", fontsize=8)
    ax.set_ylabel("row (south ↓)", fontsize=8)
    if title is not None:
        ax.set_title(title, fontsize=10)
    if legend:
        ax.legend(
            loc="upper center",
            bbox_to_anchor=(0.5, -0.1),
            ncol=3,
            fontsize=8,
            frameon=False,
            numpoints=1,
        )
    return ax


def save_map_png(
    grid_map: GridMap,
    path: str | os.PathLike[str],
    paths: Mapping[str, Sequence[Sequence[float]]] | None = None,
    *,
    title: str | None = None,
    dpi: int = 120,
    **kwargs: Any,
) -> Path:
    """Draw a map with :func:`draw_map` and save it as a PNG file, atomically.

    Uses matplotlib's object API (no pyplot state, works without a display);
    the image is written to a temporary file in the same folder and renamed.

    Parameters
    ----------
    grid_map : GridMap
    path : str or PathLike
        Where to write; the folder must exist.
    paths : dict label -> points, optional
        As in :func:`draw_map`.
    title : str, optional
        Default: the map's name, size and obstacle share.
    dpi : int
    **kwargs
        Passed to :func:`draw_map` (``moving``, ``continuous``, ``styles``...).

    Returns
    -------
    pathlib.Path
        The written file.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     out = save_map_png(GridMap.from_text("S.\\n.G\\n"), pathlib.Path(folder) / "m.png")
    ...     print(out.read_bytes()[:4] == b"\\x89PNG")
    True
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    path = Path(path)
    if not path.parent.is_dir():
        raise ValueError(f"path: folder {path.parent} does not exist")
    if title is None:
        rows, cols = grid_map.shape
        title = f"{grid_map.name or 'map'}: {rows}x{cols}, {grid_map.obstacle_ratio:.1%} obstacles"
    fig = Figure(figsize=(5, 5.6))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    draw_map(grid_map, paths, ax=ax, title=title, **kwargs)
    with atomic_write(path) as f:
        fig.savefig(f, format="png", dpi=dpi, bbox_inches="tight")
    return path


def moving_obstacle_moves(grid_map: GridMap) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """One example move per moving obstacle, for pictures: to its first free N/E/S/W neighbour.

    Examples
    --------
    >>> moving_obstacle_moves(GridMap.from_text("S#.\\n.M.\\n..G\\n"))
    [((1, 1), (1, 2))]
    """
    out = []
    for r, c in grid_map.moving:
        for dr, dc in MOVES_4:
            nxt = (r + dr, c + dc)
            if grid_map.is_free(nxt) and nxt not in (grid_map.start, grid_map.goal):
                out.append(((r, c), nxt))
                break
    return out
