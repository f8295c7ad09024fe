"""Grade a student's filled notebook (``curiousq grade NOTEBOOK.ipynb``).

The notebook is executed top to bottom in a fresh Jupyter kernel
(``python3``), in a child process of its own, with a time limit for the
whole notebook, in quick mode (``CURIOUSQ_QUICK=1``) and in the notebook's
own folder. Cells that raise do not stop it: the next cell runs, as when a
student runs every cell. Every :func:`curiousq.exercises.check` the notebook
calls appends its result to a grade log (the environment variable
``CURIOUSQ_GRADE_LOG``, see :mod:`curiousq.exercises.engine`), which is read
afterwards: each exercise of the notebook (every entry of
:data:`curiousq.exercises.EXERCISES` whose ``notebook`` matches) scores 1
when its last check passed and 0 otherwise (failed, not done, never run), with
the reason, and the number of hints it read (``hint(name, k)``: rung k).
Hints do not change the score.

Exit status of ``curiousq grade``: 0 when the notebook ran and no cell raised;
1 when it ran but some cells raised (a failed check raises too); 2 when it
could not be graded (not a notebook, no exercises, the kernel did not start);
3 when it ran out of time (the exercises checked before that still count).
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from curiousq.validate import finite_number

EXIT_OK, EXIT_CELL_ERRORS, EXIT_NOT_GRADED, EXIT_TIMEOUT = 0, 1, 2, 3

DEFAULT_TIMEOUT = 900.0
"""Seconds for the whole notebook, the kernel's start included."""

KILL_GRACE = 60.0
"""Seconds the child gets past the limit to stop its kernel before it is killed."""


class NotGradable(ValueError):
    """The file cannot be graded (not a notebook, or not one with exercises)."""


@dataclass
class ExerciseScore:
    """One exercise's score: 1 when its last check passed, else 0, and why."""

    exercise: str
    kind: str
    score: int
    status: str  # passed / failed / not-done / not-run
    message: str
    hints: int = 0  # the highest rung of its hint ladder the student read


@dataclass
class GradeReport:
    """The grade of one notebook: a score per exercise, the total, and what went wrong."""

    file: str
    notebook: str
    exercises: list[ExerciseScore]
    seconds: float
    timed_out: bool = False
    problem: str = ""  # why the notebook could not run to its end ("" when it did)
    cell_errors: list[dict] = field(default_factory=list)

    @property
    def total(self) -> int:
        return sum(e.score for e in self.exercises)

    @property
    def maximum(self) -> int:
        return len(self.exercises)

    @property
    def exit_code(self) -> int:
        if self.timed_out:
            return EXIT_TIMEOUT
        if self.problem:
            return EXIT_NOT_GRADED
        return EXIT_CELL_ERRORS if self.cell_errors else EXIT_OK

    def to_dict(self) -> dict:
        return {
            "file": self.file,
            "notebook": self.notebook,
            "total": self.total,
            "max": self.maximum,
            "seconds": round(self.seconds, 1),
            "timed_out": self.timed_out,
            "problem": self.problem,
            "cell_errors": self.cell_errors,
            "exercises": [asdict(e) for e in self.exercises],
        }

    def text(self) -> str:
        lines = [f"{self.file} (notebook {self.notebook}), ran {self.seconds:.0f} s"]
        if self.problem:
            lines.append(f"  problem: {self.problem}")
        width = max([len(e.exercise) for e in self.exercises] + [8])
        for e in self.exercises:
            first = e.message.strip().splitlines()[0] if e.message.strip() else ""
            read = f" (read {e.hints} hint{'s' if e.hints > 1 else ''})" if e.hints else ""
            lines.append(f"  {e.exercise:<{width}}  {e.score}/1  {e.status}{read}: {first}")
        for err in self.cell_errors:  # the first line: --json has the whole message
            first = (err["evalue"].strip().splitlines() or [""])[0]
            lines.append(f"  cell {err['cell']} raised {err['ename']}: {first}")
        lines.append(f"total {self.total}/{self.maximum}")
        return "\n".join(lines)


# ------------------------------------------------------------------ reading the notebook


