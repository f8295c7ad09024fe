"""mkdocs hooks: the equation index page, and the notebooks executed for the site.

1. A page that contains the marker ``<!-- EQUATION_INDEX -->`` gets it replaced
   by a table: each paper equation, its restored form, the function that
   implements it, the library modules that call that function (or its
   unchecked twin in ``curiousq.equations.core``), the tests that exercise
   it, the notebook cell that builds it by hand and asserts it against the
   function, and the guide pages that teach it. The table is computed at
   every build, so it cannot drift from the code.
2. Every notebook page is executed here, before mkdocs-jupyter renders it
   (which is configured with ``execute: false``). mkdocs-jupyter's own
   execution has no time limit, so a kernel that stops answering (seen once
   in CI: the build waited until CI's time ran out) would hang the build; here
   each notebook runs in a child process of its own (two at a time), each cell
   has :data:`CELL_TIMEOUT` seconds and the notebook :data:`NOTEBOOK_TIMEOUT`,
   a notebook whose kernel hangs or dies is run again in a fresh process
   (:data:`ATTEMPTS` tries in all), and an error in a cell fails the build.
   The executed copy is cached under ``.cache/executed-notebooks`` by a hash
   of the notebook, of the library's sources and of ``CURIOUSQ_QUICK``, so a
   rebuild re-runs only what changed.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import logging
import os
import re
import signal
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from curiousq.grading import POLL_SLICE as POLL_SLICE  # the tests read it here
from curiousq.grading import patch_nbclient, sliced_get_msg

MARKER = "<!-- EQUATION_INDEX -->"
ROOT = Path(__file__).resolve().parent.parent
EXECUTED = ROOT / ".cache" / "executed-notebooks"
CELL_TIMEOUT = 300  # seconds per cell (as nbmake); the slowest takes about a minute in quick mode
NOTEBOOK_TIMEOUT = 900  # seconds per notebook, kernel start and shutdown included
ATTEMPTS = 2
log = logging.getLogger("mkdocs.hooks.notebooks")


def _python_files(folder: str) -> list[Path]:
    return sorted((ROOT / folder).rglob("*.py"))


def _uses_equations(text: str) -> bool:
    return "curiousq.equations" in text or "from curiousq import equations" in text


def _equation_aliases(tree: ast.AST) -> tuple[set[str], dict[str, str]]:
    """How a module refers to curiousq.equations (or its unchecked twin, curiousq.equations.core):
    the names bound to either module, and ``{local name: function name}`` for the
    functions it imports from them."""
    packages = ("curiousq.equations", "curiousq.equations.core")
    modules, functions = set(), {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name in packages:
                    modules.add(alias.asname or alias.name)
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            for alias in node.names:
                if (node.module, alias.name) in (
                    ("curiousq", "equations"),
                    ("curiousq.equations", "core"),
                ):
                    modules.add(alias.asname or alias.name)
                elif node.module in packages:
                    functions[alias.asname or alias.name] = alias.name
    return modules, functions


def _calls_equation(node: ast.AST, names: set[str], aliases: tuple[set[str], dict]) -> bool:
    """Whether ``node``'s code refers to a curiousq.equations function among ``names``
    (``equations.name``, ``eq.name``, or a name imported from the module)."""
    modules, functions = aliases
    for sub in ast.walk(node):
        if isinstance(sub, ast.Attribute) and sub.attr in names:
            if ast.unparse(sub.value) in modules:
                return True
        elif isinstance(sub, ast.Name) and functions.get(sub.id) in names:
            return True
    return False


@functools.cache
def _parsed(path: Path, mtime: float) -> tuple[str, ast.AST, tuple[set[str], dict]] | None:
    """Text, syntax tree and equation aliases of a file that uses curiousq.equations, else
    None (``mtime`` keys the cache: the index reads every file once per equation)."""
    text = path.read_text(encoding="utf-8")
    if not _uses_equations(text):
        return None
    tree = ast.parse(text)
    return text, tree, _equation_aliases(tree)


def _python_sources(folder: str) -> list[tuple[Path, str, ast.AST, tuple[set[str], dict]]]:
    """``(path, text, tree, aliases)`` of the files under ``folder`` that use the equations."""
    found = []
    for path in _python_files(folder):
        parsed = _parsed(path, path.stat().st_mtime)
        if parsed is not None:
            found.append((path, *parsed))
    return found


def _mentions(name: str, folder: str) -> list[Path]:
    """Files under ``folder`` that call the equation ``name`` (checked, or its ``core`` twin)."""
    return [
        path
        for path, _, tree, aliases in _python_sources(folder)
        if _calls_equation(tree, {name}, aliases)
    ]


def _equation_calls(node: ast.AST, aliases: tuple[set[str], dict]) -> set[str]:
    """The curiousq.equations functions ``node``'s code refers to (see :func:`_calls_equation`)."""
    modules, functions = aliases
    found = set()
    for sub in ast.walk(node):
        if isinstance(sub, ast.Attribute) and ast.unparse(sub.value) in modules:
            found.add(sub.attr)
        elif isinstance(sub, ast.Name) and sub.id in functions:
            found.add(functions[sub.id])
    return found


