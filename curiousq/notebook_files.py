"""The course notebooks, copied out of the installed package (``curiousq notebooks DIR``),
and the stored results they load (:func:`stored_results`).

The notebooks live in the repository's ``notebooks/`` folder (and
``notebooks/solutions/``). A wheel (``pip install .`` or from an index) ships
a copy of them inside the package, as ``curiousq/notebooks/``: ``setup.py``
adds them while it builds the package. An editable install
(``pip install -e .``) ships nothing and reads them from the clone's
``notebooks/`` folder, next to the package's source.

The same goes for the stored full-budget runs that notebooks 08 and 11 show
(the ablation's records, the ``curiousq reproduce`` run's records): they live
in the repository's ``docs/results/``, and a wheel ships the part the
notebooks read as ``curiousq/results/`` (see :data:`STORED_RESULTS`).
"""

from __future__ import annotations

import filecmp
from pathlib import Path

from curiousq.files import atomic_write

PACKAGE = Path(__file__).resolve().parent
SHIPPED = PACKAGE / "notebooks"  # in a wheel
CHECKOUT = PACKAGE.parent / "notebooks"  # in a clone (editable install)
SHIPPED_RESULTS = PACKAGE / "results"  # in a wheel
CHECKOUT_RESULTS = PACKAGE.parent / "docs" / "results"  # in a clone

STORED_RESULTS = {
    "ablation": "the ablation of notebook 08: one JSON record per run (docs/results/ablation/)",
    "reproduce": (
        "the stored `curiousq reproduce --budget full` run of notebook 11: run.json, "
        "records/ (every record) and the three figures the notebook shows"
    ),
}
"""The stored runs a wheel ships (setup.py copies them), by name, and what each holds."""


def stored_results(name: str) -> Path:
    """The folder of the stored run ``name`` (a key of :data:`STORED_RESULTS`).

    The wheel's shipped copy (``curiousq/results/<name>``), else the clone's
    ``docs/results/<name>``. Raises ``ValueError`` for an unknown name and
    ``FileNotFoundError`` when neither folder exists.
    """
    if name not in STORED_RESULTS:
        raise ValueError(
            f"name: expected one of {', '.join(map(repr, STORED_RESULTS))}, got {name!r}"
        )
    for folder in (SHIPPED_RESULTS / name, CHECKOUT_RESULTS / name):
        if folder.is_dir():
            return folder
    raise FileNotFoundError(
        f"no stored results {name!r} in {SHIPPED_RESULTS} (installed package) or "
        f"{CHECKOUT_RESULTS} (a clone): reinstall curiousq, or use a clone of the repository"
    )


def notebooks_folder() -> Path:
    """The folder the notebooks are read from: the shipped copy, else the clone's.

    Raises ``FileNotFoundError`` when neither holds a notebook (a package built
    without them).
    """
    for folder in (SHIPPED, CHECKOUT):
        if any(folder.glob("*.ipynb")):
            return folder
    raise FileNotFoundError(
        f"no notebooks in {SHIPPED} (installed package) or {CHECKOUT} (a clone): "
        "reinstall curiousq, or clone the repository and use its notebooks/ folder"
    )


def list_notebooks(folder: Path | None = None) -> list[Path]:
    """Every notebook, relative to ``folder`` (default :func:`notebooks_folder`), sorted.

    The course (``00_gridworld.ipynb`` ...) comes first, then ``solutions/...``.
    Jupyter's ``.ipynb_checkpoints`` are left out.
    """
    folder = notebooks_folder() if folder is None else Path(folder)
    found = [
        p.relative_to(folder)
        for p in folder.rglob("*.ipynb")
        if ".ipynb_checkpoints" not in p.relative_to(folder).parts
    ]
    return sorted(found, key=lambda p: (len(p.parts), p.as_posix()))


def copy_notebooks(destination: str | Path, *, force: bool = False) -> list[Path]:
    """Copy every notebook into ``destination`` (made if needed); return the files written.

    A notebook already there with the same content is left as it is (and not
    listed). One that differs (you have run or edited it) is an error naming
    the files, unless ``force=True``, which overwrites it. Nothing is written
    when that error is raised.
    """
    if not isinstance(destination, (str, Path)):
        raise TypeError(f"destination: expected a path, got {type(destination).__name__}")
    if not str(destination).strip():  # Path("") is the current folder: never what was meant
        raise ValueError(
            "destination: the folder name is empty (an unset shell variable?); "
            "give the folder to copy the notebooks into"
        )
    destination = Path(destination)
    if destination.exists() and not destination.is_dir():
        raise ValueError(f"destination: {destination} exists and is not a folder")
    source = notebooks_folder()
    names = list_notebooks(source)
    changed = [
        n
        for n in names
        if (destination / n).exists() and not filecmp.cmp(source / n, destination / n, False)
    ]
    if changed and not force:
        shown = ", ".join(n.as_posix() for n in changed)
        raise ValueError(
            f"destination: {len(changed)} notebook(s) in {destination} differ from the "
            f"package's ({shown}); pass force=True (--force) to overwrite them"
        )
    written = []
    for name in names:
        target = destination / name
        if target.exists() and name not in changed:
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        with atomic_write(target, "wb") as out:
            out.write((source / name).read_bytes())
        written.append(target)
    return written
