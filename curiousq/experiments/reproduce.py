"""``curiousq reproduce``: every experiment of the paper's Section 4, from one command.

The work is split into *units* (:class:`~curiousq.experiments.units.Unit`:
one method on one map with one seed). Each experiment names the units it
reads (:func:`plan`); experiments share units (Table 2, the path figures and
the bar chart all read the same runs). :func:`run_units` maps the units that
have no valid record yet over any :class:`concurrent.futures.Executor` (a
process pool by default, or a Dask cluster's), and writes each record
atomically as soon as its unit finishes (:mod:`curiousq.experiments.records`),
so an interrupted run resumes where it stopped. A unit draws its random
numbers from its own seed, never from the order in which units run, so a
serial run, a process pool and a Dask cluster write identical records.
:func:`curiousq.experiments.report.write_report` then builds the tables, the
figures and ``report.md`` from the records alone.

Budgets (:data:`BUDGETS`): ``quick`` shows something true in a few minutes
on a laptop; ``full`` is the paper's protocol where this machine can afford it
(see each budget's ``note``).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import math
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tqdm.auto import tqdm

from curiousq.experiments.records import (
    RecordLock,
    check_record,
    load_json,
    lock_timeout,
    read_record,
    reject_record,
    spec_hash,
    write_record,
)
from curiousq.experiments.report import FIG9_METHODS
from curiousq.experiments.units import (
    METHODS,
    MOVING_METHODS,
    STATIC_METHODS,
    Unit,
    record_problem,
    run_unit,
)
from curiousq.validate import positive_int

STATIC_MAPS = tuple(f"{n}x{n}-{i}" for n in (20, 25, 30) for i in (1, 2, 3, 4))
MOVING_MAPS = tuple(f"25x25-moving-{i}" for i in (1, 2, 3, 4))
SIZES = (20, 25, 30)

EXPERIMENTS: dict[str, str] = {
    "table2": "Table 2: path length on the 12 static maps, every method, beside the paper's",
    "paths": "Figs 6-8: the paths of every method on the four maps of each size",
    "fig9": "Fig. 9: the agent against tabular Double Q, A* and Dijkstra on the 25x25 maps",
    "convergence": "Figs 10-13: the agents' length and return per episode, the metaheuristics' "
    "best cost per iteration",
    "fig14": "Fig. 14: mean path length per map size and method",
    "fig15": "Fig. 15: cumulative reward over training",
    "moving": "Figs 16-17: the agent and A* replanning with a moving obstacle",
}
"""The experiments of the paper's Section 4, by name."""

CONVERGENCE_METHODS = (
    "improved",
    "paper",
    "double_q",
    "ssa",
    "dbo",
    "pso",
    "ssa-astar",
    "dbo-astar",
    "pso-astar",
)
FIG15_METHODS = ("improved", "paper")


@dataclass(frozen=True)
class Budget:
    """How much work each method gets: the settings that go into every unit's spec.

    ``agent_maps`` restricts the deep agents and tabular Double Q to some maps
    (None: every map); ``moving_maps`` the moving-obstacle experiment.
    """

    name: str
    seeds: int
    improved: dict[str, Any]
    paper: dict[str, Any]
    double_q: dict[str, Any]
    metaheuristic: dict[str, Any]
    seeded_metaheuristic: dict[str, Any]
    moving_train: dict[str, Any]
    moving_eval: dict[str, Any]
    agent_maps: tuple[str, ...] | None = None
    moving_maps: tuple[str, ...] = MOVING_MAPS
    note: str = ""

    def settings(self, kind: str, method: str) -> dict[str, Any]:
        """The settings of ``method``'s units under this budget."""
        family = METHODS[method].family
        if kind == "moving":
            if method == "improved":
                return {**self.moving_train, **self.moving_eval}
            return dict(self.moving_eval)
        if family == "metaheuristic":
            return dict(self.seeded_metaheuristic if "-" in method else self.metaheuristic)
        if method in ("improved", "paper", "double_q"):
            return dict(getattr(self, method))
        return {}


