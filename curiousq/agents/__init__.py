"""The deep agents: DQN, Double DQN, dueling, prioritized replay, curiosity; training.

- :class:`AgentConfig`: every setting, defaults from the paper's Table 1.
- :class:`Agent`: one class, every component a switch; :meth:`Agent.update`
  is one learning step read top to bottom.
- Presets (:data:`PRESETS`): ``paper``, ``improved``, ``dqn``,
  ``double_dqn``, ``dueling_double_dqn`` and the tabular ``double_q``
  (:func:`double_q_agent`); :func:`make_env` and :func:`make_agent` build an
  environment and an agent from a preset name.
- :func:`train`, the one training loop, for any :class:`TrainableAgent`
  (deep or tabular): the log (:class:`TrainLog`), greedy evaluations
  (:func:`greedy_path`, :func:`evaluate`), callbacks, checkpoints
  (:func:`save_checkpoint`, :func:`load_checkpoint`) and resume.

Examples
--------
>>> from curiousq.agents import make_agent, make_env, train, greedy_path
>>> env = make_env("improved", "20x20-1")
>>> agent = make_agent("improved", env, seed=0)
>>> log = train(agent, env, 3, eval_every=3, progress=False)
>>> len(log)
3
"""

from curiousq.agents.agent import Agent, NonFiniteError, env_sizes
from curiousq.agents.checkpoint import load_checkpoint, run_identity, save_checkpoint
from curiousq.agents.config import AgentConfig, field_names
from curiousq.agents.evaluation import (
    GreedyPath,
    evaluate,
    greedy_path,
    optimal_length,
    reached_goal,
)
from curiousq.agents.guard import DIVERGENCE_FACTOR, DivergenceError
from curiousq.agents.log import EPISODE_KEYS, EVAL_KEYS, TrainLog
from curiousq.agents.presets import (
    IMPROVEMENTS,
    PRESETS,
    Improvement,
    Preset,
    describe,
    get_preset,
    make_agent,
    make_env,
)
from curiousq.agents.protocol import TrainableAgent, TrainSettings
from curiousq.agents.tabular import double_q_agent
from curiousq.agents.train import train

__all__ = [
    "DIVERGENCE_FACTOR",
    "EPISODE_KEYS",
    "EVAL_KEYS",
    "IMPROVEMENTS",
    "PRESETS",
    "Agent",
    "AgentConfig",
    "DivergenceError",
    "GreedyPath",
    "Improvement",
    "NonFiniteError",
    "Preset",
    "TrainLog",
    "TrainSettings",
    "TrainableAgent",
    "describe",
    "double_q_agent",
    "env_sizes",
    "evaluate",
    "field_names",
    "get_preset",
    "greedy_path",
    "load_checkpoint",
    "make_agent",
    "make_env",
    "optimal_length",
    "reached_goal",
    "run_identity",
    "save_checkpoint",
    "train",
]
