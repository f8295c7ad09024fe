"""Figures of the learning experiments (matplotlib is imported inside the functions).

- :func:`greedy_paths_figure`: every map with the learned greedy path of the
  median seed next to a shortest (BFS) path.
- :func:`learning_curves_figure`: per map, the share of training episodes that
  reached the goal and the greedy evaluations that were optimal.
- :func:`ablation_figure`: episodes until the greedy path was first optimal,
  per variant, one dot per run.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from curiousq.envs import bfs_path, draw_map, load_map
from curiousq.experiments.learning import ABLATION, acceptance_summary
from curiousq.files import atomic_write


def save_figure(fig: Any, path: str | os.PathLike | None) -> None:
    """Save ``fig`` as a PNG at ``path`` atomically (a temporary file, then a rename)."""
    if path is not None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_write(path) as f:
            fig.savefig(f, format="png", dpi=110, bbox_inches="tight")


def greedy_paths_figure(results: Sequence[dict[str, Any]], path: str | os.PathLike | None = None):
    """One panel per map: the median seed's final greedy path and a BFS shortest path.

    Returns the matplotlib Figure (also saved to ``path`` if given).
    """
    import matplotlib.pyplot as plt

    summary = acceptance_summary(results)
    names = list(summary)
    cols = 2  # two panels a row: readable at the docs page width
    rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 4.6 * rows), squeeze=False)
    for ax, name in zip(axes.ravel(), names, strict=False):
        s = summary[name]
        grid = load_map(name)
        shortest = bfs_path(grid.obstacles, grid.start, grid.goal)
        greedy = [tuple(c) for c in s["median_path"]["cells"]]
        verdict = "optimal" if s["optimal"] else ("reaches" if s["reaches"] else "fails")
        draw_map(
            grid,
            paths={"BFS shortest": shortest, "greedy (median seed)": greedy},
            ax=ax,
            title=f"{name}: {s['median_length']:.0f} vs {s['optimal_length']:.0f} ({verdict})",
            styles={"BFS shortest": {"linestyle": "--", "linewidth": 1.2, "color": "0.45"}},
            legend=ax is axes.ravel()[0],
        )
    for ax in axes.ravel()[len(names) :]:
        ax.axis("off")
    fig.tight_layout()
    save_figure(fig, path)
    return fig


def learning_curves_figure(
    results: Sequence[dict[str, Any]], path: str | os.PathLike | None = None
):
    """Per map, per seed: training success rate per 100 episodes, and the optimal evaluations."""
    import matplotlib.pyplot as plt

    by_map: dict[str, list[dict[str, Any]]] = {}
    for r in results:
        by_map.setdefault(r["spec"]["map"], []).append(r)
    names = sorted(by_map, key=lambda m: (len(m), m))
    cols = 2  # two panels a row: readable at the docs page width
    rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(
        rows, cols, figsize=(4.0 * cols, 2.8 * rows), squeeze=False, sharex=True, sharey=True
    )
    for ax, name in zip(axes.ravel(), names, strict=False):
        for r in sorted(by_map[name], key=lambda r: r["spec"]["seed"]):
            success = r["per_100_episodes"]["success"]
            x = 100 * np.arange(len(success)) + 50
            (line,) = ax.plot(x, success, linewidth=1.2, label=f"seed {r['spec']['seed']}")
            ev = r["evals"]
            opt = np.array(ev["optimal"], dtype=bool)
            tick = 1.02 + 0.025 * (r["spec"]["seed"] % 4)
            ax.plot(
                np.array(ev["episode"])[opt],
                np.full(opt.sum(), tick),
                "|",
                color=line.get_color(),
                markersize=3,
            )
        ax.set_title(name, fontsize=10)
        ax.set_ylim(0, 1.12)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("episode")
    for ax in axes[:, 0]:
        ax.set_ylabel("episodes reaching the goal")
    axes[0, 0].legend(fontsize=7, loc="lower right")
    for ax in axes.ravel()[len(names) :]:
        ax.axis("off")
    fig.suptitle(
        "training success rate per 100 episodes; ticks at the top: optimal greedy paths",
        fontsize=10,
    )
    fig.tight_layout()
    save_figure(fig, path)
    return fig


def ablation_figure(
    results: Sequence[dict[str, Any]],
    path: str | os.PathLike | None = None,
    budget: int | None = None,
):
    """Episodes until the greedy path was first optimal: one row per variant, one dot per run.

    Runs that never got there within the budget are drawn at ``budget`` (default:
    the runs' episode budget) as open circles.
    """
    import matplotlib.pyplot as plt

    tags = [t for t in ABLATION if any(r["spec"]["tag"] == t for r in results)]
    tags += sorted({r["spec"]["tag"] for r in results} - set(tags))
    budget = budget or max(r["spec"]["episodes"] for r in results)
    fig, ax = plt.subplots(figsize=(7.5, 0.55 * len(tags) + 1.2))
    rng = np.random.default_rng(0)  # vertical jitter only
    for i, tag in enumerate(tags):
        runs = [r for r in results if r["spec"]["tag"] == tag]
        hit = [r["first_optimal"]["episode"] for r in runs if r["first_optimal"]]
        miss = sum(r["first_optimal"] is None for r in runs)
        y = i + rng.uniform(-0.15, 0.15, len(hit))
        ax.plot(hit, y, "o", color="C0", markersize=5, alpha=0.8)
        if miss:
            ax.plot(
                [budget] * miss,
                i + rng.uniform(-0.15, 0.15, miss),
                "o",
                mfc="none",
                color="C3",
                markersize=6,
            )
        med = float(np.median(hit + [math.inf] * miss)) if runs else math.inf
        if math.isfinite(med):
            ax.plot([med, med], [i - 0.3, i + 0.3], color="k", linewidth=2)
    ax.set_yticks(range(len(tags)), tags)
    ax.invert_yaxis()
    ax.set_xlim(0, budget * 1.05)
    ax.set_xlabel(
        "episodes until the greedy path is first optimal (black: median; "
        "red circles: not within the budget)"
    )
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)
    return fig


def evaluation_raster_figure(
    results: Sequence[dict[str, Any]],
    path: str | os.PathLike | None = None,
    label: str = "{tag} | {map} seed {seed}",
):
    """Every greedy evaluation of every run as one coloured cell: optimal, reached, failed.

    One row per run (labelled by ``label``, formatted with the spec's fields),
    one column per evaluation; green = optimal, orange = reached the goal on a
    longer path, light grey = did not reach it. Runs stopped early end early.
    """
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    order = {t: i for i, t in enumerate(ABLATION)}
    runs = sorted(
        results,
        key=lambda r: (
            order.get(r["spec"]["tag"], len(order)),
            r["spec"]["tag"],
            r["spec"]["map"],
            r["spec"]["seed"],
        ),
    )
    width = max(len(r["evals"]["episode"]) for r in runs)
    grid = np.full((len(runs), width), np.nan)
    for i, r in enumerate(runs):
        ev = r["evals"]
        grid[i, : len(ev["episode"])] = [
            2 if o else (1 if reached else 0)
            for o, reached in zip(ev["optimal"], ev["reached"], strict=True)
        ]
    every = runs[0]["spec"]["eval_every"]
    fig, ax = plt.subplots(figsize=(9, 0.28 * len(runs) + 1.3))
    cmap = ListedColormap(["0.85", "#f0a030", "#2a9d4a"])
    ax.imshow(
        grid,
        aspect="auto",
        cmap=cmap,
        vmin=0,
        vmax=2,
        interpolation="nearest",
        extent=(0, width * every, len(runs) - 0.5, -0.5),
    )
    ax.set_yticks(range(len(runs)), [label.format(**r["spec"]) for r in runs], fontsize=7)
    ax.set_xlabel(
        "episode (grey: greedy path fails, orange: reaches the goal on a longer path, "
        "green: optimal)",
        fontsize=8,
    )
    fig.tight_layout()
    save_figure(fig, path)
    return fig
