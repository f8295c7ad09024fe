"""Path planners: exact grid searches, the exact any-angle optimum, metaheuristics.

Every planner's path is measured under a named motion model (4-connected,
8-connected without corner cutting, any-angle polyline) and can be divided by
the exact optimum for that model; :func:`any_angle_shortest` is the lower
bound for all of them.

- Grid searches (:mod:`~curiousq.planners.grid_search`): :func:`astar`,
  :func:`dijkstra`, :func:`bfs`, and their parts :func:`check_endpoints`,
  :func:`grid_neighbours`, :func:`heuristic_distance`, :func:`reconstruct_path`.
- Continuous geometry (:mod:`~curiousq.planners.geometry`): the exact
  :func:`line_of_sight` test and :func:`blocked_length`.
- Any-angle: :func:`any_angle_shortest` (exact), :func:`smooth`,
  :func:`theta_star`.
- Moving obstacles: :func:`replan_astar`, :func:`replan_in_world`.
- Population minimisers with one signature: :func:`pso`, :func:`ssa`,
  :func:`dbo`; path planning with them: :func:`plan_path`.
"""

from curiousq.planners.any_angle import any_angle_shortest, convex_corners
from curiousq.planners.dbo import dbo
from curiousq.planners.geometry import (
    blocked_length,
    examine_segments,
    line_of_sight,
    line_of_sight_many,
    polyline_blocked_length,
)
from curiousq.planners.grid_search import (
    SearchResult,
    astar,
    bfs,
    check_endpoints,
    dijkstra,
    grid_neighbours,
    heuristic_distance,
    legal_moves,
    reconstruct_path,
)
from curiousq.planners.minimize import OptimResult
from curiousq.planners.pso import pso
from curiousq.planners.replanning import ReplanResult, replan_astar, replan_in_world
from curiousq.planners.smoothing import smooth
from curiousq.planners.ssa import ssa
from curiousq.planners.theta_star import theta_star
from curiousq.planners.waypoints import PathPlanResult, path_cost, plan_path

__all__ = [
    "OptimResult",
    "PathPlanResult",
    "ReplanResult",
    "SearchResult",
    "any_angle_shortest",
    "astar",
    "bfs",
    "blocked_length",
    "check_endpoints",
    "convex_corners",
    "dbo",
    "dijkstra",
    "examine_segments",
    "grid_neighbours",
    "heuristic_distance",
    "legal_moves",
    "line_of_sight",
    "line_of_sight_many",
    "path_cost",
    "plan_path",
    "polyline_blocked_length",
    "pso",
    "reconstruct_path",
    "replan_astar",
    "replan_in_world",
    "smooth",
    "ssa",
    "theta_star",
]
