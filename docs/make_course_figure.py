"""Draw the course's dependency graph to ``docs/images/course-graph.png``; estimate the times.

Run from the repository root::

    python docs/make_course_figure.py [--out docs/images/course-graph.png]
    python docs/make_course_figure.py --times EXECUTION.json

With ``--times`` (a JSON file of each notebook's measured execution seconds in
quick mode, as ``.ci/installed_notebooks.py --times`` writes it) it prints,
instead of drawing, the table of the course page's time estimates: the
notebook's prose and code counted, its exercises counted by kind, and the
rates of :data:`RATES` applied to them (see :func:`estimate`).

One box per notebook, coloured by difficulty; an arrow from A to B when B
builds on A (the prerequisites of the course page, ``docs/course.md``, which
lists the same edges). The reinforcement-learning track runs along the top,
the planning track along the bottom, and both meet in notebook 11.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
from matplotlib.patches import FancyBboxPatch

from curiousq.files import atomic_write

OUT = Path(__file__).parent / "images" / "course-graph.png"

# notebook -> (short title, difficulty, (column, row)); rows: 0 = top
NOTEBOOKS = {
    "00": ("the grid world", "introductory", (0, 1.5)),
    "01": ("tabular\nQ-learning", "introductory", (1, 1.5)),
    "02": ("Double Q-learning", "intermediate", (2, 0)),
    "03": ("neural networks,\nbackprop", "intermediate", (2, 1)),
    "04": ("exploration", "intermediate", (2, 2)),
    "05": ("prioritized\nreplay", "intermediate", (2, 3)),
    "06": ("DQN to dueling\nDouble DQN", "advanced", (3, 1)),
    "07": ("curiosity (ICM)", "advanced", (4, 1.5)),
    "08": ("the improved\nagent", "advanced", (5, 1.5)),
    "09": ("A*, Dijkstra,\nany-angle", "intermediate", (1, 4.2)),
    "10": ("PSO, SSA, DBO", "intermediate", (3, 4.2)),
    "11": ("reproducing\nthe paper", "intermediate", (6, 3)),
}

# (before, after): "after" builds on "before"
EDGES = [
    ("00", "01"),
    ("01", "02"),
    ("01", "03"),
    ("01", "04"),
    ("01", "05"),
    ("02", "06"),
    ("03", "06"),
    ("05", "06"),
    ("04", "07"),
    ("06", "07"),
    ("07", "08"),
    ("00", "09"),
    ("09", "10"),
    ("08", "11"),
    ("09", "11"),
    ("10", "11"),
]

COLOURS = {"introductory": "#d9f0d3", "intermediate": "#fee8c8", "advanced": "#f4cccc"}
BOX_W, BOX_H = 1.12, 0.66
SPACING = 1.5  # between columns


def centre(number: str) -> tuple[float, float]:
    col, row = NOTEBOOKS[number][2]
    return col * SPACING, -row


def edge_point(x: float, y: float, dx: float, dy: float) -> tuple[float, float]:
    """Where the ray from a box's centre (x, y) along (dx, dy) leaves the box (plus a gap)."""
    half_w, half_h = BOX_W / 2 + 0.05, BOX_H / 2 + 0.05
    t = min(half_w / abs(dx) if dx else float("inf"), half_h / abs(dy) if dy else float("inf"))
    return x + t * dx, y + t * dy


