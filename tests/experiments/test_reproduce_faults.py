"""Faults a user of ``curiousq reproduce`` meets: locks, kills, signals, edited records, full disks.

Each test runs the real command (or ``run_units``) the way it goes wrong in
use: two runs on one folder, a lock left by a container or another machine,
``kill -9``, Ctrl-C, ``kill``, a record edited by hand, an unset shell
variable, a full disk. The lock timeout is shortened through
``$CURIOUSQ_LOCK_TIMEOUT`` so that a stale lock is taken over in seconds.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from reproduce_tiny import TINY

import curiousq.experiments.reproduce as rep
from curiousq.experiments.records import (
    LOCK_TIMEOUT_ENV,
    RecordLock,
    check_record,
    load_json,
    write_record,
)
from curiousq.experiments.reproduce import (
    UnitFailed,
    all_units,
    plan,
    record_path,
    reproduce,
    run_units,
)
from curiousq.experiments.units import METHODS, Unit, record_problem

HERE = Path(__file__).resolve().parent
ASTAR = Unit("static", "20x20-1", "astar-4", 0)
LINUX = sys.platform.startswith("linux") and Path("/proc/self/stat").exists()
needs_proc = pytest.mark.skipif(not LINUX, reason="finds child processes through /proc")


def _env(**extra: str) -> dict[str, str]:
    return {**os.environ, "OPENBLAS_NUM_THREADS": "1", **extra}


def _cli(*args: str, timeout: float = 120, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "curiousq", "reproduce", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        **kwargs,
    )


def _start(*args: str, env: dict | None = None, **kwargs) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "curiousq", "reproduce", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env or _env(),
        **kwargs,
    )


def _wait_for(predicate, timeout: float = 120.0) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def _records(out: Path) -> list[Path]:
    return sorted((out / "records").rglob("*.json")) if (out / "records").exists() else []


def _children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (Linux /proc)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rpartition(")")[2].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(entry.name))
    return found


def _end(pids: list[int]) -> None:
    """Kill what is left of ``pids`` (children of a run this test started)."""
    for pid in pids:
        if _running(pid):
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)


def _running(pid: int) -> bool:
    """Whether ``pid`` exists and is not a zombie (an exited process not reaped yet)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[0]
    except OSError:
        return False
    return state != "Z"


# a run of 24 small units (about 0.3 s each): long enough to be stopped in the middle
SLOW = ("--methods", "pso", "--only", "table2", "--maps", "20x20-1", "--seeds", "24")


# --- 1. locks that cannot hang a run ---------------------------------------------------


def test_a_lock_is_written_whole_and_its_heartbeat_is_refreshed(tmp_path):
    lock = RecordLock(tmp_path / "x.json", timeout=1.0)
    assert lock.acquire()
    try:
        held_by = json.loads(lock.path.read_text())
        assert held_by["host"] == socket.gethostname() and held_by["pid"] == os.getpid()
        assert held_by["since"] == pytest.approx(time.time(), abs=5)
        if LINUX:
            assert held_by["started"]  # this process's start: a reused pid is told apart
        first = lock.path.stat().st_mtime
        assert _wait_for(lambda: lock.path.stat().st_mtime > first, timeout=5)
        assert not lock.stale()
        time.sleep(1.5)  # longer than the timeout: the heartbeat keeps it live
        assert not lock.stale()
    finally:
        lock.release()
    assert not lock.path.exists()
    assert not list(tmp_path.iterdir())  # no temporary file of the atomic creation left


def test_a_lock_caught_before_its_contents_is_not_taken_for_stale(tmp_path):
    """An empty lock file (another process between creating and writing it) is live."""
    lock = RecordLock(tmp_path / "x.json", timeout=60)
    lock.path.write_text("")
    assert not lock.stale() and not lock.acquire()
    assert lock.path.read_text() == ""  # not deleted
    old = time.time() - 120
    os.utime(lock.path, (old, old))  # its writer never came back
    assert lock.stale() and lock.acquire()
    lock.release()


def test_a_lock_is_created_whole_without_hard_links_too(tmp_path, monkeypatch):
    def no_links(*args):
        raise PermissionError(1, "Operation not permitted")

    monkeypatch.setattr(os, "link", no_links)
    first, second = RecordLock(tmp_path / "x.json"), RecordLock(tmp_path / "x.json")
    assert first.acquire() and not second.acquire()
    assert json.loads(first.path.read_text())["pid"] == os.getpid()
    first.release()
    assert second.acquire()
    second.release()


