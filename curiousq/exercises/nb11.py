"""Notebook 11 (reproducing the paper): the exercises.

``record_ratio`` (write it)
    A record's length over the optimum of its own motion model, ``None``
    without a valid path.
``ratio_table`` (build it)
    From a list of reproduce records, the ratio-to-optimum table
    ``{(map, method): ratio or None}`` of the static records: for each map and
    method, the mean of the valid lengths of its seeds over the optimum of its
    motion model, ``None`` when no seed has a valid path. The outcome: on the
    stored full-budget records, the table printed from it is the report's own
    (:func:`curiousq.experiments.report.ratio_table`), cell for cell.
"""

from __future__ import annotations

import numpy as np

from curiousq.exercises.engine import Exercise
from curiousq.experiments import report
from curiousq.experiments.units import METHODS

_MOTION = {name: m.motion for name, m in METHODS.items()}
_OPTIMA = {  # a made-up map's optimum per motion model, for the random records
    "4-connected": 38.0,
    "8-connected": 30.52,
    "any-angle": 28.96,
}


def _record(map_name, method, seed, length, optimum, kind="static", raw=None):
    valid = length is not None
    return {
        "kind": kind,
        "map": map_name,
        "method": method,
        "seed": seed,
        "motion_model": _MOTION[method],
        "optimum": optimum,
        "length": length,
        "raw_length": length if valid else raw,
        "ratio": None if not valid else length / optimum,
        "collision_free": valid,
        "reached": valid,
        "timing": {"wall_time": 1.0},
    }


def _random_record(rng, map_name="20x20-9", method=None, seed=0):
    method = method or str(rng.choice(["astar-4", "astar-8", "any-angle", "pso", "improved"]))
    opt = _OPTIMA[_MOTION[method]] * float(rng.uniform(0.9, 1.1))
    if method in ("astar-4", "astar-8", "any-angle"):
        return _record(map_name, method, seed, opt, opt)
    if rng.random() < 0.4:  # no valid path: a colliding polyline, or a greedy path that loops
        return _record(map_name, method, seed, None, opt, raw=opt * float(rng.uniform(0.8, 2)))
    return _record(map_name, method, seed, opt * float(rng.uniform(1.0, 1.5)), opt)


# ------------------------------------------------------------------ one record


def _record_ratio(record):
    return None if record["length"] is None else record["length"] / record["optimum"]


def _record_case(rng):
    return {"record": _random_record(rng)}


_COLLIDES = _record("20x20-9", "pso", 0, None, 28.96, raw=25.0)
_VALID = _record("20x20-9", "improved", 0, 41.0, 38.0)


def _rr_raw(record):
    length = record["length"] if record["length"] is not None else record["raw_length"]
    return length / record["optimum"]


def _rr_inverted(record):
    return None if record["length"] is None else record["optimum"] / record["length"]


def _rr_zero(record):
    return 0.0 if record["length"] is None else record["length"] / record["optimum"]


# ------------------------------------------------------------------ the table


def _ratio_table(records):
    """The reference: {(map, method): mean valid length / optimum or None}, static records."""
    table = {}
    for key in sorted({(r["map"], r["method"]) for r in records if r["kind"] == "static"}):
        runs = [r for r in records if r["kind"] == "static" and (r["map"], r["method"]) == key]
        table[key] = report.summarise(runs)["ratio"]
    return table


def _table_case(rng):
    records = []
    for map_name in ("20x20-8", "25x25-9"):
        for method in ("astar-4", "any-angle", "pso", "improved"):
            for seed in range(int(rng.integers(1, 4))):
                records.append(_random_record(rng, map_name, method, seed))
    order = rng.permutation(len(records))
    return {"records": [records[i] for i in order]}


_TABLE_EDGE = {
    "records": [
        # improved: one seed fails, two do not -> the mean of the two valid lengths
        _record("20x20-9", "improved", 0, 40.0, 38.0),
        _record("20x20-9", "improved", 1, None, 38.0, raw=35.0),
        _record("20x20-9", "improved", 2, 44.0, 38.0),
        # pso: every seed collides -> None
        _record("20x20-9", "pso", 0, None, 28.96, raw=25.0),
        _record("20x20-9", "pso", 1, None, 28.96, raw=27.5),
        # exact searches: the optimum of their own model, ratio 1
        _record("20x20-9", "astar-4", 0, 38.0, 38.0),
        _record("20x20-9", "any-angle", 0, 28.96, 28.96),
        # a moving-obstacle record is not part of the static table
        _record("25x25-moving-9", "improved", 0, 60.0, 48.0, kind="moving"),
    ]
}


def _static(records):
    return [r for r in records if r["kind"] == "static"]


def _tt_mean_of_ratios_all(records):  # failures counted with their raw length
    table = {}
    for r in _static(records):
        length = r["length"] if r["length"] is not None else r["raw_length"]
        table.setdefault((r["map"], r["method"]), []).append(length / r["optimum"])
    return {k: float(np.mean(v)) for k, v in sorted(table.items())}


def _tt_any_failure(records):  # one failing seed spoils the entry
    table = {}
    for r in _static(records):
        table.setdefault((r["map"], r["method"]), []).append(r["length"])
    out = {}
    for key, lengths in sorted(table.items()):
        opt = next(r["optimum"] for r in _static(records) if (r["map"], r["method"]) == key)
        out[key] = None if any(v is None for v in lengths) else float(np.mean(lengths)) / opt
    return out


