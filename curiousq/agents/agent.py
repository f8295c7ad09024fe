r"""Agent: the DQN family with switchable components, one class.

One learning step, as data, is
:meth:`Agent.update` read top to bottom:

1. **sample** a batch from the replay memory (uniform, or prioritized with
   importance-sampling weights);
2. **intrinsic reward** of the batch: the ICM's curiosity reward (eq. 23) and
   the count bonus stored with each transition (eq. 18), computed without
   any gradient;
3. **total reward** :math:`R = e_{scale} r_e + i_{scale} r_i` (eq. 20);
4. **target**: Double DQN (eq. 3-4: the online network picks
   :math:`a^* = \arg\max_a Q(s', a; w)`, the target network values it) or the
   DQN max (eq. 24), with no bootstrap where the episode *terminated*
   (truncation is not termination);
5. **TD loss** (eq. 24, optionally Huber and importance-weighted) and its
   backward pass through the online network;
6. **Adam** step (after an optional global-norm clip);
7. **priorities** ``|delta|`` back into prioritized replay;
8. **ICM update** on the same batch with its own Adam (made in step 2, from
   the forward pass that gives the curiosity reward: the ICM never reads the
   Q network, so the order changes no number);
9. **target copy** every ``target_replace_iter`` learning steps.

The agent works with any environment that follows Gymnasium's API with a
1-D vector observation and discrete actions (:meth:`Agent.for_env`): the
grid world, or ``gymnasium.make("CartPole-v1")`` passed in directly.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from curiousq.agents.config import AgentConfig
from curiousq.curiosity import ICM
from curiousq.equations import core, total_reward
from curiousq.explore import CountBonus, epsilon_greedy
from curiousq.nn import (
    Adam,
    DuelingNetwork,
    Module,
    clip_grad_norm,
    hard_update,
    load_state_dict,
    mlp,
    state_dict,
)
from curiousq.nn.module import check_batch
from curiousq.replay import Batch, PrioritizedReplay, ReplayBuffer
from curiousq.rng import rng_state_array, set_rng_state
from curiousq.validate import float_array, is_int, is_real, positive_int


class NonFiniteError(FloatingPointError):
    """A reward, loss or Q-value became NaN or infinite; training cannot go on."""


def env_sizes(env: Any) -> tuple[int, int]:
    """``(obs_dim, n_actions)`` of a Gymnasium-style env with a 1-D Box observation.

    Raises ``TypeError`` for a discrete observation or non-discrete actions,
    naming what is needed.
    """
    space = env.observation_space
    shape = getattr(space, "shape", None)
    if getattr(space, "n", None) is not None or not shape or len(shape) != 1:
        raise TypeError(
            "the deep agents need a 1-D vector observation (a Box of shape (d,)), got "
            f"{space!r}; for a GridWorld use observation='paper' or 'coords', or the tabular "
            "'double_q' preset for observation='index'"
        )
    n_actions = getattr(env.action_space, "n", None)
    if n_actions is None:
        raise TypeError(f"the agents need discrete actions, got {env.action_space!r}")
    return int(shape[0]), int(n_actions)


class Agent:
    """Deep Q agent: DQN, Double DQN, dueling, prioritized replay, ICM, count bonus.

    Parameters
    ----------
    obs_dim : int
        Length of an observation.
    n_actions : int
    config : AgentConfig, optional
        Default ``AgentConfig()`` (Table 1, all of the paper's components on).

    Attributes
    ----------
    online, target : curiousq.nn.Module
        The Q network and its lagged copy.
    optimizer : curiousq.nn.Adam
    replay : ReplayBuffer or PrioritizedReplay
    icm : ICM or None
    rng : numpy.random.Generator
        Draws the exploring actions.
    env_seed : int
        Seed that :func:`~curiousq.agents.train` gives the environment's first reset.
    epsilon : float
        Probability of a random action in the current episode.
    env_steps, learn_steps, episode : int
        Transitions stored, updates made, episodes finished.

    Examples
    --------
    >>> from curiousq.envs import GridMap, GridWorld
    >>> env = GridWorld(GridMap.from_text("S..\\n.#.\\n..G\\n"))
    >>> agent = Agent.for_env(env, AgentConfig(seed=0))
    >>> obs, _ = env.reset(seed=0)
    >>> agent.q_values(obs).shape
    (1, 4)
    >>> a = agent.act(obs)
    >>> obs2, r, terminated, truncated, _ = env.step(a)
    >>> agent.observe(obs, a, r, obs2, terminated) is None  # no update before learning_starts
    True
    """

    def __init__(self, obs_dim: int, n_actions: int, config: AgentConfig | None = None) -> None:
        config = AgentConfig() if config is None else config
        if not isinstance(config, AgentConfig):
            raise TypeError(f"config must be an AgentConfig, got {type(config).__name__}")
        self.config = cfg = config
        self.obs_dim = positive_int(obs_dim, "obs_dim")
        self.n_actions = positive_int(n_actions, "n_actions")
        self.dtype = cfg.dtype_np
        # One seed, five independent streams: Q weights, ICM weights, replay, actions, env.
        seeds = np.random.SeedSequence(cfg.seed).spawn(5)
        q_rng, icm_rng, replay_rng = (np.random.default_rng(s) for s in seeds[:3])
        self.rng = np.random.default_rng(seeds[3])
        self.env_seed = int(seeds[4].generate_state(1)[0] % 2**31)

        if cfg.dueling is None:  # Section 4.1: 3 x 64 x 32 x 4 (sizes from the env)
            self.online: Module = mlp(
                [self.obs_dim, *cfg.hidden, self.n_actions], rng=q_rng, dtype=self.dtype
            )
        else:
            self.online = DuelingNetwork(
                self.obs_dim, self.n_actions, cfg.hidden, cfg.dueling, rng=q_rng, dtype=self.dtype
            )
        self.target = self.online.clone()
        self.optimizer = Adam(self.online, lr=cfg.lr)

        if cfg.prioritized:
            self.replay: ReplayBuffer | PrioritizedReplay = PrioritizedReplay(
                cfg.memory,
                self.obs_dim,
                alpha=cfg.per_alpha,
                beta_start=cfg.per_beta,
                beta_steps=cfg.per_beta_steps,
                eps=cfg.per_eps,
                dtype=self.dtype,
                rng=replay_rng,
            )
        else:
            self.replay = ReplayBuffer(cfg.memory, self.obs_dim, dtype=self.dtype, rng=replay_rng)

        self.icm = None
        if cfg.icm:
            self.icm = ICM(
                self.obs_dim,
                self.n_actions,
                encoder=cfg.icm_encoder,
                hidden=cfg.icm_hidden,
                train_encoder_with_forward=cfg.icm_train_encoder_with_forward,
                beta=cfg.beta,
                eta=cfg.eta,
                lr=cfg.lr if cfg.icm_lr is None else cfg.icm_lr,
                dtype=self.dtype,
                rng=icm_rng,
            )
        # Count bonus (eq. 18): visits by exact observation, and the bonus stored per slot.
        self.counter = CountBonus(cfg.count_bonus) if cfg.count_bonus is not None else None
        self.bonus = np.zeros(cfg.memory) if cfg.count_bonus is not None else None
        self.last_bonus = 0.0

        self._schedule = cfg.epsilon_schedule()  # made once, called every episode
        self.epsilon = cfg.epsilon_at(0)
        self.env_steps = 0
        self.learn_steps = 0
        self.episode = 0
        self.name = "agent"  # shown by train's progress bar; make_agent sets the preset's name

    @classmethod
    def for_env(cls, env: Any, config: AgentConfig | None = None, **overrides: Any) -> Agent:
        """An agent sized for ``env`` (see :func:`env_sizes`), with config fields overridden."""
        config = AgentConfig() if config is None else config
        if overrides:
            config = config.replace(**overrides)
        return cls(*env_sizes(env), config)

    # ------------------------------------------------------------------ acting
    def begin_episode(self, episode: int, episodes: int) -> None:
        """Set :attr:`epsilon` from the schedule for ``episode`` (0-based) of ``episodes``."""
        self.epsilon = float(self._schedule(episode, episodes))  # config.epsilon_at's number

    def _as_batch(self, obs: object) -> np.ndarray:
        """``obs`` checked: ``(B, obs_dim)`` of the agent's dtype (one obs: B = 1), finite."""
        x = float_array(obs, "observations", dtype=self.dtype, finite=False)
        if x.ndim == 1:
            x = x[None]
        if x.ndim != 2 or x.shape[1] != self.obs_dim:
            raise ValueError(
                f"observations must have shape ({self.obs_dim},) or (B, {self.obs_dim}), "
                f"got {np.shape(obs)}"
            )
        if not np.isfinite(x).all():  # after the shape, as float_array(finite=True) would
            raise ValueError("observations must be finite, got NaN or inf")
        return x

    def q_values(self, obs: object) -> np.ndarray:
        """``Q(s, .)`` of the online network, ``(B, n_actions)``, for ``(B, obs_dim)`` or one."""
        return self._q_values(self._as_batch(obs))

    def _q_values(self, x: np.ndarray) -> np.ndarray:
        """:meth:`q_values` of a checked batch (the network's unchecked pass)."""
        q = self.online._forward(x)
        if not np.isfinite(q).all():
            raise NonFiniteError(
                f"the Q network returned non-finite values {q[~np.isfinite(q)][:3]}"
            )
        return q

    def act(self, obs: object, explore: bool = True) -> int:
        """Epsilon-greedy: random with probability :attr:`epsilon`, else ``argmax_a Q(s, a)``.

        The distribution is :func:`curiousq.explore.epsilon_greedy_probabilities`.
        With ``explore=False`` the greedy action (ties: the first maximal index).
        The observation is checked first (one observation of shape
        ``(obs_dim,)`` or ``(1, obs_dim)``, finite), then
        :meth:`act_unchecked` chooses.
        """
        if not isinstance(explore, bool | np.bool_):
            raise TypeError(f"explore must be a bool, got {type(explore).__name__}")
        x = self._as_batch(obs)
        if x.shape[0] != 1:
            raise ValueError(
                f"act takes one observation of shape ({self.obs_dim},), got {np.shape(obs)}"
            )
        return self.act_unchecked(x[0], explore)

    def act_unchecked(self, obs: np.ndarray, explore: bool = True) -> int:
        """:meth:`act` for a checked observation: ``(obs_dim,)``, the agent's dtype, finite.

        :func:`curiousq.agents.train` calls it when it has checked once that
        the environment is a :class:`~curiousq.envs.GridWorld` whose
        observations are such arrays by construction. The random draw comes
        first, so an exploring step skips the network.
        """

        def greedy() -> int:
            return int(np.argmax(self._q_values(obs[None])[0]))

        if not explore:
            return greedy()
        return epsilon_greedy(greedy, self.n_actions, self.epsilon, self.rng)

    # ----------------------------------------------------------------- storing
    def observe(
        self, obs: object, action: int, reward: float, next_obs: object, terminated: bool
    ) -> dict[str, float] | None:
        """Store one transition and, when due, make one learning step.

        Parameters
        ----------
        obs, next_obs : array, shape (obs_dim,)
        action : int
        reward : float
            The environment's (extrinsic) reward ``r_e``; must be finite.
        terminated : bool
            True only for a terminal state; a truncated episode passes False.

        Returns
        -------
        The dict of :meth:`update` if an update happened (once the memory holds
        ``learning_starts`` transitions, every ``train_every`` steps), else None.

        Raises
        ------
        NonFiniteError
            The reward is NaN or infinite.
        TypeError, ValueError
            The action is not an int in ``[0, n_actions)``, the reward is not a
            number, or an observation has the wrong shape or is not finite;
            nothing is stored.
        """
        if isinstance(action, np.ndarray) and action.ndim == 0:
            action = action[()]
        if not is_int(action):
            raise TypeError(f"action must be an int, got {type(action).__name__} {action!r}")
        if not 0 <= action < self.n_actions:
            raise ValueError(f"action must be in [0, {self.n_actions}), got {action}")
        if not is_real(reward):
            raise TypeError(f"reward must be a real number, got {type(reward).__name__}")
        if not math.isfinite(reward):
            raise NonFiniteError(f"the environment's reward is {reward!r}")
        o = float_array(obs, "obs", (self.obs_dim,), dtype=self.dtype)
        o2 = float_array(next_obs, "next_obs", (self.obs_dim,), dtype=self.dtype)
        return self.observe_unchecked(o, action, reward, o2, bool(terminated))

    def observe_unchecked(
        self, obs: np.ndarray, action: int, reward: float, next_obs: np.ndarray, terminated: bool
    ) -> dict[str, float] | None:
        """:meth:`observe` for a transition already checked.

        ``obs`` and ``next_obs`` are finite ``(obs_dim,)`` arrays of the
        agent's dtype, ``action`` an int in ``[0, n_actions)``, ``reward`` a
        finite number, ``terminated`` a bool (what :meth:`observe` makes of
        its arguments). :func:`curiousq.agents.train` calls it when it has
        checked once that the environment is a :class:`~curiousq.envs.GridWorld`
        giving such transitions by construction.
        """
        slot = self.replay.add_unchecked(obs, action, reward, next_obs, terminated)
        if self.counter is not None:  # eq. 18 for the state reached, counting this visit
            self.bonus[slot] = self.last_bonus = self.counter.visit(next_obs.tobytes())
        self.env_steps += 1
        cfg = self.config
        if len(self.replay) >= cfg.learning_starts and self.env_steps % cfg.train_every == 0:
            return self.update()
        return None

    # ---------------------------------------------------------------- learning
    def update(self) -> dict[str, float]:
        """One learning step (module docstring, steps 1-9); returns losses and statistics.

        Returns
        -------
        dict with ``"td_loss"``, ``"q_max"`` (batch mean of ``max_a Q(s, a)``),
        ``"intrinsic"`` (batch mean of ``r_i``) and, with the ICM,
        ``"icm_forward"``, ``"icm_inverse"`` (its losses before its step).
        """
        cfg = self.config
        batch, indices, weights = self.sample()  # 1
        r_int, icm_losses = self.intrinsic_reward(batch, indices)  # 2 (and 8): no gradient to Q
        reward = total_reward(batch.reward, r_int, cfg.e_scale, cfg.i_scale)  # 3: eq. 20
        # 4 and 5 on the batch the replay memory checked when it stored each transition
        y = self.td_target_unchecked(reward, batch.next_obs, batch.terminated)  # 4: eq. 3-4, 24
        loss, td_error, q = self.td_backward_unchecked(batch.obs, batch.action, y, weights)  # 5
        if cfg.grad_clip is not None:
            clip_grad_norm(self.online, cfg.grad_clip)
        self.optimizer.step()  # 6
        if cfg.prioritized:
            # 7: the slots come from sample, and a finite loss means finite TD errors
            self.replay.update_priorities_unchecked(indices, td_error)
        self.learn_steps += 1
        if self.learn_steps % cfg.target_replace_iter == 0:
            hard_update(self.target, self.online)  # 9
        q_max = float(q.max(axis=1).mean())
        if not math.isfinite(q_max):
            raise NonFiniteError("the Q network returned non-finite values during an update")
        out = {"td_loss": loss, "q_max": q_max, "intrinsic": float(np.mean(r_int))}
        if icm_losses is not None:
            out["icm_forward"], out["icm_inverse"] = icm_losses["forward"], icm_losses["inverse"]
        return out

    def sample(self) -> tuple[Batch, np.ndarray, np.ndarray | None]:
        """Step 1: ``(batch, slots, importance weights or None)`` of ``batch_size`` transitions."""
        if self.config.prioritized:
            return self.replay.sample(self.config.batch_size)
        indices = self.replay.sample_indices(self.config.batch_size)
        return self.replay.gather(indices), indices, None

    def intrinsic_reward(
        self, batch: Batch, indices: np.ndarray, learn: bool = True
    ) -> tuple[np.ndarray | float, dict[str, float] | None]:
        """Step 2: ``r_i`` of each transition, curiosity (eq. 23) plus count bonus (eq. 18).

        The curiosity reward comes from the ICM's forward pass with its
        current parameters; with ``learn=True`` the ICM then makes its own
        Adam step on the same batch (step 8, :meth:`ICM.reward_and_update`).
        The ICM never reads the Q network, so learning it here rather than
        after the Q step gives the same numbers with one forward pass less.
        ``r_i`` enters the TD target as a constant: no gradient flows
        between the Q network and the ICM.

        Returns
        -------
        r_int : array (B,) or 0.0 when neither intrinsic reward is on
        icm_losses : dict of the ICM's losses, or None
        """
        r_int: np.ndarray | float = 0.0
        icm_losses = None
        if self.icm is not None:
            if learn:  # the replay memory checked the batch when it stored it
                r_int, icm_losses = self.icm.reward_and_update_unchecked(
                    batch.obs, batch.action, batch.next_obs
                )
            else:
                r_int = self.icm.intrinsic_reward(batch.obs, batch.action, batch.next_obs)
        if self.bonus is not None:
            r_int = r_int + self.bonus[indices]
        return r_int, icm_losses

    def td_target(
        self, reward: np.ndarray, next_obs: np.ndarray, terminated: np.ndarray
    ) -> np.ndarray:
        r"""Step 4: the TD target ``y`` (B,) from rewards ``R``, next states and the terminal mask.

        ``double=True`` (eq. 3-4): :math:`y = R + \gamma\, Q(s', \arg\max_a Q(s', a; w); w^-)`;
        ``double=False`` (eq. 24): :math:`y = R + \gamma \max_a Q(s', a; w^-)`;
        :math:`y = R` where ``terminated``.
        """
        next_obs = check_batch(next_obs, self.obs_dim, self.dtype)
        return self.td_target_unchecked(reward, next_obs, terminated)

    def td_target_unchecked(
        self, reward: np.ndarray, next_obs: np.ndarray, terminated: np.ndarray
    ) -> np.ndarray:
        """:meth:`td_target` of checked states, through the networks' unchecked passes.

        ``next_obs`` is a finite ``(B, obs_dim)`` array of the agent's dtype.
        :meth:`update` calls it on the batch the replay memory checked when it
        stored each transition: a subclass that overrides it changes step 4 of
        the update and :meth:`td_target` alike.
        """
        gamma = self.config.gamma
        q_next_target = self.target._forward(next_obs)
        if self.config.double:
            # The online network's pass on s' comes before its pass on s (td_backward),
            # whose cache the backward pass needs.
            q_next_online = self.online._forward(next_obs)
            return core.double_q_target(reward, q_next_online, q_next_target, gamma, terminated)
        return core.max_q_target(reward, q_next_target, gamma, terminated)

    def td_backward(
        self,
        obs: np.ndarray,
        actions: np.ndarray,
        y: np.ndarray,
        weights: np.ndarray | None = None,
    ) -> tuple[float, np.ndarray, np.ndarray]:
        r"""Step 5: TD loss (eq. 24) of ``Q(s, a)`` against the constant ``y``, and its gradient.

        :math:`L = \frac1B \sum_i w_i \tfrac12 (Q(s_i, a_i) - y_i)^2` (Huber with
        ``config.huber``). Leaves :math:`\partial L / \partial w` in
        ``online.flat_grads`` (zeroed first); nothing flows into ``y``.

        Returns
        -------
        loss : float
        td_error : array (B,)
            ``Q(s_i, a_i) - y_i``, for the priorities.
        q : array (B, n_actions)
            ``Q(s, .)``.
        """
        obs = check_batch(obs, self.obs_dim, self.dtype)
        return self.td_backward_unchecked(obs, actions, y, weights)

    def td_backward_unchecked(
        self,
        obs: np.ndarray,
        actions: np.ndarray,
        y: np.ndarray,
        weights: np.ndarray | None = None,
    ) -> tuple[float, np.ndarray, np.ndarray]:
        """:meth:`td_backward` of checked states, through the networks' unchecked passes.

        ``obs`` is a finite ``(B, obs_dim)`` array of the agent's dtype.
        :meth:`update` calls it on its sampled batch: a subclass that
        overrides it changes step 5 of the update and :meth:`td_backward` alike.
        """
        q = self.online._forward(obs)
        rows = np.arange(q.shape[0])
        q_sa = q[rows, actions]
        loss = core.td_loss(q_sa, y, weights, self.config.huber, "mean")
        td_error = q_sa - y
        if not math.isfinite(loss):  # a NaN or inf in R, in y or in Q(s, a) makes it non-finite
            raise NonFiniteError(
                f"the TD loss is {loss!r}: a reward, a Q-value or the TD target is not finite"
            )
        grad = np.zeros_like(q)  # dL/dQ(s, a) is zero for the actions not taken
        grad[rows, actions] = core.td_loss_grad(td_error, weights, self.config.huber)
        self.online.zero_grad()
        self.online._backward_params(grad)  # the input s is data: no dL/ds needed
        return loss, td_error, q

    def curiosity(self, obs: object, actions: object, next_obs: object) -> np.ndarray | None:
        """The curiosity reward (eq. 23) of transitions under the current ICM (None without one).

        ``obs``, ``next_obs`` of shape ``(B, obs_dim)``, ``actions`` of shape
        ``(B,)``, checked once, by :meth:`ICM.intrinsic_reward`.
        """
        if self.icm is None:
            return None
        return self.icm.intrinsic_reward(obs, np.asarray(actions), next_obs)

    def curiosity_unchecked(
        self, obs: np.ndarray, actions: np.ndarray, next_obs: np.ndarray
    ) -> np.ndarray | None:
        """:meth:`curiosity` of checked transitions (:meth:`ICM.intrinsic_reward_unchecked`).

        ``obs``, ``next_obs``: finite ``(B, obs_dim)`` arrays of the agent's
        dtype; ``actions``: an int array ``(B,)`` in ``[0, n_actions)``.
        :func:`~curiousq.agents.train` calls it for an episode's transitions on
        a world it checked once.
        """
        if self.icm is None:
            return None
        return self.icm.intrinsic_reward_unchecked(obs, actions, next_obs)

    # ------------------------------------------------------------- checkpoints
    def state_dict(self) -> dict[str, np.ndarray]:
        """Everything needed to continue bit-identically, as plain arrays (no pickle).

        Keys: ``config`` (JSON), ``online.*``, ``target.*``, ``adam.*``,
        ``icm.*``, ``replay.*``, ``bonus``, ``visit_keys``/``visit_counts``,
        ``rng`` (the action generator's state), ``counters``
        (env steps, learning steps, episodes) and ``epsilon``.
        """
        state = {"config": np.array(self.config.to_json())}
        state.update({f"online.{k}": v for k, v in state_dict(self.online).items()})
        state.update({f"target.{k}": v for k, v in state_dict(self.target).items()})
        state.update({f"adam.{k}": v for k, v in self.optimizer.state_dict().items()})
        if self.icm is not None:
            state.update({f"icm.{k}": v for k, v in self.icm.state_dict().items()})
        state.update({f"replay.{k}": v for k, v in self.replay.state_dict().items()})
        if self.counter is not None:
            counts = self.counter.counts
            width = self.obs_dim * self.dtype.itemsize
            state["bonus"] = self.bonus.copy()
            state["visit_keys"] = np.frombuffer(b"".join(counts), dtype=np.uint8).reshape(-1, width)
            state["visit_counts"] = np.array(list(counts.values()), dtype=np.int64)
            state["last_bonus"] = np.array(self.last_bonus)
        state["rng"] = rng_state_array(self.rng)
        state["counters"] = np.array([self.env_steps, self.learn_steps, self.episode], np.int64)
        state["epsilon"] = np.array(self.epsilon)
        return state

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        """Restore :meth:`state_dict`; the saved config must equal this agent's.

        A missing key is a ``ValueError`` naming it. For a load that changes
        nothing on failure, use :func:`~curiousq.agents.load_checkpoint`.
        """
        needed = ["config", "rng", "counters", "epsilon"]
        if self.bonus is not None:
            needed += ["bonus", "visit_keys", "visit_counts", "last_bonus"]
        missing = [k for k in needed if k not in state]
        if missing:
            raise ValueError(f"the state is missing keys {missing}")
        saved = json.loads(str(state["config"]))
        mine = self.config.to_dict()
        differ = sorted(k for k in set(saved) | set(mine) if saved.get(k) != mine.get(k))
        if differ:
            raise ValueError(
                "the checkpoint was made with another config; differing fields: "
                + ", ".join(f"{k} (saved {saved.get(k)!r}, here {mine.get(k)!r})" for k in differ)
            )

        def part(prefix: str) -> dict[str, np.ndarray]:
            return {k[len(prefix) :]: v for k, v in state.items() if k.startswith(prefix)}

        load_state_dict(self.online, part("online."), source="checkpoint online")
        load_state_dict(self.target, part("target."), source="checkpoint target")
        self.optimizer.load_state_dict(part("adam."))
        if self.icm is not None:
            self.icm.load_state_dict(part("icm."))
        self.replay.load_state_dict(part("replay."))
        if self.bonus is not None:
            self.bonus[...] = state["bonus"]
            keys = np.asarray(state["visit_keys"])
            counts = np.asarray(state["visit_counts"])
            self.counter.load_counts(
                {row.tobytes(): int(n) for row, n in zip(keys, counts, strict=True)}
            )
            self.last_bonus = float(state["last_bonus"])
        set_rng_state(self.rng, state["rng"])
        self.env_steps, self.learn_steps, self.episode = (int(v) for v in state["counters"])
        self.epsilon = float(state["epsilon"])

    @property
    def visit_counts(self) -> Mapping[bytes, int]:
        """Visits of each observation (its bytes) for the count bonus; empty without one."""
        return {} if self.counter is None else self.counter.counts

    def __repr__(self) -> str:
        cfg = self.config
        parts = ["Double DQN" if cfg.double else "DQN"]
        if cfg.dueling:
            parts.append(f"dueling({cfg.dueling})")
        if cfg.prioritized:
            parts.append("PER")
        if cfg.icm:
            parts.append("ICM")
        if cfg.count_bonus:
            parts.append(f"count bonus ({cfg.count_bonus})")
        return f"Agent({self.obs_dim} -> {self.n_actions}: {' + '.join(parts)}, dtype={cfg.dtype})"
