"""Every notebook 00-10 ends with exercises, and every exercise has a checked solution.

The solution notebooks (``notebooks/solutions/``) are executed by ``pytest --nbmake``
like the others (it collects the subfolder); this file checks, without running them,
that each exercise of :data:`curiousq.exercises.EXERCISES` is asked in its notebook
with an unfilled stub and asserted in its solution, so that a solution cannot silently
stop checking anything.
"""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest

from curiousq.exercises import EXERCISES

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
NUMBERS = [f"{i:02d}" for i in range(11)]


def notebook(number: str, solutions: bool = False) -> nbformat.NotebookNode:
    folder = NOTEBOOKS / "solutions" if solutions else NOTEBOOKS
    (path,) = folder.glob(f"{number}_*.ipynb")
    return nbformat.read(path, as_version=4)


def sources(nb: nbformat.NotebookNode, kind: str) -> list[str]:
    return [c.source for c in nb.cells if c.cell_type == kind]


@pytest.mark.parametrize("number", NUMBERS)
def test_the_notebook_ends_with_exercises(number):
    nb = notebook(number)
    markdown = sources(nb, "markdown")
    start = next(i for i, c in enumerate(nb.cells) if c.source.startswith("## Exercises"))
    assert not any(c.source.startswith("## ") for c in nb.cells[start + 1 :])  # the last section
    exercises = [m for m in markdown if m.startswith("**Exercise ")]
    assert 3 <= len(exercises) <= 6
    assert any("Open question" in m for m in exercises)
    code = "\n".join(sources(nb, "code"))
    assert "my_prediction = None" in code and "reveal(my_prediction" in code


@pytest.mark.parametrize("number", NUMBERS)
def test_every_exercise_is_a_stub_here_and_asserted_in_the_solution(number):
    names = [name for name, ex in EXERCISES.items() if ex.notebook == number]
    assert names
    code = "\n".join(sources(notebook(number), "code"))
    solution = "\n".join(sources(notebook(number, solutions=True), "code"))
    for name in names:
        assert f'check("{name}", my_{name})' in code
        stub = code.split(f"def my_{name}(", 1)[1].split("\n\n", 1)[0]
        assert "raise NotImplementedError" in stub
        assert f'assert check("{name}", my_{name})' in solution
        assert (
            "NotImplementedError" not in solution.split(f"def my_{name}(", 1)[1].split("assert")[0]
        )
    # predictions are made and checked, not left at None
    assert solution.count("assert reveal(my_prediction") == code.count("reveal(my_prediction")
    assert "my_prediction = None" not in solution


@pytest.mark.parametrize("number", NUMBERS)
def test_stored_without_outputs(number):
    for nb in (notebook(number), notebook(number, solutions=True)):
        for cell in nb.cells:
            if cell.cell_type == "code":
                assert cell.outputs == [] and cell.execution_count is None