BUDGETS: dict[str, Budget] = {
    "quick": Budget(
        name="quick",
        seeds=1,
        improved={"episodes": 400, "eval_every": 25, "stop_after_optimal": 3},
        paper={"episodes": 300, "eval_every": 25},
        double_q={"episodes": 3000, "eval_every": 50, "stop_after_optimal": 3},
        metaheuristic={"waypoints": 10, "pop_size": 30, "iterations": 100},
        seeded_metaheuristic={"waypoints": 15, "pop_size": 20, "iterations": 40},
        moving_train={"episodes": 400, "eval_every": 25, "stop_after_optimal": 3},
        moving_eval={"eval_episodes": 20, "eval_seed0": 10_000},
        agent_maps=("20x20-1", "20x20-2", "20x20-3", "20x20-4"),
        moving_maps=("25x25-moving-2",),
        note=(
            "quick: one seed; the planners on all 12 maps, the metaheuristics with 100 "
            "iterations; the agents and tabular Double Q on the four 20x20 maps only (at most "
            "400 improved episodes, stopped after 3 optimal evaluations in a row; 300 paper "
            "episodes), so Fig. 9 has no agent columns; the moving obstacle on 25x25-moving-2 "
            "only (the moving map the agent learns fastest), evaluated on 20 episodes."
        ),
    ),
    "full": Budget(
        name="full",
        seeds=3,
        improved={"episodes": 3000, "eval_every": 25, "stop_after_optimal": 5},
        paper={"episodes": 15_000, "eval_every": 250},
        double_q={"episodes": 10_000, "eval_every": 100, "stop_after_optimal": 5},
        metaheuristic={"waypoints": 10, "pop_size": 50, "iterations": 300},
        seeded_metaheuristic={"waypoints": 15, "pop_size": 20, "iterations": 40},
        moving_train={"episodes": 3000, "eval_every": 25, "stop_after_optimal": 5},
        moving_eval={"eval_episodes": 100, "eval_seed0": 10_000},
        note=(
            "full: three seeds on every map. The paper's agent trains Table 1's 15,000 "
            "episodes. The improved agent trains at most 3,000, not 15,000, and stops once 5 "
            "greedy evaluations in a row are optimal (the learning-results page shows the "
            "policy staying optimal after that); tabular Double Q at most "
            "10,000. The metaheuristics get 300 iterations of 50 individuals (the paper gives "
            "no setting). The moving obstacle: 100 evaluation episodes per map."
        ),
    ),
}
"""The budgets by name."""


def _check_names(kind: str, given: Iterable[str], known: Sequence[str]) -> tuple[str, ...]:
    given = tuple(given)
    unknown = [g for g in given if g not in known]
    if unknown:
        raise ValueError(
            f"unknown {kind} {', '.join(map(repr, unknown))}; known: {', '.join(known)}"
        )
    return given


def _maps_of(experiment: str) -> tuple[str, ...]:
    if experiment == "moving":
        return MOVING_MAPS
    if experiment == "fig9":
        return tuple(m for m in STATIC_MAPS if m.startswith("25x25"))
    if experiment == "fig15":
        return STATIC_MAPS
    return STATIC_MAPS


def _methods_of(experiment: str) -> tuple[str, ...]:
    return {
        "moving": MOVING_METHODS,
        "fig9": FIG9_METHODS,
        "convergence": CONVERGENCE_METHODS,
        "fig15": FIG15_METHODS,
    }.get(experiment, STATIC_METHODS)


MAX_SEEDS = 100
"""The most seeds a plan may ask for (the paper runs 3): more is refused before planning."""

MAX_UNITS = 20_000
"""The most units one plan may hold (``full`` with 3 seeds has about 500)."""


def plan(
    budget: str | Budget = "quick",
    *,
    only: Iterable[str] | None = None,
    maps: Iterable[str] | None = None,
    methods: Iterable[str] | None = None,
    seeds: int | None = None,
) -> dict[str, list[Unit]]:
    """The units each selected experiment reads: experiment name -> list of units.

    Parameters
    ----------
    budget : "quick", "full" or a Budget
    only : experiment names (default: all of :data:`EXPERIMENTS`)
    maps, methods : names to keep (default: all)
    seeds : int in [1, MAX_SEEDS], optional
        Seeds 0 .. seeds-1 of every seeded method (default: the budget's).
        Methods whose result does not depend on a seed (A*, Dijkstra, the
        any-angle optimum) run once, with seed 0.

    Raises
    ------
    ValueError
        An unknown name, ``seeds`` above :data:`MAX_SEEDS`, or a plan of more
        than :data:`MAX_UNITS` distinct units (counted before any is made).
    """
    if isinstance(budget, str):
        if budget not in BUDGETS:
            raise ValueError(f"unknown budget {budget!r}; known: {', '.join(BUDGETS)}")
        budget = BUDGETS[budget]
    if not isinstance(budget, Budget):
        raise TypeError(f"budget must be a budget name or a Budget, got {type(budget).__name__}")
    experiments = _check_names(
        "experiment", only if only is not None else EXPERIMENTS, tuple(EXPERIMENTS)
    )
    keep_maps = _check_names("map", maps, STATIC_MAPS + MOVING_MAPS) if maps is not None else None
    keep_methods = _check_names("method", methods, tuple(METHODS)) if methods is not None else None
    if seeds is None:
        seeds = budget.seeds
    seeds = positive_int(seeds, "seeds")
    if seeds > MAX_SEEDS:
        raise ValueError(
            f"seeds {seeds} is more than the limit of {MAX_SEEDS} (the paper runs 3); "
            "run more seeds as several folders, or raise reproduce.MAX_SEEDS from Python"
        )
    # what each experiment reads, without the seeds: (kind, map, method, seeded)
    cells: dict[str, list[tuple[str, str, str, bool]]] = {}
    for experiment in experiments:
        kind = "moving" if experiment == "moving" else "static"
        cells[experiment] = []
        for map_name in _maps_of(experiment):
            if keep_maps is not None and map_name not in keep_maps:
                continue
            if kind == "moving" and map_name not in budget.moving_maps:
                continue
            for method in _methods_of(experiment):
                if keep_methods is not None and method not in keep_methods:
                    continue
                info = METHODS[method]
                if (
                    kind == "static"
                    and info.family in ("agent", "tabular")
                    and budget.agent_maps is not None
                    and map_name not in budget.agent_maps
                ):
                    continue
                cells[experiment].append((kind, map_name, method, info.seeded))
    distinct = {c for cs in cells.values() for c in cs}
    count = sum(seeds if seeded else 1 for *_, seeded in distinct)
    if count > MAX_UNITS:
        raise ValueError(
            f"this plan has {count:,} units ({seeds} seeds), more than the limit of "
            f"{MAX_UNITS:,}; select fewer (--only, --maps, --methods, --seeds)"
        )
    out: dict[str, list[Unit]] = {}
    for experiment, selected in cells.items():
        out[experiment] = [
            Unit(kind, map_name, method, seed, budget.settings(kind, method))
            for kind, map_name, method, seeded in selected
            for seed in range(seeds if seeded else 1)
        ]
    return out


