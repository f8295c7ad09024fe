"""The ``curiousq`` command line (also ``python -m curiousq``).

Sub-commands
------------
``curiousq reproduce [--budget quick|full] [--only ...] [--jobs N] ...``
    Regenerate the experiments of the paper's Section 4 (tables, figures,
    ``report.md``) under ``--out`` (default ``out/reproduce``); see
    :mod:`curiousq.experiments.reproduce`.
``curiousq maps --out DIR [--force] [NAME ...]``
    Draw every shipped map (or the named ones) to ``DIR/<name>.png`` with its
    shortest 4-connected path, and print one summary line per map. Every name
    is checked before anything is written; PNG files already in ``DIR`` are
    kept unless ``--force``.
"""

from __future__ import annotations

import argparse
import os
import shlex
import sys
from collections.abc import Sequence
from pathlib import Path


def _cmd_maps(args: argparse.Namespace) -> int:
    from curiousq.envs import bfs_path, list_maps, load_map, save_map_png

    known = list_maps()
    names = args.names or known
    unknown = [n for n in names if n not in known]
    if unknown:  # every name is checked before anything is written
        raise ValueError(
            f"unknown map name {', '.join(repr(n[:60]) for n in unknown)}; known: "
            + ", ".join(known)
        )
    if not str(args.out).strip():
        raise ValueError("--out is empty (an unset shell variable?); give the folder for the PNGs")
    out = Path(args.out)
    try:
        if out.exists() and not out.is_dir():
            raise ValueError(f"--out {out} is a file, not a folder")
        existing = [out / f"{n}.png" for n in names if (out / f"{n}.png").exists()]
    except OSError as err:  # e.g. a name too long for the file system
        raise ValueError(f"--out {out}: cannot use it ({err.strerror or err})") from None
    if existing and not args.force:
        shown = ", ".join(p.name for p in existing[:5]) + (", ..." if len(existing) > 5 else "")
        raise ValueError(
            f"--out {out} already has {len(existing)} of these PNG files ({shown}); "
            "pass --force to overwrite them"
        )
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ValueError(f"--out {out}: cannot make the folder ({err.strerror or err})") from None
    for name in names:
        grid_map = load_map(name)
        path = bfs_path(grid_map.obstacles, grid_map.start, grid_map.goal, 4)
        target = out / f"{name}.png"
        save_map_png(grid_map, target, paths={"shortest 4-connected path": path})
        print(f"{grid_map.summary()}; shortest 4-connected path {len(path) - 1} m -> {target}")
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from curiousq.experiments import reproduce

    # shell-quoted, so that the report's Command: line can be pasted back
    return reproduce.main(args, command=shlex.join(["curiousq", *args.argv]))


def _cmd_notebooks(args: argparse.Namespace) -> int:
    from curiousq.notebook_files import copy_notebooks, notebooks_folder

    written = copy_notebooks(args.dir, force=args.force)
    print(f"{len(written)} notebook(s) from {notebooks_folder()} written to {args.dir}")
    print(f"open one with: jupyter lab {Path(args.dir) / '01_q_learning.ipynb'}")
    return 0


def _cmd_grade(args: argparse.Namespace) -> int:
    from curiousq import grading

    return grading.main(args)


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
    maps.add_argument("--force", action="store_true", help="overwrite PNG files already there")
    maps.set_defaults(func=_cmd_maps)
    nbs = sub.add_parser("notebooks", help="copy the course notebooks into a folder")
    nbs.add_argument("dir", help="folder to copy them into (made if needed)")
    nbs.add_argument("--force", action="store_true", help="overwrite notebooks that differ")
    nbs.set_defaults(func=_cmd_notebooks)
    grade = sub.add_parser("grade", help="execute a student's filled notebook and score it")
    grade.add_argument("notebook", help="the student's notebook (.ipynb)")
    grade.add_argument(
        "--timeout", type=float, default=900.0, help="seconds for the whole notebook (900)"
    )
    grade.add_argument("--json", action="store_true", help="print the report as JSON")
    grade.add_argument(
        "--notebook", dest="number", help="which course notebook it is, e.g. 01 (default: its name)"
    )
    grade.set_defaults(func=_cmd_grade)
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
    except KeyboardInterrupt:  # Ctrl-C outside a long run: no traceback
        print(f"curiousq {args.command}: interrupted", file=sys.stderr)
        return 130
    except OSError as err:  # a full disk, a folder that vanished: one line, not a traceback
        where = f" {err.filename}" if err.filename else ""
        print(
            f"curiousq {args.command}: cannot write{where}: {err.strerror or err}", file=sys.stderr
        )
        return 1


if __name__ == "__main__":
    sys.exit(main())
