"""``curiousq reproduce``: plans, records, the runner on every executor, the report, the CLI."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from reproduce_tiny import TINY

from curiousq.experiments.records import RecordLock, load_json, read_record, spec_hash
from curiousq.experiments.reproduce import (
    BUDGETS,
    EXPERIMENTS,
    all_units,
    plan,
    process_pool,
    record_path,
    reproduce,
    run_units,
)
from curiousq.experiments.units import METHODS, Unit, run_unit

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
COMMITTED = ROOT / "docs" / "results" / "reproduce" / "records"


def _strip(record: dict) -> dict:
    """A record without its wall time, the one part that differs between runs."""
    return {k: v for k, v in record.items() if k != "timing"}


def _same(a: dict, b: dict) -> bool:
    return json.dumps(_strip(a), sort_keys=True) == json.dumps(_strip(b), sort_keys=True)


def _records(folder: Path) -> dict[str, dict]:
    return {
        str(p.relative_to(folder)): json.loads(p.read_text())
        for p in sorted(folder.rglob("*.json"))
    }


# --- plans --------------------------------------------------------------------------


def test_plan_covers_every_experiment_and_method():
    planned = plan("full")
    assert set(planned) == set(EXPERIMENTS)
    methods = {u.method for units in planned.values() for u in units}
    assert methods == set(METHODS)
    table2 = planned["table2"]
    # 12 maps; seeded methods 3 seeds, A*, Dijkstra and the any-angle optimum once
    assert len({u.map for u in table2}) == 12
    assert {u.seed for u in table2 if u.method == "pso"} == {0, 1, 2}
    assert {u.seed for u in table2 if u.method == "astar-4"} == {0}
    assert {u.map for u in planned["moving"]} == {f"25x25-moving-{i}" for i in range(1, 5)}
    assert {u.map for u in planned["fig9"]} == {f"25x25-{i}" for i in range(1, 5)}


def test_plan_selection_and_quick_budget():
    planned = plan("quick", only=["table2", "moving"], maps=["20x20-1", "30x30-1"], seeds=2)
    assert set(planned) == {"table2", "moving"}
    assert planned["moving"] == []  # no moving map selected
    units = planned["table2"]
    assert {u.map for u in units} == {"20x20-1", "30x30-1"}
    # quick trains the agents on the 20x20 maps only
    assert {u.map for u in units if u.method == "improved"} == {"20x20-1"}
    assert {u.seed for u in units if u.method == "improved"} == {0, 1}
    assert plan("quick", methods=["astar-4"])["table2"][0].method == "astar-4"
    names = [u.name for u in all_units(plan("quick"))]
    assert len(names) == len(set(names))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"only": ["table3"]}, "unknown experiment 'table3'; known: table2"),
        ({"maps": ["40x40-1"]}, "unknown map '40x40-1'; known: 20x20-1"),
        ({"methods": ["rrt"]}, "unknown method 'rrt'; known: astar-4"),
        ({"seeds": 0}, r"seeds must be a positive int \(>= 1\)"),
    ],
)
def test_plan_refuses_unknown_names(kwargs, message):
    with pytest.raises(ValueError, match=message):
        plan("quick", **kwargs)


def test_plan_refuses_a_seed_count_that_is_not_an_int():
    with pytest.raises(TypeError, match="seeds must be an int, got bool True"):
        plan("quick", seeds=True)


def test_plan_refuses_unknown_budget():
    with pytest.raises(ValueError, match="unknown budget 'huge'; known: quick, full"):
        plan("huge")
    with pytest.raises(TypeError, match="budget must be"):
        plan(3)


def test_spec_hash_changes_with_the_budget_and_the_preset():
    a = Unit("static", "20x20-1", "improved", 0, dict(BUDGETS["quick"].improved))
    b = Unit("static", "20x20-1", "improved", 0, dict(BUDGETS["full"].improved))
    assert spec_hash(a.spec()) != spec_hash(b.spec())
    assert spec_hash(a.spec()) == spec_hash(Unit(**{**a.__dict__}).spec())
    assert "preset" in a.spec() and "preset" not in Unit("static", "20x20-1", "astar-4", 0).spec()


# --- units --------------------------------------------------------------------------


def test_grid_units_are_optimal_for_their_motion_model():
    for method in ("astar-4", "dijkstra-4", "astar-8", "dijkstra-8", "any-angle"):
        r = run_unit(Unit("static", "20x20-1", method, 0))
        assert r["motion_model"] == METHODS[method].motion
        assert r["length"] == pytest.approx(r["optimum"], abs=1e-9)
        assert r["ratio"] == pytest.approx(1.0)
        assert r["collision_free"] and r["reached"]
    four = run_unit(Unit("static", "20x20-1", "astar-4", 0))
    eight = run_unit(Unit("static", "20x20-1", "astar-8", 0))
    any_angle = run_unit(Unit("static", "20x20-1", "any-angle", 0))
    assert any_angle["optimum"] < eight["optimum"] < four["optimum"]


def test_a_colliding_path_has_no_length():
    r = run_unit(Unit("static", "20x20-1", "pso", 0, dict(TINY.metaheuristic)))
    assert not r["collision_free"]
    assert r["length"] is None and r["ratio"] is None
    assert r["raw_length"] > 0 and len(r["curve"]["best_cost"]) == 3


def test_run_unit_refuses_bad_units():
    with pytest.raises(TypeError, match="unit must be a Unit"):
        run_unit("static/20x20-1/astar-4")
    with pytest.raises(ValueError, match="unknown method 'rrt'"):
        run_unit(Unit("static", "20x20-1", "rrt", 0))
    with pytest.raises(ValueError, match="runs on moving maps only"):
        run_unit(Unit("static", "20x20-1", "replan-astar", 0))
    with pytest.raises(ValueError, match="does not run on moving maps"):
        run_unit(Unit("moving", "25x25-moving-1", "pso", 0))
    with pytest.raises(ValueError, match="kind must be"):
        run_unit(Unit("dynamic", "20x20-1", "astar-4", 0))


# --- every experiment, end to end -----------------------------------------------------


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    maps = [f"20x20-{i}" for i in (1, 2, 3, 4)] + ["25x25-1", "25x25-moving-1"]
    report = reproduce(TINY, maps=maps, out_dir=out, jobs=1, progress=False, command="test")
    return out, report


def test_every_experiment_writes_its_tables_and_figures(tiny_run):
    out, report = tiny_run
    text = report.read_text()
    for heading in (
        "## Table 2",
        "## Figs 6-8",
        "## Fig. 9",
        "## Figs 10-13",
        "## Fig. 14",
        "## Fig. 15",
        "## Figs 16-17",
        "## How this was made",
    ):
        assert heading in text
    for name in (
        "paths_20x20.png",
        "convergence_20x20.png",
        "convergence_25x25.png",
        "fig14_mean_length.png",
        "fig15_cumulative_reward.png",
        "moving.png",
    ):
        png = out / "figures" / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
        assert f"figures/{name}" in text
    for table in ("table2.md", "table2.csv", "fig9.md"):
        assert (out / table).stat().st_size > 0
    # the paper's numbers sit beside ours
    assert "26.35" in text and "35.95" in text and "1.992e+06" in text
    assert "Command: `test`" in text
    info = load_json(out / "run.json")
    assert info["units"] == info["computed"] + info["reused"]
    assert not list(out.rglob("*.lock")) and not list(out.rglob("*.tmp*"))


def test_report_only_computes_nothing(tiny_run, tmp_path):
    out, report = tiny_run
    full = report.read_text()
    maps = ["20x20-1", "25x25-moving-1"]
    again = reproduce(TINY, maps=maps, out_dir=out, report_only=True, progress=False)
    # a narrower selection does not shrink the full report: it gets its own folder
    assert again.parent.parent == out / "selections" and report.read_text() == full
    info = load_json(again.parent / "run.json")
    assert info["report_only"] and info["computed"] == 0 and info["missing"] == 0
    assert "nothing computed" in again.read_text()
    empty = reproduce(TINY, maps=maps, out_dir=tmp_path, report_only=True, progress=False)
    assert load_json(tmp_path / "run.json")["missing"] == load_json(tmp_path / "run.json")["units"]
    assert "not run" in empty.read_text() and not (tmp_path / "records").exists()


def _all_records(folder: Path) -> list[dict]:
    return [json.loads(p.read_text()) for p in folder.rglob("*.json")] if folder.exists() else []


def test_no_length_is_below_its_optimum(tiny_run):
    out, _ = tiny_run
    records = _all_records(out / "records") + _all_records(COMMITTED)
    assert records
    for r in records:
        if r["kind"] == "static":
            if r["length"] is not None:
                assert r["length"] >= r["optimum"] - 1e-9, r
                assert r["collision_free"] and r["reached"]
        else:
            for e in r["episodes"]:
                if e["reached"]:
                    assert e["length"] >= r["optimum"], r["map"]


def test_a_rerun_reuses_every_record(tiny_run):
    out, _ = tiny_run
    units = all_units(plan(TINY, maps=["20x20-1", "25x25-moving-1"]))
    _, stats = run_units(units, out, progress=False)
    assert stats.computed == 0 and stats.reused == len(units)


def test_a_changed_spec_is_rerun_not_reused(tmp_path):
    unit = Unit("static", "20x20-1", "pso", 0, {"waypoints": 2, "pop_size": 6, "iterations": 3})
    first, _ = run_units([unit], tmp_path, progress=False)
    longer = Unit("static", "20x20-1", "pso", 0, {"waypoints": 2, "pop_size": 6, "iterations": 4})
    assert record_path(tmp_path, unit) == record_path(tmp_path, longer)  # same file name
    second, stats = run_units([longer], tmp_path, progress=False)
    assert stats.computed == 1 and stats.reused == 0
    assert len(second[longer.name]["curve"]["best_cost"]) == 4
    saved = load_json(record_path(tmp_path, unit))
    assert saved["hash"] == spec_hash(longer.spec()) != first[unit.name]["hash"]
    # a record edited by hand (or truncated) is not reused either
    record_path(tmp_path, longer).write_text('{"hash": ')
    _, stats = run_units([longer], tmp_path, progress=False)
    assert stats.computed == 1
    _, stats = run_units([longer], tmp_path, progress=False, fresh=True)
    assert stats.computed == 1


# --- executors ----------------------------------------------------------------------


SMALL_UNITS = [
    Unit("static", "20x20-1", "astar-4", 0),
    Unit("static", "20x20-1", "dbo", 1, dict(TINY.metaheuristic)),
    Unit("static", "20x20-1", "ssa-astar", 0, dict(TINY.seeded_metaheuristic)),
    Unit("static", "20x20-1", "improved", 1, dict(TINY.improved)),
    Unit("static", "20x20-1", "double_q", 0, dict(TINY.double_q)),
    Unit("moving", "25x25-moving-1", "replan-astar", 0, dict(TINY.moving_eval)),
]


def test_serial_process_pool_and_dask_give_identical_records(tmp_path):
    serial, _ = run_units(SMALL_UNITS, tmp_path / "serial", progress=False)
    with process_pool(2) as pool:
        pooled, _ = run_units(SMALL_UNITS, tmp_path / "pool", executor=pool, progress=False)
    assert serial.keys() == pooled.keys()
    assert all(_same(serial[k], pooled[k]) for k in serial)
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        dasked, _ = run_units(
            SMALL_UNITS, tmp_path / "dask", executor=client.get_executor(), progress=False
        )
    assert all(_same(serial[k], dasked[k]) for k in serial)
    # and the files on disk are the same too
    a, b = _records(tmp_path / "serial"), _records(tmp_path / "dask")
    assert a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)


KILL_SCRIPT = """
import sys
sys.path.insert(0, {here!r})
from reproduce_tiny import TINY
from curiousq.experiments.reproduce import run_units
from curiousq.experiments.units import Unit
units = [Unit("static", "20x20-1", "pso", s, {{"waypoints": 6, "pop_size": 30, "iterations": 60}})
         for s in range(6)]