@functools.cache
def _test_functions(path: Path, mtime: float) -> list[tuple[str, bool, set[str]]]:
    """``(test name, parametrised over EQUATIONS, equation functions it calls)`` per test."""
    text, tree, aliases = _parsed(path, mtime)
    lines = text.splitlines()
    tests = []
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef) and node.name.startswith("test_"):
            first = min([node.lineno] + [d.lineno for d in node.decorator_list])
            decorators = "\n".join(lines[first - 1 : node.lineno])
            over_registry = "parametrize" in decorators and "EQUATIONS" in decorators
            calls = _equation_calls(node, aliases).union(
                *(_equation_calls(d, aliases) for d in node.decorator_list)
            )
            tests.append((node.name, over_registry, calls))
    return tests


def _tests_using(name: str, number: str) -> list[str]:
    """``file::test`` for each test function whose code (decorators included) calls ``name``.

    A test parametrised over the registry itself (its decorators name
    ``EQUATIONS``) checks every equation: it is listed as ``test[number]``.
    """
    found = []
    for path, *_ in _python_sources("tests"):
        where = path.relative_to(ROOT).as_posix()
        for test, over_registry, calls in _test_functions(path, path.stat().st_mtime):
            if over_registry:
                found.insert(0, f"{where}::{test}[{number}]")
            elif name in calls:
                found.append(f"{where}::{test}")
    return found


# "eq. 12", "Eq. 3-4", "eqs. 5, 8 and 9", "equation 26", "(eq. 10–11)"
_CITATION = re.compile(
    r"\b(?:eqs?|equations?)\.?\s*(\d+(?:\s*(?:[-–]|,|and|&)\s*\d+)*)", re.IGNORECASE
)


def cited_numbers(text: str) -> set[str]:
    """The equation numbers ``text`` cites; "ICM" when it names the overall ICM loss."""
    found = set()
    for group in _CITATION.findall(text):
        for part in re.split(r"\s*(?:,|and|&)\s*", group):
            lo, _, hi = re.sub(r"\s*[-–]\s*", "-", part).partition("-")
            found.update(str(n) for n in range(int(lo), int(hi or lo) + 1))
    if re.search(r"\b(?:overall|total|combined)\s+ICM\s+loss|\bicm_loss\b", text, re.I):
        found.add("ICM")
    return found


def _notebooks() -> list[Path]:
    return sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))


@functools.cache
def _notebook_cells(path: Path, mtime: float) -> list[tuple[str, str, ast.AST | None]]:
    """``(cell_type, source, syntax tree or None)`` of each cell (``mtime`` keys the cache).

    IPython's ``%magic`` and ``!shell`` lines are blanked before parsing."""
    import json

    cells = []
    for c in json.loads(path.read_text(encoding="utf-8"))["cells"]:
        source = "".join(c["source"]) if isinstance(c["source"], list) else c["source"]
        tree = None
        if c["cell_type"] == "code":
            python = re.sub(r"(?m)^\s*[%!].*$", "", source)
            try:
                tree = ast.parse(python)
            except SyntaxError:
                tree = None
        cells.append((c["cell_type"], source, tree))
    return cells


def notebook_checks(name: str, number: str) -> list[tuple[Path, int]]:
    """The notebook cells that build eq. ``number`` by hand and assert it against ``name``.

    A code cell counts when it calls the library function ``name`` (imported
    from curiousq.equations anywhere in the notebook), asserts (``assert`` or
    ``np.testing.assert_*``), and it or the markdown cells directly above it
    cite eq. ``number``. Returns ``(notebook, cell index from 1)`` pairs in
    reading order.
    """
    found = []
    for path in _notebooks():
        cells = _notebook_cells(path, path.stat().st_mtime)
        modules, functions = set(), {}
        for _, _, tree in cells:
            if tree is not None:
                m, f = _equation_aliases(tree)
                modules |= m
                functions |= f
        for i, (_, source, tree) in enumerate(cells):
            if tree is None or "assert" not in source:
                continue
            if not _calls_equation(tree, {name}, (modules, functions)):
                continue
            context = [source]
            j = i - 1
            while j >= 0 and cells[j][0] == "markdown":
                context.append(cells[j][1])
                j -= 1
            if number in cited_numbers("\n".join(context)):
                found.append((path, i + 1))
    return found