def _foreign_lock(path: Path, host: str, pid: int, started: str | None = "x") -> None:
    lock = Path(str(path) + ".lock")
    lock.parent.mkdir(parents=True, exist_ok=True)
    lock.write_text(json.dumps({"host": host, "pid": pid, "started": started, "since": 0}))


def test_a_lock_of_another_host_is_taken_over_after_the_timeout_with_messages(tmp_path):
    """A container's random host name, or a shared folder: the heartbeat decides."""
    out = tmp_path / "out"
    _foreign_lock(record_path(out, ASTAR), "container-3f2a9c", 1)
    start = time.monotonic()
    done = _cli(
        "--maps", "20x20-1", "--methods", "astar-4", "--only", "table2", "--jobs", "1",
        "--no-progress", "--out", str(out), timeout=60, env=_env(**{LOCK_TIMEOUT_ENV: "4"}),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert time.monotonic() - start >= 4  # it waited for the heartbeat to time out
    waits = [line for line in done.stdout.splitlines() if line.startswith("waiting for")]
    assert len(waits) >= 2, done.stdout  # and kept saying so
    assert "static/20x20-1/astar-4/seed0" in waits[0] and "container-3f2a9c pid 1" in waits[0]
    assert "taking over static/20x20-1/astar-4/seed0" in done.stdout
    assert "heartbeat is" in done.stdout
    assert load_json(record_path(out, ASTAR))["length"] == 38.0
    assert not list(out.rglob("*.lock"))


LOCK_OF_MY_PID = """
import json, os, socket, sys
from pathlib import Path
from curiousq.experiments.reproduce import record_path, run_units
from curiousq.experiments.units import Unit
unit = Unit("static", "20x20-1", "astar-4", 0)
lock = Path(str(record_path(sys.argv[1], unit)) + ".lock")
lock.parent.mkdir(parents=True)
# a lock naming this very pid: a container restarted after kill -9 runs as pid 1 again
if sys.argv[2] == "old":  # the plain "host pid" of earlier versions: only the heartbeat tells
    lock.write_text(f"{socket.gethostname()} {os.getpid()}\\n")
else:  # this pid, but another process's start
    lock.write_text(json.dumps({"host": socket.gethostname(), "pid": os.getpid(),
                                "started": "another-boot:12", "since": 0}))
records, stats = run_units([unit], sys.argv[1], progress=False, echo=print, poll=0.1)
print("computed", stats.computed, records[unit.name]["length"])
"""


@pytest.mark.parametrize("kind", ["old", "other-start"])
def test_a_lock_naming_this_pid_does_not_hang_the_run(tmp_path, kind):
    script = tmp_path / "run.py"
    script.write_text(LOCK_OF_MY_PID)
    out = tmp_path / "out"
    timeout = "3" if kind == "old" else "600"
    start = time.monotonic()
    done = subprocess.run(
        [sys.executable, str(script), str(out), kind],
        capture_output=True,
        text=True,
        timeout=60,
        env=_env(**{LOCK_TIMEOUT_ENV: timeout}),
    )
    assert done.returncode == 0, done.stderr
    assert "computed 1 38.0" in done.stdout
    assert "taking over static/20x20-1/astar-4/seed0" in done.stdout
    if kind == "old":  # same pid, no start recorded: after the heartbeat timeout
        assert "waiting for static/20x20-1/astar-4/seed0" in done.stdout
        assert time.monotonic() - start >= 3
    else:  # same pid, another start: stale at once
        assert "is now another process" in done.stdout
        assert time.monotonic() - start < 30
    assert not list(out.rglob("*.lock"))


# --- 2. no orphans; SIGINT and SIGTERM end the run cleanly -----------------------------


@needs_proc
def test_kill_9_of_the_main_process_ends_its_workers(tmp_path):
    out = tmp_path / "out"
    proc = _start(*SLOW, "--jobs", "2", "--no-progress", "--out", str(out))
    children: list[int] = []
    try:
        assert _wait_for(lambda: len(_records(out)) >= 1)
        children = _children(proc.pid)
        assert len(children) >= 2  # the two workers (and the resource tracker)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        assert _wait_for(lambda: not any(_running(c) for c in children), timeout=10), [
            _cmdline(c) for c in children if _running(c)
        ]
    finally:
        if proc.poll() is None:
            proc.kill()
        _end(children)  # orphans of a failed test would hold the pipes open
        proc.communicate()
    # the rerun takes the dead run's locks over and finishes
    done = _cli(*SLOW, "--jobs", "2", "--no-progress", "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert len(_records(out)) == 24 and not list(out.rglob("*.lock"))


@needs_proc
@pytest.mark.parametrize(("sig", "code", "jobs"), [
    (signal.SIGINT, 130, "1"), (signal.SIGINT, 130, "2"),
    (signal.SIGTERM, 143, "1"), (signal.SIGTERM, 143, "2"),
])  # fmt: skip
def test_sigint_and_sigterm_end_the_run_with_one_line(tmp_path, sig, code, jobs):
    out = tmp_path / "out"
    # a session of its own: SIGINT goes to the whole group, as Ctrl-C in a terminal does
    proc = _start(*SLOW, "--jobs", jobs, "--no-progress", "--out", str(out), start_new_session=True)
    children: list[int] = []
    try:
        assert _wait_for(lambda: len(_records(out)) >= 2)
        children = _children(proc.pid)
        if sig == signal.SIGINT:
            os.killpg(proc.pid, sig)
        else:
            os.kill(proc.pid, sig)  # `kill PID`, or `docker stop`
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
        if not _wait_for(lambda: not any(_running(c) for c in children), timeout=10):
            _end(children)
            pytest.fail(f"workers left running: {children}")
    assert proc.returncode == code, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert f"stopped by {signal.Signals(sig).name}" in err and "to resume" in err
    assert "have records in" in err
    assert not list(out.rglob("*.lock")) and not list(out.rglob("*.tmp"))
    kept = _records(out)
    assert 2 <= len(kept) < 24
    for path in kept:  # every finished record is whole and sound
        assert record_problem(load_json(path)) is None


# --- 3./4. records verified, not trusted -----------------------------------------------


@pytest.mark.parametrize(
    ("edit", "reason"),
    [
        ({"map": "30x30-4"}, "edited after it was written"),
        ({"method": "dbo"}, "edited after it was written"),
        ({"settings": {"iterations": 1}}, "edited after it was written"),
        ({"length": 1.0}, "below the 4-connected optimum"),
        ({"length": "38.0"}, "length is '38.0', not a number"),
        ({"timing": None}, "the field 'timing' is NoneType"),
        ({"optimum": 1.0}, "optimum is 1.0"),
    ],
)
def test_an_edited_record_is_named_kept_aside_and_recomputed(tmp_path, edit, reason):
    run_units([ASTAR], tmp_path, progress=False)
    path = record_path(tmp_path, ASTAR)
    edited = {**load_json(path), **edit}  # the hash is kept
    write_record(path, edited)
    lines = []
    again, stats = run_units([ASTAR], tmp_path, progress=False, echo=lines.append)
    assert stats.computed == 1 and stats.reused == 0
    assert again[ASTAR.name]["length"] == 38.0
    assert len(stats.rejected) == 1 and reason in stats.rejected[0]
    assert stats.rejected[0].startswith(ASTAR.name) and stats.rejected[0] in lines
    aside = list(path.parent.glob(path.name + ".rejected-*"))
    assert len(aside) == 1 and json.loads(aside[0].read_text()) == json.loads(
        json.dumps(edited)
    )  # nothing lost
    assert check_record(path, again[ASTAR.name]["hash"], record_problem).status == "ok"


@pytest.mark.parametrize("missing", ["timing", "length", "path", "optimum"])
def test_a_record_with_a_missing_field_is_named_by_report_only(tmp_path, missing):
    out = tmp_path / "out"
    args = ("--maps", "20x20-1", "--methods", "astar-4", "--only", "table2", "--jobs", "1")
    assert _cli(*args, "--no-progress", "--out", str(out)).returncode == 0
    path = record_path(out, ASTAR)
    record = load_json(path)
    del record[missing]
    write_record(path, record)
    done = _cli(*args, "--report-only", "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    line = next(x for x in done.stdout.splitlines() if "rejected" in x)
    assert ASTAR.name in line and f"the field {missing!r} is missing" in line
    assert path.exists()  # --report-only changes no record
    text = (out / "report.md").read_text()
    assert "1 not run yet; 1 record(s) failed their check, named in the run's output" in text
    # and a run recomputes it, keeping the bad one aside
    done = _cli(*args, "--no-progress", "--out", str(out))
    assert done.returncode == 0 and "kept as" in done.stdout
    assert load_json(path)["length"] == 38.0
    assert len(list(path.parent.glob("*.rejected-*"))) == 1


def test_a_truncated_record_is_named_not_silently_recomputed(tmp_path):
    run_units([ASTAR], tmp_path, progress=False)
    path = record_path(tmp_path, ASTAR)
    path.write_text('{"hash": "ab')
    lines = []
    _, stats = run_units([ASTAR], tmp_path, progress=False, echo=lines.append)
    assert stats.computed == 1 and "not valid JSON" in stats.rejected[0]
    (aside,) = path.parent.glob("*.rejected-*")
    assert aside.read_text() == '{"hash": "ab'


def test_records_of_a_tiny_run_pass_their_check(tmp_path):
    units = all_units(plan(TINY, maps=["20x20-1", "25x25-moving-1"]))
    units = [u for u in units if METHODS[u.method].family != "agent" or u.method == "improved"]
    records, _ = run_units(units, tmp_path, progress=False)
    for unit in units:
        assert record_problem(records[unit.name]) is None, unit.name


# --- 5. an empty selection writes nothing; a narrower one keeps the full report ---------


def test_an_empty_selection_leaves_a_full_report_unchanged(tmp_path):
    out = tmp_path / "out"
    base = ("--methods", "astar-4,dijkstra-4", "--jobs", "1", "--no-progress")
    assert _cli(*base, "--out", str(out)).returncode == 0
    report = (out / "report.md").read_bytes()
    files = sorted(p for p in out.rglob("*"))
    for args, message in [
        (["--maps="], "--maps '' names no maps (an unset shell variable?); known: 20x20-1"),
        (["--only="], "--only '' names no experiments"),
        (["--methods", ","], "--methods ',' names no methods"),
        (["--only", "moving", "--maps", "20x20-1"], "this selection has no units"),
    ]:
        done = _cli(*base, *args, "--out", str(out))
        assert done.returncode == 2, (args, done.stdout)
        assert message in done.stderr
        assert (out / "report.md").read_bytes() == report
        assert sorted(p for p in out.rglob("*")) == files
    # a narrower selection writes its own report beside, not over, the full one
    done = _cli(*base, "--maps", "20x20-1", "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert (out / "report.md").read_bytes() == report
    assert "covers more than this selection" in done.stdout
    (own,) = (out / "selections").glob("*/report.md")
    assert "Units: 2 " in own.read_text()


# --- 6. size limits before any work ----------------------------------------------------


def test_absurd_seed_counts_and_plans_are_refused_at_once(tmp_path, monkeypatch):
    start = time.monotonic()
    done = _cli("--seeds", "1000000", "--out", str(tmp_path / "a"), timeout=30)
    assert done.returncode == 2
    assert "seeds 1000000 is more than the limit of 100" in done.stderr
    done = _cli("--seeds", "1000000", "--report-only", "--out", str(tmp_path / "b"), timeout=30)
    assert done.returncode == 2 and "more than the limit" in done.stderr
    assert time.monotonic() - start < 30 and not (tmp_path / "a").exists()
    n = len(all_units(plan("full")))  # counted before any unit is made: the same number
    monkeypatch.setattr(rep, "MAX_UNITS", n - 1)
    with pytest.raises(ValueError, match=rf"this plan has {n} units \(3 seeds\), more than the "):
        plan("full")
    assert len(all_units(plan("full", maps=["20x20-1"], methods=["pso"]))) == 3


# --- 7. a failing unit: its name, the cause, no lock, the finished records kept ---------


def test_a_unit_that_raises_is_named_and_its_lock_released(tmp_path, monkeypatch):
    real = rep.run_unit

    def fails_on_dbo(unit):
        if unit.method == "dbo":
            raise FloatingPointError("overflow in the update\nsecond line")
        return real(unit)

    monkeypatch.setattr(rep, "run_unit", fails_on_dbo)
    units = [ASTAR, Unit("static", "20x20-1", "dbo", 0, dict(TINY.metaheuristic)), *[
        Unit("static", "20x20-1", "astar-8", 0)]]  # fmt: skip
    with pytest.raises(UnitFailed) as caught:
        run_units(units, tmp_path, progress=False)
    err = caught.value
    assert str(err) == (
        "unit static/20x20-1/dbo/seed0 failed: FloatingPointError: overflow in the update"
    )
    assert err.stats.computed == 1
    assert record_path(tmp_path, ASTAR).exists()  # finished before: kept
    assert not list(tmp_path.rglob("*.lock"))


@needs_proc
def test_a_killed_worker_is_named_with_the_records_kept(tmp_path):
    out = tmp_path / "out"
    proc = _start(*SLOW, "--jobs", "2", "--no-progress", "--out", str(out))
    children: list[int] = []
    try:
        assert _wait_for(lambda: len(_records(out)) >= 1)
        children = _children(proc.pid)
        workers = [c for c in children if "resource_tracker" not in _cmdline(c)]
        os.kill(workers[0], signal.SIGKILL)  # as the out-of-memory killer does
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            _end(children)
            proc.communicate()
    assert proc.returncode == 1, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert "failed: the worker process running it died" in err and "static/20x20-1/pso/" in err
    assert "finished records are kept" in err
    assert not list(out.rglob("*.lock"))
    assert _records(out) and all(record_problem(load_json(p)) is None for p in _records(out))


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_text().replace("\0", " ")
    except OSError:
        return ""


def _mount_tmpfs(folder: Path, size: str) -> bool:
    if not LINUX or os.geteuid() != 0:
        return False
    folder.mkdir()
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)], capture_output=True
    )
    return done.returncode == 0