run_units(units, sys.argv[1], progress=False)
"""


def test_kill_9_then_rerun_gives_the_uninterrupted_records(tmp_path):
    script = tmp_path / "run.py"
    script.write_text(KILL_SCRIPT.format(here=str(HERE)))
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    killed = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, str(script), str(killed)], env=env)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(killed.rglob("*.json"))) < 2:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    done_before = len(list(killed.rglob("*.json")))
    assert 2 <= done_before < 6, "the run must be killed in the middle"
    assert list(killed.rglob("*.lock")), "the killed run leaves its lock behind"
    subprocess.run([sys.executable, str(script), str(killed)], env=env, check=True, timeout=300)
    subprocess.run(
        [sys.executable, str(script), str(tmp_path / "whole")], env=env, check=True, timeout=300
    )
    a, b = _records(killed), _records(tmp_path / "whole")
    assert len(a) == 6 and a.keys() == b.keys()
    assert all(_same(a[k], b[k]) for k in a)
    assert not list(killed.rglob("*.lock")) and not list(killed.rglob("*.tmp*"))


# --- locks --------------------------------------------------------------------------


def test_a_unit_locked_by_a_live_process_is_waited_for(tmp_path):
    unit = Unit("static", "20x20-1", "astar-4", 0)
    path = record_path(tmp_path, unit)
    path.parent.mkdir(parents=True)
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(1.5)"])
    # reap it as soon as it exits (an unreaped child still "exists" for os.kill)
    threading.Thread(target=sleeper.wait, daemon=True).start()
    lock = RecordLock(path)
    lock.path.write_text(f"{os.uname().nodename} {sleeper.pid}\n")
    assert not lock.acquire() and not lock.stale()
    start = time.monotonic()
    records, stats = run_units([unit], tmp_path, progress=False, poll=0.1)
    assert time.monotonic() - start >= 1.0  # it waited for the other process
    assert stats.computed == 1 and records[unit.name]["length"] == 38.0
    assert not lock.path.exists()


def test_a_stale_lock_is_taken_over(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    lock = RecordLock(tmp_path / "x.json")
    lock.path.write_text(f"{os.uname().nodename} {dead.pid}\n")
    assert lock.stale()
    assert lock.acquire() and lock.held
    held_by = json.loads(lock.path.read_text())
    assert held_by["pid"] == os.getpid() and held_by["host"] == os.uname().nodename
    lock.release()
    assert not lock.path.exists()
    with RecordLock(tmp_path / "x.json") as held:
        assert held.held
        with (
            pytest.raises(RuntimeError, match="held by another process"),
            RecordLock(tmp_path / "x.json"),
        ):
            pass


def test_records_refuse_bad_files_with_the_path(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("[1, 2")
    with pytest.raises(ValueError, match=r"bad\.json is not valid JSON"):
        load_json(bad)
    bad.write_text("[1, 2]")
    with pytest.raises(ValueError, match="must hold a JSON object"):
        load_json(bad)
    with pytest.raises(ValueError, match="cannot read"):
        load_json(tmp_path / "missing.json")
    assert read_record(bad, "abc") is None
    assert read_record(tmp_path / "missing.json", "abc") is None


# --- the command line -----------------------------------------------------------------


def _cli(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "curiousq", "reproduce", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def test_cli_runs_a_selection(tmp_path):
    out = tmp_path / "out"
    done = _cli(
        "--only", "table2,fig9", "--maps", "25x25-1", "--methods", "astar-4,dijkstra-4",
        "--jobs", "1", "--out", str(out), "--no-progress",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "static/25x25-1/astar-4/seed0: 48.00 m" in done.stdout
    text = (out / "report.md").read_text()
    assert "A* and Dijkstra give equal lengths (48.00 m, 4-connected)" in text
    assert "40.93" in text and "43.17" in text


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--only", "table2,fig99"], "unknown experiment 'fig99'; known: table2, paths"),
        (["--maps", "20x20-9"], "unknown map '20x20-9'"),
        (["--methods", "astar"], "unknown method 'astar'; known: astar-4"),
        (["--jobs", "0"], "jobs must be a positive int (>= 1)"),
        (["--seeds", "-1"], "seeds must be a positive int (>= 1)"),
        (["--budget", "huge"], "invalid choice: 'huge'"),
    ],
)
def test_cli_refuses_bad_input_with_status_2(tmp_path, args, message):
    out = tmp_path / "out"
    done = _cli(*args, "--out", str(out))
    assert done.returncode == 2
    assert message in done.stderr
    assert not out.exists() or not any(out.rglob("*"))


def test_cli_refuses_an_output_folder_it_cannot_write(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    done = _cli("--maps", "20x20-1", "--methods", "astar-4", "--out", str(blocker / "out"))
    assert done.returncode == 2 and "cannot write there" in done.stderr
    assert blocker.read_text() == "not a folder"


def test_cli_refuses_an_unreachable_scheduler_quickly(tmp_path):
    pytest.importorskip("distributed")
    start = time.monotonic()
    done = _cli(
        "--maps", "20x20-1", "--methods", "astar-4", "--scheduler", "tcp://127.0.0.1:9",
        "--out", str(tmp_path / "out"),
    )  # fmt: skip
    assert done.returncode == 2
    assert "cannot reach the Dask scheduler at 'tcp://127.0.0.1:9'" in done.stderr
    assert time.monotonic() - start < 60
    assert not list((tmp_path / "out").rglob("*.json"))
