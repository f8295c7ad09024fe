"""The ``curiousq`` command line (also ``python -m curiousq``).

Sub-commands
------------
``curiousq reproduce [--budget quick|full] [--only ...] [--jobs N] ...``
    Regenerate the experiments of the paper's Section 4 (tables, figures,
    ``report.md``) under ``--out`` (default ``out/reproduce``); see
    :mod:`curiousq.experiments.reproduce`.
``curiousq maps --out DIR``
    Draw every shipped map to ``DIR/<name>.png`` with its shortest
    4-connected path, and print one summary line per map.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path


def _cmd_maps(args: argparse.Namespace) -> int:
    from curiousq.envs import bfs_path, list_maps, load_map, save_map_png

    names = args.names or list_maps()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for name in names:
        grid_map = load_map(name)
        path = bfs_path(grid_map.obstacles, grid_map.start, grid_map.goal, 4)
        target = out / f"{name}.png"
        save_map_png(grid_map, target, paths={"shortest 4-connected path": path})
        print(f"{grid_map.summary()}; shortest 4-connected path {len(path) - 1} m -> {target}")
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from curiousq.experiments import reproduce

    return reproduce.main(args, command="curiousq " + " ".join(args.argv))


def _cmd_notebooks(args: argparse.Namespace) -> int:
    from curiousq.notebook_files import copy_notebooks, notebooks_folder

    written = copy_notebooks(args.dir, force=args.force)
    print(f"{len(written)} notebook(s) from {notebooks_folder()} written to {args.dir}")
    print(f"open one with: jupyter lab {Path(args.dir) / '01_q_learning.ipynb'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="curiousq",
        description="Zhao et al. (Symmetry 2025) rebuilt in pure NumPy: maps, planners, agents.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("reproduce", help="regenerate the paper's tables and figures")
    from curiousq.experiments.reproduce import add_arguments

    add_arguments(rep)
    rep.set_defaults(func=_cmd_reproduce)
    maps = sub.add_parser("maps", help="draw every shipped map to PNG and print a summary")
    maps.add_argument("--out", required=True, help="folder for the PNG files")
    maps.add_argument("names", nargs="*", help="map names (default: all shipped maps)")
    maps.set_defaults(func=_cmd_maps)
    nbs = sub.add_parser("notebooks", help="copy the course notebooks into a folder")
    nbs.add_argument("dir", help="folder to copy them into (made if needed)")
    nbs.add_argument("--force", action="store_true", help="overwrite notebooks that differ")
    nbs.set_defaults(func=_cmd_notebooks)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``curiousq`` console script."""
    # One BLAS thread: faster on the library's small matrices, and no fight over the cores
    # with the worker processes. It only takes effect if NumPy is not imported yet.
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(name, "1")
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    args = parser.parse_args(argv)
    args.argv = argv
    try:
        return args.func(args)
    except (ValueError, TypeError) as err:
        parser.error(str(err))  # prints usage and the message, exits with status 2
        raise  # unreachable: parser.error exits


if __name__ == "__main__":
    sys.exit(main())