def test_a_full_disk_is_one_line_with_the_unit_and_no_lock(tmp_path):
    disk = tmp_path / "disk"
    if not _mount_tmpfs(disk, "256k"):
        pytest.skip("needs root and tmpfs to make a small full disk")
    try:
        out = disk / "out"
        args = ("--methods", "astar-4", "--only", "table2", "--jobs", "1", "--no-progress")
        assert _cli(*args, "--maps", "20x20-1", "--out", str(out)).returncode == 0
        first = record_path(out, ASTAR).read_bytes()
        # fill the disk but for a few kilobytes: the next records do not fit
        fd = os.open(disk / "filler", os.O_WRONLY | os.O_CREAT)
        with pytest.raises(OSError, match="No space left"):
            while True:
                os.write(fd, b"x" * 4096)
        os.close(fd)
        os.truncate(disk / "filler", (disk / "filler").stat().st_size - 4096)
        done = _cli(*args, "--maps", ",".join(rep.STATIC_MAPS), "--out", str(out))
        assert done.returncode == 1, done.stderr
        assert "Traceback" not in done.stderr and len(done.stderr.strip().splitlines()) == 1
        assert "No space left on device" in done.stderr and "failed" in done.stderr
        assert "static/" in done.stderr  # the unit's name
        assert not list(out.rglob("*.lock"))
        assert record_path(out, ASTAR).read_bytes() == first  # kept
    finally:
        subprocess.run(["umount", "-l", str(disk)], capture_output=True)


