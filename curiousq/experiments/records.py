"""Result records on disk: one JSON file per unit of work, keyed by a hash of its spec.

A *record* is the JSON-able result of one unit (one map, one method, one
seed). It is written atomically (:func:`curiousq.files.atomic_write`) when the
unit finishes, and it carries the hash of everything that determines it: the
unit's spec, its budget and the library's version (:func:`spec_hash`). A
rerun reuses a record only when the hash on disk matches the hash it would
write (:func:`read_record`); a record made with another budget or by another
version is run again, never mixed with new ones.

:func:`check_record` verifies a record instead of trusting it: the hash is
recomputed from the record's own spec fields, and its result fields are
checked; a record that fails is moved aside (:func:`reject_record`), never
deleted.

:class:`RecordLock` keeps two processes from computing the same record at
once: a lock file beside the record, created atomically, naming the process
that holds it, with a heartbeat its holder refreshes. A lock whose holder
died (``kill -9``, a container stopped, another machine gone) is detected
and taken over (see :class:`RecordLock` for when).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import socket
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import curiousq
from curiousq.files import atomic_write, remove_stale_temporaries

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


SPEC_KEYS = ("kind", "map", "method", "seed", "settings", "preset")
"""The fields of a record that form its unit's spec (``Unit.spec()``): what its hash covers."""


def own_hash(record: dict[str, Any]) -> str:
    """The hash of the spec stored in ``record`` itself (its :data:`SPEC_KEYS` fields)."""
    return spec_hash({k: record[k] for k in SPEC_KEYS if k in record})


@dataclass
class RecordCheck:
    """What :func:`check_record` found at a path.

    ``status`` is ``"ok"`` (``record`` holds it), ``"missing"``, ``"other"``
    (a sound record of another spec, budget or library version: recomputed
    without comment) or ``"bad"`` (``reason`` says why in one line: unreadable,
    edited, or a field missing or of the wrong type).
    """

    status: str
    record: dict[str, Any] | None = None
    reason: str = ""


def check_record(
    path: str | os.PathLike,
    expected_hash: str,
    validate: Callable[[dict[str, Any]], str | None] | None = None,
) -> RecordCheck:
    """Read the record at ``path`` and verify it instead of trusting its ``hash`` field.

    The hash is recomputed from the record's own spec fields (:func:`own_hash`):
    a record whose spec was edited (its ``map``, ``method``, ``settings``, ...)
    no longer matches the hash it carries. Then ``validate(record)`` (e.g.
    :func:`curiousq.experiments.units.record_problem`) checks the result
    fields and returns a one-line reason, or None.
    """
    path = Path(path)
    if not path.exists():
        return RecordCheck("missing")
    try:
        record = load_json(path)
    except ValueError as err:
        return RecordCheck("bad", reason=str(err).replace(f"{path} ", "").replace(str(path), ""))
    stored = record.get("hash")
    if not isinstance(stored, str):
        return RecordCheck("bad", reason="it has no hash field")
    try:
        recomputed = own_hash(record)
    except (TypeError, ValueError) as err:
        return RecordCheck("bad", reason=f"its spec cannot be hashed ({err})")
    if stored != expected_hash:
        # another budget, spec or library version (the version is in the hash, not in the
        # record, so its own hash cannot be recomputed here): recomputed, as always
        return RecordCheck("other")
    if recomputed != stored:
        return RecordCheck(
            "bad",
            reason="its hash is this unit's but its spec fields (kind, map, method, seed, "
            "settings, preset) are not: edited after it was written",
        )
    if validate is not None:
        problem = validate(record)
        if problem:
            return RecordCheck("bad", reason=problem)
    return RecordCheck("ok", record)


def read_record(
    path: str | os.PathLike,
    expected_hash: str,
    validate: Callable[[dict[str, Any]], str | None] | None = None,
) -> dict[str, Any] | None:
    """The record at ``path`` if :func:`check_record` finds it sound and of ``expected_hash``.

    None means "compute it (again)": missing, unreadable, edited, or made from
    another spec, budget or library version.
    """
    return check_record(path, expected_hash, validate).record


