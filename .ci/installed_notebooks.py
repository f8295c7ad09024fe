"""Execute the notebooks ``curiousq notebooks DIR`` wrote, with the installed wheel (CI).

Run with the Python of a fresh venv that has only the built wheel and its
``notebooks`` extra::

    VENV/bin/python .ci/installed_notebooks.py DIR [--times FILE]

Every notebook under DIR runs top to bottom in quick mode, in DIR (outside
the clone), two at a time, each in a child process with the docs build's
limits and retry (``tools/mkdocs_hooks.py``). The executed copies go where
the docs build looks for them (``.cache/executed-notebooks/<key>/``, the key
being the hash of the clone's notebook, the library's sources and the quick
mode), so ``mkdocs build`` renders these copies instead of executing every
notebook a third time. The wall time of each notebook is printed (and written
to ``--times`` as JSON). Exits 1 when a notebook fails.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))

import mkdocs_hooks  # noqa: E402  (the docs build's executor and cache)


def run_one(notebook: Path, folder: Path) -> tuple[str, float, str]:
    """Execute one notebook into the docs cache; return (name, seconds, error or "")."""
    name = notebook.relative_to(folder).as_posix()
    twin = ROOT / "notebooks" / name
    if not twin.exists() or twin.read_bytes() != notebook.read_bytes():
        return name, 0.0, f"differs from the clone's notebooks/{name}: a stale wheel?"
    out = mkdocs_hooks.EXECUTED / mkdocs_hooks.notebook_key(twin) / notebook.name
    start = time.monotonic()
    for attempt in range(1, mkdocs_hooks.ATTEMPTS + 1):
        try:
            mkdocs_hooks.execute_notebook(notebook, out)
            return name, time.monotonic() - start, ""
        except mkdocs_hooks.NotebookFailed as err:
            return name, time.monotonic() - start, str(err)
        except mkdocs_hooks.NotebookHung as err:
            if attempt == mkdocs_hooks.ATTEMPTS:
                return name, time.monotonic() - start, f"hung in {attempt} attempts: {err}"
            print(f"{name}: {err}; running it again", flush=True)
    raise AssertionError("unreachable")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path, help="the folder curiousq notebooks wrote")
    parser.add_argument("--times", type=Path, help="write each notebook's seconds here (JSON)")
    args = parser.parse_args()
    import curiousq

    where = Path(curiousq.__file__).resolve()
    if ROOT in where.parents:
        print(f"curiousq is imported from the clone ({where}), not an installed wheel")
        return 1
    if os.environ.get("CURIOUSQ_QUICK") != "1":
        print("set CURIOUSQ_QUICK=1 (the docs build's cache key includes it)")
        return 1
    folder = args.folder.resolve()
    if ROOT in folder.parents or folder == ROOT:
        print(f"{folder} is inside the clone: the point is to run them outside it")
        return 1
    notebooks = sorted(p for p in folder.rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts)
    if not notebooks:
        print(f"no notebooks in {folder}")
        return 1
    print(f"{len(notebooks)} notebooks in {folder}, curiousq from {where.parent}", flush=True)
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda nb: run_one(nb, folder), notebooks))
    failed = []
    for name, seconds, error in results:
        print(f"{seconds:7.1f} s  {name}" + (f"  FAILED: {error}" if error else ""))
        if error:
            failed.append(name)
    print(f"{sum(s for _, s, _ in results):7.1f} s  in all (two at a time)")
    if args.times:
        args.times.write_text(json.dumps({n: round(s, 1) for n, s, _ in results}, indent=1))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
