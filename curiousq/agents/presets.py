r"""Named presets: an agent configuration *and* the environment it is meant for.

A preset fixes both halves of an experiment, because what makes the paper's
agent learn is partly the agent (discount) and partly the environment (what
the robot senses, the reward scale, where episodes start, what a collision
does). Build them with

>>> from curiousq.agents import make_agent, make_env
>>> env = make_env("improved", "20x20-1")
>>> agent = make_agent("improved", env, seed=0)

and override any field: ``make_env("improved", "20x20-1", random_start=0.0)``,
``make_agent("improved", env, icm=False)``.

The presets
-----------
``paper``
    The paper's agent exactly as Table 1 gives it, in the paper's
    environment: observation ``(x, y, angle to the goal)``, rewards +500 for
    the goal and -50 for a collision, gamma 0.9, every episode from the
    map's start, and a collision ends the episode (the paper does not say;
    our reading, and the prototype's). All components on: Double DQN,
    dueling head (max, eq. 11), prioritized replay, ICM on the raw state.
    It does not learn the 20x20-30x30 maps: see ``docs/guide/learning-results.md``.
``improved``
    The paper's agent with the smallest set of named changes that make it
    learn (:data:`IMPROVEMENTS`; each is one config or environment field
    and can be turned back to the paper's value).
``dqn``, ``double_dqn``, ``dueling_double_dqn``
    The ``improved`` agent and environment with components taken away:
    plain DQN (max target, MLP head, uniform replay, no intrinsic reward);
    + Double DQN target; + dueling head. With ``prioritized=True``,
    ``icm=True`` or ``count_bonus="sqrt"`` on top they make the ablation of
    :mod:`curiousq.experiments.learning`.
``double_q``
    Tabular Double Q-learning (eq. 2, :class:`curiousq.tabular.DoubleQLearning`)
    on the cell index, with the ``improved`` rewards and starts, behind the
    same :func:`~curiousq.agents.train` interface (``lr`` is its step size alpha).

Episode length
--------------
The paper does not give its ``max_steps_per_episode``. Every preset truncates
an episode after ``4 (rows + cols)`` steps (160 on 20x20, 240 on 30x30): about
four times a shortest path, long enough to detour, short enough that random
early episodes do not dominate the step budget. Truncation bootstraps.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from curiousq.agents.agent import Agent
from curiousq.agents.config import AgentConfig
from curiousq.agents.tabular import double_q_agent
from curiousq.envs import (
    IMPROVED_REWARDS,
    PAPER_REWARDS,
    GridMap,
    GridWorld,
    load_map,
    preset_max_steps,
)
from curiousq.tabular import DoubleQLearning


@dataclass(frozen=True)
class Improvement:
    """One named change from the paper's setting: where it lives, the paper's value, ours, why."""

    name: str
    where: str  # "env" or "agent"
    field: str
    paper: Any
    ours: Any
    why: str


IMPROVEMENTS: tuple[Improvement, ...] = (
    Improvement(
        "blocked flags",
        "env",
        "sensing",
        None,
        "flags",
        "Four 'this move is blocked' entries appended to (x, y, angle): from three "
        "coordinates alone a 64-32 network cannot tell which neighbour is an obstacle.",
    ),
    Improvement(
        "rewards scaled to about 1",
        "env",
        "rewards",
        PAPER_REWARDS,
        IMPROVED_REWARDS,
        "+1 / -0.1 and a step cost of 0.01: Q-values of order 1 suit Adam at lr 1e-4 "
        "and the small network, and the step cost makes shorter paths pay.",
    ),
    Improvement(
        "gamma 0.99",
        "agent",
        "gamma",
        0.9,
        0.99,
        "With gamma 0.9 over 40-60 steps the goal's value has decayed to 1e-3 - 1e-2 of "
        "itself and the gap between the best and the next-best move is below what the "
        "network fits; 0.99 keeps it visible.",
    ),
    Improvement(
        "random starts",
        "env",
        "random_start",
        0.0,
        0.5,
        "Half of the episodes start on a random cell from which the goal is reachable: "
        "from the fixed corner start, exploration never reaches the far corner.",
    ),
    Improvement(
        "collisions leave the robot in place",
        "env",
        "collision",
        "end",
        "stay",
        "A collision costs -0.1 and the episode goes on, so an early bump does not end "
        "the exploration of an episode.",
    ),
    Improvement(
        "wider network",
        "agent",
        "hidden",
        (64, 32),
        (128, 64),
        "On 30x30 maps the value of the best move exceeds the next-best by about 2 % of "
        "the range of the values; a 64-32 network fits the value field of a dense map too "
        "coarsely to keep the greedy path exactly shortest, a 128-64 one does.",
    ),
    Improvement(
        "larger memory",
        "agent",
        "memory",
        2000,
        20_000,
        "2,000 transitions are the last ~30 episodes: once exploration drops to 5 %, the "
        "memory holds little but the greedy route, the rest of the map is forgotten and "
        "the greedy path breaks; 20,000 keep the map covered.",
    ),
)
"""The changes that turn ``paper`` into ``improved``, in the order they are documented."""


@dataclass(frozen=True)
class Preset:
    """A named agent configuration with the environment settings it is meant for.

    Attributes
    ----------
    name, description : str
    config : dict
        Fields of :class:`AgentConfig` that differ from its (Table 1) defaults.
    env : dict
        Keyword arguments of :class:`curiousq.envs.GridWorld`.
    tabular : bool
        Built as a :class:`~curiousq.tabular.DoubleQLearning` (:func:`double_q_agent`)
        instead of an :class:`Agent`.
    """

    name: str
    description: str
    config: dict[str, Any] = field(default_factory=dict)
    env: dict[str, Any] = field(default_factory=dict)
    tabular: bool = False

    def agent_config(self, seed: int | None = 0, **overrides: Any) -> AgentConfig:
        """The :class:`AgentConfig` of this preset, with ``seed`` and any field overridden."""
        return AgentConfig(**{**self.config, "seed": seed}).replace(**overrides)


PAPER_ENV: dict[str, Any] = {
    "observation": "paper",
    "angle": "goal",
    "sensing": None,
    "rewards": PAPER_REWARDS,
    "collision": "end",
    "random_start": 0.0,
}

IMPROVED_ENV: dict[str, Any] = {
    **PAPER_ENV,
    **{imp.field: imp.ours for imp in IMPROVEMENTS if imp.where == "env"},
}

IMPROVED_CONFIG: dict[str, Any] = {
    imp.field: imp.ours for imp in IMPROVEMENTS if imp.where == "agent"
}

_NO_INTRINSIC = {"icm": False, "count_bonus": None}

PRESETS: dict[str, Preset] = {
    p.name: p
    for p in (
        Preset(
            "paper",
            "The paper's agent as Table 1 gives it, in the paper's environment.",
            config={},
            env=PAPER_ENV,
        ),
        Preset(
            "improved",
            "The paper's agent with the named changes of IMPROVEMENTS.",
            config=IMPROVED_CONFIG,
            env=IMPROVED_ENV,
        ),
        Preset(
            "dqn",
            "DQN: max target, MLP head, uniform replay, no intrinsic reward (improved setting).",
            config={
                **IMPROVED_CONFIG,
                **_NO_INTRINSIC,
                "double": False,
                "dueling": None,
                "prioritized": False,
            },
            env=IMPROVED_ENV,
        ),
        Preset(
            "double_dqn",
            "Double DQN (eq. 3-4), MLP head, uniform replay (improved setting).",
            config={**IMPROVED_CONFIG, **_NO_INTRINSIC, "dueling": None, "prioritized": False},
            env=IMPROVED_ENV,
        ),
        Preset(
            "dueling_double_dqn",
            "Double DQN with the dueling head (eq. 11, max), uniform replay (improved setting).",
            config={**IMPROVED_CONFIG, **_NO_INTRINSIC, "prioritized": False},
            env=IMPROVED_ENV,
        ),
        Preset(
            "double_q",
            "Tabular Double Q-learning (eq. 2) on the cell index (improved rewards and starts).",
            config={
                **IMPROVED_CONFIG,
                **_NO_INTRINSIC,
                "lr": 0.1,
                "prioritized": False,
                "dueling": None,
            },
            env={**IMPROVED_ENV, "observation": "index", "sensing": None},
            tabular=True,
        ),
    )
}
"""All presets by name."""


def get_preset(preset: str | Preset) -> Preset:
    """The :class:`Preset` of a name (a Preset is returned as it is)."""
    if isinstance(preset, Preset):
        return preset
    if not isinstance(preset, str):
        raise TypeError(f"preset must be a name or a Preset, got {type(preset).__name__}")
    if preset not in PRESETS:
        raise ValueError(f"unknown preset {preset!r}; known: {', '.join(PRESETS)}")
    return PRESETS[preset]


def make_env(preset: str | Preset, grid_map: GridMap | str, **env_overrides: Any) -> GridWorld:
    """The :class:`~curiousq.envs.GridWorld` of a preset on a map, with any argument overridden.

    Parameters
    ----------
    preset : str or Preset
        A name of :data:`PRESETS`.
    grid_map : GridMap or str
        A map, or the name of a shipped map (:func:`curiousq.envs.load_map`).
    **env_overrides
        Any :class:`~curiousq.envs.GridWorld` argument, e.g.
        ``random_start=0.0`` or ``rewards=Rewards(...)``. ``max_steps``
        defaults to ``4 (rows + cols)``.

    Examples
    --------
    >>> env = make_env("paper", "20x20-1")
    >>> env.observation_space.shape, env.rewards.goal, env.collision, env.max_steps
    ((3,), 500.0, 'end', 160)
    >>> make_env("improved", "20x20-1").observation_space.shape  # (x, y, angle) + 4 flags
    (7,)
    """
    p = get_preset(preset)
    if isinstance(grid_map, str):
        grid_map = load_map(grid_map)
    if not isinstance(grid_map, GridMap):
        raise TypeError(f"grid_map must be a GridMap or a map name, got {type(grid_map).__name__}")
    kwargs = {"max_steps": preset_max_steps(grid_map), **p.env, **env_overrides}
    return GridWorld(grid_map, **kwargs)


def make_agent(
    preset: str | Preset, env: Any, *, seed: int | None = 0, **overrides: Any
) -> Agent | DoubleQLearning:
    """An agent of a preset, sized for ``env``, with any :class:`AgentConfig` field overridden.

    Parameters
    ----------
    preset : str or Preset
    env : Gymnasium-style environment
        Vector observations (a 1-D Box) for the deep presets; discrete ones
        (``observation="index"``) for ``double_q``.
    seed : int or None, default 0
    **overrides
        Fields of :class:`AgentConfig`, e.g. ``icm=False`` or ``gamma=0.9``.

    Examples
    --------
    >>> env = make_env("improved", "20x20-1")
    >>> make_agent("improved", env, seed=1)
    Agent(7 -> 4: Double DQN + dueling(max) + PER + ICM, dtype=float64)
    >>> make_agent("dqn", env).config.double
    False
    """
    p = get_preset(preset)
    config = p.agent_config(seed=seed, **overrides)
    if p.tabular:
        return double_q_agent(env, config, name=p.name)
    agent = Agent.for_env(env, config)
    agent.name = p.name
    return agent


def describe(preset: str | Preset) -> str:
    """A few lines naming a preset's configuration and environment (for notebooks and docs)."""
    p = get_preset(preset)
    cfg = p.agent_config()
    env = {k: v for k, v in p.env.items()}
    lines = [f"{p.name}: {p.description}"]
    lines.append(
        f"  agent: gamma={cfg.gamma}, lr={cfg.lr}, double={cfg.double}, dueling={cfg.dueling}, "
        f"prioritized={cfg.prioritized}, icm={cfg.icm}, count_bonus={cfg.count_bonus}, "
        f"e_scale={cfg.e_scale}, i_scale={cfg.i_scale}"
    )
    lines.append("  env: " + ", ".join(f"{k}={v!r}" for k, v in env.items()))
    return "\n".join(lines)
