"""Tables and ``report.md`` of ``curiousq reproduce``, generated from the records alone.

No number in the report is typed by hand except the paper's own (the
``PAPER_*`` constants below, copied from the paper's Table 2 and text).
Each table shows the paper's number, ours and the exact optimum of our
motion model side by side; each experiment gets a sentence, computed from
the records, on what agrees and what does not.
"""

from __future__ import annotations

import csv
import io
import os
import platform
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from curiousq.experiments import paper_figures
from curiousq.experiments.units import METHODS, STATIC_METHODS
from curiousq.files import atomic_write

TABLE2_MAPS = tuple(f"{n}x{n}-{i}" for n in (20, 25, 30) for i in (1, 2, 3, 4))

# fmt: off
PAPER_TABLE2: dict[str, dict[str, float]] = {
    method: dict(zip(TABLE2_MAPS, lengths, strict=True))
    for method, lengths in {
        "ssa": (35.0564, 33.2074, 31.7121, 37.0226, 43.8584, 52.4361, 46.0552, 43.5563,
                59.3848, 61.1908, 66.6493, 62.3338),
        "improved": (26.3478, 28.4268, 28.0192, 28.0932, 34.8282, 35.1193, 34.9859, 35.2752,
                     43.6276, 42.4656, 43.7405, 43.4581),
        "dbo": (29.5514, 29.0778, 31.9641, 36.0067, 37.9499, 39.0432, 40.6303, 47.9148,
                51.1516, 51.8012, 50.6116, 51.3346),
        "pso": (31.4204, 30.3883, 30.6962, 30.8259, 38.0633, 39.0101, 37.4334, 41.4558,
                46.6471, 50.1706, 48.1259, 50.5918),
    }.items()
}
# fmt: on
"""The paper's Table 2 (path length in m, on the paper's own maps, which are not published)."""

PAPER_FIG9 = {"improved": 35.9478, "double_q": 48.2068, "astar-4": 40.9287, "dijkstra-4": 43.17}
"""The paper's 25x25 comparison (Section 4.3 text): improved, traditional double Q, A*, Dijkstra."""

PAPER_FIG15 = {20: 1.9917e6, 30: 4.427e6}
"""Cumulative reward the paper reports over 20,000 training episodes (+500 goal, -50 collision)."""

TABLE2_METHODS = ("ssa", "dbo", "pso", "improved")
FIG9_METHODS = (
    "improved",
    "double_q",
    "astar-4",
    "dijkstra-4",
    "astar-8",
    "dijkstra-8",
    "any-angle",
)
"""The methods of the 25x25 comparison (Fig. 9) and their order in its table."""


def _fmt(x: float | None, digits: int = 2) -> str:
    return "-" if x is None else f"{x:,.{digits}f}"


def _by(
    records: Sequence[dict[str, Any]], kind: str, map_name: str, method: str
) -> list[dict[str, Any]]:
    return sorted(
        (
            r
            for r in records
            if r["kind"] == kind and r["map"] == map_name and r["method"] == method
        ),
        key=lambda r: r["seed"],
    )


def summarise(runs: Sequence[dict[str, Any]]) -> dict[str, Any] | None:
    """Mean and std of the valid lengths of some seeds' records, and how many were valid."""
    if not runs:
        return None
    lengths = [r["length"] for r in runs if r["length"] is not None]
    return {
        "n": len(runs),
        "valid": len(lengths),
        "mean": float(np.mean(lengths)) if lengths else None,
        "std": float(np.std(lengths)) if lengths else None,
        "optimum": runs[0]["optimum"],
        "motion": runs[0]["motion_model"],
        "ratio": float(np.mean(lengths)) / runs[0]["optimum"] if lengths else None,
        "wall": float(np.median([r["timing"]["wall_time"] for r in runs])),
    }


def _cell(s: dict[str, Any] | None) -> str:
    """``mean ± std`` of the valid runs, with how many of the seeds had no valid path."""
    if s is None:
        return "not run"
    if s["valid"] == 0:
        return "no valid path" + (f" ({s['n']}/{s['n']} seeds)" if s["n"] > 1 else "")
    text = f"{s['mean']:.2f}" if s["n"] == 1 else f"{s['mean']:.2f} ± {s['std']:.2f}"
    if s["valid"] < s["n"]:
        text += f" ({s['n'] - s['valid']}/{s['n']} fail)"
    return text


