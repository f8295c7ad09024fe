"""Benchmark: curiousq's A* against networkx's ``astar_path`` on the same grid graph.

Maps: 100x100 and 200x200, 25 % obstacles, start in the north-west corner,
goal in the south-east corner, drawn with ``curiousq.envs.random_map`` (seeds
0, 1, 2, ... so the goal is reachable). Both motion models: 4-connected
(Manhattan heuristic) and 8-connected with the corner rule (octile heuristic).

networkx (optional; not a dependency of curiousq) gets the equivalent graph:
one node per free cell ``(row, col)``, one weighted edge per legal move (from
``curiousq.envs.neighbours``), and the same heuristic as a Python function. Its
graph is built once per map and timed separately; curiousq's time includes all
its own preparation (the legal-move table, the heuristic array), so it is the
cost of one call of ``astar(grid_map, connectivity)``. Before timing, every
map's two path lengths are checked to be equal.

Run::

    python benchmarks/bench_planners.py           # 5 maps per size, 5 repeats
    python benchmarks/bench_planners.py --quick   # 2 maps, 3 repeats

Printed: medians in milliseconds (over repeats, curiousq and networkx timed in
turns so that both see the same machine load; then the median over maps), and
the ratios networkx / curiousq for the search alone and for graph build +
search (> 1 means curiousq is faster). curiousq's A* is the plain textbook
loop (a heap of tuples, like networkx's), so expect about 1x for the search
alone with 8-connectivity, 2-4x with 4, and several times faster including
the graph build (numbers in docs/guide/planners.md, "Benchmark").

To compare two versions of curiousq, run this script from each tree in turns,
e.g. ``PYTHONPATH=/path/to/other/tree python benchmarks/bench_planners.py``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

from curiousq.envs import GridMap, neighbours, random_map
from curiousq.planners import astar


def heuristic(connectivity: int):
    if connectivity == 4:
        return lambda a, b: abs(a[0] - b[0]) + abs(a[1] - b[1])
    k = math.sqrt(2.0) - 1.0

    def octile(a, b):
        dr, dc = abs(a[0] - b[0]), abs(a[1] - b[1])
        return max(dr, dc) + k * min(dr, dc)

    return octile


def build_graph(nx, m: GridMap, connectivity: int):
    graph = nx.Graph()
    for cell in m.free_cells():
        for nxt, cost in neighbours(m.obstacles, cell, connectivity):
            graph.add_edge(cell, nxt, weight=cost)
    return graph


def interleaved(fns, repeats: int) -> list[float]:
    """Median wall time in seconds of each function, timed in turns (same machine load)."""
    times: list[list[float]] = [[] for _ in fns]
    for _ in range(repeats):
        for fn, bucket in zip(fns, times, strict=True):
            t = time.perf_counter()
            fn()
            bucket.append(time.perf_counter() - t)
    return [statistics.median(bucket) for bucket in times]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2 maps per size, 3 repeats")
    args = parser.parse_args()
    n_maps, repeats = (2, 3) if args.quick else (5, 5)
    try:
        import networkx as nx
    except ImportError:
        nx = None
        print("networkx is not installed: timing curiousq alone")

    print(
        f"{'size':>8} {'conn':>4} {'expanded':>9} {'curiousq ms':>12} {'nx search ms':>13} "
        f"{'nx build ms':>12} {'search x':>9} {'build+search x':>15}"
    )
    for size in (100, 200):
        for connectivity in (4, 8):
            ours, theirs, builds, expanded = [], [], [], []
            for seed in range(n_maps):
                m = random_map(size, 0.25, seed=seed, connectivity=connectivity)
                result = astar(m, connectivity)
                expanded.append(result.expanded)

                def ours_fn(m=m, c=connectivity):
                    return astar(m, c)

                if nx is None:
                    ours.append(interleaved([ours_fn], repeats)[0])
                    continue
                t = time.perf_counter()
                graph = build_graph(nx, m, connectivity)
                builds.append(time.perf_counter() - t)
                h = heuristic(connectivity)

                def search(graph=graph, m=m, h=h):
                    return nx.astar_path(graph, m.start, m.goal, heuristic=h, weight="weight")

                length = nx.path_weight(graph, search(), "weight")
                if not math.isclose(length, result.length, rel_tol=1e-12):
                    raise AssertionError(
                        f"lengths differ: networkx {length}, curiousq {result.length}"
                    )
                mine, theirs_t = interleaved([ours_fn, search], repeats)
                ours.append(mine)
                theirs.append(theirs_t)
            ms = statistics.median(ours) * 1e3
            n_exp = statistics.median(expanded)
            line = f"{size:>4}x{size:<3} {connectivity:>4} {n_exp:>9.0f} {ms:>12.1f}"
            if nx is not None:
                s, b = statistics.median(theirs) * 1e3, statistics.median(builds) * 1e3
                line += f" {s:>13.1f} {b:>12.1f} {s / ms:>9.1f} {(s + b) / ms:>15.1f}"
            print(line, flush=True)


if __name__ == "__main__":
    main()
