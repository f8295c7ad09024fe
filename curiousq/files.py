"""The file rule every part of curiousq follows: write to a temporary file, then rename.

A reader of ``path`` sees the old file or the new one, never half of one: an
interrupted run (Ctrl-C, a full disk, a crash in the middle of ``np.savez``)
leaves the previous checkpoint, table or figure intact. This module is at the
bottom of the import order (like :mod:`curiousq.rng`): any layer may use it.

A process killed in the middle of a write (``kill -9``, a power cut) cannot
clean up after itself: its temporary file stays. Temporary files are named
``.<name>.<pid>.<random>.tmp`` beside the target ``<name>``
(:func:`temporary_files` finds them), and the next write to the same target
removes those whose process is gone.
"""

from __future__ import annotations

import os
import re
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

TEMP_SUFFIX = ".tmp"
"""Suffix of every temporary file; the prefix is ``.<target name>.<pid>.``."""

_MIDDLE = re.compile(r"(\d+)\.([A-Za-z0-9_]+)")
_active: set[str] = set()  # temporary files this process is writing now
_active_lock = threading.Lock()


def temporary_files(path: str | os.PathLike[str]) -> list[Path]:
    """The temporary files of writes to ``path`` (finished or not) in its folder, sorted.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_write(folder / "log.txt", "w") as f:
    ...     _ = f.write("ok")
    >>> temporary_files(folder / "log.txt")
    []
    """
    path = Path(path)
    if not path.parent.is_dir():
        return []
    prefix = f".{path.name}."
    return sorted(
        p
        for p in path.parent.iterdir()
        if p.name.startswith(prefix)
        and p.name.endswith(TEMP_SUFFIX)
        and _owner(p.name[len(prefix) : -len(TEMP_SUFFIX)]) is not None
    )


def _owner(middle: str) -> int | None:
    """The pid in ``<pid>.<random>`` (the middle of a temporary name), or None.

    The random part has no dot, so the files of a target ``a.5`` never count
    as files of the target ``a``.
    """
    match = _MIDDLE.fullmatch(middle)
    return int(match[1]) if match else None


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True  # exists (another user's), or cannot tell: leave its file alone
    return True


def remove_stale_temporaries(path: str | os.PathLike[str]) -> list[Path]:
    """Delete the temporary files left by interrupted writes to ``path``; return them.

    A file is stale when the process in its name is no longer running, or is
    this process but no write of it is using the file. Files of live writers
    are kept, so two processes may write the same target at once.
    """
    path = Path(path)
    prefix = f".{path.name}."
    removed = []
    for tmp in temporary_files(path):
        pid = _owner(tmp.name[len(prefix) : -len(TEMP_SUFFIX)])
        with _active_lock:
            busy = str(tmp) in _active
        if busy or (pid != os.getpid() and _alive(pid)):  # type: ignore[arg-type]
            continue
        try:
            tmp.unlink()
        except FileNotFoundError:
            continue  # another writer removed it first
        removed.append(tmp)
    return removed


def _umask() -> int:
    try:  # Linux reports it without changing it
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextmanager
def atomic_write(
    path: str | os.PathLike[str], mode: str = "wb", *, encoding: str | None = None
) -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; when the block ends, rename it to ``path``.

    The temporary file is in the same folder (so the rename is atomic) and is
    hidden (``.name.<pid>.<random>.tmp``). If the block raises, the temporary
    file is removed, ``path`` is left as it was, and the exception goes on.
    Before writing, temporary files of earlier writes to ``path`` whose
    process has died are removed (:func:`remove_stale_temporaries`). The file
    gets the usual permissions of a new file, ``0o666 & ~umask``.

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
    remove_stale_temporaries(path)
    fd, tmp = tempfile.mkstemp(
        dir=path.parent, prefix=f".{path.name}.{os.getpid()}.", suffix=TEMP_SUFFIX
    )
    with _active_lock:
        _active.add(tmp)
    try:
        os.chmod(fd, 0o666 & ~_umask())  # mkstemp makes it 0o600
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
    finally:
        with _active_lock:
            _active.discard(tmp)