def reject_record(path: str | os.PathLike) -> Path:
    """Move a record that failed :func:`check_record` aside (never delete it); return where.

    The new name is ``<name>.json.rejected-<UTC time>`` beside it: it no
    longer ends in ``.json``, so ``records/**/*.json`` still means "the
    records", and nothing is lost.
    """
    path = Path(path)
    stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime())
    target = path.with_name(f"{path.name}.rejected-{stamp}")
    n = 1
    while target.exists():
        n += 1
        target = path.with_name(f"{path.name}.rejected-{stamp}-{n}")
    os.replace(path, target)
    return target


# --- locks ----------------------------------------------------------------------------

LOCK_TIMEOUT_ENV = "CURIOUSQ_LOCK_TIMEOUT"
DEFAULT_LOCK_TIMEOUT = 120.0
"""Seconds without a heartbeat after which a lock is stale, whoever holds it."""


def lock_timeout() -> float:
    """``$CURIOUSQ_LOCK_TIMEOUT`` in seconds if set, else :data:`DEFAULT_LOCK_TIMEOUT`."""
    text = os.environ.get(LOCK_TIMEOUT_ENV)
    if not text:
        return DEFAULT_LOCK_TIMEOUT
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"${LOCK_TIMEOUT_ENV} must be a number of seconds, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"${LOCK_TIMEOUT_ENV} must be a positive number of seconds, got {text!r}")
    return value


def process_start(pid: int) -> str | None:
    """An identity of the process ``pid``'s start (boot id and start tick), or None.

    Two processes that share a pid (one died, the other reused its number, or
    two containers each run as pid 1) have different start identities. Read
    from ``/proc`` on Linux; None where it cannot be read (then only the pid
    and the heartbeat count).
    """
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as f:
            fields = f.read().rpartition(")")[2].split()
        with open("/proc/sys/kernel/random/boot_id", encoding="ascii") as f:
            boot = f.read().strip()
        return f"{boot}:{fields[19]}"  # field 22 of stat: start time in clock ticks since boot
    except (OSError, IndexError):
        return None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    except OSError:
        return True  # cannot tell: the heartbeat decides
    return True


def _create_exclusive(path: Path, text: str) -> bool:
    """Create ``path`` holding ``text`` if it does not exist: True if this call created it.

    The text is written to a temporary file first, which is then hard-linked
    to ``path`` (``link`` fails if ``path`` exists, like ``O_EXCL``, also on
    NFS): nobody ever sees ``path`` empty or half written. Where the file
    system has no hard links, ``O_EXCL`` and a write (readers treat a lock
    they cannot parse as live until its heartbeat times out).
    """
    remove_stale_temporaries(path)
    prefix = f".{path.name}.{os.getpid()}."
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=prefix, suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        try:
            os.link(tmp, path)
            return True
        except FileExistsError:
            return False
        except OSError:  # no hard links here (some FUSE or FAT file systems)
            try:
                fd2 = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                return False
            with os.fdopen(fd2, "w", encoding="utf-8") as f:
                f.write(text)
            return True
    finally:
        Path(tmp).unlink(missing_ok=True)


@dataclass
class LockOwner:
    """What a lock file says about its holder, and how old its heartbeat is."""

    host: str
    pid: int
    started: str | None  # process_start() of the holder
    since: float  # time.time() when it was taken
    heartbeat_age: float  # seconds since the holder last refreshed it

    def describe(self) -> str:
        since = time.strftime("%H:%M:%S", time.localtime(self.since)) if self.since else "?"
        return (
            f"host {self.host} pid {self.pid}, since {since}, "
            f"heartbeat {self.heartbeat_age:.0f} s ago"
        )


