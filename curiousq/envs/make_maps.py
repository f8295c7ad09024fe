"""Regenerate the 16 shipped maps in ``curiousq/envs/maps/`` from fixed seeds.

The text files are the source of truth; this script records how they were
made, so anyone can rebuild them bit for bit::

    python -m curiousq.envs.make_maps            # rewrite the files
    python -m curiousq.envs.make_maps --check    # exit 1 if a file differs

Choices (the paper gives neither density nor start and goal; see
``docs/guide/maps.md``):

- obstacles: ``OBSTACLE_RATIO`` = 27 % of all cells, uniformly at random
  (:func:`~curiousq.envs.generate.random_map`, which redraws until the goal
  is reachable from the start); a draw is also redrawn (from the same
  generator, at most ``MAX_DRAWS`` times) while more than ``MAX_FILL`` = 1 %
  of the cells are free but unreachable, so filling pockets does not make
  big black blobs; then those few cells are filled, so every free cell is
  reachable (4-connectivity) and the obstacle share ends near 27-28 %;
- start ``(0, 0)`` (north-west corner), goal ``(n - 1, n - 1)`` (south-east);
- seed of the i-th map in ``MAPS`` (0-based): ``BASE_SEED + i``;
- ``25x25-moving-k``: one moving obstacle ``M`` on a cell of the shortest
  4-connected path between 40 % and 60 % of the way along it, chosen at
  random among the cells where a frozen obstacle would leave every other
  free cell reachable.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from curiousq.envs.generate import random_map
from curiousq.envs.gridmap import GridMap
from curiousq.envs.moves import bfs_path, reachable_mask
from curiousq.files import atomic_write

BASE_SEED = 1530  # the paper's article number in Symmetry 17(9)
OBSTACLE_RATIO = 0.27
MAX_FILL = 0.01
MAX_DRAWS = 1000
MAPS: tuple[tuple[str, int, bool], ...] = tuple(
    [(f"{n}x{n}-{k}", n, False) for n in (20, 25, 30) for k in (1, 2, 3, 4)]
    + [(f"25x25-moving-{k}", 25, True) for k in (1, 2, 3, 4)]
)
MAPS_DIR = Path(__file__).with_name("maps")


def place_moving_obstacle(grid_map: GridMap, rng: np.random.Generator) -> GridMap:
    """Add one moving-obstacle start ``M`` on the middle fifth of the shortest path."""
    path = bfs_path(grid_map.obstacles, grid_map.start, grid_map.goal, 4)
    if path is None:
        raise ValueError(f"{grid_map.name}: the goal is unreachable")
    n_free = int((~grid_map.obstacles).sum())
    candidates = []
    for cell in path[round(0.4 * len(path)) : round(0.6 * len(path)) + 1]:
        frozen = grid_map.with_obstacles([cell]).obstacles
        if reachable_mask(frozen, grid_map.start, 4).sum() == n_free - 1:
            candidates.append(cell)
    if not candidates:
        raise ValueError(f"{grid_map.name}: no cell of the path keeps the map connected")
    cell = candidates[int(rng.integers(len(candidates)))]
    return GridMap(grid_map.obstacles, grid_map.start, grid_map.goal, (cell,), grid_map.name)


def make_map(index: int) -> GridMap:
    """The ``index``-th shipped map of ``MAPS``, drawn from its seed."""
    name, n, moving = MAPS[index]
    rng = np.random.default_rng(BASE_SEED + index)
    for _ in range(MAX_DRAWS):
        grid_map = random_map(n, OBSTACLE_RATIO, rng, name=name)
        reach = reachable_mask(grid_map.obstacles, grid_map.start, 4)
        pockets = ~grid_map.obstacles & ~reach
        if pockets.sum() <= MAX_FILL * n * n:
            grid_map = GridMap(
                grid_map.obstacles | pockets, grid_map.start, grid_map.goal, name=name
            )
            return place_moving_obstacle(grid_map, rng) if moving else grid_map
    raise ValueError(f"{name}: no draw with at most {MAX_FILL:.0%} unreachable cells")


def _write_atomic(path: Path, text: str) -> None:
    with atomic_write(path, "w") as f:
        f.write(text)


def main(argv: Sequence[str] | None = None) -> int:
    """Write (or with ``--check`` compare) every shipped map file."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only compare, write nothing")
    parser.add_argument("--out", type=Path, default=MAPS_DIR, help="folder of the map files")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    differ = []
    for index in range(len(MAPS)):
        grid_map = make_map(index)
        path = args.out / f"{grid_map.name}.txt"
        text = grid_map.to_text()
        if args.check:
            if not path.exists() or path.read_text(encoding="utf-8") != text:
                differ.append(path.name)
        else:
            _write_atomic(path, text)
        print(grid_map.summary())
    if differ:
        print(f"differ from their seeds: {', '.join(differ)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