def require_jupyter() -> None:
    """:class:`NotGradable` unless nbformat and nbclient (the ``notebooks`` extra) are installed."""
    import importlib.util

    missing = [
        m for m in ("nbformat", "nbclient", "ipykernel") if importlib.util.find_spec(m) is None
    ]
    if missing:
        raise NotGradable(
            f"curiousq grade needs {', '.join(missing)}: pip install 'curiousq[notebooks]'"
        )


def read_notebook(path: str | os.PathLike) -> object:
    """The notebook at ``path`` (nbformat 4); :class:`NotGradable` if it is not one."""
    require_jupyter()
    import nbformat

    path = Path(path)
    if not path.is_file():
        raise NotGradable(f"notebook: {path} is not a file")
    try:
        return nbformat.read(path, as_version=4)
    except Exception as err:  # nbformat raises several kinds: JSON, validation, version
        raise NotGradable(f"notebook: {path} is not a Jupyter notebook ({err})") from None


_CHECK = re.compile(r"""check\(\s*["']([A-Za-z_][A-Za-z0-9_]*)["']""")


def checked_names(nb) -> dict[str, int]:
    """Exercise name -> the first cell that calls ``check("name", ...)`` (counted from 1)."""
    found: dict[str, int] = {}
    for i, cell in enumerate(nb.cells, start=1):
        if cell.cell_type == "code":
            for name in _CHECK.findall(cell.source):
                found.setdefault(name, i)
    return found


def notebook_number(path: Path, nb, exercises: dict) -> str:
    """The course notebook a file is: its name's two leading digits, else its check calls."""
    match = re.match(r"(\d\d)(?!\d)", path.name)
    numbers = {ex.notebook for ex in exercises.values()}
    if match and match.group(1) in numbers:
        return match.group(1)
    called = {exercises[n].notebook for n in checked_names(nb) if n in exercises}
    if len(called) == 1:
        return called.pop()
    raise NotGradable(
        f"notebook: cannot tell which course notebook {path.name} is (name it like "
        f"01_q_learning.ipynb, or pass --notebook NN; the graded notebooks are "
        f"{', '.join(sorted(numbers))})"
    )


# ------------------------------------------------------------------ running it (the child)


POLL_SLICE = 1.0  # seconds: the longest single wait for a kernel message


def sliced_get_msg(get_msg):
    """``get_msg(timeout)`` of a kernel channel, waiting in slices of :data:`POLL_SLICE` seconds.

    After a cell that displays ipywidgets, the asynchronous ZeroMQ poll in
    jupyter_client sometimes misses the reply that has already arrived and
    wakes only when its timeout ends (nbclient issue 312): with an unlimited
    timeout a run waits forever; with a 300-second cell limit, the next cell
    starts 300 s late. A fresh poll sees the waiting message at once, so
    waiting in short slices bounds the delay by the slice and keeps the
    caller's timeout.
    """
    import queue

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
    """Make every nbclient kernel client wait for messages through :func:`sliced_get_msg`.

    Used by the grader's child process and by the docs build
    (``tools/mkdocs_hooks.py``); patching twice does nothing.
    """
    from nbclient import NotebookClient
    from nbclient.util import run_sync

    if getattr(NotebookClient, "_curiousq_sliced", False):
        return
    start = NotebookClient.async_start_new_kernel_client

    async def start_with_sliced_polling(self):
        kc = await start(self)
        kc.shell_channel.get_msg = sliced_get_msg(kc.shell_channel.get_msg)
        kc.iopub_channel.get_msg = sliced_get_msg(kc.iopub_channel.get_msg)
        return kc

    NotebookClient.async_start_new_kernel_client = start_with_sliced_polling
    NotebookClient.start_new_kernel_client = run_sync(start_with_sliced_polling)
    NotebookClient._curiousq_sliced = True


