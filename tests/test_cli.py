"""The command line: ``curiousq maps --out DIR`` and ``python -m curiousq``."""

import subprocess
import sys

import pytest

from curiousq.cli import main
from curiousq.envs import list_maps, load_map


def test_maps_draws_every_shipped_map_and_prints_a_line_each(tmp_path, capsys):
    assert main(["maps", "--out", str(tmp_path)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    names = list_maps()
    assert len(lines) == len(names) == 16
    for name, line in zip(names, lines, strict=True):
        png = tmp_path / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        m = load_map(name)
        rows, cols = m.shape
        assert line.startswith(f"{name}: {rows}x{cols}, obstacles {m.obstacle_ratio:.1%}")
        assert f"start {m.start}, goal {m.goal}" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(f"{n}.png" for n in names)


def test_maps_with_named_maps_only(tmp_path, capsys):
    assert main(["maps", "--out", str(tmp_path), "20x20-2", "30x30-1"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["20x20-2.png", "30x30-1.png"]
    assert len(capsys.readouterr().out.strip().splitlines()) == 2


def test_unknown_map_is_a_clear_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["maps", "--out", str(tmp_path), "no-such-map"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "unknown map name 'no-such-map'" in err and "20x20-1" in err


def test_maps_needs_out(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["maps"])
    assert exit_info.value.code == 2
    assert "--out" in capsys.readouterr().err


def test_python_dash_m_runs_the_same_command(tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "curiousq", "maps", "--out", str(tmp_path), "25x25-moving-1"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert done.stdout.startswith("25x25-moving-1: 25x25")
    assert "moving obstacles from" in done.stdout
    assert (tmp_path / "25x25-moving-1.png").exists()


# --- faults a user meets: every name checked first, no silent overwrite ----------------


def _maps(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "curiousq", "maps", *args], capture_output=True, text=True
    )


def test_maps_refuses_a_file_as_out_without_a_traceback(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("mine")
    done = _maps("--out", str(blocker), "20x20-1")
    assert done.returncode == 2 and "is a file, not a folder" in done.stderr
    assert "Traceback" not in done.stderr and blocker.read_text() == "mine"


@pytest.mark.parametrize("bad", ["bogus-map", "x" * 300])
def test_maps_checks_every_name_before_writing_anything(tmp_path, bad):
    out = tmp_path / "new"
    done = _maps("--out", str(out), "20x20-1", bad)
    assert done.returncode == 2 and "unknown map name" in done.stderr
    assert "Traceback" not in done.stderr
    assert not out.exists()  # no PNG, not even the folder


def test_maps_refuses_an_overly_long_out_name(tmp_path):
    done = _maps("--out", str(tmp_path / ("d" * 300)), "20x20-1")
    assert done.returncode == 2 and "File name too long" in done.stderr
    assert "Traceback" not in done.stderr


def test_maps_keeps_a_users_png_unless_forced(tmp_path):
    mine = tmp_path / "20x20-1.png"
    mine.write_bytes(b"my own drawing")
    done = _maps("--out", str(tmp_path), "20x20-1", "20x20-2")
    assert done.returncode == 2 and "pass --force to overwrite" in done.stderr
    assert mine.read_bytes() == b"my own drawing" and not (tmp_path / "20x20-2.png").exists()
    assert _maps("--out", str(tmp_path), "--force", "20x20-1").returncode == 0
    assert mine.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_maps_refuses_an_empty_out(tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "curiousq", "maps", "--out", "", "20x20-1"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert done.returncode == 2 and "--out is empty" in done.stderr
    assert not list(tmp_path.iterdir())