EXPECTED_SECONDS = {"paper": 180.0, "moving": 200.0, "improved": 85.0, "double_q": 50.0}
"""Rough seconds of one ``full`` unit on a 25x25 map (the reproduce guide's timings): the order.

Only the order of the units depends on these numbers, never a record.
"""


def expected_seconds(unit: Unit) -> float:
    """A rough cost of ``unit`` for ordering the run: :data:`EXPECTED_SECONDS` x (side / 25)^2."""
    side = int(unit.map.split("x")[0])
    key = "moving" if unit.kind == "moving" and unit.method == "improved" else unit.method
    return EXPECTED_SECONDS.get(key, 1.0) * (side / 25) ** 2


def all_units(planned: dict[str, list[Unit]]) -> list[Unit]:
    """The distinct units of a :func:`plan`, in the order they start.

    First the planners, cheapest first (an interrupted run has every one of
    them); then the agents, longest expected first (:func:`expected_seconds`:
    the paper agent, the 30x30 and moving units), so that no core is left
    idle at the end waiting for one long unit; tabular Double Q last. Each
    unit draws its random numbers from its own seed, so the order changes no
    record.
    """
    seen: dict[str, Unit] = {}
    for units in planned.values():
        for unit in units:
            seen.setdefault(unit.name, unit)

    def order(u: Unit) -> tuple:
        family = METHODS[u.method].family
        if u.kind == "moving" and u.method == "improved":
            family = "agent"
        planners = {"grid": 0, "optimum": 1, "replanning": 2, "metaheuristic": 3}
        if family in planners:
            return (0, planners[family], u.seed, u.name)
        tier = 2 if family == "tabular" else 1
        return (tier, -expected_seconds(u), u.seed, u.name)

    return sorted(seen.values(), key=order)


def record_path(out_dir: str | os.PathLike, unit: Unit) -> Path:
    return Path(out_dir) / "records" / unit.filename


class SerialExecutor(cf.Executor):
    """Runs each submitted call at once, in this process (``--jobs 1``)."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future:
        future: cf.Future = cf.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as err:
            if isinstance(err, KeyboardInterrupt):
                raise
            future.set_exception(err)
        return future


BLAS_THREADS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _worker_init(parent: int, pdeathsig: bool = True) -> None:
    """Set up a pool worker: leave Ctrl-C to the main process, and die with it.

    A terminal's Ctrl-C reaches every process of the group; the main process
    handles it (and ends the workers). A worker must never outlive the main
    process, however that dies (``kill -9``, the out-of-memory killer):
    on Linux the kernel sends it SIGKILL when its parent dies
    (``prctl(PR_SET_PDEATHSIG)``); everywhere, a thread checks once a second
    that its parent is still ``parent`` (``pdeathsig=False``: this check
    alone, as on other systems).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # tqdm's default lock is a multiprocessing semaphore, which a killed worker would leave
    # registered (a "leaked semaphore" warning at exit); a worker draws no bar to share
    tqdm.set_lock(threading.RLock())
    if pdeathsig and sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # 1: PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    # SIGKILL to itself, as the kernel would: no clean-up of a unit nobody will read
    kill = getattr(signal, "SIGKILL", signal.SIGTERM)
    if os.getppid() != parent:  # it died before we got here
        os.kill(os.getpid(), kill)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os.kill(os.getpid(), kill)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def _terminate(pool: cf.ProcessPoolExecutor) -> None:
    """End a pool now: its workers are killed, its queued calls cancelled (no waiting)."""
    workers = list((getattr(pool, "_processes", None) or {}).values())
    for worker in workers:
        with contextlib.suppress(OSError, ValueError, AttributeError):
            worker.terminate()
    for worker in workers:
        with contextlib.suppress(OSError, ValueError, AttributeError, AssertionError):
            worker.join(timeout=5)
    pool.shutdown(wait=True, cancel_futures=True)  # quick now: the manager sees them gone