def execute(notebook: Path, summary: Path, limit: float) -> None:
    """Run ``notebook`` in a fresh kernel, past failing cells, within ``limit`` seconds.

    Writes to ``summary`` (JSON) what each cell did and why the run stopped
    early, if it did. This runs in the child process of :func:`grade`.
    """
    import nbformat
    from nbclient import NotebookClient
    from nbclient.exceptions import CellTimeoutError, DeadKernelError

    from curiousq.files import atomic_write

    patch_nbclient()
    deadline = time.monotonic() + limit
    nb = nbformat.read(notebook, as_version=4)
    state = {"current": None, "stopped": "", "run": []}

    def on_cell_start(cell, cell_index, **kwargs):
        state["current"] = cell_index
        state["run"].append(cell_index)

    client = NotebookClient(
        nb,
        timeout_func=lambda cell: max(1.0, deadline - time.monotonic()),
        kernel_name="python3",
        allow_errors=True,
        resources={"metadata": {"path": str(notebook.resolve().parent)}},
        on_cell_start=on_cell_start,
    )

    def where() -> str:
        return "" if state["current"] is None else f" at cell {state['current'] + 1}"

    try:
        client.execute()
    except CellTimeoutError:
        state["stopped"] = "timeout" + where()
    except DeadKernelError as err:
        state["stopped"] = f"the kernel died{where()} ({err})"
    except Exception as err:  # the kernel did not start, or the client failed
        state["stopped"] = f"the notebook could not run: {type(err).__name__}: {err}"
    cells = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        errors = [o for o in cell.get("outputs", []) if o.get("output_type") == "error"]
        ename, evalue = (errors[0]["ename"], errors[0]["evalue"]) if errors else ("", "")
        if state["stopped"].startswith("timeout") and i == state["current"]:
            ename, evalue = "TimeoutError", f"stopped at the time limit ({limit:g} s)"
        # cells are counted from 1, markdown included, as a reader counts them
        cells.append({"cell": i + 1, "ran": i in state["run"], "ename": ename, "evalue": evalue})
    with atomic_write(summary, "w") as out:
        json.dump({"stopped": state["stopped"], "cells": cells}, out)


# ------------------------------------------------------------------ grading (the parent)


def _run_child(notebook: Path, summary: Path, log: Path, limit: float) -> str:
    """Execute the notebook in a child process; return "" or why it was stopped."""
    env = dict(os.environ)
    env.update({"CURIOUSQ_QUICK": "1", "CURIOUSQ_GRADE_LOG": str(log), "MPLBACKEND": "Agg"})
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env.setdefault(name, "1")
    cmd = [sys.executable, "-m", "curiousq.grading", str(notebook), str(summary), str(limit)]
    with subprocess.Popen(
        cmd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    ) as proc:
        try:
            output, _ = proc.communicate(timeout=limit + KILL_GRACE)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)  # its kernel exits when it sees its parent gone
            proc.communicate()
            return f"timeout: not done after {limit + KILL_GRACE:.0f} s"
    if proc.returncode != 0 or not summary.exists():
        tail = (output or "").strip().splitlines()[-3:]
        return f"the notebook could not run (exit code {proc.returncode}): " + " | ".join(tail)
    return ""


def _read_log(log: Path, names: set[str]) -> tuple[dict[str, dict], dict[str, int]]:
    """The last check of each exercise (it counts), and the highest hint rung read of each."""
    results: dict[str, dict] = {}
    hints: dict[str, int] = {}
    if not log.exists():
        return results, hints
    for line in log.read_text(encoding="utf-8").splitlines():
        try:
            entry = json.loads(line)
        except json.JSONDecodeError:
            continue
        if not isinstance(entry, dict) or entry.get("exercise") not in names:
            continue
        name = entry["exercise"]
        if entry.get("status") == "hint":
            rung = re.match(r"hint (\d+)", str(entry.get("message", "")))
            hints[name] = max(hints.get(name, 0), int(rung.group(1)) if rung else 1)
        elif entry.get("status") in ("passed", "failed", "not-done"):
            results[name] = entry
    return results, hints