def _tt_with_moving(records):
    table = {}
    for key in sorted({(r["map"], r["method"]) for r in records}):
        runs = [r for r in records if (r["map"], r["method"]) == key]
        table[key] = report.summarise(runs)["ratio"]
    return table


def _tt_one_optimum(records):  # every method divided by the map's 4-connected optimum
    four = {r["map"]: r["optimum"] for r in _static(records) if r["motion_model"] == "4-connected"}
    table = {}
    for key in sorted({(r["map"], r["method"]) for r in _static(records)}):
        lengths = [
            r["length"]
            for r in _static(records)
            if (r["map"], r["method"]) == key and r["length"] is not None
        ]
        table[key] = float(np.mean(lengths)) / four[key[0]] if lengths else None
    return table


def _tt_failures_as_zero(records):  # a failing seed averaged in as length 0
    table = {}
    for r in _static(records):
        table.setdefault((r["map"], r["method"]), []).append((r["length"] or 0.0) / r["optimum"])
    return {k: float(np.mean(v)) for k, v in sorted(table.items())}


def _entries(table):
    """A table as a sorted tuple of (map, method, ratio): compared entry by entry."""
    if not isinstance(table, dict):
        return table
    return tuple((k[0], k[1], v) for k, v in sorted(table.items()))


def _apply_table(answer, case):
    return _entries(answer(**case))


def _as_report_table(table, records, maps, methods):
    """The report's ratio table (markdown) printed from a {(map, method): ratio} dict."""
    header = ["map"] + [f"{METHODS[m].label} ({METHODS[m].motion})" for m in methods]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for name in maps:
        row = [name]
        for m in methods:
            runs = [
                r
                for r in records
                if r["kind"] == "static" and r["map"] == name and r["method"] == m
            ]
            valid = sum(r["length"] is not None for r in runs)
            ratio = table.get((name, m))
            if not runs:
                row.append("not run")
            elif ratio is None:
                row.append(f"fails {len(runs)}/{len(runs)}")
            else:
                fail = f", fails {len(runs) - valid}/{len(runs)}" if valid < len(runs) else ""
                row.append(f"x{ratio:.3f}{fail}")
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def stored_records() -> list[dict]:
    """The stored full-budget reproduce records (shipped with curiousq, or the clone's docs/)."""
    import json

    from curiousq.notebook_files import stored_results

    folder = stored_results("reproduce") / "records"
    return [json.loads(p.read_text()) for p in sorted(folder.rglob("*.json"))]


def _same_as_report(my_table) -> tuple[bool, str]:
    try:
        records = stored_records()
    except FileNotFoundError as err:
        return False, f"the stored records are missing ({err})"
    static = [r for r in records if r["kind"] == "static"]
    maps = sorted({r["map"] for r in static}, key=lambda n: (int(n.split("x")[0]), n))
    methods = [m for m in METHODS if any(r["method"] == m for r in static)]
    expected = report.ratio_table(static, maps, methods)
    got = _as_report_table(my_table(records), records, maps, methods)
    if got != expected:
        bad = [
            (e, g) for e, g in zip(expected.splitlines(), got.splitlines(), strict=False) if e != g
        ]
        return (
            False,
            "the table printed from yours differs from the report's, first row:\n"
            f"  report: {bad[0][0]}\n  yours:  {bad[0][1]}",
        )
    return True, (
        f"the table printed from yours is the report's ratio table, cell for cell "
        f"({len(maps)} maps x {len(methods)} methods, {len(static)} stored records)"
    )


EXERCISES: list[Exercise] = [
    Exercise(
        "record_ratio",
        "11",
        "record",
        _record_ratio,
        _record_case,
        edge_cases=[{"record": _VALID}, {"record": _COLLIDES}],
        mistakes={
            "a colliding path measured by its raw length (it has no valid length: None)": _rr_raw,
            "0 instead of None for a record without a valid path": _rr_zero,
            "the ratio inverted (optimum / length; it is at least 1)": _rr_inverted,
        },
        hints=(
            "A record without a valid path (length None) has no ratio; otherwise the ratio "
            "compares the length with the best possible length of the same motion model.",
            "The record is a dict: record['length'] (a float or None) and record['optimum'] "
            "(the optimum of its own motion model, a float).",
            "None if the length is None, else length / optimum.",
        ),
    ),
    Exercise(
        "ratio_table",
        "11",
        "records -> {(map, method): ratio or None}",
        _ratio_table,
        _table_case,
        kind="build",
        edge_cases=[_TABLE_EDGE],
        apply=_apply_table,
        mistakes={
            "failed seeds averaged in with their raw (colliding) length": _tt_mean_of_ratios_all,
            "one failing seed makes the whole entry None (the mean is over the valid seeds)": (
                _tt_any_failure
            ),
            "failed seeds averaged in as length 0": _tt_failures_as_zero,
            "the moving-obstacle records mixed into the static table": _tt_with_moving,
            "every method divided by the 4-connected optimum (each by its own model's)": (
                _tt_one_optimum
            ),
        },
        hints=(
            "Group the static records by (map, method); each group is one cell of the table: "
            "the seeds of one method on one map.",
            "Skip records whose kind is not 'static'. In a group, average the lengths that are "
            "not None; every record of a group has the same 'optimum' (its motion model's).",
            "ratio = mean(valid lengths) / optimum, or None when no length is valid.",
        ),
        outcome=_same_as_report,
    ),
]