@contextlib.contextmanager
def process_pool(jobs: int) -> Iterator[cf.Executor]:
    """A pool of ``jobs`` fresh processes with one BLAS thread each.

    On these small matrices one BLAS thread is faster than several, and two
    workers that each start a thread per core would fight over the cores.
    The variables are set while the pool lives, so each spawned worker reads
    them before it imports NumPy. The workers ignore Ctrl-C and die with the
    main process (:func:`_worker_init`); when the block ends with an error or
    an interrupt, they are killed at once instead of finishing their units.
    """
    saved = {k: os.environ.get(k) for k in BLAS_THREADS}
    os.environ.update({k: "1" for k in BLAS_THREADS})
    try:
        context = multiprocessing.get_context("spawn")
        pool = cf.ProcessPoolExecutor(
            max_workers=jobs,
            mp_context=context,
            initializer=_worker_init,
            initargs=(os.getpid(),),
        )
        try:
            yield pool
        except BaseException:
            _terminate(pool)
            raise
        pool.shutdown(wait=True)
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@contextlib.contextmanager
def dask_executor(address: str, timeout: float = 10.0) -> Iterator[cf.Executor]:
    """The executor of the Dask ``distributed`` cluster at ``address``.

    Needs ``pip install "curiousq[distributed]"``.

    A scheduler that cannot be reached within ``timeout`` seconds is a
    ``ValueError`` (not a hang).
    """
    try:
        from distributed import Client
    except ImportError:
        raise ValueError(
            "--scheduler needs Dask's distributed package: pip install 'curiousq[distributed]'"
        ) from None
    try:
        client = Client(address, timeout=f"{timeout}s")
    except (OSError, TimeoutError, ValueError) as err:
        raise ValueError(f"cannot reach the Dask scheduler at {address!r}: {err}") from None
    try:
        yield client.get_executor()
    finally:
        client.close()


def _summary(unit: Unit, record: dict[str, Any]) -> str:
    wall = record["timing"]["wall_time"]
    if unit.kind == "moving":
        what = f"success {record['success_rate']:.0%}, collisions {record['collision_rate']:.0%}"
    elif record["length"] is not None:
        what = (
            f"{record['length']:.2f} m, x{record['ratio']:.3f} of the "
            f"{record['motion_model']} optimum"
        )
    else:
        what = "no collision-free path to the goal"
    return f"{unit.name}: {what} ({wall:.1f} s)"


@dataclass
class RunStats:
    """What :func:`run_units` did: units reused from disk, computed here, waited for."""

    reused: int = 0
    computed: int = 0
    waited: int = 0
    wall_time: float = 0.0
    lines: list[str] = field(default_factory=list)
    rejected: list[str] = field(default_factory=list)  # one line per record moved aside
    in_flight: list[str] = field(default_factory=list)  # units running when it stopped


class RunInterrupted(KeyboardInterrupt):
    """:func:`run_units` stopped by Ctrl-C (or a signal made one); ``stats`` says what finished.

    Every finished record is on disk and no lock of this process is left.
    """

    def __init__(self, stats: RunStats, total: int) -> None:
        super().__init__("interrupted")
        self.stats = stats
        self.total = total


class UnitFailed(RuntimeError):
    """A unit could not be computed or its record not written; the message names it.

    ``unit`` is its name, ``cause`` the reason in one line, ``stats`` what
    finished (kept on disk); no lock of this process is left.
    """

    def __init__(self, unit: str, cause: str) -> None:
        super().__init__(f"unit {unit} failed: {cause}")
        self.unit = unit
        self.cause = cause
        self.stats = RunStats()