def draw(out: Path) -> None:
    fig, ax = plt.subplots(figsize=(12, 6.4))
    for number, (title, level, _) in NOTEBOOKS.items():
        x, y = centre(number)
        ax.add_patch(
            FancyBboxPatch(
                (x - BOX_W / 2, y - BOX_H / 2),
                BOX_W,
                BOX_H,
                boxstyle="round,pad=0.02,rounding_size=0.08",
                facecolor=COLOURS[level],
                edgecolor="0.3",
                lw=1.2,
                zorder=2,
            )
        )
        ax.text(x, y + 0.14, number, ha="center", va="center", fontsize=12, weight="bold")
        ax.text(x, y - 0.11, title, ha="center", va="center", fontsize=8.5, linespacing=1.0)
    for before, after in EDGES:
        (x0, y0), (x1, y1) = centre(before), centre(after)
        dx, dy = x1 - x0, y1 - y0
        ax.annotate(
            "",
            xy=edge_point(x1, y1, -dx, -dy),
            xytext=edge_point(x0, y0, dx, dy),
            arrowprops={
                "arrowstyle": "-|>",
                "color": "0.35",
                "lw": 1.1,
                "shrinkA": 0,
                "shrinkB": 0,
            },
            zorder=1,
        )
    for level, colour in COLOURS.items():
        ax.scatter([], [], marker="s", s=120, color=colour, edgecolor="0.3", label=level)
    ax.legend(loc="lower right", frameon=False, title="difficulty", fontsize=9)
    ax.text(-0.6, 0.5, "reinforcement learning", fontsize=10, color="0.4", style="italic")
    ax.text(-0.6, -3.7, "path planning", fontsize=10, color="0.4", style="italic")
    ax.set_xlim(-0.7, 6 * SPACING + 0.7)
    ax.set_ylim(-4.7, 0.8)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title("The course: which notebook builds on which (an arrow A → B: do A first)")
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(out) as f:
        fig.savefig(f, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    print(f"-> {out}")


# minutes, (low, high): a student reading carefully and doing every exercise
RATES = {
    "prose": (1 / 150, 1 / 100),  # per word of the markdown cells (technical text with maths)
    "code": (1 / 8, 1 / 4),  # per line of the code cells, read and run
    "write": (10, 20),  # per "write it" exercise
    "build": (30, 60),  # per "build it" exercise
    "bug": (20, 40),  # per "find the bug" exercise
    "prediction": (5, 10),  # per predict-then-run exercise
    "open": (15, 30),  # per open question (a paragraph, with an experiment where asked)
}


def estimate(times: dict[str, float]) -> list[dict]:
    """Each notebook's counts and its time range in hours: RATES applied to the counts.

    The execution time (``times``, seconds in quick mode) is added once: it is
    the waiting while the cells run.
    """
    import json
    import re

    from curiousq.exercises import EXERCISES

    rows = []
    for path in sorted((Path(__file__).parent.parent / "notebooks").glob("[0-9][0-9]_*.ipynb")):
        number = path.name[:2]
        cells = json.loads(path.read_text())["cells"]
        prose, code = (
            "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == kind)
            for kind in ("markdown", "code")
        )
        counts = {
            "prose": len(prose.split()),
            "code": sum(1 for line in code.splitlines() if line.strip()),
            "write": 0,
            "build": 0,
            "bug": 0,
            "prediction": code.count("reveal(my_prediction") or code.count("my_prediction = None"),
            "open": len(re.findall(r"Open question", prose)),
        }
        for ex in EXERCISES.values():
            if ex.notebook == number:
                counts[ex.kind] += 1
        low = sum(RATES[k][0] * n for k, n in counts.items())
        high = sum(RATES[k][1] * n for k, n in counts.items())
        run = times.get(path.name, 0.0) / 60
        rows.append(
            {
                "notebook": number,
                **counts,
                "run_min": run,
                "hours": ((low + run) / 60, (high + run) / 60),
            }
        )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument("--times", type=Path, help="print the time estimates instead of drawing")
    args = parser.parse_args()
    if args.times is None:
        draw(args.out)
        return
    import json

    rows = estimate(json.loads(args.times.read_text()))
    print("nb  words  code  write build bug pred open  run(min)  hours")
    for r in rows:
        lo, hi = r["hours"]
        print(
            f"{r['notebook']}  {r['prose']:5d} {r['code']:5d}  {r['write']:4d} {r['build']:5d} "
            f"{r['bug']:3d} {r['prediction']:4d} {r['open']:4d}  {r['run_min']:7.1f}  "
            f"{lo:.1f}-{hi:.1f}"
        )


if __name__ == "__main__":
    main()
