"""curiousq.notebook_files and ``curiousq notebooks DIR``: the notebooks out of the package."""

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from curiousq import notebook_files
from curiousq.cli import main

ROOT = Path(__file__).resolve().parents[2]
COURSE = sorted(p.name for p in (ROOT / "notebooks").glob("*.ipynb"))


def test_the_notebooks_are_the_repository_ones_course_first():
    names = [p.as_posix() for p in notebook_files.list_notebooks()]
    assert names[: len(COURSE)] == COURSE and "01_q_learning.ipynb" in names
    assert all(n.startswith("solutions/") for n in names[len(COURSE) :])
    for name in names:
        assert (notebook_files.notebooks_folder() / name).read_bytes() == (
            ROOT / "notebooks" / name
        ).read_bytes()


def test_copy_writes_every_notebook_once_and_refuses_to_overwrite_a_changed_one(tmp_path):
    out = tmp_path / "nb"
    written = notebook_files.copy_notebooks(out)
    names = notebook_files.list_notebooks()
    assert sorted(p.relative_to(out) for p in written) == sorted(names)
    assert (out / "01_q_learning.ipynb").read_bytes() == (
        ROOT / "notebooks" / "01_q_learning.ipynb"
    ).read_bytes()
    assert notebook_files.copy_notebooks(out) == []  # all there already, unchanged
    edited = out / "02_double_q.ipynb"
    edited.write_text("my own work", encoding="utf-8")
    (out / "03_neural_networks.ipynb").unlink()
    with pytest.raises(ValueError, match=r"1 notebook\(s\) .* differ .*02_double_q.ipynb.*--force"):
        notebook_files.copy_notebooks(out)
    assert edited.read_text(encoding="utf-8") == "my own work"  # nothing written
    assert not (out / "03_neural_networks.ipynb").exists()
    again = notebook_files.copy_notebooks(out, force=True)
    assert sorted(p.name for p in again) == ["02_double_q.ipynb", "03_neural_networks.ipynb"]
    assert edited.read_bytes() == (ROOT / "notebooks" / "02_double_q.ipynb").read_bytes()


def test_copy_refuses_a_destination_that_is_a_file_or_not_a_path(tmp_path):
    file = tmp_path / "a.txt"
    file.write_text("x", encoding="utf-8")
    with pytest.raises(ValueError, match=r"destination: .* is not a folder"):
        notebook_files.copy_notebooks(file)
    with pytest.raises(TypeError, match="destination: expected a path, got int"):
        notebook_files.copy_notebooks(3)


def test_no_notebooks_anywhere_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setattr(notebook_files, "SHIPPED", tmp_path / "a")
    monkeypatch.setattr(notebook_files, "CHECKOUT", tmp_path / "b")
    with pytest.raises(FileNotFoundError, match="no notebooks in"):
        notebook_files.notebooks_folder()


def test_the_command_copies_them_and_reports_a_refusal_as_a_usage_error(tmp_path, capsys):
    out = tmp_path / "nb"
    assert main(["notebooks", str(out)]) == 0
    said = capsys.readouterr().out
    assert f"{len(notebook_files.list_notebooks())} notebook(s)" in said and "jupyter lab" in said
    (out / "00_gridworld.ipynb").write_text("changed", encoding="utf-8")
    with pytest.raises(SystemExit) as stop:
        main(["notebooks", str(out)])
    assert stop.value.code == 2 and "--force" in capsys.readouterr().err
    assert main(["notebooks", str(out), "--force"]) == 0


def test_a_built_wheel_ships_the_notebooks_inside_the_package(tmp_path):
    # built with this environment's setuptools (no download): pyproject.toml asks for >= 68
    pytest.importorskip("setuptools", minversion="68", reason="setuptools >= 68 builds curiousq")
    src = tmp_path / "src"  # a copy of the sources: the build writes build/ beside them
    src.mkdir()
    for name in ("pyproject.toml", "setup.py", "MANIFEST.in", "README.md"):
        shutil.copy(ROOT / name, src / name)
    ignore = shutil.ignore_patterns("__pycache__", ".ipynb_checkpoints", "*.egg-info")
    shutil.copytree(ROOT / "curiousq", src / "curiousq", ignore=ignore)
    shutil.copytree(ROOT / "notebooks", src / "notebooks", ignore=ignore)
    shutil.copytree(ROOT / "docs" / "results", src / "docs" / "results", ignore=ignore)
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(tmp_path / "dist"),
            str(src),
        ],
        check=True,
        capture_output=True,
        timeout=300,
    )
    (wheel,) = (tmp_path / "dist").glob("curiousq-*.whl")
    with zipfile.ZipFile(wheel) as zf:
        shipped = sorted(
            n.removeprefix("curiousq/notebooks/")
            for n in zf.namelist()
            if n.startswith("curiousq/notebooks/")
        )
        assert shipped == sorted(p.as_posix() for p in notebook_files.list_notebooks())
        assert (
            zf.read("curiousq/notebooks/01_q_learning.ipynb")
            == (ROOT / "notebooks" / "01_q_learning.ipynb").read_bytes()
        )
        # the stored runs notebooks 08 and 11 load, byte for byte
        results = ROOT / "docs" / "results"
        ablation = sorted((results / "ablation").glob("*.json"))
        records = sorted((results / "reproduce" / "records").rglob("*.json"))
        assert ablation and records
        for path in [*ablation, *records, results / "reproduce" / "run.json"]:
            name = "curiousq/results/" + path.relative_to(results).as_posix()
            assert zf.read(name) == path.read_bytes()
        shipped_results = [n for n in zf.namelist() if n.startswith("curiousq/results/")]
        assert len(shipped_results) == len(ablation) + len(records) + 1 + 3  # + 3 figures
    assert wheel.stat().st_size < 4_000_000  # a reasonable download


def test_stored_results_are_found_in_the_clone():
    assert notebook_files.stored_results("ablation") == ROOT / "docs" / "results" / "ablation"
    reproduce = notebook_files.stored_results("reproduce")
    assert (reproduce / "run.json").is_file() and any((reproduce / "records").rglob("*.json"))
    with pytest.raises(ValueError, match="name: expected one of 'ablation', 'reproduce'"):
        notebook_files.stored_results("tuning")


def test_stored_results_missing_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setattr(notebook_files, "SHIPPED_RESULTS", tmp_path / "a")
    monkeypatch.setattr(notebook_files, "CHECKOUT_RESULTS", tmp_path / "b")
    with pytest.raises(FileNotFoundError, match="no stored results 'ablation'"):
        notebook_files.stored_results("ablation")


def test_an_empty_folder_name_is_refused(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    for empty in ("", "  "):
        with pytest.raises(ValueError, match="the folder name is empty"):
            notebook_files.copy_notebooks(empty)
        with pytest.raises(SystemExit) as stop:
            main(["notebooks", empty])
        assert stop.value.code == 2 and "folder name is empty" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []  # nothing written into the current folder


def test_the_wheel_ships_every_stored_figure_notebook_11_shows():
    import json
    import re

    cells = json.loads((ROOT / "notebooks" / "11_reproducing_the_paper.ipynb").read_text())["cells"]
    shown = {
        name
        for cell in cells
        if cell["cell_type"] == "code" and '"figures"' in "".join(cell["source"])
        for name in re.findall(r"[\w-]+\.png", "".join(cell["source"]))
    }
    assert shown
    setup = (ROOT / "setup.py").read_text()
    for name in shown:  # setup.py's RESULTS, which a wheel ships
        assert f'"reproduce/figures/{name}"' in setup, name
