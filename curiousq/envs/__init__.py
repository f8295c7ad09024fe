"""The paper's grid world: maps, motion models, the environment and drawing.

``import curiousq.envs`` needs NumPy only: matplotlib is imported inside the
drawing functions and gymnasium inside :func:`gymnasium_env`.
"""

from curiousq.envs.draw import draw_map, save_map_png
from curiousq.envs.generate import random_map
from curiousq.envs.gridmap import Cell, GridMap, path_length
from curiousq.envs.gridworld import CellPath, GridWorld, compass_angle, preset_max_steps
from curiousq.envs.gym_adapter import ENV_ID, gymnasium_env, register_gymnasium
from curiousq.envs.moves import (
    MOVE_NAMES,
    MOVES_4,
    MOVES_8,
    bfs_path,
    bfs_steps,
    can_move,
    move_cost,
    moves,
    neighbours,
    reachable_mask,
)
from curiousq.envs.settings import (
    DEFAULT_REWARDS,
    IMPROVED_REWARDS,
    PAPER_REWARDS,
    Rewards,
    WorldSettings,
)
from curiousq.envs.shipped import list_maps, load_map
from curiousq.envs.spaces import Box, Discrete

__all__ = [
    "DEFAULT_REWARDS",
    "ENV_ID",
    "IMPROVED_REWARDS",
    "MOVES_4",
    "MOVES_8",
    "MOVE_NAMES",
    "PAPER_REWARDS",
    "Box",
    "Cell",
    "CellPath",
    "Discrete",
    "GridMap",
    "GridWorld",
    "Rewards",
    "WorldSettings",
    "bfs_path",
    "bfs_steps",
    "can_move",
    "compass_angle",
    "draw_map",
    "gymnasium_env",
    "list_maps",
    "load_map",
    "move_cost",
    "moves",
    "neighbours",
    "path_length",
    "preset_max_steps",
    "random_map",
    "reachable_mask",
    "register_gymnasium",
    "save_map_png",
]