@functools.cache
def _cell_ids(path: Path, mtime: float) -> list[str | None]:
    """The ``id`` of each cell (nbformat 4.5), ``None`` where a cell has none."""
    import json

    return [c.get("id") for c in json.loads(path.read_text(encoding="utf-8"))["cells"]]


def notebook_link(path: Path, cell: int) -> str:
    """The docs link to cell ``cell`` (from 1) of a notebook: its page, at the cell's anchor.

    nbconvert's HTML gives every cell with an id the anchor ``cell-id=<id>``."""
    cell_id = _cell_ids(path, path.stat().st_mtime)[cell - 1]
    return f"notebooks/{path.name}" + (f"#cell-id={cell_id}" if cell_id else "")


def guide_pages(name: str) -> list[Path]:
    """The guide pages (``docs/guide/*.md``) that name the function ``name`` in inline code."""
    word = re.compile(rf"\b{re.escape(name)}\b")
    found = []
    for path in sorted((ROOT / "docs" / "guide").glob("*.md")):
        text = re.sub(r"(?ms)^[ \t]*```.*?^[ \t]*```", "", path.read_text(encoding="utf-8"))
        if any(word.search(span) for span in re.findall(r"`([^`]+)`", text)):
            found.append(path)
    return found


def equation_index_rows() -> list[dict[str, object]]:
    """One dict per registry entry, in order: what the index page shows of it."""
    from curiousq.equations import EQUATIONS

    rows = []
    for eq in EQUATIONS.values():
        name = eq.function.__name__
        rows.append(
            {
                "number": eq.number,
                "title": eq.title,
                "latex": eq.latex,
                "function": name,
                "users": [
                    p.relative_to(ROOT).as_posix()
                    for p in _mentions(name, "curiousq")
                    if p.parent.name != "equations"
                ],
                "tests": _tests_using(name, eq.number),
                "notebooks": notebook_checks(name, eq.number),
                "guides": guide_pages(name),
            }
        )
    return rows


def _per_file(tests: list[str]) -> list[str]:
    """``file (n)`` for each test file in ``file::test`` entries, in order of appearance."""
    counts: dict[str, int] = {}
    for test in tests:
        where = test.split("::")[0]
        counts[where] = counts.get(where, 0) + 1
    return [f"`{where}` ({n})" for where, n in counts.items()]


def equation_forms_markdown() -> str:
    """The first table of the index: each equation's number, name and restored form."""
    from curiousq.equations import EQUATIONS

    lines = ["| eq. | what | restored form |", "|---|---|---|"]
    lines += [f"| {e.number} | {e.title} | ${e.latex}$ |" for e in EQUATIONS.values()]
    return "\n".join(lines)


def equation_index_markdown() -> str:
    """The second table: where each equation is taught, implemented, used and tested.

    Cells stay short (modules without ``curiousq/``, tests counted per file) so
    that the table fits the page."""
    lines = [
        "| eq. | notebook | guide | function | used in | tests |",
        "|---|---|---|---|---|---|",
    ]
    for row in equation_index_rows():
        name = row["function"]
        users = [u.removeprefix("curiousq/") for u in row["users"]]
        notebooks = [
            f"[{p.stem[:2]}&nbsp;·&nbsp;cell&nbsp;{cell}]({notebook_link(p, cell)})"
            for p, cell in row["notebooks"][:2]
        ]
        guides = [f"[{p.stem}](guide/{p.name})" for p in row["guides"]]
        lines.append(
            f"| {row['number']} | {'<br>'.join(notebooks) or '**none**'} | "
            f"{', '.join(guides) or '**none**'} | "
            f"[`{name}`][curiousq.equations.{name}] | "
            f"{'<br>'.join(f'`{u}`' for u in users) or '—'} | "
            f"{'<br>'.join(_per_file(row['tests'])) or '**none**'} |"
        )
    return "\n".join(lines)


def on_page_markdown(markdown: str, page, config, files) -> str:
    if MARKER in markdown:
        tables = (
            f"{equation_forms_markdown()}\n\n## Where each is taught, implemented and tested\n\n"
            f"{equation_index_markdown()}"
        )
        markdown = markdown.replace(MARKER, tables)
    return markdown


# ---------------------------------------------------------------- executed notebooks
@functools.cache
def _library_digest() -> bytes:
    """A hash of the library's sources and shipped maps (read once per build, not per notebook)."""
    digest = hashlib.sha256()
    for path in _python_files("curiousq"):
        digest.update(path.relative_to(ROOT).as_posix().encode())
        digest.update(path.read_bytes())
    for path in sorted((ROOT / "curiousq").rglob("*.txt")):  # the shipped maps
        digest.update(path.read_bytes())
    return digest.digest()


