"""The file rule every part of curiousq follows: write to a temporary file, then rename.

A reader of ``path`` sees the old file or the new one, never half of one: an
interrupted run (Ctrl-C, a full disk, a crash in the middle of ``np.savez``)
leaves the previous checkpoint, table or figure intact. This module is at the
bottom of the import order (like :mod:`curiousq.rng`): any layer may use it.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any


@contextmanager
def atomic_write(
    path: str | os.PathLike[str], mode: str = "wb", *, encoding: str | None = None
) -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; when the block ends, rename it to ``path``.

    The temporary file is in the same folder (so the rename is atomic) and is
    hidden (``.name.<random>.tmp``). If the block raises, the temporary file
    is removed, ``path`` is left as it was, and the exception goes on.

    Parameters
    ----------
    path : str or PathLike
        The file to write. Its folder must exist.
    mode : {"wb", "w"}, default "wb"
        Binary, or text (written with ``newline="\\n"``).
    encoding : str, optional
        For text mode; default UTF-8.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "table.csv"
    >>> with atomic_write(path, "w") as f:
    ...     _ = f.write("a,b\\n1,2\\n")
    >>> path.read_text()
    'a,b\\n1,2\\n'
    """
    if mode not in ("wb", "w"):
        raise ValueError(f"mode must be 'wb' or 'w', got {mode!r}")
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"path must be a file name, got the directory {path}")
    if not path.parent.is_dir():
        raise ValueError(f"path: folder {path.parent} does not exist")
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        if mode == "wb":
            f = os.fdopen(fd, "wb")
        else:
            f = os.fdopen(fd, "w", encoding=encoding or "utf-8", newline="\n")
        with f:
            yield f
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