# --- 8. smaller: an empty --out, a failed scheduler, the Command: line ------------------


def test_an_empty_out_is_refused_and_writes_nothing(tmp_path):
    done = _cli("--maps", "20x20-1", "--methods", "astar-4", "--out", "", cwd=tmp_path)
    assert done.returncode == 2 and "--out is empty" in done.stderr
    assert not list(tmp_path.iterdir())
    with pytest.raises(ValueError, match="out_dir must name a folder, got ''"):
        reproduce(TINY, maps=["20x20-1"], methods=["astar-4"], out_dir="", progress=False)


def test_a_failed_scheduler_leaves_no_out_folder(tmp_path):
    pytest.importorskip("distributed")
    out = tmp_path / "new" / "out"
    done = _cli(
        "--maps", "20x20-1", "--methods", "astar-4", "--scheduler", "tcp://127.0.0.1:9",
        "--out", str(out),
    )  # fmt: skip
    assert done.returncode == 2 and "cannot reach the Dask scheduler" in done.stderr
    assert not (tmp_path / "new").exists()


def test_the_report_command_line_is_shell_quoted(tmp_path):
    out = tmp_path / "a folder with spaces"
    done = _cli("--maps", "20x20-1", "--methods", "astar-4", "--only", "table2", "--jobs", "1",
                "--no-progress", "--out", str(out))  # fmt: skip
    assert done.returncode == 0, done.stderr
    line = next(x for x in (out / "report.md").read_text().splitlines() if "Command:" in x)
    assert f"--out '{out}'`" in line