def notebook_key(notebook: Path) -> str:
    """A hash of everything a notebook's outputs depend on: itself, the library, the mode."""
    digest = hashlib.sha256(notebook.read_bytes())
    digest.update(_library_digest())
    digest.update(f"quick={os.environ.get('CURIOUSQ_QUICK', '')}".encode())
    return digest.hexdigest()[:20]


class NotebookHung(RuntimeError):
    """The kernel stopped answering, died, or a cell ran past its time limit (retried)."""


class NotebookFailed(RuntimeError):
    """A cell raised an error (not retried: the notebook is wrong)."""


# The kernel-message polling fix lives in the package (the grader needs it too).
_sliced = sliced_get_msg


def _execute_here(notebook: Path, out: Path, timeout: int) -> None:
    """Run ``notebook`` in a fresh kernel, in this process; write it with outputs to ``out``."""
    import nbformat
    from nbclient import NotebookClient

    patch_nbclient()
    nb = nbformat.read(notebook, as_version=4)
    client = NotebookClient(
        nb,
        timeout=timeout,
        kernel_name="python3",
        allow_errors=False,
        store_widget_state=True,  # widgets render (static) on the site
        resources={"metadata": {"path": str(notebook.resolve().parent)}},
    )
    client.execute()
    from curiousq.files import atomic_write

    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(out, "w") as f:
        nbformat.write(nb, f)


def execute_notebook(
    notebook: Path, out: Path, timeout: int = CELL_TIMEOUT, wall: int = NOTEBOOK_TIMEOUT
) -> None:
    """Run ``notebook`` top to bottom and write it, outputs included, to ``out`` (atomically).

    It runs in a child process of its own (a fresh client, ZeroMQ context and
    event loop for each notebook), killed after ``wall`` seconds; each cell
    has ``timeout`` seconds. Raises :class:`NotebookFailed` when a cell raises
    and :class:`NotebookHung` when a cell or the whole notebook runs out of
    time or the kernel dies.
    """
    cmd = [sys.executable, __file__, str(notebook), str(out), str(timeout)]
    with subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True
    ) as proc:
        try:
            output, _ = proc.communicate(timeout=wall)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)  # its kernel exits when it sees its parent gone
            proc.communicate()
            raise NotebookHung(f"{notebook.name}: not done after {wall} s") from None
    if proc.returncode == _FAILED:
        raise NotebookFailed(f"{notebook.name}: a cell raised an error:\n{output}")
    if proc.returncode != 0:
        raise NotebookHung(f"{notebook.name}: exit code {proc.returncode}:\n{output[-3000:]}")


_FAILED = 2  # the child's exit code when a cell raised


def executed_copy(notebook: Path, attempts: int = ATTEMPTS) -> Path:
    """The cached executed copy of ``notebook``, executing it (with retries on a hang) if needed."""
    out = EXECUTED / notebook_key(notebook) / notebook.name
    if out.exists():
        log.info("executed notebook from cache: %s", notebook.name)
        return out
    for attempt in range(1, attempts + 1):
        log.info("executing %s (attempt %d of %d)", notebook.name, attempt, attempts)
        try:
            execute_notebook(notebook, out)
            return out
        except NotebookHung as exc:  # a cell's own error (NotebookFailed) is not retried
            if attempt == attempts:
                raise NotebookHung(f"{notebook.name}: hung in {attempts} attempts: {exc}") from exc
            # info, not a warning: a strict build fails on warnings, and this one recovered
            log.info("%s; running it again in a fresh kernel", exc)
    raise AssertionError("unreachable")


def on_files(files, config):
    """Execute every notebook of the site before the pages are built, two at a time."""
    notebooks = [Path(f.abs_src_path) for f in files if f.src_uri.endswith(".ipynb")]
    with ThreadPoolExecutor(max_workers=min(2, os.cpu_count() or 1)) as pool:
        list(pool.map(executed_copy, notebooks))  # re-raises the first failure
    return files


def on_pre_page(page, config, files):
    if page.file.src_uri.endswith(".ipynb"):
        page.file.abs_src_path = str(executed_copy(Path(page.file.abs_src_path)))
    return page


# what mkdocs.plugins.event_priority(100) sets: run before mkdocs-jupyter renders the page
# (set by hand so that the tests can import this file without mkdocs)
on_pre_page.mkdocs_priority = 100


if __name__ == "__main__":  # the child process of execute_notebook: NOTEBOOK OUT TIMEOUT
    from nbclient.exceptions import CellExecutionError

    try:
        _execute_here(Path(sys.argv[1]), Path(sys.argv[2]), int(sys.argv[3]))
    except CellExecutionError as exc:
        print(exc)
        sys.exit(_FAILED)
