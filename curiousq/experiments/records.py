"""Result records on disk: one JSON file per unit of work, keyed by a hash of its spec.

A *record* is the JSON-able result of one unit (one map, one method, one
seed). It is written atomically (:func:`curiousq.files.atomic_write`) when the
unit finishes, and it carries the hash of everything that determines it: the
unit's spec, its budget and the library's version (:func:`spec_hash`). A
rerun reuses a record only when the hash on disk matches the hash it would
write (:func:`read_record`); a record made with another budget or by another
version is run again, never mixed with new ones.

:class:`RecordLock` keeps two processes from computing the same record at
once: a lock file beside the record, created exclusively, naming the process
that holds it. A lock left by a process that died (``kill -9``) is detected
(its process no longer exists) and taken over.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import socket
from pathlib import Path
from typing import Any

import numpy as np

import curiousq
from curiousq.files import atomic_write

RECORD_FORMAT = 1
"""Bumped when the layout of a record changes (part of every hash)."""


def to_json(value: Any) -> Any:
    """``value`` as plain JSON types: NumPy scalars and arrays to Python, NaN and inf to None."""
    if isinstance(value, dict):
        return {str(k): to_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_json(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_json(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def canonical(value: Any) -> str:
    """The canonical JSON text of ``value`` (sorted keys, no spaces): what is hashed."""
    return json.dumps(to_json(value), sort_keys=True, separators=(",", ":"))


def spec_hash(spec: dict[str, Any]) -> str:
    """SHA-256 of a spec together with the library's version and the record format.

    Two units with the same hash compute the same record (same seed, same bits).
    """
    payload = {"spec": spec, "version": curiousq.__version__, "format": RECORD_FORMAT}
    return hashlib.sha256(canonical(payload).encode("utf-8")).hexdigest()


def load_json(path: str | os.PathLike) -> dict[str, Any]:
    """Read a JSON object from ``path``; any problem is a ``ValueError`` naming the path."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise ValueError(f"cannot read {path}: {err.strerror or err}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        raise ValueError(f"{path} is not valid JSON ({err.msg}, line {err.lineno})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path} must hold a JSON object, got {type(data).__name__}")
    return data


def write_record(path: str | os.PathLike, record: dict[str, Any]) -> None:
    """Write ``record`` as compact JSON, atomically (the whole file or the old one).

    Compact (one line) because records hold per-episode curves of up to
    15,000 episodes; ``python -m json.tool FILE`` shows one indented.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path, "w") as f:
        json.dump(to_json(record), f, separators=(",", ":"))
        f.write("\n")


def read_record(path: str | os.PathLike, expected_hash: str) -> dict[str, Any] | None:
    """The record at ``path`` if it exists, is readable and has ``expected_hash``; else None.

    None means "compute it (again)": missing, unreadable (e.g. edited by hand)
    or made from another spec, budget or library version.
    """
    path = Path(path)
    if not path.exists():
        return None
    try:
        record = load_json(path)
    except ValueError:
        return None
    return record if record.get("hash") == expected_hash else None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    return True


class RecordLock:
    """An exclusive lock file ``<record>.lock`` for computing one record.

    ``acquire()`` returns True when this process now holds the lock: it
    created the file, or took over one whose process (on this host) is gone.
    It returns False while another live process holds it. ``release()``
    removes the file if this process holds it. Usable as a context manager
    that raises ``RuntimeError`` when the lock is held elsewhere.
    """

    def __init__(self, record_path: str | os.PathLike) -> None:
        self.path = Path(str(record_path) + ".lock")
        self.held = False

    def _owner(self) -> tuple[str, int] | None:
        try:
            host, pid = self.path.read_text(encoding="utf-8").split()
            return host, int(pid)
        except (OSError, ValueError):
            return None

    def stale(self) -> bool:
        """Whether the lock file exists but its process, on this host, is gone."""
        owner = self._owner()
        if owner is None:
            return self.path.exists()  # unreadable or empty: left by a crash mid-write
        host, pid = owner
        return host == socket.gethostname() and not _alive(pid)

    def acquire(self) -> bool:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                if not self.stale():
                    return False
                self.path.unlink(missing_ok=True)  # a dead process's lock: take it over
                continue
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(f"{socket.gethostname()} {os.getpid()}\n")
            self.held = True
            return True
        return False

    def release(self) -> None:
        if self.held:
            self.path.unlink(missing_ok=True)
            self.held = False

    def __enter__(self) -> RecordLock:
        if not self.acquire():
            raise RuntimeError(f"{self.path} is held by another process ({self._owner()})")
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()