class RecordLock:
    """An exclusive lock file ``<record>.lock`` for computing one record.

    The file (JSON, created atomically: :func:`_create_exclusive`) names the
    holder's host, pid and process start (:func:`process_start`) and when it
    was taken. While it is held, a background thread refreshes its
    modification time every ``timeout / 4`` seconds: the heartbeat.

    A lock is stale, and taken over by the next ``acquire()``, when

    - it names this host and a pid that is gone, or that pid now belongs to
      another process (another start): at once;
    - its heartbeat is older than ``timeout`` seconds (default
      :func:`lock_timeout`), whatever host or pid it names: its holder is
      dead on another machine or container, or hung.

    ``acquire()`` returns True when this process now holds the lock (then
    ``took_over`` says why the stale lock it replaced was stale, if it did),
    False while someone else holds a live one. ``release()`` stops the heartbeat
    and removes the file if this process holds it. Usable as a context
    manager that raises ``RuntimeError`` when the lock is held elsewhere.
    """

    def __init__(self, record_path: str | os.PathLike, timeout: float | None = None) -> None:
        self.path = Path(str(record_path) + ".lock")
        self.timeout = lock_timeout() if timeout is None else float(timeout)
        self.held = False
        self.took_over: str | None = None  # why the stale lock it replaced was stale
        self._mine = ""  # the text of the lock file this object wrote
        self._stop = threading.Event()
        self._beat: threading.Thread | None = None

    def owner(self) -> LockOwner | None:
        """The holder named in the lock file, or None if there is no (readable) file."""
        try:
            text = self.path.read_text(encoding="utf-8")
            age = time.time() - self.path.stat().st_mtime
        except OSError:
            return None
        try:
            data = json.loads(text)
            return LockOwner(
                str(data["host"]), int(data["pid"]), data.get("started"), float(data["since"]), age
            )
        except (ValueError, KeyError, TypeError):
            pass
        try:  # the plain "host pid" of curiousq 0.x locks
            host, pid = text.split()
            return LockOwner(host, int(pid), None, 0.0, age)
        except ValueError:
            return LockOwner("?", -1, None, 0.0, age)  # unreadable: only the heartbeat counts

    def stale_reason(self) -> str | None:
        """Why the lock file is stale (one line), or None if it is live or absent."""
        owner = self.owner()
        if owner is None:
            return None
        if owner.heartbeat_age > self.timeout:
            return f"its heartbeat is {owner.heartbeat_age:.0f} s old (timeout {self.timeout:g} s)"
        if owner.host == socket.gethostname() and owner.pid > 0:
            if not _alive(owner.pid):
                return f"its process {owner.pid} on this host is gone"
            now = process_start(owner.pid)
            if owner.started is not None and now is not None and now != owner.started:
                return f"pid {owner.pid} on this host is now another process"
        return None

    def stale(self) -> bool:
        """Whether the lock file exists but its holder is gone (see :meth:`stale_reason`)."""
        return self.stale_reason() is not None

    def _content(self) -> str:
        me = {
            "host": socket.gethostname(),
            "pid": os.getpid(),
            "started": process_start(os.getpid()),
            "since": time.time(),
        }
        return json.dumps(me) + "\n"

    def acquire(self) -> bool:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._mine = self._content()
        if not _create_exclusive(self.path, self._mine):
            if not self.stale() or not self._take_over():
                return False
        self.held = True
        self._stop.clear()
        self._beat = threading.Thread(target=self._heartbeat, name="lock-heartbeat", daemon=True)
        self._beat.start()
        return True

    def _take_over(self) -> bool:
        """Replace a stale lock, under a second lock so that two takers never both win."""
        breaker = Path(str(self.path) + ".break")
        if not _create_exclusive(breaker, self._content()):
            try:  # a taker that died in these few lines
                if time.time() - breaker.stat().st_mtime > self.timeout:
                    breaker.unlink(missing_ok=True)
            except OSError:
                pass
            return False
        try:
            reason = self.stale_reason()  # still stale now that no one else can take it over
            if reason is not None:
                self.path.unlink(missing_ok=True)
            won = _create_exclusive(self.path, self._mine)
            if won and reason is not None:
                self.took_over = reason
            return won
        finally:
            breaker.unlink(missing_ok=True)

    def _ours(self) -> bool:
        """Whether the lock file is still the one this object wrote (not taken over)."""
        try:
            return self.path.read_text(encoding="utf-8") == self._mine
        except OSError:
            return False

    def _heartbeat(self) -> None:
        interval = max(self.timeout / 4, 0.05)
        while not self._stop.wait(interval):
            if not self._ours():
                return  # taken over after this process hung past the timeout: not ours now
            try:
                os.utime(self.path)
            except OSError:
                pass

    def release(self) -> None:
        """Stop the heartbeat and remove the lock file, if it is still this one's."""
        if self.held:
            self._stop.set()
            if self._beat is not None and self._beat is not threading.current_thread():
                self._beat.join(timeout=5)
            if self._ours():  # never another run's lock, taken over while this one hung
                self.path.unlink(missing_ok=True)
            self.held = False

    def __enter__(self) -> RecordLock:
        if not self.acquire():
            owner = self.owner()
            raise RuntimeError(
                f"{self.path} is held by another process"
                + (f" ({owner.describe()})" if owner else "")
            )
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()
