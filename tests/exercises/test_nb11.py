"""Notebook 11's own exercise tests (what every exercise satisfies: test_every_exercise.py)."""

from __future__ import annotations

import pytest
from exercise_checks import exercises_of

from curiousq.exercises import EXERCISES, check, nb11
from curiousq.experiments import report

NAMES = exercises_of("11")


def test_the_notebook_has_its_exercises():
    assert {"record_ratio", "ratio_table"} <= set(NAMES)
    assert EXERCISES["ratio_table"].kind == "build"


def test_the_reference_agrees_with_the_stored_records_own_ratios():
    records = nb11.stored_records()
    table = EXERCISES["ratio_table"].reference(records)
    for r in records:
        if r["kind"] == "static" and r["seed"] == 0 and r["ratio"] is not None:
            runs = [
                x
                for x in records
                if x["kind"] == "static" and (x["map"], x["method"]) == (r["map"], r["method"])
            ]
            if len(runs) == 1:
                assert table[r["map"], r["method"]] == pytest.approx(r["ratio"], rel=1e-12)


def test_a_table_off_in_the_third_decimal_fails_the_outcome():
    def off(records):
        table = EXERCISES["ratio_table"].reference(records)
        return {k: (None if v is None else v + 2e-3) for k, v in table.items()}

    ok, message = EXERCISES["ratio_table"].outcome(off)
    assert not ok and "report" in message
    with pytest.raises(AssertionError, match="differs from curiousq"):
        check("ratio_table", off)


def test_the_printed_table_is_the_reports_for_the_reference():
    records = nb11.stored_records()
    static = [r for r in records if r["kind"] == "static"]
    maps = sorted({r["map"] for r in static})
    methods = sorted({r["method"] for r in static})
    ok, _ = EXERCISES["ratio_table"].outcome(EXERCISES["ratio_table"].reference)
    assert ok and report.ratio_table(static, maps, methods).count("\n") == len(maps) + 1