def _one_line(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return f"{type(err).__name__}: {text[0]}" if text else type(err).__name__


def run_units(
    units: Sequence[Unit],
    out_dir: str | os.PathLike,
    *,
    executor: cf.Executor | None = None,
    fresh: bool = False,
    progress: bool = True,
    echo: Callable[[str], Any] | None = None,
    max_in_flight: int | None = None,
    poll: float = 2.0,
    notice_every: float | None = None,
) -> tuple[dict[str, dict[str, Any]], RunStats]:
    """Compute every unit without a valid record in ``out_dir/records``; return all records.

    A record is reused when it passes :func:`~curiousq.experiments.records.check_record`:
    its hash, recomputed from its own spec, is the unit's, and its fields are
    sound (:func:`~curiousq.experiments.units.record_problem`). A record that
    fails is named in one line, moved aside (never deleted) and computed again;
    ``fresh=True`` recomputes every unit. The others run on ``executor``
    (default: in this process); each record is written atomically when its
    unit finishes, under a lock file, so an interrupted run loses only the
    units in flight, and two processes never compute the same record: a unit
    locked by another live process is waited for, with a line every
    ``notice_every`` seconds (default: 30 s, or a quarter of the lock timeout) naming
    the unit and the holder, and taken over when that lock goes stale
    (:class:`~curiousq.experiments.records.RecordLock`). ``progress`` shows a
    tqdm bar with a line per finished unit; without it, ``echo`` (default:
    standard error) receives those lines. ``max_in_flight`` bounds the units
    handed to the executor at once (the pool's size: the others stay
    unlocked, free for another process).

    Returns
    -------
    records : dict unit name -> record
    stats : RunStats

    Raises
    ------
    UnitFailed
        A unit raised, its worker died, or its record could not be written:
        the unit's name and the cause; the locks are released, the records
        finished so far are kept.
    RunInterrupted
        Ctrl-C (a ``KeyboardInterrupt``): the same, with what finished.
    """
    start = time.perf_counter()
    stats = RunStats()
    records: dict[str, dict[str, Any]] = {}
    held: dict[str, RecordLock] = {}  # every lock this call holds, released whatever happens
    if notice_every is None:
        notice_every = min(30.0, lock_timeout() / 4)
    hashes = {u.name: spec_hash(u.spec()) for u in units}
    bar = tqdm(total=len(units), desc="reproduce", unit="unit", disable=not progress)

    def say(line: str) -> None:
        if progress:
            bar.write(line)
        elif echo is not None:
            echo(line)
        else:
            print(line, file=sys.stderr, flush=True)

    def lookup(unit: Unit, *, locked: bool) -> dict[str, Any] | None:
        """The unit's sound record, if on disk; a bad one is moved aside (under its lock)."""
        path = record_path(out_dir, unit)
        check = check_record(path, hashes[unit.name], record_problem)
        if check.status == "bad" and locked:
            try:
                moved = reject_record(path)
            except FileNotFoundError:
                return None
            line = (
                f"{unit.name}: record rejected ({check.reason}); kept as {moved.name}, "
                "computing it again"
            )
            stats.rejected.append(line)
            say(line)
        return check.record

    def finish(unit: Unit, record: dict[str, Any]) -> None:
        record = {"hash": hashes[unit.name], **record}
        path = record_path(out_dir, unit)
        try:
            write_record(path, record)
        except OSError as err:
            raise UnitFailed(
                unit.name, f"cannot write its record {path}: {err.strerror or err}"
            ) from None
        held.pop(unit.name).release()
        records[unit.name] = record
        stats.computed += 1
        line = _summary(unit, record)
        stats.lines.append(line)
        bar.update(1)
        if progress:
            bar.write(line)
        elif echo is not None:
            echo(line)

    def collect(future: cf.Future, unit: Unit) -> None:
        try:
            result = future.result()
        except BrokenProcessPool:
            raise UnitFailed(
                unit.name,
                "the worker process running it died (killed by a signal, or out of memory)",
            ) from None
        except cf.CancelledError:
            raise UnitFailed(unit.name, "it was cancelled") from None
        except Exception as err:
            raise UnitFailed(unit.name, _one_line(err)) from err
        finish(unit, result)

    def reuse(unit: Unit, found: dict[str, Any], waited: bool = False) -> None:
        records[unit.name] = found
        if waited:
            stats.waited += 1
        else:
            stats.reused += 1
        bar.update(1)

    def launch(batch: Sequence[Unit]) -> list[tuple[Unit, RecordLock]]:
        """Run ``batch``, at most ``max_in_flight`` units at a time, each under its lock.

        A unit is locked only when it is handed to the executor, so that a second
        process on the same folder can take the units this one has not reached yet.
        Returns the units another process holds.
        """
        queue = list(batch)
        busy: list[tuple[Unit, RecordLock]] = []
        futures: dict[cf.Future, Unit] = {}
        try:
            while queue or futures:
                while queue and (max_in_flight is None or len(futures) < max_in_flight):
                    unit = queue.pop(0)
                    lock = RecordLock(record_path(out_dir, unit))
                    try:
                        got = lock.acquire()
                    except OSError as err:
                        raise UnitFailed(
                            unit.name, f"cannot create its lock {lock.path}: {err.strerror or err}"
                        ) from None
                    if not got:
                        busy.append((unit, lock))
                        continue
                    held[unit.name] = lock
                    if lock.took_over:
                        say(f"taking over {unit.name}: its lock was stale ({lock.took_over})")
                    # another process may have finished it since we looked
                    found = None if fresh else lookup(unit, locked=True)
                    if found is not None:
                        held.pop(unit.name).release()
                        reuse(unit, found)
                        continue
                    stats.in_flight.append(unit.name)
                    futures[executor.submit(run_unit, unit)] = unit
                    # the serial executor is done already: write it now
                    for future in [f for f in futures if f.done()]:
                        collect(future, futures[future])
                        stats.in_flight.remove(futures.pop(future).name)
                if futures:
                    done, _ = cf.wait(futures, return_when=cf.FIRST_COMPLETED)
                    for future in done:
                        collect(future, futures[future])
                        stats.in_flight.remove(futures.pop(future).name)
        finally:
            for future in futures:
                future.cancel()
        return busy

    executor = executor if executor is not None else SerialExecutor()
    try:
        todo = []
        for unit in units:
            found = None if fresh else lookup(unit, locked=False)
            if found is not None:
                reuse(unit, found)
                # a run killed between writing this record and removing its lock left the lock
                lock = RecordLock(record_path(out_dir, unit))
                if lock.path.exists() and lock.stale() and lock.acquire():
                    lock.release()
            else:
                todo.append(unit)
        waiting = launch(todo)
        noticed: dict[str, float] = {}
        while waiting:  # units another process is computing: wait for its record, or its end
            still = []
            for unit, lock in waiting:
                found = read_record(record_path(out_dir, unit), hashes[unit.name], record_problem)
                if found is not None:
                    reuse(unit, found, waited=True)
                    continue
                if lock.path.exists() and not lock.stale():
                    now = time.monotonic()
                    if now - noticed.get(unit.name, -math.inf) >= notice_every:
                        noticed[unit.name] = now
                        owner = lock.owner()
                        say(
                            f"waiting for {unit.name}: another run holds its lock "
                            f"({owner.describe() if owner else 'unreadable'}; taken over if "
                            f"its heartbeat stops for {lock.timeout:g} s)"
                        )
                    still.append((unit, lock))
                    continue
                still += launch([unit])  # stale or gone: take it (or wait for a new holder)
            waiting = [w for w in still if w[0].name not in records]
            if waiting:
                time.sleep(poll)
    except KeyboardInterrupt:
        raise RunInterrupted(stats, len(units)) from None
    except UnitFailed as err:
        err.stats = stats
        raise
    finally:
        for lock in held.values():
            lock.release()
        held.clear()
        bar.close()
    stats.wall_time = time.perf_counter() - start
    return records, stats


def _commit() -> str:
    """The git commit of the checkout this module runs from, if it runs from one."""
    import subprocess

    here = Path(__file__).resolve()
    unknown = "unknown (installed, not run from a git checkout)"

    def git(*args: str) -> str | None:
        try:
            out = subprocess.run(
                ["git", *args], capture_output=True, text=True, timeout=5, cwd=here.parent
            )
        except (OSError, subprocess.SubprocessError):
            return None
        return out.stdout.strip() if out.returncode == 0 else None

    top = git("rev-parse", "--show-toplevel")
    # only our own checkout: a virtual environment inside some other repository is not one
    if top is None or Path(top, "curiousq", "experiments", "reproduce.py").resolve() != here:
        return unknown
    return git("rev-parse", "--short", "HEAD") or unknown


def _check_writable(out_dir: Path) -> list[Path]:
    """Make ``out_dir`` (if needed) and check it can be written; returns the folders it made."""
    import tempfile

    made: list[Path] = []
    try:
        made = [p for p in (out_dir, *out_dir.parents) if not p.exists()][::-1]
        out_dir.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=out_dir, prefix=".write-test-"):
            pass
    except OSError as err:
        _remove_empty(made)
        raise ValueError(f"--out {out_dir}: cannot write there ({err.strerror or err})") from None
    return made


