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
import multiprocessing
import os
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tqdm.auto import tqdm

from curiousq.experiments.records import RecordLock, read_record, spec_hash, write_record
from curiousq.experiments.report import FIG9_METHODS
from curiousq.experiments.units import METHODS, MOVING_METHODS, STATIC_METHODS, Unit, run_unit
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
    seeds : int >= 1, optional
        Seeds 0 .. seeds-1 of every seeded method (default: the budget's).
        Methods whose result does not depend on a seed (A*, Dijkstra, the
        any-angle optimum) run once, with seed 0.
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
    out: dict[str, list[Unit]] = {}
    for experiment in experiments:
        kind = "moving" if experiment == "moving" else "static"
        units = []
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
                settings = budget.settings(kind, method)
                for seed in range(seeds if info.seeded else 1):
                    units.append(Unit(kind, map_name, method, seed, settings))
        out[experiment] = units
    return out


def all_units(planned: dict[str, list[Unit]]) -> list[Unit]:
    """The distinct units of a :func:`plan`, in a stable order (the slowest kinds first)."""
    seen: dict[str, Unit] = {}
    for units in planned.values():
        for unit in units:
            seen.setdefault(unit.name, unit)

    # the cheap units first, so that an interrupted run has every planner; the paper's
    # agent (Table 1's 15,000 episodes) last
    def cost(u: Unit) -> int:
        if u.kind == "moving":
            return 6
        if u.method == "paper":
            return 7
        order = {"grid": 0, "optimum": 1, "metaheuristic": 2, "tabular": 3, "agent": 4}
        return order[METHODS[u.method].family]

    return sorted(seen.values(), key=lambda u: (cost(u), u.seed, u.name))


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


@contextlib.contextmanager
def process_pool(jobs: int) -> Iterator[cf.Executor]:
    """A pool of ``jobs`` fresh processes with one BLAS thread each.

    On these small matrices one BLAS thread is faster than several, and two
    workers that each start a thread per core would fight over the cores.
    The variables are set while the pool lives, so each spawned worker reads
    them before it imports NumPy.
    """
    saved = {k: os.environ.get(k) for k in BLAS_THREADS}
    os.environ.update({k: "1" for k in BLAS_THREADS})
    try:
        context = multiprocessing.get_context("spawn")
        with cf.ProcessPoolExecutor(max_workers=jobs, mp_context=context) as pool:
            yield pool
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
) -> tuple[dict[str, dict[str, Any]], RunStats]:
    """Compute every unit without a valid record in ``out_dir/records``; return all records.

    A record is reused when its file holds the hash of the unit's spec
    (``fresh=True`` recomputes every unit). The others run on ``executor``
    (default: in this process); each record is written atomically when its
    unit finishes, under a lock file, so an interrupted run loses only the
    units in flight, and two processes never compute the same record: a unit
    locked by another live process is waited for (or taken over when that
    process dies). ``progress`` shows a tqdm bar with a line per finished
    unit; without it, ``echo`` (e.g. ``print``) receives those lines.
    ``max_in_flight`` bounds the units handed to the executor at once (the
    pool's size: the others stay unlocked, free for another process).

    Returns
    -------
    records : dict unit name -> record
    stats : RunStats
    """
    start = time.perf_counter()
    stats = RunStats()
    records: dict[str, dict[str, Any]] = {}
    hashes = {u.name: spec_hash(u.spec()) for u in units}
    todo = []
    for unit in units:
        found = None if fresh else read_record(record_path(out_dir, unit), hashes[unit.name])
        if found is not None:
            records[unit.name] = found
            stats.reused += 1
        else:
            todo.append(unit)
    executor = executor if executor is not None else SerialExecutor()
    bar = tqdm(total=len(todo), desc="reproduce", unit="unit", disable=not progress)
    waiting: list[tuple[Unit, RecordLock]] = []

    def finish(unit: Unit, lock: RecordLock, record: dict[str, Any]) -> None:
        record = {"hash": hashes[unit.name], **record}
        write_record(record_path(out_dir, unit), record)
        lock.release()
        records[unit.name] = record
        stats.computed += 1
        line = _summary(unit, record)
        stats.lines.append(line)
        bar.update(1)
        if progress:
            bar.write(line)
        elif echo is not None:
            echo(line)

    def launch(batch: Sequence[Unit]) -> None:
        """Run ``batch``, at most ``max_in_flight`` units at a time, each under its lock.

        A unit is locked only when it is handed to the executor, so that a second
        process on the same folder can take the units this one has not reached yet.
        """
        queue = list(batch)
        futures: dict[cf.Future, tuple[Unit, RecordLock]] = {}
        try:
            while queue or futures:
                while queue and (max_in_flight is None or len(futures) < max_in_flight):
                    unit = queue.pop(0)
                    lock = RecordLock(record_path(out_dir, unit))
                    if not lock.acquire():
                        waiting.append((unit, lock))
                        continue
                    # another process may have finished it since we looked
                    found = (
                        None
                        if fresh
                        else read_record(record_path(out_dir, unit), hashes[unit.name])
                    )
                    if found is not None:
                        lock.release()
                        records[unit.name] = found
                        stats.reused += 1
                        bar.update(1)
                        continue
                    futures[executor.submit(run_unit, unit)] = (unit, lock)
                    # the serial executor is done already: write it now
                    for future in [f for f in futures if f.done()]:
                        finish(*futures.pop(future), future.result())
                if futures:
                    done, _ = cf.wait(futures, return_when=cf.FIRST_COMPLETED)
                    for future in done:
                        finish(*futures.pop(future), future.result())
        finally:
            for future, (_, lock) in futures.items():
                future.cancel()
                lock.release()

    try:
        launch(todo)
        while waiting:  # units another process is computing: wait for its record, or its death
            time.sleep(poll)
            still = []
            for unit, lock in waiting:
                found = read_record(record_path(out_dir, unit), hashes[unit.name])
                if found is not None:
                    records[unit.name] = found
                    stats.waited += 1
                    bar.update(1)
                elif lock.path.exists() and not lock.stale():
                    still.append((unit, lock))
                else:
                    launch([unit])
            waiting = [w for w in still if w[0].name not in records]
    finally:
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


