"""The acceptance and ablation runners: one JSON per run, skip what is on disk, the tables."""

import json

import pytest

from curiousq.experiments import (
    ABLATION,
    STATIC_MAPS,
    RunSpec,
    ablation_specs,
    ablation_table,
    acceptance_summary,
    acceptance_table,
    load_results,
    run_many,
    run_one,
)

TINY = "S..\n.#.\n..G\n"


def _spec(seed=0, tag="improved", preset="improved", episodes=4, **config):
    return RunSpec(tag, preset, "tiny", seed, episodes, config, {}, 2, map_text=TINY)


def test_static_maps_and_ablation_variants():
    assert len(STATIC_MAPS) == 12 and STATIC_MAPS[0] == "20x20-1"
    assert list(ABLATION)[:3] == ["dqn", "double_dqn", "dueling_double_dqn"]
    specs = ablation_specs(["30x30-1"], seeds=[0, 1], episodes=10)
    assert len(specs) == 2 * len(ABLATION)
    assert {s.tag for s in specs} == set(ABLATION)


def test_run_one_writes_json_and_skips_it_next_time(tmp_path):
    spec = _spec()
    result = run_one(spec, tmp_path)
    path = tmp_path / spec.filename
    assert path.exists() and not list(tmp_path.glob("*.tmp"))
    on_disk = json.loads(path.read_text())
    assert on_disk == result
    assert result["spec"]["map"] == "tiny" and result["optimal_length"] == 4
    assert result["evals"]["episode"] == [2, 4]
    assert len(result["evals"]["env_steps"]) == 2
    assert result["env_steps"] >= result["evals"]["env_steps"][-1]
    assert result["final_path"]["cells"][0] == [0, 0]
    # A second call reads the file: change it and see the change come back.
    on_disk["wall_time"] = -1.0
    path.write_text(json.dumps(on_disk))
    assert run_one(spec, tmp_path)["wall_time"] == -1.0


def test_run_many_shards_and_tables(tmp_path):
    specs = [_spec(seed=s) for s in range(3)]
    first = run_many(specs, tmp_path, shard=(0, 2), progress=False)
    assert [r["spec"]["seed"] for r in first] == [0, 2]
    rest = run_many(specs, tmp_path, shard=(1, 2), progress=False)
    assert [r["spec"]["seed"] for r in rest] == [1]
    results = load_results(tmp_path)
    assert len(results) == 3
    summary = acceptance_summary(results)["tiny"]
    assert summary["seeds"] == [0, 1, 2]
    assert summary["optimal_length"] == 4
    table = acceptance_table(results)
    assert table.count("\n| tiny |") == 1 and "maps; optimal:" in table
    with pytest.raises(ValueError, match="shard"):
        run_many(specs, tmp_path, shard=(2, 2), progress=False)


def test_ablation_table_rows_follow_the_variant_order(tmp_path):
    specs = [_spec(tag="full preset"), _spec(tag="dqn", preset="dqn")]
    results = run_many(specs, tmp_path, progress=False)
    table = ablation_table(results)
    rows = [line.split("|")[1].strip() for line in table.splitlines()[2:]]
    assert rows == ["dqn", "full preset"]


def test_stop_when_optimal_ends_a_run_early(tmp_path):
    from curiousq.experiments.learning import stop_when_optimal

    spec = RunSpec(
        "dqn",
        "dqn",
        "tiny",
        0,
        120,
        {"hidden": (16, 16), "memory": 500},
        {},
        2,
        map_text=TINY,
        stop_after_optimal=2,
    )
    result = run_one(spec, tmp_path)
    assert result["stopped_early"] and result["episodes_run"] < 120
    assert result["evals"]["optimal"][-2:] == [True, True]
    assert result["episodes_run"] == result["evals"]["episode"][-1]
    with pytest.raises(ValueError, match="k must be"):
        stop_when_optimal(0)


def test_a_run_derived_from_a_full_run_equals_the_early_stopped_run(tmp_path):
    small = {"hidden": (16, 16), "memory": 500}
    full = RunSpec("dqn", "dqn", "tiny", 0, 120, small, {}, 2, map_text=TINY)
    stopped = RunSpec(
        "stop", "dqn", "tiny", 0, 120, small, {}, 2, map_text=TINY, stop_after_optimal=2
    )
    run_one(full, tmp_path / "full")
    derived = run_one(stopped, tmp_path / "derived", reuse_from=tmp_path / "full")
    trained = run_one(stopped, tmp_path / "trained")
    assert trained["stopped_early"]
    assert derived["derived_from"]["tag"] == "dqn" and derived["wall_time_estimated"]
    assert derived["evals"] == trained["evals"]
    for key in ("episodes_run", "stopped_early", "env_steps", "first_optimal", "last5_optimal"):
        assert derived[key] == trained[key], key
    # a different setting is not reused
    other = RunSpec(
        "stop",
        "dqn",
        "tiny",
        0,
        120,
        {**small, "gamma": 0.9},
        {},
        2,
        map_text=TINY,
        stop_after_optimal=2,
    )
    assert "derived_from" not in run_one(other, tmp_path / "other", reuse_from=tmp_path / "full")


