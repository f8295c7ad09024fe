"""Tables and figures of docs/guide/learning-results.md from the JSON results in this folder.

Run from the repository root after the experiments (``python -m
curiousq.experiments ...``)::

    MPLBACKEND=Agg python docs/results/make_report.py

It saves the figures under ``docs/results/figures/`` and writes every table
into ``docs/guide/learning-results.md`` between the markers
``<!-- BEGIN name -->`` and ``<!-- END name -->`` (the text around them is
written by hand); ``--print`` prints the tables instead.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import numpy as np

from curiousq.experiments import ablation_table, acceptance_summary, acceptance_table, load_results
from curiousq.experiments.figures import (
    ablation_figure,
    evaluation_raster_figure,
    greedy_paths_figure,
    learning_curves_figure,
)
from curiousq.experiments.learning import write_json
from curiousq.files import atomic_write

HERE = Path(__file__).parent
FIGURES = HERE / "figures"
PAGE = HERE.parent / "guide" / "learning-results.md"


def totals(results: list[dict]) -> str:
    steps = sum(r["env_steps"] for r in results)
    wall = sum(r["wall_time"] for r in results)
    us = np.median([r["us_per_step"] for r in results])
    return (
        f"{len(results)} runs, {steps:,} environment steps, {wall / 3600:.1f} h of training "
        f"(median {us:,.0f} us per environment step on the shared machine)"
    )


def paper_run(results: list[dict]) -> str:
    lines = []
    for r in results:
        s = r["per_100_episodes"]
        ev = r["evals"]
        lines.append(
            f"- `{r['spec']['tag']}` on {r['spec']['map']}, {r['episodes_run']:,} episodes, "
            f"{r['env_steps']:,} environment steps, {r['wall_time'] / 60:.0f} min: "
            f"training episodes that reached the goal: {sum(s['success']) / len(s['success']):.3%} "
            f"(per 100 episodes, max {max(s['success']):.2f}); mean episode length "
            f"{np.mean(s['length']):.1f} steps; greedy evaluations that reached the goal: "
            f"{sum(ev['reached'])} of {len(ev['reached'])}; last greedy path: "
            f"{len(r['final_path']['cells']) - 1} moves, collisions "
            f"{r['final_path']['collisions']}, reached {r['final_path']['reached']}."
        )
    return "\n".join(lines)


def tuning_table() -> str:
    """The exploratory runs in ``tuning/`` (their own, older JSON layout)."""
    lines = [
        "| run (name_map_seed) | network | memory | ICM | first reached (episode) "
        "| first optimal (episode) | optimal, last 5 evals | last greedy length / optimum "
        "| env steps | us per step |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for path in sorted((HERE / "tuning").glob("*.json")):
        r = json.loads(path.read_text(encoding="utf-8"))
        cfg = r["cfg"]
        net = "-".join(map(str, cfg.get("hidden") or (64, 32)))
        icm = "off" if cfg.get("icm") is False else "on"
        lines.append(
            f"| `{path.stem}` | {net} | {cfg.get('memory') or 2000:,} | {icm} "
            f"| {r['first_reach'] or '—'} | {r['first_opt'] or '—'} | {r['last5_opt']}/5 "
            f"| {r['last_len']:.0f} / {r['opt_len']:.0f} | {r['env_steps']:,} "
            f"| {r['us_per_step']:,.0f} |"
        )
    return "\n".join(lines)


def value_gaps() -> str:
    """How far apart the best and the next-best move are in Q* (value iteration), per setting."""
    from curiousq.agents import make_env
    from curiousq.tabular import value_iteration

    lines = [
        "| setting | map | Q* range (times e_scale) | Q* of the best move at the start "
        "| smallest gap best - next-best over all cells, / range | median gap / range |",
        "|---|---|---|---|---|---|",
    ]
    for preset, gamma in (("paper", 0.9), ("improved", 0.99)):
        for name in ("20x20-1", "30x30-1"):
            env = make_env(preset, name)
            q = 0.4 * value_iteration(env, gamma=gamma)
            finite = q[np.isfinite(q)]
            span = finite.max() - finite.min()
            gaps = []
            for cell in env.grid_map.free_cells():
                if cell == env.grid_map.goal or env.goal_distance(cell) < 0:
                    continue
                row = np.sort(q[env.cell_index(cell)])[::-1]
                worse = row[row < row[0] - 1e-12]
                if worse.size:
                    gaps.append((row[0] - worse[0]) / span)
            start = q[env.cell_index(env.grid_map.start)].max()
            lines.append(
                f"| `{preset}` (gamma {gamma}) | {name} | {finite.min():.3g} .. {finite.max():.3g} "
                f"| {start:.3g} | {min(gaps):.2g} | {np.median(gaps):.2g} |"
            )
    return "\n".join(lines)


def fill_page(page: str, sections: dict[str, str]) -> str:
    """``page`` with the text between ``<!-- BEGIN name -->`` and ``<!-- END name -->`` replaced."""
    for name, body in sections.items():
        pattern = re.compile(
            rf"(<!-- BEGIN {re.escape(name)} -->\n)(?:.*?\n)?(<!-- END {re.escape(name)} -->)", re.S
        )
        if not pattern.search(page):
            raise ValueError(f"the page has no markers for the table {name!r}")
        page = pattern.sub(lambda m, body=body: m.group(1) + body + "\n" + m.group(2), page)
    return page


def main() -> None:
    sections = [("value gaps", value_gaps()), ("tuning", tuning_table())]
    acceptance = load_results(HERE / "acceptance")
    if acceptance:
        sections.append(("acceptance", acceptance_table(acceptance) + "\n\n" + totals(acceptance)))
        greedy_paths_figure(acceptance, FIGURES / "acceptance_greedy_paths.png")
        evaluation_raster_figure(
            acceptance, FIGURES / "acceptance_evaluations.png", label="{map} seed {seed}"
        )
        learning_curves_figure(acceptance, FIGURES / "acceptance_learning_curves.png")
        summary = acceptance_summary(acceptance)
        write_json(HERE / "acceptance_summary.json", summary)
    for name in ("ablation", "leave_one_out", "sensitivity"):
        results = load_results(HERE / name)
        if results:
            sections.append((name, ablation_table(results) + "\n\n" + totals(results)))
            ablation_figure(results, FIGURES / f"{name}.png")
            evaluation_raster_figure(results, FIGURES / f"{name}_evaluations.png")
    paper = load_results(HERE / "paper")
    if paper:
        sections.append(("paper", paper_run(paper)))
    if "--print" in sys.argv[1:]:
        for title, body in sections:
            print(f"## {title}\n\n{body}\n")
        return
    page = fill_page(PAGE.read_text(encoding="utf-8"), dict(sections))
    with atomic_write(PAGE, "w") as f:
        f.write(page)


if __name__ == "__main__":
    main()
