"""The figures of ``curiousq reproduce``, drawn from its records only.

Each function takes the records (dicts of
:func:`~curiousq.experiments.units.run_unit`) and a PNG path, draws with
matplotlib (imported inside), saves atomically and returns the Figure.

- :func:`paths_figure` (Figs 6-8): the four maps of one size with every method's path.
- :func:`convergence_figure` (Figs 10-13): the agents' steps and return per
  episode, the metaheuristics' best cost per iteration.
- :func:`length_bars_figure` (Fig. 14): mean length per map size and method.
- :func:`cumulative_reward_figure` (Fig. 15): cumulative reward over training.
- :func:`moving_figure` (Figs 16-17): executed paths with the moving obstacle, and training curves.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from curiousq.envs import draw_map, load_map
from curiousq.experiments.figures import save_figure
from curiousq.experiments.units import METHODS

PATH_METHODS = ("any-angle", "astar-4", "improved", "pso-astar", "ssa", "dbo", "pso")
PATH_STYLES = {
    "any-angle": {"color": "black", "linewidth": 1.0, "linestyle": "--"},
    "astar-4": {"color": "0.55", "linewidth": 1.2},
    "improved": {"color": "tab:blue", "linewidth": 2.2},
    "pso-astar": {"color": "tab:purple", "linewidth": 1.5},
    "ssa": {"color": "tab:orange", "linewidth": 1.3},
    "dbo": {"color": "tab:green", "linewidth": 1.3},
    "pso": {"color": "tab:red", "linewidth": 1.3},
}
COLOURS = {
    "any-angle": "black",
    "astar-4": "0.55",
    "astar-8": "0.75",
    "improved": "tab:blue",
    "paper": "tab:purple",
    "double_q": "tab:brown",
    "ssa": "tab:orange",
    "dbo": "tab:green",
    "pso": "tab:red",
    "ssa-astar": "tab:orange",
    "dbo-astar": "tab:green",
    "pso-astar": "tab:red",
}


def _pick(records: Sequence[dict[str, Any]], **where: Any) -> list[dict[str, Any]]:
    return [r for r in records if all(r.get(k) == v for k, v in where.items())]


def _smooth(values: Sequence[float], window: int) -> np.ndarray:
    """Running mean over ``window`` episodes (shorter at the start)."""
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return x
    c = np.cumsum(np.insert(x, 0, 0.0))
    n = np.minimum(np.arange(1, x.size + 1), window)
    return (c[1:] - c[np.arange(1, x.size + 1) - n]) / n


def _label(record: dict[str, Any]) -> str:
    label = METHODS[record["method"]].label
    if record["length"] is None:
        return f"{label}: collides" if not record["collision_free"] else f"{label}: fails"
    return f"{label}: {record['length']:.2f}"


def paths_figure(
    records: Sequence[dict[str, Any]], size: int, path: str | os.PathLike | None = None
) -> Any:
    """Figs 6-8: the four maps of ``size``, the seed-0 path of each method of :data:`PATH_METHODS`.

    A colliding metaheuristic path is drawn dotted; its label says so.
    """
    import matplotlib.pyplot as plt

    names = [f"{size}x{size}-{i}" for i in (1, 2, 3, 4)]
    fig, axes = plt.subplots(2, 2, figsize=(13, 14.5), squeeze=False, layout="constrained")
    for ax, name in zip(axes.ravel(), names, strict=True):
        grid = load_map(name)
        paths, styles = {}, {}
        for method in PATH_METHODS:
            found = _pick(records, kind="static", map=name, method=method, seed=0)
            if not found or not found[0]["path"]:
                continue
            r = found[0]
            label = _label(r)
            cells = METHODS[method].motion != "any-angle"
            points = [tuple(int(v) for v in p) if cells else tuple(p) for p in r["path"]]
            paths[label] = points
            style = dict(PATH_STYLES[method])
            if r["length"] is None:
                style.update(linestyle=":", alpha=0.8)
            styles[label] = style
        draw_map(grid, paths=paths, ax=ax, title=name, styles=styles, legend=True)
    fig.suptitle(f"Paths on the {size}x{size} maps (seed 0; lengths in m, 1 cell = 1 m)")
    save_figure(fig, path)
    return fig


def convergence_figure(
    records: Sequence[dict[str, Any]], size: int, path: str | os.PathLike | None = None
) -> Any:
    """Figs 10-13 on the maps of ``size``: one row per map.

    Columns: the agents' steps per training episode (running mean over 50),
    their return per episode (running mean), and each metaheuristic's best
    cost per iteration (seed 0; log scale).
    """
    import matplotlib.pyplot as plt

    names = [f"{size}x{size}-{i}" for i in (1, 2, 3, 4)]
    fig, axes = plt.subplots(4, 3, figsize=(17, 15), squeeze=False, layout="constrained")
    for row, name in enumerate(names):
        ax_steps, ax_return, ax_cost = axes[row]
        for method in ("improved", "paper", "double_q"):
            for r in _pick(records, kind="static", map=name, method=method, seed=0):
                curve = r["curve"]
                episodes = np.arange(1, len(curve["steps"]) + 1)
                label = METHODS[method].label
                ax_steps.plot(
                    episodes, _smooth(curve["steps"], 50), color=COLOURS[method], label=label
                )
                ax_return.plot(
                    episodes, _smooth(curve["return"], 50), color=COLOURS[method], label=label
                )
        for method in ("ssa", "dbo", "pso", "ssa-astar", "dbo-astar", "pso-astar"):
            for r in _pick(records, kind="static", map=name, method=method, seed=0):
                cost = np.asarray(r["curve"]["best_cost"], dtype=float)
                ax_cost.plot(
                    np.arange(1, cost.size + 1),
                    cost,
                    color=COLOURS[method],
                    linestyle="--" if "-" in method else "-",
                    label=METHODS[method].label,
                )
        ax_steps.set(
            title=f"{name}: steps per episode", xlabel="episode", ylabel="steps (mean of 50)"
        )
        ax_return.set(
            title=f"{name}: return per episode", xlabel="episode", ylabel="return (mean of 50)"
        )
        ax_return.set_yscale("symlog", linthresh=1.0)  # the paper agent's -20 beside returns near 0
        ax_cost.set(title=f"{name}: best cost", xlabel="iteration", ylabel="length + penalties")
        if ax_cost.lines:
            ax_cost.set_yscale("log")
        for ax in (ax_steps, ax_return, ax_cost):
            if ax.lines:
                ax.legend(fontsize=8)
            ax.grid(alpha=0.3)
    fig.suptitle(f"Convergence on the {size}x{size} maps (seed 0)")
    save_figure(fig, path)
    return fig


def length_bars_figure(
    table: dict[str, dict[int, tuple[float, float] | None]],
    paper: dict[str, dict[int, float]],
    path: str | os.PathLike | None = None,
) -> Any:
    """Fig. 14: bars of the mean length per map size for each method.

    ``table[method][size]`` is (mean, std over seeds) of the per-seed mean
    over that size's maps, or None when some run has no valid path;
    ``paper[method][size]`` the paper's mean (drawn as a black cross).
    """
    import matplotlib.pyplot as plt

    methods = list(table)
    sizes = sorted({s for per in table.values() for s in per})
    width = 0.8 / max(len(methods), 1)
    fig, ax = plt.subplots(figsize=(13, 5.5))
    for i, method in enumerate(methods):
        xs = np.arange(len(sizes)) + (i - (len(methods) - 1) / 2) * width
        means = [table[method].get(s) for s in sizes]
        heights = [m[0] if m else 0.0 for m in means]
        errors = [m[1] if m else 0.0 for m in means]
        seeded = "-astar" in method
        ax.bar(
            xs,
            heights,
            width,
            yerr=errors,
            capsize=3,
            label=METHODS[method].label,
            color=COLOURS.get(method),
            hatch="//" if seeded else None,
            edgecolor="white" if seeded else None,
        )
        for x, m, s in zip(xs, means, sizes, strict=True):
            if m is None:
                note = "no valid path" if s in table[method] else "not run"
                ax.text(x, 1, note, ha="center", va="bottom", rotation=90, fontsize=8)
            if method in paper and s in paper[method]:
                ax.plot(x, paper[method][s], "kx", markersize=8)
    ax.plot([], [], "kx", label="paper (Table 2 means)")
    ax.set_xticks(np.arange(len(sizes)), [f"{s}x{s}" for s in sizes])
    ax.set_ylabel("mean path length (m)")
    ax.set_title("Mean path length per map size (error bars: std over seeds)")
    ax.legend(fontsize=8, ncol=3)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)
    return fig


def cumulative_reward_figure(
    records: Sequence[dict[str, Any]], path: str | os.PathLike | None = None
) -> Any:
    """Fig. 15: cumulative extrinsic reward over the training episodes, one panel per size.

    Two scales side by side for the improved agent: its own rewards, and the
    same episodes re-scored with the paper's (+500 per goal, -50 per collision).
    """
    import matplotlib.pyplot as plt

    sizes = sorted({int(r["map"].split("x")[0]) for r in records})
    fig, axes = plt.subplots(
        2, max(len(sizes), 1), figsize=(6 * max(len(sizes), 1), 8), squeeze=False
    )
    for col, size in enumerate(sizes):
        top, bottom = axes[0, col], axes[1, col]
        for r in records:
            if not r["map"].startswith(f"{size}x{size}") or r["seed"] != 0:
                continue
            curve = r["curve"]
            ep = np.arange(1, len(curve["extrinsic"]) + 1)
            index = int(r["map"].rsplit("-", 1)[1]) - 1  # one colour per map, one line per method
            style = {
                "color": f"C{index}",
                "linestyle": "-" if r["method"] == "improved" else "--",
                "alpha": 0.85,
            }
            own = np.cumsum(curve["extrinsic"])
            paper_scale = np.cumsum(
                500.0 * np.asarray(curve["success"], float)
                - 50.0 * np.asarray(curve["collisions"], float)
            )
            tag = f"{METHODS[r['method']].label}, {r['map']}"
            top.plot(ep, own, label=tag, **style)
            bottom.plot(ep, paper_scale, label=tag, **style)
        top.set(
            title=f"{size}x{size}: cumulative reward, each preset's own rewards", xlabel="episode"
        )
        bottom.set(title=f"{size}x{size}: re-scored +500 goal / -50 collision", xlabel="episode")
        for ax in (top, bottom):
            ax.grid(alpha=0.3)
            if ax.lines:
                ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path)
    return fig


def moving_figure(records: Sequence[dict[str, Any]], path: str | os.PathLike | None = None) -> Any:
    """Figs 16-17: per moving map, the paths of one evaluation episode, and the training curve."""
    import matplotlib.pyplot as plt

    names = sorted({r["map"] for r in records})
    fig, axes = plt.subplots(
        2, max(len(names), 1), figsize=(6 * max(len(names), 1), 11), squeeze=False
    )
    for col, name in enumerate(names):
        grid = load_map(name)
        paths, styles = {}, {}
        for r in _pick(records, kind="moving", map=name, seed=0):
            label = f"{METHODS[r['method']].label} (episode seed {r['path_seed']})"
            paths[label] = [tuple(int(v) for v in c) for c in r["path"]]
            styles[label] = PATH_STYLES.get(r["method"], {"color": "0.4", "linewidth": 1.5})
        draw_map(grid, paths=paths, ax=axes[0, col], title=f"{name}: executed paths", styles=styles)
        ax = axes[1, col]
        for r in _pick(records, kind="moving", map=name, method="improved", seed=0):
            curve = r["curve"]
            ep = np.arange(1, len(curve["steps"]) + 1)
            ax.plot(ep, _smooth(curve["success"], 25), label="training episodes reaching the goal")
            ev = r["evals"]
            ax.plot(
                ev["episode"],
                np.asarray(ev["optimal"], float),
                "o",
                ms=3,
                label="greedy evaluation optimal (static map)",
            )
        ax.set(
            title=f"{name}: convergence of the improved agent",
            xlabel="episode",
            ylabel="share (running mean of 25)",
            ylim=(-0.05, 1.05),
        )
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)
    return fig