def _remove_empty(folders: Sequence[Path]) -> None:
    """Remove the folders this run made, deepest first, if they are still empty."""
    for folder in reversed(folders):
        with contextlib.suppress(OSError):
            folder.rmdir()


def _no_units_message(budget: Budget) -> str:
    agent_maps = ", ".join(budget.agent_maps) if budget.agent_maps else "every static map"
    return (
        "this selection has no units: no selected experiment runs a selected method on a "
        f"selected map under the {budget.name} budget; nothing was written. Experiments: "
        f"{', '.join(EXPERIMENTS)}. Static maps: {', '.join(STATIC_MAPS)}; moving maps (the "
        f"moving experiment): {', '.join(budget.moving_maps)}; the agents and tabular Double Q "
        f"run on {agent_maps}. Methods: {', '.join(METHODS)}"
    )


def _covered(out: Path) -> tuple[set[str], set[str]] | None:
    """The unit names and experiments the report in ``out`` was written from (None: no report).

    An old ``run.json`` without the names counts as covering more than any
    plan of fewer units; a report without a readable ``run.json`` as
    covering everything (``{"*"}``).
    """
    if not (out / "report.md").exists():
        return None
    try:
        info = load_json(out / "run.json")
    except ValueError:
        return {"*"}, set()
    names = info.get("unit_names")
    experiments = info.get("experiments")
    if isinstance(names, list) and isinstance(experiments, list):
        return {str(n) for n in names}, {str(e) for e in experiments}
    count = info.get("units")
    return ({f"#{i}" for i in range(count)} if isinstance(count, int) else {"*"}), set()


def report_folder(out: Path, names: set[str], experiments: Sequence[str]) -> Path:
    """Where this selection's report goes: ``out``, unless that would shrink the report there.

    ``out/report.md`` is rewritten only by a plan that covers at least the
    units and experiments it was written from; a narrower selection writes
    its report (tables, figures, ``report.md``, ``run.json``) into
    ``out/selections/<UTC time>/`` and leaves the full one as it was.
    """
    prior = _covered(out)
    if prior is None:
        return out
    units, exps = prior
    if any(n.startswith("#") for n in units):
        narrower = len(units) > len(names)
    else:
        narrower = not units <= names
    if not (narrower or not exps <= set(experiments)):
        return out
    stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime())
    target = out / "selections" / stamp
    n = 1
    while target.exists():
        n += 1
        target = out / "selections" / f"{stamp}-{n}"
    return target


