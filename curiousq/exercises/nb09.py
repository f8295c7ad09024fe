"""Notebook 09 (the classical planners): the exercises."""

from __future__ import annotations

from curiousq.envs import GridMap, bfs_steps, random_map
from curiousq.exercises.engine import Exercise
from curiousq.planners import dijkstra


def _dijkstra_length(obstacles, start, goal):
    grid_map = GridMap(obstacles, start=start, goal=goal)
    return dijkstra(grid_map, 8).length


def _bfs_case(rng):
    grid_map = random_map(int(rng.integers(4, 10)), 0.3, seed=rng)
    return {"obstacles": grid_map.obstacles.copy(), "source": grid_map.start}


def _dijkstra_case(rng):
    grid_map = random_map(int(rng.integers(4, 10)), 0.25, seed=rng)
    return {"obstacles": grid_map.obstacles.copy(), "start": grid_map.start, "goal": grid_map.goal}


EXERCISES: list[Exercise] = [
    Exercise("bfs_steps", "09", "obstacles, source", bfs_steps, _bfs_case),
    Exercise("dijkstra_length", "09", "obstacles, start, goal", _dijkstra_length, _dijkstra_case),
]
