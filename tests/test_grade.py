"""``curiousq grade``: a solution scores full marks, an unfilled notebook 0, a single wrong
answer loses exactly that exercise; bad input is reported per exercise, never a traceback.

Notebook 00 (the cheapest, a few seconds) stands for the others: the grader treats every
notebook alike. The filled variants are built from its solution notebook, so these tests
follow the exercises as they are added.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import nbformat
import pytest

from curiousq.cli import main
from curiousq.exercises import EXERCISES
from curiousq.grading import EXIT_CELL_ERRORS, EXIT_NOT_GRADED, EXIT_OK, EXIT_TIMEOUT, grade

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
NUMBER = "00"
NAMES = [name for name, ex in EXERCISES.items() if ex.notebook == NUMBER]


def course_notebook(solutions: bool) -> Path:
    folder = NOTEBOOKS / "solutions" if solutions else NOTEBOOKS
    (path,) = folder.glob(f"{NUMBER}_*.ipynb")
    return path


def run_grade(capsys, *args: str) -> tuple[int, dict]:
    code = main(["grade", *args, "--json"])
    return code, json.loads(capsys.readouterr().out)


def scores(report: dict) -> dict[str, int]:
    return {e["exercise"]: e["score"] for e in report["exercises"]}


@pytest.fixture
def solution(tmp_path) -> Path:
    target = tmp_path / course_notebook(True).name
    shutil.copy(course_notebook(True), target)
    return target


def test_the_solution_scores_full_marks(solution, capsys):
    code, report = run_grade(capsys, str(solution))
    assert code == EXIT_OK, report
    assert report["notebook"] == NUMBER
    assert list(scores(report)) == NAMES  # every exercise of the notebook, in order
    assert report["total"] == report["max"] == len(NAMES) >= 2
    assert all(e["status"] == "passed" for e in report["exercises"])


def test_the_unfilled_notebook_scores_zero(tmp_path, capsys):
    target = tmp_path / course_notebook(False).name
    shutil.copy(course_notebook(False), target)
    code, report = run_grade(capsys, str(target))
    assert code == EXIT_OK  # it runs top to bottom unfilled
    assert report["total"] == 0 and report["max"] == len(NAMES)
    assert {e["status"] for e in report["exercises"]} == {"not-done"}


def test_a_single_wrong_answer_loses_exactly_that_exercise(solution, capsys):
    nb = nbformat.read(solution, as_version=4)
    wrong = NAMES[0]
    pattern = re.compile(rf'check\("{wrong}",\s*[A-Za-z_][A-Za-z0-9_]*')
    replaced = 0
    for cell in nb.cells:
        if cell.cell_type == "code" and pattern.search(cell.source):
            cell.source, n = pattern.subn(f'check("{wrong}", lambda *a, **k: None', cell.source)
            replaced += n
    assert replaced == 1
    nbformat.write(nb, solution)
    code, report = run_grade(capsys, str(solution))
    assert code == EXIT_CELL_ERRORS  # the failed check raised
    assert scores(report) == {name: int(name != wrong) for name in NAMES}
    (lost,) = [e for e in report["exercises"] if e["exercise"] == wrong]
    assert lost["status"] == "failed" and "AssertionError" in lost["message"]
    assert report["total"] == len(NAMES) - 1


def write_notebook(path: Path, *sources: str) -> Path:
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(s) for s in sources]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3"}
    nbformat.write(nb, path)
    return path


def test_cells_that_raise_are_reported_per_exercise(tmp_path, capsys):
    path = write_notebook(
        tmp_path / f"{NUMBER}_mine.ipynb",
        "from curiousq.exercises import check, hint",
        "1 / 0",
        f'check("{NAMES[0]}", my_undefined_answer)',
        f'hint("{NAMES[0]}"); hint("{NAMES[0]}", 2); hint("{NAMES[0]}")',  # read, not scored
    )
    assert len(EXERCISES[NAMES[0]].hints) >= 2
    code = main(["grade", str(path)])
    out = capsys.readouterr().out
    assert code == EXIT_CELL_ERRORS
    assert re.search(
        rf"{NAMES[0]}\s+0/1\s+not-run \(read 2 hints\): its check cell \(cell 3\) raised NameError",
        out,
    )
    assert "cell 2 raised ZeroDivisionError" in out
    for name in NAMES[1:]:
        assert re.search(rf"{name}\s+0/1\s+not-run: the notebook has no check", out)
    assert out.rstrip().endswith(f"total 0/{len(NAMES)}")
    assert "Traceback" not in out


def test_a_notebook_out_of_time_keeps_what_it_checked(tmp_path):
    path = write_notebook(
        tmp_path / "mine.ipynb",  # no number in the name: told by its check calls
        "from curiousq.exercises import check\n"
        "def ok(**kw):\n"
        "    from curiousq.exercises import EXERCISES\n"
        f"    return EXERCISES[{NAMES[0]!r}].reference(**kw)",
        f'check("{NAMES[0]}", ok)',
        "import time\ntime.sleep(120)",
        f'check("{NAMES[1]}", ok)',
    )
    report = grade(path, timeout=20)  # room for a slow kernel start before the first check
    assert report.exit_code == EXIT_TIMEOUT and report.timed_out
    assert "did not finish within 20 s (timeout at cell 3)" in report.problem
    by_name = {e.exercise: e for e in report.exercises}
    assert by_name[NAMES[0]].score == 1
    assert by_name[NAMES[1]].status == "not-run"
    assert "its check cell (cell 4) did not run" in by_name[NAMES[1]].message
    assert report.seconds < 20 + 30


def test_not_a_notebook(tmp_path, capsys):
    path = tmp_path / f"{NUMBER}_essay.ipynb"
    path.write_text("Dear teacher, ...")
    code, report = run_grade(capsys, str(path))
    assert code == EXIT_NOT_GRADED
    assert "is not a Jupyter notebook" in report["problem"]
    assert report["total"] == 0 and len(report["exercises"]) == len(NAMES)
    assert all("not a Jupyter notebook" in e["message"] for e in report["exercises"])
    code, report = run_grade(capsys, str(tmp_path / "missing.ipynb"))
    assert code == EXIT_NOT_GRADED and "is not a file" in report["problem"]


def test_bad_arguments(tmp_path, solution, capsys):
    code, report = run_grade(capsys, str(solution), "--timeout", "0")
    assert code == EXIT_NOT_GRADED and "timeout must be in (0, inf)" in report["problem"]
    code, report = run_grade(capsys, str(solution), "--notebook", "99")
    assert code == EXIT_NOT_GRADED and "expected one of 00" in report["problem"]
    # a notebook that names no exercise and has no number: which one is it?
    path = write_notebook(tmp_path / "untitled.ipynb", "print('hi')")
    code, report = run_grade(capsys, str(path))
    assert code == EXIT_NOT_GRADED and "cannot tell which course notebook" in report["problem"]


def test_without_jupyter_it_says_what_to_install(solution, monkeypatch, capsys):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "nbclient" else real(name, *a)
    )
    code, report = run_grade(capsys, str(solution))
    assert code == EXIT_NOT_GRADED
    assert "needs nbclient: pip install 'curiousq[notebooks]'" in report["problem"]