def reproduce(
    budget: str | Budget = "quick",
    *,
    only: Iterable[str] | None = None,
    maps: Iterable[str] | None = None,
    methods: Iterable[str] | None = None,
    seeds: int | None = None,
    out_dir: str | os.PathLike = "out/reproduce",
    jobs: int | None = None,
    scheduler: str | None = None,
    fresh: bool = False,
    progress: bool = True,
    command: str = "",
    report_only: bool = False,
    echo: Callable[[str], Any] | None = None,
) -> Path:
    """Run the selected experiments (see :func:`plan`) and write ``report.md``; returns its path.

    Units run on a process pool of ``jobs`` workers (default: the CPU count;
    ``jobs=1`` runs them in this process), or on the Dask cluster whose
    scheduler is at ``scheduler`` (e.g. ``"tcp://10.0.0.5:8786"``).
    ``report_only=True`` computes nothing: the report is written from the
    valid records already in ``out_dir`` (the missing units show as "not
    run"; a record that fails its check is named and counted as missing).

    A selection with no units is a ``ValueError`` (nothing is written). The
    report replaces ``out_dir/report.md`` only if it covers at least what that
    report did; otherwise it goes to a new folder (:func:`report_folder`).

    Raises
    ------
    ValueError, TypeError
        Bad arguments, an empty selection, a plan over the limits, an
        unwritable ``out_dir``, an unreachable scheduler: before any unit runs.
    UnitFailed, RunInterrupted
        See :func:`run_units`.
    """
    from curiousq.experiments.records import write_record as write_json
    from curiousq.experiments.report import machine_info, write_report

    if not isinstance(out_dir, str | os.PathLike) or not str(out_dir).strip():
        raise ValueError(f"out_dir must name a folder, got {out_dir!r}")
    planned = plan(budget, only=only, maps=maps, methods=methods, seeds=seeds)
    budget_obj = BUDGETS[budget] if isinstance(budget, str) else budget
    units = all_units(planned)
    if not units:
        raise ValueError(_no_units_message(budget_obj))
    if jobs is None:
        jobs = os.cpu_count() or 1
    jobs = positive_int(jobs, "jobs")
    if scheduler is not None and not isinstance(scheduler, str):
        raise TypeError(f"scheduler must be an address string, got {type(scheduler).__name__}")
    out = Path(out_dir)
    made = _check_writable(out)
    if scheduler is not None:
        context: Any = dask_executor(scheduler)
    elif jobs == 1 or len(units) <= 1:
        context = contextlib.nullcontext(SerialExecutor())
    else:
        context = process_pool(min(jobs, len(units)))
    say = echo if echo is not None else (lambda line: print(line, flush=True))
    start = time.perf_counter()
    if report_only:
        records = {}
        rejected = []
        for unit in units:
            path = record_path(out, unit)
            check = check_record(path, spec_hash(unit.spec()), record_problem)
            if check.record is not None:
                records[unit.name] = check.record
            elif check.status == "bad":
                line = f"{unit.name}: record {path} rejected ({check.reason}); counted as not run"
                rejected.append(line)
                say(line)
        stats = RunStats(reused=len(records), rejected=rejected)
    else:
        try:
            executor = context.__enter__()
        except BaseException:
            _remove_empty(made)  # e.g. the scheduler: no empty --out left behind
            raise
        try:
            records, stats = run_units(
                units,
                out,
                executor=executor,
                fresh=fresh,
                progress=progress,
                echo=say,
                max_in_flight=None if scheduler is not None else jobs,
            )
        except BaseException:
            context.__exit__(*sys.exc_info())
            raise
        context.__exit__(None, None, None)
    names = {u.name for u in units}
    target = report_folder(out, names, list(planned))
    if target != out:
        say(
            f"{out / 'report.md'} covers more than this selection: it is kept as it was; "
            f"this selection's report goes to {target}"
        )
        target.mkdir(parents=True, exist_ok=True)
    info = {
        "command": command or "curiousq reproduce",
        "commit": _commit(),
        "version": __import__("curiousq").__version__,
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        **machine_info(),
        "units": len(units),
        "missing": len(units) - len(records),
        "computed": stats.computed,
        "reused": stats.reused + stats.waited,
        "rejected": len(stats.rejected),
        "jobs": "Dask " + scheduler if scheduler else jobs,
        "wall_time": time.perf_counter() - start,
        "report_only": report_only,
        "unit_time": sum(r["timing"]["wall_time"] for r in records.values()),
        "experiments": list(planned),
        "unit_names": sorted(names),
    }
    note = budget_obj.note
    if seeds is not None and seeds != budget_obj.seeds:
        note += f" This run: --seeds {seeds}."
    write_json(target / "run.json", info)
    return write_report(records, target, run_info=info, experiments=list(planned), budget_note=note)