def _markdown(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def table2(
    records: Sequence[dict[str, Any]], maps: Sequence[str]
) -> tuple[str, list[dict[str, Any]]]:
    """Table 2 side by side: the paper's four columns, ours beside each, and the optima."""
    header = ["map"]
    for m in TABLE2_METHODS:
        header += [f"{METHODS[m].label}: paper", "ours"]
    header += ["optimum any-angle", "optimum 4-conn."]
    rows, data = [], []
    for name in maps:
        row = [name]
        for m in TABLE2_METHODS:
            s = summarise(_by(records, "static", name, m))
            row += [_fmt(PAPER_TABLE2[m][name]), _cell(s)]
            data.append({"map": name, "method": m, "paper": PAPER_TABLE2[m][name], **(s or {})})
        opt_any = summarise(_by(records, "static", name, "any-angle"))
        opt_4 = summarise(_by(records, "static", name, "astar-4"))
        row += [_fmt(opt_any and opt_any["optimum"]), _fmt(opt_4 and opt_4["optimum"], 0)]
        rows.append(row)
    return _markdown(header, rows), data


def ratio_table(
    records: Sequence[dict[str, Any]], maps: Sequence[str], methods: Sequence[str]
) -> str:
    """Every method on every map: its length divided by its own motion model's optimum."""
    header = ["map"] + [f"{METHODS[m].label} ({METHODS[m].motion})" for m in methods]
    rows = []
    for name in maps:
        row = [name]
        for m in methods:
            s = summarise(_by(records, "static", name, m))
            if s is None:
                row.append("not run")
            elif s["valid"] == 0:
                row.append(f"fails {s['n']}/{s['n']}")
            else:
                fail = f", fails {s['n'] - s['valid']}/{s['n']}" if s["valid"] < s["n"] else ""
                row.append(f"x{s['ratio']:.3f}{fail}")
        rows.append(row)
    return _markdown(header, rows)


def long_rows(records: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """One flat row per static record (the CSV)."""
    keys = (
        "map",
        "method",
        "seed",
        "motion_model",
        "length",
        "optimum",
        "ratio",
        "collision_free",
        "reached",
    )
    rows = []
    for r in sorted(records, key=lambda r: (r["map"], r["method"], r["seed"])):
        if r["kind"] != "static":
            continue
        rows.append(
            {
                **{k: r[k] for k in keys},
                "label": METHODS[r["method"]].label,
                "wall_time": round(r["timing"]["wall_time"], 3),
            }
        )
    return rows


def fig9_table(records: Sequence[dict[str, Any]]) -> tuple[str, dict[str, Any]]:
    """The 25x25 comparison: the paper's number, our mean over the four maps, the optimum."""
    maps = [f"25x25-{i}" for i in (1, 2, 3, 4)]
    header = [
        "method",
        "motion model",
        "paper (m)",
        "ours: mean over maps (m)",
        "maps with a valid path",
        "optimum of our model (mean, m)",
        "ours / optimum",
    ]
    rows, data = [], {}
    for m in FIG9_METHODS:
        per_map = [summarise(_by(records, "static", name, m)) for name in maps]
        ran = [s for s in per_map if s is not None]
        if not ran:
            rows.append(
                [
                    METHODS[m].label,
                    METHODS[m].motion,
                    _fmt(PAPER_FIG9.get(m)),
                    "not run",
                    "0/4",
                    "-",
                    "-",
                ]
            )
            continue
        valid = [s for s in ran if s["mean"] is not None and s["valid"] == s["n"]]
        mean = float(np.mean([s["mean"] for s in valid])) if len(valid) == len(ran) else None
        opt = float(np.mean([s["optimum"] for s in ran]))
        data[m] = {"mean": mean, "optimum": opt, "maps": len(ran), "valid": len(valid)}
        rows.append(
            [
                METHODS[m].label,
                METHODS[m].motion,
                _fmt(PAPER_FIG9.get(m)),
                _fmt(mean),
                f"{len(valid)}/{len(ran)}",
                _fmt(opt),
                "-" if mean is None else f"x{mean / opt:.3f}",
            ]
        )
    return _markdown(header, rows), data


def size_means(
    records: Sequence[dict[str, Any]], methods: Sequence[str]
) -> dict[str, dict[int, Any]]:
    """Per method and size: (mean, std over seeds) of the per-seed mean over the size's maps.

    None when a size's maps do not all have a valid path for every seed run.
    """
    out: dict[str, dict[int, Any]] = {}
    for m in methods:
        out[m] = {}
        for size in (20, 25, 30):
            maps = [f"{size}x{size}-{i}" for i in (1, 2, 3, 4)]
            runs = [_by(records, "static", name, m) for name in maps]
            if not all(runs):
                continue
            seeds = sorted({r["seed"] for per in runs for r in per})
            per_seed = []
            for seed in seeds:
                lengths = [r["length"] for per in runs for r in per if r["seed"] == seed]
                per_seed.append(
                    None if None in lengths or len(lengths) < 4 else float(np.mean(lengths))
                )
            out[m][size] = (
                None if None in per_seed else (float(np.mean(per_seed)), float(np.std(per_seed)))
            )
    return out


def _paper_size_means() -> dict[str, dict[int, float]]:
    return {
        m: {
            s: float(np.mean([v for k, v in PAPER_TABLE2[m].items() if k.startswith(f"{s}x{s}")]))
            for s in (20, 25, 30)
        }
        for m in TABLE2_METHODS
    }


def fig14_table(means: dict[str, dict[int, Any]]) -> str:
    paper = _paper_size_means()
    header = ["method"] + [f"{s}x{s}: paper / ours" for s in (20, 25, 30)]
    rows = []
    for m, per in means.items():
        row = [METHODS[m].label]
        for s in (20, 25, 30):
            ours = (
                "not run"
                if s not in per
                else ("no valid path" if per[s] is None else f"{per[s][0]:.2f} ± {per[s][1]:.2f}")
            )
            row.append(f"{_fmt(paper.get(m, {}).get(s))} / {ours}")
        rows.append(row)
    return _markdown(header, rows)


def fig15_table(records: Sequence[dict[str, Any]]) -> str:
    header = [
        "map",
        "method",
        "episodes",
        "episodes reaching the goal",
        "collisions",
        "cumulative reward (own scale)",
        "re-scored +500 / -50",
        "paper (20,000 episodes)",
    ]
    rows = []
    for r in sorted(records, key=lambda r: (r["map"], r["method"], r["seed"])):
        if r["kind"] != "static" or r["method"] not in ("improved", "paper") or r["seed"] != 0:
            continue
        c = r["curve"]
        goals, hits = int(np.sum(c["success"])), int(np.sum(c["collisions"]))
        size = int(r["map"].split("x")[0])
        rows.append(
            [
                r["map"],
                METHODS[r["method"]].label,
                f"{len(c['extrinsic']):,}",
                f"{goals:,}",
                f"{hits:,}",
                f"{np.sum(c['extrinsic']):,.1f}",
                f"{500 * goals - 50 * hits:,}",
                f"{PAPER_FIG15[size]:.4g}" if size in PAPER_FIG15 else "-",
            ]
        )
    return _markdown(header, rows)


def moving_table(records: Sequence[dict[str, Any]]) -> str:
    header = [
        "map",
        "method",
        "seed",
        "evaluation episodes",
        "success (goal, no collision)",
        "reached the goal",
        "episodes with a collision",
        "mean length of successes (m)",
        "static optimum (m)",
        "ratio",
        "training episodes",
    ]
    rows = []
    for r in sorted(records, key=lambda r: (r["map"], r["method"], r["seed"])):
        rows.append(
            [
                r["map"],
                METHODS[r["method"]].label,
                str(r["seed"]),
                str(len(r["episodes"])),
                f"{r['success_rate']:.0%}",
                f"{r['reached_rate']:.0%}",
                f"{r['collision_rate']:.0%}",
                _fmt(r["length"]),
                _fmt(r["optimum"], 0),
                "-" if r["ratio"] is None else f"x{r['ratio']:.3f}",
                str(r.get("episodes_run", "-")),
            ]
        )
    return _markdown(header, rows)


def timing_table(records: Sequence[dict[str, Any]]) -> str:
    """Where the time goes: per kind and method, the units' median and total wall time."""
    groups: dict[tuple[str, str], list[float]] = {}
    for r in records:
        groups.setdefault((r["kind"], r["method"]), []).append(r["timing"]["wall_time"])
    header = ["kind", "method", "units", "median s per unit", "total s"]
    rows = [
        [kind, METHODS[m].label, str(len(t)), f"{np.median(t):,.1f}", f"{np.sum(t):,.0f}"]
        for (kind, m), t in sorted(groups.items())
    ]
    return _markdown(header, rows)


def _write_text(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path, "w") as f:
        f.write(text)


def _csv(rows: list[dict[str, Any]]) -> str:
    buf = io.StringIO()
    if rows:
        writer = csv.DictWriter(buf, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return buf.getvalue()


def _sentence_table2(data: list[dict[str, Any]], static: Sequence[dict[str, Any]]) -> str:
    """What agrees with the paper's Table 2 and what does not, computed from the records."""
    parts = []
    for m in ("ssa", "dbo", "pso"):
        rows = [d for d in data if d["method"] == m and d.get("n")]
        if rows:
            valid = sum(1 for d in rows if d["valid"] == d["n"])
            parts.append(
                f"{METHODS[m].label} ends collision-free for every seed on {valid} of "
                f"{len(rows)} maps"
            )
    text = ("; ".join(parts) + ".") if parts else ""
    seeded = [r for r in static if r["method"].endswith("-astar")]
    if seeded:
        ok = [r for r in seeded if r["length"] is not None]
        text += (
            f" Seeded with the smoothed A* path they are collision-free in {len(ok)} of "
            f"{len(seeded)} runs"
        )
        if ok:
            ratios = [r["ratio"] for r in ok]
            text += f", at x{min(ratios):.3f} to x{max(ratios):.3f} of the any-angle optimum"
        text += "."
    ours = [d for d in data if d["method"] == "improved" and d.get("n")]
    if ours:
        optimal = sum(
            1 for d in ours if d["mean"] is not None and abs(d["mean"] - d["optimum"]) < 1e-9
        )
        text += (
            f" Our improved agent moves in 4-connected steps; its greedy path equals the "
            f"4-connected optimum on {optimal} of the {len(ours)} maps it was trained on."
        )
    below = []
    for d in (d for d in data if d["method"] == "improved"):
        size = int(d["map"].split("x")[0])
        if d["paper"] < 2 * (size - 1):
            below.append(d["map"])
    if below:
        text += (
            f" The paper's improved lengths are shorter than any 4-connected path between "
            f"opposite corners can be (2 (n - 1) m on an n x n map) on {len(below)} of its 12 "
            "maps, so its robot did not move in 4-connected steps; they are close to our "
            "any-angle optima, which is the model to compare them with."
        )
    return text.strip()


def write_report(
    records: dict[str, dict[str, Any]],
    out_dir: str | os.PathLike,
    *,
    run_info: dict[str, Any],
    experiments: Sequence[str],
    budget_note: str,
) -> Path:
    """Write the tables (Markdown and CSV), the figures and ``report.md`` into ``out_dir``."""
    out = Path(out_dir)
    figs = out / "figures"
    recs = list(records.values())
    static = [r for r in recs if r["kind"] == "static"]
    moving = [r for r in recs if r["kind"] == "moving"]
    maps = sorted({r["map"] for r in static}, key=lambda n: (int(n.split("x")[0]), n))
    lines = [
        "# Reproducing Zhao et al. (Symmetry 2025), Section 4",
        "",
        "Generated by `curiousq reproduce` from the records under `records/` (one JSON file per "
        "map, method and seed); no number below is typed by hand except the paper's own. "
        "Lengths are in metres (1 cell = 1 m). Every length is that of a collision-free path "
        "that reaches the goal (a path that collides has no length: it is not a path) and is "
        "divided by the exact optimum of its own motion model: 4-connected (N/E/S/W), "
        "8-connected (no corner cutting) or any-angle (a polyline among the square obstacles). "
        "The paper's maps are not published: ours are stand-ins of the same sizes (27 % "
        "obstacles), so the paper's numbers and ours are compared in kind, not digit by digit.",
        "",
        f"Budget: {budget_note}",
        "",
    ]
    if "table2" in experiments and static:
        md, data = table2(static, maps)
        _write_text(out / "table2.md", md + "\n")
        _write_text(out / "table2.csv", _csv(long_rows(static)))
        ratio_methods = [m for m in STATIC_METHODS if any(r["method"] == m for r in static)]
        lines += [
            "## Table 2: path length on the 12 static maps",
            "",
            "The paper's four columns with ours beside each (mean ± std over seeds), and the "
            "optima "
            "of our maps. SSA, DBO and PSO run as in the paper as far as it is stated: the "
            "metaheuristic finds the route from a random population (a polyline through 10 "
            "waypoints). [CSV of every run](table2.csv).",
            "",
            md,
            "",
            _sentence_table2(data, static),
            "",
            "### Every method against the optimum of its own motion model",
            "",
            'Length / optimum (1 = optimal; mean over seeds; "fails": seeds without a valid path). '
            "The A*-seeded metaheuristics are the best honest setting we found: a refiner started "
            "on the smoothed 8-connected A* path (15 waypoints); they measure how well each "
            "metaheuristic polishes a path, not whether it finds one.",
            "",
            ratio_table(static, maps, ratio_methods),
            "",
        ]
    if "paths" in experiments and static:
        lines += ["## Figs 6-8: the paths", ""]
        for size in sorted({int(m.split("x")[0]) for m in maps}):
            if all(any(r["map"] == f"{size}x{size}-{i}" for r in static) for i in (1, 2, 3, 4)):
                name = f"paths_{size}x{size}.png"
                paper_figures.paths_figure(static, size, figs / name)
                lines += [f"![Paths on the {size}x{size} maps](figures/{name})", ""]
        lines += [
            "Dotted: a metaheuristic's best polyline that still collides (it is drawn, but has no "
            "length). The improved agent's path is a 4-connected cell path, the any-angle "
            "optimum a "
            "polyline: a 4-connected path is always longer than the polyline optimum.",
            "",
        ]
    if "fig9" in experiments and static:
        md, data = fig9_table(static)
        _write_text(out / "fig9.md", md + "\n")
        lines += [
            "## Fig. 9: the agent against tabular Double Q, A* and Dijkstra (25x25)",
            "",
            md,
            "",
        ]
        a, d = data.get("astar-4"), data.get("dijkstra-4")
        if a and d and a["mean"] is not None and d["mean"] is not None:
            same = "equal" if abs(a["mean"] - d["mean"]) < 1e-9 else "different"
            lines += [
                f"A* and Dijkstra give {same} lengths ({a['mean']:.2f} m, 4-connected): both are "
                "optimal for the motion model, so they cannot differ. The paper's 40.93 m vs "
                "43.17 m means different motion models, different maps, or a search that is "
                "not optimal.",
            ]
        imp = data.get("improved")
        if imp and imp["mean"] is not None and a and a["mean"] is not None:
            rel = (
                "equal to"
                if abs(imp["mean"] - a["mean"]) < 1e-9
                else ("longer than" if imp["mean"] > a["mean"] else "shorter than")
            )
            lines += [
                f"Our improved agent moves in the same 4-connected model and is {rel} A* "
                f"({imp['mean']:.2f} m vs {a['mean']:.2f} m): a learned policy can match the "
                "optimum, "
                "never beat it in the same model."
            ]
        lines += [""]
    if "convergence" in experiments and static:
        lines += ["## Figs 10-13: convergence", ""]
        for size in sorted({int(m.split("x")[0]) for m in maps}):
            name = f"convergence_{size}x{size}.png"
            paper_figures.convergence_figure(static, size, figs / name)
            lines += [f"![Convergence on the {size}x{size} maps](figures/{name})", ""]
        lines += [
            "Left and middle: the agents' training episodes (running mean of 50; an agent that "
            "stops early has a shorter curve); right: each metaheuristic's best cost (length plus "
            "penalties for length inside obstacles and colliding segments) per iteration.",
            "",
        ]
    if "fig14" in experiments and static:
        bar_methods = [
            m
            for m in (
                "ssa",
                "dbo",
                "pso",
                "ssa-astar",
                "dbo-astar",
                "pso-astar",
                "improved",
                "double_q",
                "astar-4",
                "astar-8",
                "any-angle",
            )
            if any(r["method"] == m for r in static)
        ]
        means = size_means(static, bar_methods)
        paper_figures.length_bars_figure(means, _paper_size_means(), figs / "fig14_mean_length.png")
        lines += [
            "## Fig. 14: mean path length per map size",
            "",
            "![Mean length per size](figures/fig14_mean_length.png)",
            "",
            fig14_table(means),
            "",
        ]
    if "fig15" in experiments and static:
        agents = [r for r in static if r["method"] in ("improved", "paper")]
        if agents:
            paper_figures.cumulative_reward_figure(agents, figs / "fig15_cumulative_reward.png")
            lines += [
                "## Fig. 15: cumulative reward over training",
                "",
                "![Cumulative reward](figures/fig15_cumulative_reward.png)",
                "",
                fig15_table(static),
                "",
                "The paper reports 1.9917e6 (20x20) and 4.427e6 (30x30) over 20,000 episodes with "
                "+500 per goal and -50 per collision: net of collisions, "
                f"{PAPER_FIG15[20] / 500:,.0f} and {PAPER_FIG15[30] / 500:,.0f} goals' worth. A "
                "cumulative reward counts episodes more than it measures learning. Our "
                "improved preset uses +1 per goal, -0.1 per collision and -0.01 per step, lets a "
                "collision leave the robot in place (so an exploring episode can collide many "
                "times) and stops once its greedy path is optimal; we show its own sum and the "
                "same episodes re-scored with the paper's rewards; the paper agent (Table 1, "
                "+500 / -50, an "
                "episode ends at a collision) is shown in its own scale.",
                "",
            ]
    if "moving" in experiments and moving:
        paper_figures.moving_figure(moving, figs / "moving.png")
        lines += [
            "## Figs 16-17: a moving obstacle",
            "",
            "The improved agent trains on each moving-obstacle map (the `M` cell makes one random "
            "N/E/S/W move after every robot step), then runs greedily, the obstacle moving, on "
            "seeded evaluation episodes from the map's start; A* replanning (`replan_in_world`: "
            "it replans whenever the obstacle meets its remaining path) runs on the same seeds. "
            "Success: the goal reached without a collision.",
            "",
            moving_table(moving),
            "",
            "![Moving obstacle: executed paths and convergence](figures/moving.png)",
            "",
        ]
        agent = [r for r in moving if r["method"] == "improved"]
        if agent:
            rate = float(np.mean([r["success_rate"] for r in agent]))
            goal = "meets" if rate >= 0.95 else "misses"
            replan = [r for r in moving if r["method"] == "replan-astar"]
            rrate = float(np.mean([r["success_rate"] for r in replan])) if replan else None
            looped = sum(
                1 for r in agent for e in r["episodes"] if not e["reached"] and e["collisions"] == 0
            )
            failed = sum(1 for r in agent for e in r["episodes"] if not e["reached"])
            text = f"The agent's mean success rate is {rate:.0%}, so it {goal} the 95 % goal"
            text += f"; A* replanning on the same seeds: {rrate:.0%}." if replan else "."
            stuck = sum(1 for r in replan for e in r["episodes"] if not e["reached"])
            if stuck:
                text += (
                    f" A* replanning stops in {stuck} episodes: when the obstacle cuts every "
                    "path at that moment it has no plan, and the grid world has no wait action "
                    "(`replan_in_world` then ends the episode)."
                )
            if failed:
                text += (
                    f" Of its {failed} episodes that did not reach the goal, {looped} ended at the "
                    "time limit without a collision: its greedy policy is deterministic and "
                    "sees the obstacle only through the four blocked-move flags, so a detour "
                    "the obstacle forces can take it off the states it learned, where it "
                    "wanders until the episode is cut."
                )
            lines += [text, ""]
    lines += [
        "## How this was made",
        "",
        f"- Command: `{run_info['command']}`",
        f"- Commit: `{run_info['commit']}`; curiousq {run_info['version']}",
        f"- Date: {run_info['date']}",
        f"- Machine: {run_info['cpus']} CPUs, Python {run_info['python']}, "
        f"NumPy {run_info['numpy']}, "
        f"{run_info['platform']}",
        f"- Units: {run_info['units']} ({run_info['computed']} computed in this invocation, "
        f"{run_info['reused']} reused from earlier ones, {run_info.get('missing', 0)} not run "
        f"yet"
        + (
            f"; {run_info['rejected']} record(s) failed their check, named in the run's output"
            if run_info.get("rejected")
            else ""
        )
        + f"); jobs: {run_info['jobs']}",
        f"- Wall time of this invocation: {run_info['wall_time']:.0f} s"
        + (" (--report-only: nothing computed)" if run_info.get("report_only") else "")
        + f"; sum of the units' own wall times: {run_info['unit_time']:.0f} s",
        "",
    ]
    lines += [
        "Where the time went (each unit's own wall time; on a shared machine these are upper "
        "bounds):",
        "",
        timing_table(recs),
        "",
    ]
    path = out / "report.md"
    _write_text(path, "\n".join(lines))
    return path


def machine_info() -> dict[str, Any]:
    """CPU count, Python, NumPy and platform, for the report's last section."""
    return {
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "platform": platform.platform(terse=True),
    }