# --- run order: longest first, no record changed ----------------------------------------


def test_agent_units_start_longest_first_and_tabular_last():
    units = all_units(plan("full"))
    families = [METHODS[u.method].family for u in units]
    agents = [i for i, u in enumerate(units) if families[i] in ("agent", "tabular")]
    planners = [i for i, f in enumerate(families) if f not in ("agent", "tabular")]
    assert max(planners) < min(agents)  # every planner first
    first = units[agents[0]]
    assert (first.method, first.map[:5]) == ("paper", "30x30")
    head = {(units[i].kind, units[i].method) for i in agents[:24]}  # 12 paper 30x30 units, then
    assert ("moving", "improved") in head
    tabular = [i for i, f in enumerate(families) if f == "tabular"]
    assert tabular == list(range(len(units) - len(tabular), len(units)))  # tabular last
    costs = [rep.expected_seconds(units[i]) for i in agents if families[i] == "agent"]
    assert costs == sorted(costs, reverse=True)
    assert len({u.name for u in units}) == len(units)


def test_the_run_order_changes_no_record(tmp_path):
    units = [
        Unit("static", "20x20-1", "double_q", 0, dict(TINY.double_q)),
        Unit("static", "20x20-1", "improved", 0, dict(TINY.improved)),
        Unit("static", "20x20-1", "pso", 0, dict(TINY.metaheuristic)),
    ]
    a, _ = run_units(units, tmp_path / "a", progress=False)
    b, _ = run_units(units[::-1], tmp_path / "b", progress=False)

    def strip(r):
        return {k: v for k, v in r.items() if k != "timing"}

    assert all(strip(a[k]) == strip(b[k]) for k in a)