def add_arguments(parser: Any) -> None:
    """The options of ``curiousq reproduce`` (see the README and the docs page)."""
    parser.add_argument(
        "--budget",
        default="quick",
        choices=sorted(BUDGETS),
        help="quick: a few minutes; full: the paper's protocol where feasible",
    )
    parser.add_argument("--only", help=f"comma-separated experiments: {','.join(EXPERIMENTS)}")
    parser.add_argument("--maps", help="comma-separated map names (default: all)")
    parser.add_argument("--methods", help=f"comma-separated methods: {','.join(METHODS)}")
    parser.add_argument(
        "--seeds", type=int, help=f"number of seeds, at most {MAX_SEEDS} (default: the budget's)"
    )
    parser.add_argument(
        "--out", default="out/reproduce", help="output folder (default: out/reproduce)"
    )
    parser.add_argument("--jobs", type=int, help="worker processes (default: the CPU count)")
    parser.add_argument("--scheduler", help="address of a Dask scheduler to run the units on")
    parser.add_argument(
        "--fresh", action="store_true", help="recompute every unit (default: resume)"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument(
        "--report-only",
        action="store_true",
        help="compute nothing: write the report from the records already in --out",
    )


KNOWN = {
    "only": ("experiments", tuple(EXPERIMENTS)),
    "maps": ("maps", STATIC_MAPS + MOVING_MAPS),
    "methods": ("methods", tuple(METHODS)),
}


def _split(text: str | None, option: str = "") -> list[str] | None:
    """A comma-separated option as a list; an option given but empty is a ``ValueError``."""
    if text is None:
        return None
    names = [t.strip() for t in text.split(",") if t.strip()]
    if not names:
        what, known = KNOWN.get(option, ("names", ()))
        raise ValueError(
            f"--{option} {text!r} names no {what} (an unset shell variable?); known: "
            + ", ".join(known)
        )
    return names


class _Signals:
    """SIGTERM as a KeyboardInterrupt, like Ctrl-C; remembers which one came first."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self._saved: dict[int, Any] = {}

    def _handle(self, signum: int, frame: Any) -> None:
        if self.signum is None:
            self.signum = signum
            raise KeyboardInterrupt
        # a second signal while the run cleans up (a few hundred ms): ignored

    def __enter__(self) -> _Signals:
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._saved[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        for sig, handler in self._saved.items():
            signal.signal(sig, handler)

    def exit_code(self) -> int:
        return 128 + (self.signum or signal.SIGINT)

    def name(self) -> str:
        return signal.Signals(self.signum or signal.SIGINT).name


def main(args: Any, command: str = "") -> int:
    """Run ``curiousq reproduce`` with parsed ``args``; prints where the report is.

    Ctrl-C and SIGTERM end it with one line (what finished, how to resume),
    exit status 130 or 143; a unit that fails, with its name and the cause,
    status 1. Every finished record is kept; no lock is left.
    """
    if not str(args.out).strip():
        raise ValueError("--out is empty (an unset shell variable?); give the output folder")
    options = {k: _split(getattr(args, k), k) for k in ("only", "maps", "methods")}
    resume = f"run the same command again to resume ({command or 'curiousq reproduce ...'})"
    records_dir = Path(args.out) / "records"
    with _Signals() as signals:
        try:
            report = reproduce(
                args.budget,
                **options,
                seeds=args.seeds,
                out_dir=args.out,
                jobs=args.jobs,
                scheduler=args.scheduler,
                fresh=args.fresh,
                progress=not args.no_progress,
                command=command,
                report_only=args.report_only,
            )
        except RunInterrupted as err:
            st = err.stats
            done = st.computed + st.reused + st.waited
            lost = f"; lost in flight: {', '.join(st.in_flight)}" if st.in_flight else ""
            print(
                f"curiousq reproduce: stopped by {signals.name()}: {done} of {err.total} units "
                f"have records in {records_dir} ({st.computed} computed now){lost}; no lock "
                f"left; {resume}",
                file=sys.stderr,
                flush=True,
            )
            return signals.exit_code()
        except KeyboardInterrupt:
            print(
                f"curiousq reproduce: stopped by {signals.name()} outside the units (every "
                f"file is written whole or not at all); {resume}",
                file=sys.stderr,
                flush=True,
            )
            return signals.exit_code()
        except UnitFailed as err:
            st = err.stats
            done = st.computed + st.reused + st.waited
            print(
                f"curiousq reproduce: {err}; the {done} finished records are kept in "
                f"{records_dir} and no lock is left; {resume}",
                file=sys.stderr,
                flush=True,
            )
            return 1
        except OSError as err:
            print(
                f"curiousq reproduce: cannot write {err.filename or 'the report'}: "
                f"{err.strerror or err}; the finished records are kept; {resume}",
                file=sys.stderr,
                flush=True,
            )
            return 1
    print(f"report: {report}")
    return 0