def grade(
    path: str | os.PathLike,
    timeout: float = DEFAULT_TIMEOUT,
    notebook: str | None = None,
) -> GradeReport:
    """Execute the notebook at ``path`` and score each of its exercises.

    Parameters
    ----------
    path : path of a ``.ipynb`` file
    timeout : float > 0
        Seconds for the whole notebook.
    notebook : str, optional
        The course notebook it is (``"01"``); default: the file name's two
        leading digits, else the notebook its ``check`` calls belong to.

    Raises
    ------
    NotGradable
        Not a notebook, or no way to tell which course notebook it is.
    """
    from curiousq.exercises import EXERCISES

    timeout = finite_number(timeout, "timeout", low=0, low_open=True)
    path = Path(path)
    nb = read_notebook(path)
    numbers = sorted({ex.notebook for ex in EXERCISES.values()})
    if notebook is None:
        notebook = notebook_number(path, nb, EXERCISES)
    elif notebook not in numbers:
        raise NotGradable(f"notebook: expected one of {', '.join(numbers)}, got {notebook!r}")
    ours = [ex for ex in EXERCISES.values() if ex.notebook == notebook]
    cells = checked_names(nb)
    start = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="curiousq-grade-") as tmp:
        summary, log = Path(tmp) / "summary.json", Path(tmp) / "grades.jsonl"
        problem = _run_child(path, summary, log, timeout)
        ran = json.loads(summary.read_text()) if summary.exists() else {"stopped": "", "cells": []}
        results, hints = _read_log(log, {ex.name for ex in ours})
    seconds = time.monotonic() - start
    problem = problem or ran["stopped"]
    timed_out = problem.startswith("timeout")
    if timed_out:
        problem = f"the notebook did not finish within {timeout:g} s ({problem})"
    by_cell = {c["cell"]: c for c in ran["cells"]}
    errors = [c for c in ran["cells"] if c["ename"]]
    scores = []
    for ex in ours:
        entry = results.get(ex.name)
        if entry is not None:
            status, message = entry["status"], entry["message"]
        else:
            status = "not-run"
            message = _why_not_run(ex.name, cells.get(ex.name), by_cell, problem)
        score = int(status == "passed")
        scores.append(
            ExerciseScore(ex.name, ex.kind, score, status, message, hints.get(ex.name, 0))
        )
    return GradeReport(
        file=path.name,
        notebook=notebook,
        exercises=scores,
        seconds=seconds,
        timed_out=timed_out,
        problem=problem,
        cell_errors=[{k: c[k] for k in ("cell", "ename", "evalue")} for c in errors],
    )


def _why_not_run(name: str, cell: int | None, by_cell: dict, problem: str) -> str:
    if cell is None:
        return f'the notebook has no check("{name}", ...) cell'
    info = by_cell.get(cell)
    if info is None or not info["ran"]:
        return f"its check cell (cell {cell}) did not run" + (f": {problem}" if problem else "")
    if info["ename"]:
        return f"its check cell (cell {cell}) raised {info['ename']}: {info['evalue']}"
    return f"its check cell (cell {cell}) ran but did not call check({name!r}, ...)"


def not_graded(path: str | os.PathLike, reason: str) -> GradeReport:
    """The report of a file that could not be graded: every exercise we can name scores 0."""
    from curiousq.exercises import EXERCISES

    path = Path(path)
    match = re.match(r"(\d\d)(?!\d)", path.name)
    number = match.group(1) if match else "?"
    ours = [ex for ex in EXERCISES.values() if ex.notebook == number]
    scores = [ExerciseScore(ex.name, ex.kind, 0, "not-run", reason) for ex in ours]
    return GradeReport(path.name, number, scores, 0.0, problem=reason)


def main(args) -> int:
    """``curiousq grade``: print the report (text or JSON); return the exit status."""
    try:
        report = grade(args.notebook, timeout=args.timeout, notebook=args.number)
    except (NotGradable, ValueError, TypeError) as err:  # not a notebook; a bad --timeout
        report = not_graded(args.notebook, str(err))
    print(json.dumps(report.to_dict(), indent=2) if args.json else report.text())
    return report.exit_code


if __name__ == "__main__":  # the child process of grade(): NOTEBOOK SUMMARY LIMIT
    execute(Path(sys.argv[1]), Path(sys.argv[2]), float(sys.argv[3]))