def test_a_run_stopped_later_is_reused_for_an_earlier_stop_but_not_the_reverse(tmp_path):
    small = {"hidden": (16, 16), "memory": 500}

    def spec(tag, k):
        return RunSpec(
            tag, "dqn", "tiny", 0, 120, small, {}, 2, map_text=TINY, stop_after_optimal=k
        )

    later = run_one(spec("five", 5), tmp_path / "five")
    assert later["stopped_early"]
    derived = run_one(spec("two", 2), tmp_path / "derived", reuse_from=tmp_path / "five")
    trained = run_one(spec("two", 2), tmp_path / "trained")
    assert derived["derived_from"]["tag"] == "five"
    assert derived["evals"] == trained["evals"]
    assert derived["env_steps"] == trained["env_steps"]
    # a run stopped after 2 cannot stand for one that goes on to 5 in a row
    again = run_one(spec("five", 5), tmp_path / "again", reuse_from=tmp_path / "trained")
    assert "derived_from" not in again


def test_the_command_line_runs_as_a_package_module(tmp_path):
    import subprocess
    import sys

    run_many([_spec()], tmp_path / "acceptance", progress=False)
    out = subprocess.run(
        [sys.executable, "-m", "curiousq.experiments", "tables", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stdout.startswith("## acceptance") and "| tiny |" in out.stdout
    assert "RuntimeWarning" not in out.stderr


def test_a_result_of_another_budget_is_rerun_not_returned(tmp_path):
    short = run_one(_spec(episodes=2), tmp_path)
    assert short["episodes_run"] == 2 and "hash" in short
    longer = run_one(_spec(episodes=4), tmp_path)  # same file name, another spec
    assert longer["episodes_run"] == 4 and longer["hash"] != short["hash"]
    assert json.loads((tmp_path / _spec().filename).read_text())["episodes_run"] == 4
    # a damaged file is rerun too
    (tmp_path / _spec().filename).write_text('{"spec": ')
    assert run_one(_spec(episodes=4), tmp_path)["episodes_run"] == 4
    assert not list(tmp_path.rglob("*.lock")) and not list((tmp_path / ".checkpoints").iterdir())


def test_a_result_written_before_hashes_counts_when_its_spec_matches(tmp_path):
    result = run_one(_spec(episodes=2), tmp_path)
    path = tmp_path / _spec().filename
    legacy = {k: v for k, v in result.items() if k != "hash"}
    legacy["wall_time"] = -1.0
    path.write_text(json.dumps(legacy))
    assert run_one(_spec(episodes=2), tmp_path)["wall_time"] == -1.0
    assert run_one(_spec(episodes=3), tmp_path)["episodes_run"] == 3


def test_a_run_locked_by_another_process_is_waited_for(tmp_path):
    import os
    import subprocess
    import sys
    import threading
    import time

    from curiousq.experiments.records import RecordLock

    spec = _spec(episodes=2)
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(1.0)"])
    threading.Thread(target=holder.wait, daemon=True).start()
    lock = RecordLock(tmp_path / spec.filename)
    lock.path.write_text(f"{os.uname().nodename} {holder.pid}\n")
    start = time.monotonic()
    result = run_one(spec, tmp_path, poll=0.1)
    assert time.monotonic() - start >= 0.9 and result["episodes_run"] == 2
    assert not lock.path.exists()


KILL_RUN = """
import sys
from curiousq.experiments import RunSpec, run_one
spec = RunSpec("improved", "improved", "tiny", 0, 400, {{}}, {{}}, 100, map_text={tiny!r})
run_one(spec, sys.argv[1])
"""


def test_a_run_killed_mid_way_resumes_from_its_checkpoint(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    script = tmp_path / "run.py"
    script.write_text(KILL_RUN.format(tiny=TINY))
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    killed = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, str(script), str(killed)], env=env)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and not list(killed.glob(".checkpoints/*.npz")):
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert list(killed.glob(".checkpoints/*.npz")) and not list(killed.glob("*.json"))
    subprocess.run([sys.executable, str(script), str(killed)], env=env, check=True, timeout=600)
    whole = tmp_path / "whole"
    subprocess.run([sys.executable, str(script), str(whole)], env=env, check=True, timeout=600)
    a = json.loads(next(killed.glob("*.json")).read_text())
    b = json.loads(next(whole.glob("*.json")).read_text())
    for key in ("wall_time", "us_per_step"):
        a.pop(key), b.pop(key)
    assert a == b  # resumed bit-identically from the checkpoint
    assert not list(killed.glob(".checkpoints/*.npz"))
