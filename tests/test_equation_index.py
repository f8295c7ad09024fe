"""The generated equation index: all 26 equations, each with its four pieces.

Each paper equation must have (1) a public function in ``curiousq.equations``
whose docstring cites it, (2) a test that calls that function, (3) a notebook
cell that builds it by hand and asserts it against the function, and (4) a
guide page that names the function. ``NOTEBOOK_GAPS`` lists the equations
whose notebook cell is still to be written; the test fails when a listed one
gets its cell (take it off the list) as well as when an unlisted one loses it,
so the list can only shrink.
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

import curiousq.equations
from curiousq.equations import EQUATIONS

ROOT = Path(__file__).resolve().parent.parent
NUMBERS = [str(n) for n in range(1, 27)]
ALL = [*NUMBERS, "ICM"]

# equations whose notebook cell (builds it by hand, asserts against the function) is missing
NOTEBOOK_GAPS: set[str] = set()


@pytest.fixture(scope="module")
def hooks():
    spec = importlib.util.spec_from_file_location("mkdocs_hooks", ROOT / "tools/mkdocs_hooks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def rows(hooks):
    return {row["number"]: row for row in hooks.equation_index_rows()}


def test_the_registry_lists_the_26_equations_in_order_then_the_icm_loss():
    assert list(EQUATIONS) == ALL


@pytest.mark.parametrize("number", ALL)
def test_every_equation_has_a_public_documented_function(number):
    function = EQUATIONS[number].function
    name = function.__name__
    assert not name.startswith("_")
    assert getattr(curiousq.equations, name) is function
    doc = function.__doc__ or ""
    assert "Examples" in doc, f"eq. {number}: {name} has no runnable example"
    if number != "ICM":
        cited = re.findall(r"[Ee]q\. (\d+)(?:-(\d+))?", doc)
        numbers = {str(n) for lo, hi in cited for n in range(int(lo), int(hi or lo) + 1)}
        assert number in numbers, f"{name}'s docstring does not cite eq. {number}"


@pytest.mark.parametrize("number", ALL)
def test_every_equation_has_a_test_that_calls_its_function(rows, number):
    named = [t for t in rows[number]["tests"] if not t.endswith(f"[{number}]")]
    assert named, f"eq. {number}: no test calls {rows[number]['function']} by name"


@pytest.mark.parametrize("number", ALL)
def test_every_equation_has_a_notebook_cell_that_checks_it(rows, number):
    cells = rows[number]["notebooks"]
    if number in NOTEBOOK_GAPS:
        assert not cells, f"eq. {number} now has a notebook cell {cells}: remove it from the gaps"
    else:
        assert cells, f"eq. {number}: no notebook cell builds it and asserts against the library"


def test_the_notebook_gaps_are_only_equations():
    assert NOTEBOOK_GAPS <= set(NUMBERS)


@pytest.mark.parametrize("number", ALL)
def test_every_equation_is_taught_on_a_guide_page(rows, number):
    assert rows[number]["guides"], f"eq. {number}: no guide page names {rows[number]['function']}"


def test_the_index_page_is_generated_with_one_row_per_equation(hooks):
    page = (ROOT / "docs" / "equations-index.md").read_text(encoding="utf-8")
    assert hooks.MARKER in page
    assert "shared/" not in page
    out = hooks.on_page_markdown(page, page=None, config=None, files=None)
    headers = {
        "| eq. | what | restored form |": hooks.equation_forms_markdown(),
        "| eq. | notebook | guide | function | used in | tests |": hooks.equation_index_markdown(),
    }
    for header, table in headers.items():
        assert header in out
        lines = table.splitlines()
        assert lines[0] == header
        body = lines[2:]
        assert [r.split("|")[1].strip() for r in body] == ALL
        width = header.count("|") - 1
        for row in body:
            assert len(row.strip("|").split("|")) == width, row  # no stray "|" in a formula
            assert "**none**" not in row, row


def test_used_in_follows_the_unchecked_twin(rows):
    # the agent calls equations.core.double_q_target, the Double DQN target minus its checks
    assert "curiousq/agents/agent.py" in rows["4"]["users"]
    # and a file naming an attribute "forward_model" does not count as using eq. 19
    assert "curiousq/curiosity/icm.py" not in rows["19"]["users"]


def test_notebook_links_point_at_checking_cells(rows, hooks):
    import json

    for number in ["1", "2", "4", "23"]:
        for path, cell in rows[number]["notebooks"]:
            source = "".join(json.loads(path.read_text())["cells"][cell - 1]["source"])
            assert "assert" in source and rows[number]["function"] in source


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("eq. 12", {"12"}),
        ("Eq. 3-4 and eq. 24", {"3", "4", "24"}),
        ("eqs. 5, 8 and 9", {"5", "8", "9"}),
        ("(equation 26)", {"26"}),
        ("Eq. 13–15", {"13", "14", "15"}),
        ("the overall ICM loss", {"ICM"}),
        ("a frequency of 12 Hz; see section 3", set()),
    ],
)
def test_cited_numbers(hooks, text, expected):
    assert hooks.cited_numbers(text) == expected


def test_a_cell_without_an_assert_or_a_citation_does_not_count(hooks, tmp_path, monkeypatch):
    import nbformat

    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_code_cell("from curiousq import equations as E"),
        nbformat.v4.new_markdown_cell("Eq. 8, by hand:"),
        nbformat.v4.new_code_cell("assert E.state_value(q) == q.max()"),
        nbformat.v4.new_code_cell("E.state_value(q)  # eq. 8, but no check"),
        nbformat.v4.new_code_cell("assert E.state_value(q) == 1  # no equation cited"),
        nbformat.v4.new_code_cell("assert icm.state_value(q) == 1  # eq. 8: not the library's"),
    ]
    folder = tmp_path / "notebooks"
    folder.mkdir()
    nbformat.write(nb, folder / "00_x.ipynb")
    monkeypatch.setattr(hooks, "ROOT", tmp_path)
    assert hooks.notebook_checks("state_value", "8") == [(folder / "00_x.ipynb", 3)]


def test_the_equations_guide_snippets_run():
    text = (ROOT / "docs" / "guide" / "equations.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```python\n(.*?)^```", text, re.M | re.S)
    assert blocks
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "equations.md", "exec"), namespace)


def test_notebook_links_carry_the_cells_anchor(rows, hooks):
    import json

    path, cell = rows["1"]["notebooks"][0]
    cell_id = json.loads(path.read_text())["cells"][cell - 1]["id"]
    assert hooks.notebook_link(path, cell) == f"notebooks/{path.name}#cell-id={cell_id}"
    assert f"#cell-id={cell_id})" in hooks.equation_index_markdown()