def test_the_waiting_message_names_the_holder_again_and_again(tmp_path):
    """In process: a live holder (a lock of this test) keeps the run waiting until it writes."""
    run_units([ASTAR], tmp_path / "other", progress=False)
    finished = record_path(tmp_path / "other", ASTAR).read_bytes()
    path = record_path(tmp_path, ASTAR)
    path.parent.mkdir(parents=True)
    holder = RecordLock(path, timeout=60)
    assert holder.acquire()

    def finish_it():
        time.sleep(1.2)
        path.write_bytes(finished)
        holder.release()

    thread = threading.Thread(target=finish_it)
    thread.start()
    lines: list[str] = []
    records, stats = run_units(
        [ASTAR], tmp_path, progress=False, echo=lines.append, poll=0.05, notice_every=0.3
    )
    thread.join()
    assert stats.waited == 1 and stats.computed == 0
    assert records[ASTAR.name]["length"] == 38.0
    waits = [x for x in lines if x.startswith("waiting for static/20x20-1/astar-4/seed0")]
    assert len(waits) >= 2 and f"pid {os.getpid()}" in waits[0] and "since" in waits[0]


def test_a_run_that_hung_past_the_timeout_leaves_the_new_holders_lock(tmp_path):
    """A holder stopped (SIGSTOP, a laptop asleep) past the timeout is taken over; when it
    wakes up and finishes, it must not remove the lock of the run that took over."""
    hung = RecordLock(tmp_path / "x.json", timeout=0.5)
    assert hung.acquire()
    hung._stop.set()  # its heartbeat stops, as if the process were stopped
    hung._beat.join()
    old = time.time() - 5
    os.utime(hung.path, (old, old))
    taker = RecordLock(tmp_path / "x.json", timeout=0.5)
    assert taker.acquire() and "heartbeat is" in taker.took_over
    hung.release()  # it wakes up and finishes
    assert taker.path.exists() and json.loads(taker.path.read_text()) == json.loads(taker._mine)
    taker.release()
    assert not taker.path.exists()


PARENT_DIES = """
import multiprocessing, os, sys, time
from curiousq.experiments.reproduce import _worker_init

def child(parent, ready):
    _worker_init(parent, pdeathsig=False)  # the portable check alone
    open(ready, "w").close()
    time.sleep(120)

if __name__ == "__main__":
    worker = multiprocessing.get_context("spawn").Process(
        target=child, args=(os.getpid(), sys.argv[1])
    )
    worker.start()
    print(worker.pid, flush=True)
    time.sleep(120)
"""


@needs_proc
def test_without_pdeathsig_a_worker_still_ends_with_its_parent(tmp_path):
    script = tmp_path / "parent.py"
    script.write_text(PARENT_DIES)
    ready = tmp_path / "ready"
    parent = subprocess.Popen(
        [sys.executable, str(script), str(ready)], stdout=subprocess.PIPE, text=True, env=_env()
    )
    worker = int(parent.stdout.readline())
    try:
        assert _wait_for(ready.exists, timeout=60)  # the worker is set up
        assert _running(worker)
        parent.kill()
        parent.wait()
        assert _wait_for(lambda: not _running(worker), timeout=10)
    finally:
        _end([worker])
        parent.stdout.close()
