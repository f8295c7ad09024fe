"""A tiny budget for the tests of ``curiousq reproduce`` (seconds, not minutes)."""

from curiousq.experiments.reproduce import Budget

TINY = Budget(
    name="tiny",
    seeds=1,
    improved={"episodes": 4, "eval_every": 2},
    paper={"episodes": 4, "eval_every": 2},
    double_q={"episodes": 6, "eval_every": 3},
    metaheuristic={"waypoints": 2, "pop_size": 6, "iterations": 3},
    seeded_metaheuristic={"waypoints": 4, "pop_size": 4, "iterations": 2},
    moving_train={"episodes": 3, "eval_every": 3},
    moving_eval={"eval_episodes": 2, "eval_seed0": 0},
    agent_maps=("20x20-1", "25x25-1"),
    moving_maps=("25x25-moving-1",),
    note="tiny (tests)",
)
