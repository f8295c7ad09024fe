"""Crash leftovers: temporary files of a killed write are recognisable and removed next time.

The subprocess tests kill a real writer with SIGKILL in the middle of a save,
so nothing in the writer can clean up; the next write to the same target must.
"""

import os
import signal
import stat
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from curiousq.files import atomic_write, remove_stale_temporaries, temporary_files


def _spawn(script: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(script)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _reap(child: subprocess.Popen) -> None:
    if child.poll() is None:
        child.kill()
        child.wait()
    child.stdout.close()
    child.stderr.close()


def _wait_for(predicate, timeout=60.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.02)
    return False


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs POSIX signals")
def test_kill_9_in_the_middle_of_a_write_leaves_a_temp_that_the_next_write_removes(tmp_path):
    target = tmp_path / "checkpoint.npz"
    target.write_bytes(b"old")
    child = _spawn(
        f"""
        import sys, time
        from curiousq.files import atomic_write
        with atomic_write({str(target)!r}) as f:
            f.write(b"half of a checkpoint")
            f.flush()
            print("writing", flush=True)
            time.sleep(600)
        """
    )
    try:
        assert child.stdout.readline().strip() == "writing"
        orphans = temporary_files(target)
        assert len(orphans) == 1
        assert orphans[0].name.startswith(f".checkpoint.npz.{child.pid}.")
        assert orphans[0].name.endswith(".tmp")
        os.kill(child.pid, signal.SIGKILL)
        child.wait(timeout=30)
    finally:
        _reap(child)
    assert target.read_bytes() == b"old"  # the old file is intact
    assert temporary_files(target) == orphans  # the orphan survived the kill
    with atomic_write(target) as f:
        f.write(b"new")
    assert target.read_bytes() == b"new"
    assert temporary_files(target) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["checkpoint.npz"]


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs POSIX signals")
def test_kill_9_during_repeated_checkpoint_saves(tmp_path):
    """A training-like writer saving real checkpoints is killed at an arbitrary moment."""
    target = tmp_path / "run.npz"
    child = _spawn(
        f"""
        from curiousq.agents import make_agent, make_env, save_checkpoint
        from curiousq.envs import GridMap
        env = make_env("improved", GridMap.from_text("S...\\n....\\n...G\\n"))
        agent = make_agent("improved", env, seed=0)
        env.reset(seed=0)
        print("ready", flush=True)
        while True:
            save_checkpoint({str(target)!r}, agent, env)
        """
    )
    try:
        assert child.stdout.readline().strip() == "ready", child.stderr.read()
        assert _wait_for(target.exists)
        assert _wait_for(lambda: temporary_files(target))  # caught in the middle of a save
        os.kill(child.pid, signal.SIGKILL)
        child.wait(timeout=30)
    finally:
        _reap(child)
    # The last complete checkpoint still loads; an orphan may or may not be left.
    with np.load(target, allow_pickle=False) as data:
        assert "version" in data.files
    with atomic_write(target) as f:
        np.savez(f, x=np.arange(3))
    assert temporary_files(target) == []
    assert [p.name for p in tmp_path.iterdir()] == ["run.npz"]


def test_live_writers_temporaries_are_kept(tmp_path):
    target = tmp_path / "a.json"
    with atomic_write(target, "w") as f:
        f.write("1")
        # Inside the block our own temporary is in use: a nested write must not remove it.
        (ours,) = temporary_files(target)
        with atomic_write(target, "w") as g:
            g.write("2")
        assert ours.exists()
        # A temporary of a live process (our parent, here) is kept too.
        alive = tmp_path / f".a.json.{os.getppid()}.abcd_123.tmp"
        alive.write_text("busy")
        assert remove_stale_temporaries(target) == []
    assert target.read_text() == "1"
    assert alive.exists()


def test_only_temporaries_of_the_target_are_recognised(tmp_path):
    dead = 2**22 + 12345  # above the default pid_max of Linux: no such process
    names = {
        f".a.{dead}.xyz_1.tmp": True,  # of "a", stale
        f".a.5.{dead}.xyz.tmp": False,  # of the target "a.5"
        f".ab.{dead}.xyz.tmp": False,  # of "ab"
        f".a.{dead}.xyz.tmp.bak": False,
        f"a.{dead}.xyz.tmp": False,  # not hidden
        ".a.notapid.xyz.tmp": False,
    }
    for name in names:
        (tmp_path / name).write_text("x")
    found = {p.name for p in temporary_files(tmp_path / "a")}
    assert found == {n for n, ours in names.items() if ours}
    removed = remove_stale_temporaries(tmp_path / "a")
    assert {p.name for p in removed} == found
    assert {p.name for p in tmp_path.iterdir()} == {n for n, ours in names.items() if not ours}


@pytest.mark.parametrize("umask", [0o022, 0o027, 0o002])
def test_written_files_get_the_usual_permissions(tmp_path, umask):
    old = os.umask(umask)
    try:
        with atomic_write(tmp_path / "f.bin") as f:
            f.write(b"x")
        with atomic_write(tmp_path / "g.txt", "w") as f:
            f.write("x")
    finally:
        os.umask(old)
    for name in ("f.bin", "g.txt"):
        mode = stat.S_IMODE((tmp_path / name).stat().st_mode)
        assert mode == 0o666 & ~umask, oct(mode)


@pytest.mark.parametrize(
    "damage",
    [
        lambda raw: b"",
        lambda raw: raw[: len(raw) // 2],
        lambda raw: raw[:-20],
        lambda raw: raw[:200] + bytes(b ^ 0xFF for b in raw[200:260]) + raw[260:],
        lambda raw: b"not an npz file at all",
    ],
)
def test_a_damaged_parameter_file_is_a_value_error_naming_it(tmp_path, damage):
    from curiousq.nn import load_parameters, mlp, save_parameters

    path = save_parameters(mlp([3, 8, 2], seed=0), tmp_path / "q.npz")
    path.write_bytes(damage(path.read_bytes()))
    net = mlp([3, 8, 2], seed=1)
    before = net.flat_params.copy()
    with pytest.raises(ValueError, match=r"q\.npz"):
        load_parameters(net, path)
    assert np.array_equal(net.flat_params, before)


def test_a_missing_file_is_file_not_found(tmp_path):
    from curiousq.nn import load_parameters, mlp

    with pytest.raises(FileNotFoundError, match=r"nothing\.npz"):
        load_parameters(mlp([2, 2], seed=0), tmp_path / "nothing.npz")
    with pytest.raises(ValueError, match="is not a file"):
        load_parameters(mlp([2, 2], seed=0), tmp_path)
