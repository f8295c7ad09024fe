"""Draw the course's dependency graph to ``docs/images/course-graph.png``; estimate the times.

Run from the repository root::

    python docs/make_course_figure.py [--out docs/images/course-graph.png]
    python docs/make_course_figure.py --times [EXECUTION.json]
    python docs/make_course_figure.py --update-page [--times EXECUTION.json]

With ``--times [FILE]`` (a JSON file of each notebook's measured execution
seconds in quick mode, as ``.ci/installed_notebooks.py --times`` writes it;
default ``docs/course-times.json``) it prints, instead of drawing, the time
estimates (the notebook's prose and code counted, its exercises counted by
kind, the rates of :data:`RATES` applied to them, see :func:`estimate`) and
the two tables of the course page that hold them (:func:`course_tables`);
``--update-page`` writes those tables into ``docs/course.md`` (run it when an
exercise is added or a notebook changes; tests/test_solutions.py checks the
page holds them).

One box per notebook, coloured by difficulty; an arrow from A to B when B
builds on A (the prerequisites of the course page, ``docs/course.md``, which
lists the same edges). The reinforcement-learning track runs along the top,
the planning track along the bottom, and both meet in notebook 11.
"""

from __future__ import annotations

import argparse
import json
import math
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
from matplotlib.patches import FancyBboxPatch

from curiousq.files import atomic_write

OUT = Path(__file__).parent / "images" / "course-graph.png"
NOTEBOOK_DIR = Path(__file__).resolve().parent.parent / "notebooks"

# notebook -> (short title, difficulty, (column, row)); rows: 0 = top
NOTEBOOKS = {
    "00": ("the grid world", "introductory", (0, 1.5)),
    "01": ("tabular\nQ-learning", "introductory", (1, 1.5)),
    "02": ("Double Q-learning", "intermediate", (2, 0)),
    "03": ("neural networks,\nbackprop", "intermediate", (2, 1)),
    "04": ("exploration", "intermediate", (2, 2)),
    "05": ("prioritized\nreplay", "intermediate", (2, 3)),
    "06": ("DQN to dueling\nDouble DQN", "intermediate", (3, 1)),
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
    ("04", "07"),
    ("06", "07"),
    ("05", "08"),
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
    from curiousq.exercises import EXERCISES

    rows = []
    for path in sorted(NOTEBOOK_DIR.glob("[0-9][0-9]_*.ipynb")):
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


LEVELS = {"introductory": 1, "intermediate": 2, "advanced": 3}
TIMES = Path(__file__).parent / "course-times.json"
"""Each notebook's measured execution seconds in quick mode (``.ci/installed_notebooks.py``)."""


def half_hours(hours: float, up: bool) -> str:
    """``hours`` rounded to the half hour (down for a range's low end, up for its high end)."""
    halves = math.ceil(hours * 2) if up else max(1, math.floor(hours * 2))
    return f"{halves / 2:g}"


def course_tables(times: dict[str, float]) -> tuple[str, str]:
    """The course page's two tables (Markdown): the notebooks at a glance, the execution times.

    The page must contain both as printed (tests/test_solutions.py checks it).
    """
    files = {p.name[:2]: p.name for p in NOTEBOOK_DIR.glob("[0-9][0-9]_*.ipynb")}
    builds_on: dict[str, list[str]] = {n: [] for n in NOTEBOOKS}
    for before, after in EDGES:
        builds_on[after].append(before)
    glance = [
        "| notebook | difficulty | builds on | time (h) | exercises: write / build / bug |",
        "|---|---|---|---|---|",
    ]
    for r in estimate(times):
        n = r["notebook"]
        title, level, _ = NOTEBOOKS[n]
        lo, hi = r["hours"]
        shown = " ".join(title.split()).replace("*", "\\*")  # A* is not emphasis
        link = f"[{n} {shown}](notebooks/{files[n]})"
        glance.append(
            f"| {link} | {LEVELS[level]} {level} | {', '.join(builds_on[n]) or '—'} | "
            f"{half_hours(lo, False)}–{half_hours(hi, True)} | "
            f"{r['write']} / {r['build']} / {r['bug']} |"
        )
    runs = ["| notebook | exercises (s) | solution (s) |", "|---|---|---|"]
    for n in sorted(files):
        name = files[n]
        runs.append(
            f"| {name.removesuffix('.ipynb')} | {times[name]:.0f} | "
            f"{times['solutions/' + name]:.0f} |"
        )
    return "\n".join(glance), "\n".join(runs)


COURSE_PAGE = Path(__file__).parent / "course.md"


def update_page(times: dict[str, float], page: Path = COURSE_PAGE) -> None:
    """Replace the course page's two tables by the ones :func:`course_tables` computes."""
    from curiousq.files import atomic_write

    text = page.read_text(encoding="utf-8")
    for table in course_tables(times):
        header = table.split("\n", 1)[0]
        start = text.index(header)
        end = text.find("\n\n", start)
        text = text[:start] + table + (text[end:] if end != -1 else "\n")
    with atomic_write(page, "w", encoding="utf-8") as out:
        out.write(text)
    print(f"-> {page}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument(
        "--times",
        type=Path,
        nargs="?",
        const=TIMES,
        help="print the course page's tables instead of drawing (default file: %(const)s)",
    )
    parser.add_argument(
        "--update-page",
        action="store_true",
        help="write the tables into docs/course.md (with --times' file, default the stored one)",
    )
    args = parser.parse_args()
    if args.update_page:
        update_page(json.loads((args.times or TIMES).read_text()))
        return
    if args.times is None:
        draw(args.out)
        return
    rows = estimate(json.loads(args.times.read_text()))
    print("nb  words  code  write build bug pred open  run(min)  hours")
    for r in rows:
        lo, hi = r["hours"]
        print(
            f"{r['notebook']}  {r['prose']:5d} {r['code']:5d}  {r['write']:4d} {r['build']:5d} "
            f"{r['bug']:3d} {r['prediction']:4d} {r['open']:4d}  {r['run_min']:7.1f}  "
            f"{lo:.1f}-{hi:.1f}"
        )
    for table in course_tables(json.loads(args.times.read_text())):
        print("\n" + table)


if __name__ == "__main__":
    main()
