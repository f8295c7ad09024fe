"""mkdocs hooks: the equation index page, and the notebooks executed for the site.

1. A page that contains the marker ``<!-- EQUATION_INDEX -->`` gets it replaced
   by a table: each paper equation, its restored form, the function that
   implements it, the library modules that call that function, and the tests
   that exercise it. The table is computed at every build, so it cannot drift
   from the code.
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


def _mentions(name: str, folder: str) -> list[Path]:
    """Files under ``folder`` that import curiousq.equations and use ``name``."""
    pattern = re.compile(rf"\b{re.escape(name)}\b")
    found = []
    for path in _python_files(folder):
        text = path.read_text(encoding="utf-8")
        if _uses_equations(text) and pattern.search(text):
            found.append(path)
    return found


def _tests_using(name: str, number: str) -> list[str]:
    """``file::test`` for each test function whose source (decorators included) names ``name``.

    A test parametrised over the registry itself (its decorators name
    ``EQUATIONS``) checks every equation: it is listed as ``test[number]``.
    """
    found = []
    word = re.compile(rf"\b{re.escape(name)}\b")
    for path in _python_files("tests"):
        text = path.read_text(encoding="utf-8")
        if not _uses_equations(text):
            continue
        lines = text.splitlines()
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.FunctionDef) and node.name.startswith("test_"):
                first = min([node.lineno] + [d.lineno for d in node.decorator_list])
                decorators = "\n".join(lines[first - 1 : node.lineno])
                if "parametrize" in decorators and "EQUATIONS" in decorators:
                    found.insert(0, f"{path.relative_to(ROOT).as_posix()}::{node.name}[{number}]")
                elif word.search("\n".join(lines[first - 1 : node.end_lineno])):
                    found.append(f"{path.relative_to(ROOT).as_posix()}::{node.name}")
    return found


def equation_index_markdown() -> str:
    from curiousq.equations import EQUATIONS

    lines = [
        "| eq. | what | restored form | function | used in | tests |",
        "|---|---|---|---|---|---|",
    ]
    for eq in EQUATIONS.values():
        name = eq.function.__name__
        users = [
            p.relative_to(ROOT).as_posix()
            for p in _mentions(name, "curiousq")
            if p.name != "equations.py"
        ]
        tests = _tests_using(name, eq.number)
        lines.append(
            f"| {eq.number} | {eq.title} | ${eq.latex}$ | "
            f"[`{name}`][curiousq.equations.{name}] | "
            f"{'<br>'.join(f'`{u}`' for u in users) or '—'} | "
            f"{'<br>'.join(f'`{t}`' for t in tests[:4]) or '**none**'}"
            f"{f' (+{len(tests) - 4} more)' if len(tests) > 4 else ''} |"
        )
    return "\n".join(lines)


def on_page_markdown(markdown: str, page, config, files) -> str:
    if MARKER in markdown:
        markdown = markdown.replace(MARKER, equation_index_markdown())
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


POLL_SLICE = 1.0  # seconds: the longest single wait for a kernel message


def _sliced(get_msg):
    """``get_msg(timeout)`` of a kernel channel, waiting in slices of :data:`POLL_SLICE` seconds.

    After a cell that displays ipywidgets, the asynchronous ZeroMQ poll in
    jupyter_client sometimes misses the reply that has already arrived and
    wakes only when its timeout ends (nbclient issue 312): with
    mkdocs-jupyter's unlimited timeout the build waited forever; with a
    300-second cell limit, the next cell started 300 s late (measured here).
    A fresh poll sees the waiting message at once, so waiting in short slices
    bounds the delay by the slice and keeps the caller's timeout.
    """
    import queue
    import time

    async def get_msg_in_slices(timeout: float | None = None):
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            left = POLL_SLICE if deadline is None else max(0.0, deadline - time.monotonic())
            try:
                return await get_msg(timeout=min(POLL_SLICE, left))
            except queue.Empty:
                if deadline is not None and time.monotonic() >= deadline:
                    raise

    return get_msg_in_slices


def patch_nbclient() -> None:
    """Make every ``nbclient.NotebookClient`` wait for kernel messages in short slices.

    Applied in the docs build's child processes and, by ``conftest.py``, in
    the test session (nbmake runs the notebooks with nbclient too). See
    :func:`_sliced`.
    """
    from nbclient import NotebookClient
    from nbclient.util import run_sync

    if getattr(NotebookClient, "_curiousq_sliced", False):
        return
    start = NotebookClient.async_start_new_kernel_client

    async def start_with_sliced_polling(self):
        kc = await start(self)
        kc.shell_channel.get_msg = _sliced(kc.shell_channel.get_msg)
        kc.iopub_channel.get_msg = _sliced(kc.iopub_channel.get_msg)
        return kc

    NotebookClient.async_start_new_kernel_client = start_with_sliced_polling
    NotebookClient.start_new_kernel_client = run_sync(start_with_sliced_polling)
    NotebookClient._curiousq_sliced = True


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