def _check_writable(out_dir: Path) -> None:
    import tempfile

    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=out_dir, prefix=".write-test-"):
            pass
    except OSError as err:
        raise ValueError(f"--out {out_dir}: cannot write there ({err.strerror or err})") from None


def reproduce(
    budget: str = "quick",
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
) -> Path:
    """Run the selected experiments (see :func:`plan`) and write ``report.md``; returns its path.

    Units run on a process pool of ``jobs`` workers (default: the CPU count;
    ``jobs=1`` runs them in this process), or on the Dask cluster whose
    scheduler is at ``scheduler`` (e.g. ``"tcp://10.0.0.5:8786"``).
    ``report_only=True`` computes nothing: the report is written from the
    valid records already in ``out_dir`` (the missing units show as "not run").
    """
    from curiousq.experiments.records import write_record as write_json
    from curiousq.experiments.report import machine_info, write_report

    planned = plan(budget, only=only, maps=maps, methods=methods, seeds=seeds)
    units = all_units(planned)
    if jobs is None:
        jobs = os.cpu_count() or 1
    jobs = positive_int(jobs, "jobs")
    if scheduler is not None and not isinstance(scheduler, str):
        raise TypeError(f"scheduler must be an address string, got {type(scheduler).__name__}")
    out = Path(out_dir)
    _check_writable(out)
    if scheduler is not None:
        context: Any = dask_executor(scheduler)
    elif jobs == 1 or len(units) <= 1:
        context = contextlib.nullcontext(SerialExecutor())
    else:
        context = process_pool(min(jobs, len(units)))
    start = time.perf_counter()
    if report_only:
        records = {}
        for unit in units:
            found = read_record(record_path(out, unit), spec_hash(unit.spec()))
            if found is not None:
                records[unit.name] = found
        stats = RunStats(reused=len(records))
    else:
        with context as executor:
            records, stats = run_units(
                units,
                out,
                executor=executor,
                fresh=fresh,
                progress=progress,
                echo=lambda line: print(line, flush=True),
                max_in_flight=None if scheduler is not None else jobs,
            )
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
        "jobs": "Dask " + scheduler if scheduler else jobs,
        "wall_time": time.perf_counter() - start,
        "report_only": report_only,
        "unit_time": sum(r["timing"]["wall_time"] for r in records.values()),
    }
    budget_obj = BUDGETS[budget] if isinstance(budget, str) else budget
    note = budget_obj.note
    if seeds is not None and seeds != budget_obj.seeds:
        note += f" This run: --seeds {seeds}."
    write_json(out / "run.json", info)
    return write_report(records, out, run_info=info, experiments=list(planned), budget_note=note)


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
    parser.add_argument("--seeds", type=int, help="number of seeds (default: the budget's)")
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


def _split(text: str | None) -> list[str] | None:
    return None if text is None else [t.strip() for t in text.split(",") if t.strip()]


def main(args: Any, command: str = "") -> int:
    """Run ``curiousq reproduce`` with parsed ``args``; prints where the report is."""
    report = reproduce(
        args.budget,
        only=_split(args.only),
        maps=_split(args.maps),
        methods=_split(args.methods),
        seeds=args.seeds,
        out_dir=args.out,
        jobs=args.jobs,
        scheduler=args.scheduler,
        fresh=args.fresh,
        progress=not args.no_progress,
        command=command,
        report_only=args.report_only,
    )
    print(f"report: {report}")
    return 0
