"""Every notebook ends with exercises, and every exercise has a checked solution.

The solution notebooks (``notebooks/solutions/``) are executed by ``pytest --nbmake``
like the others (it collects the subfolder); this file checks, without running them,
that each exercise of :data:`curiousq.exercises.EXERCISES` is asked in its notebook
with an unfilled stub and asserted in its solution, so that a solution cannot silently
stop checking anything.
"""

from __future__ import annotations

import ast
import json
import re
from pathlib import Path

import nbformat
import pytest

from curiousq.exercises import EXERCISES

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
NUMBERS = [f"{i:02d}" for i in range(12)]
# the notebooks whose exercises follow the convention (predict with reveal, check with check)
CONVENTIONAL = sorted({ex.notebook for ex in EXERCISES.values()})


def notebook(number: str, solutions: bool = False) -> nbformat.NotebookNode:
    folder = NOTEBOOKS / "solutions" if solutions else NOTEBOOKS
    (path,) = folder.glob(f"{number}_*.ipynb")
    return nbformat.read(path, as_version=4)


def sources(nb: nbformat.NotebookNode, kind: str) -> list[str]:
    return [c.source for c in nb.cells if c.cell_type == kind]


def code_trees(nb: nbformat.NotebookNode) -> list[ast.Module]:
    """The notebook's code cells, parsed (IPython's % and ! lines left out)."""
    trees = []
    for source in sources(nb, "code"):
        lines = [line for line in source.splitlines() if not line.lstrip().startswith(("%", "!"))]
        trees.append(ast.parse("\n".join(lines)))
    return trees


def checked_answers(trees: list[ast.Module]) -> dict[str, tuple[str, bool]]:
    """Exercise name -> (the name of the answer passed to ``check``, asserted or not)."""
    found = {}
    for tree in trees:
        asserted = {id(node.test) for node in ast.walk(tree) if isinstance(node, ast.Assert)}
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Name)
                and node.func.id == "check"
                and len(node.args) >= 2
                and isinstance(node.args[0], ast.Constant)
                and isinstance(node.args[1], ast.Name)
            ):
                found[node.args[0].value] = (node.args[1].id, id(node) in asserted)
    return found


def definition(trees: list[ast.Module], name: str) -> ast.AST | None:
    """The last top-level ``def name`` or ``class name`` of the notebook."""
    last = None
    for tree in trees:
        for node in tree.body:
            if isinstance(node, ast.FunctionDef | ast.ClassDef) and node.name == name:
                last = node
    return last


def raises_not_implemented(node: ast.AST) -> bool:
    for sub in ast.walk(node):
        if isinstance(sub, ast.Raise) and sub.exc is not None:
            exc = sub.exc.func if isinstance(sub.exc, ast.Call) else sub.exc
            if isinstance(exc, ast.Name) and exc.id == "NotImplementedError":
                return True
    return False


@pytest.mark.parametrize("number", NUMBERS)
def test_the_notebook_ends_with_exercises(number):
    nb = notebook(number)
    markdown = sources(nb, "markdown")
    start = next(i for i, c in enumerate(nb.cells) if "\n## Exercises" in "\n" + c.source)
    after = "\n".join(c.source for c in nb.cells[start:]).split("## Exercises", 1)[1]
    assert "\n## " not in after  # the last section
    exercises = [m for m in markdown if "**Exercise " in m]
    assert 3 <= len(exercises)
    assert any("Open question" in m for m in exercises)
    if number in CONVENTIONAL:
        code = "\n".join(sources(nb, "code"))
        assert "my_prediction = None" in code and "reveal(my_prediction" in code


@pytest.mark.parametrize("number", CONVENTIONAL)
def test_every_exercise_is_a_stub_here_and_asserted_in_the_solution(number):
    names = [name for name, ex in EXERCISES.items() if ex.notebook == number]
    asked = code_trees(notebook(number))
    solved = code_trees(notebook(number, solutions=True))
    asked_calls, solved_calls = checked_answers(asked), checked_answers(solved)
    for name in names:
        assert name in asked_calls, f'notebook {number} never calls check("{name}", ...)'
        answer, _ = asked_calls[name]
        stub = definition(asked, answer)
        assert stub is not None, f"{name}: the notebook does not define {answer}"
        assert raises_not_implemented(stub), f"{name}: {answer} is not a stub here"
        assert name in solved_calls, f'the solution of {number} never checks "{name}"'
        answer, asserted = solved_calls[name]
        assert asserted, f'the solution of {number} does not assert check("{name}", ...)'
        solution = definition(solved, answer)
        assert solution is not None and not raises_not_implemented(solution), name
    # predictions are made and checked, not left at None
    code = "\n".join(sources(notebook(number), "code"))
    solution = "\n".join(sources(notebook(number, solutions=True), "code"))
    assert solution.count("assert reveal(my_prediction") == code.count("reveal(my_prediction")
    assert "my_prediction = None" not in solution


@pytest.mark.parametrize("number", NUMBERS)
def test_stored_without_outputs(number):
    for nb in (notebook(number), notebook(number, solutions=True)):
        for cell in nb.cells:
            if cell.cell_type == "code":
                assert cell.outputs == [] and cell.execution_count is None


# ------------------------------------------------------------------ the course page

ROOT = NOTEBOOKS.parent
COURSE = ROOT / "docs" / "course.md"


def course_figure_module():
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "course_figure", ROOT / "docs" / "make_course_figure.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_course_page_and_the_readme_list_every_notebook():
    course, readme = COURSE.read_text(), (NOTEBOOKS / "README.md").read_text()
    for path in sorted(NOTEBOOKS.glob("[0-9][0-9]_*.ipynb")):
        assert f"`{path.name}`" in readme, path.name
        assert f"(notebooks/{path.name})" in course, path.name
        assert f"### {path.name[:2]} · " in course, path.name


def test_the_course_tables_are_the_ones_computed_from_the_notebooks():
    # exercise counts from EXERCISES, the prerequisites from the figure's edges, the times
    # from the measured execution times (docs/course-times.json): regenerate them with
    # `python docs/make_course_figure.py --times` when a notebook changes
    module = course_figure_module()
    glance, runs = module.course_tables(json.loads(module.TIMES.read_text()))
    course = COURSE.read_text()
    assert glance in course
    assert runs in course
    assert set(module.NOTEBOOKS) == {p.name[:2] for p in NOTEBOOKS.glob("[0-9][0-9]_*.ipynb")}


@pytest.mark.parametrize("number", NUMBERS)
def test_every_open_question_has_a_rubric(number):
    markdown = "\n".join(sources(notebook(number), "markdown"))
    asked = re.findall(r"\*\*Exercise (\d+)\.\*\*\s*Open question", markdown)
    assert asked, f"notebook {number} has no open question"
    course = COURSE.read_text()
    for k in asked:
        assert f"**{number}, Exercise {k}**" in course, f"no rubric for {number} Exercise {k}"
