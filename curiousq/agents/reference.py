r"""The improved agent's whole learning update in one file, on plain NumPy arrays.

:meth:`curiousq.agents.Agent.update` spreads one learning step over the
library's modules (networks, losses, optimiser, ICM, replay). :func:`update`
writes the same step out, CleanRL-style, for the components of the
``improved`` preset: the weights are flat arrays, the forward and backward
passes, the losses, their gradients and Adam are written here, and the
update reads top to bottom in one sitting. Its numbers are the library's
*bit for bit*, in float64 and float32 (``tests/agents/test_reference.py``),
so it is also the thing to test your own implementation against.

One learning step, with the paper's equation numbers (``B`` transitions,
states of ``d`` numbers, ``n`` actions):

1. **sample** a batch from prioritized replay with importance weights
   :math:`w_i = (N P(i))^{-\beta} / \max_j w_j` (Schaul et al. 2016; the
   library's :class:`~curiousq.replay.PrioritizedReplay` does it);
2. **ICM** on the raw state (:math:`\phi(s) = s`): forward model (eq. 19)
   :math:`\hat s' = f(s, a)`, its loss (eq. 25)
   :math:`L_F = \tfrac12 \lVert \hat s' - s' \rVert^2`, the **curiosity
   reward** (eq. 23) :math:`r_i = \eta L_F` per transition; inverse model
   (eq. 21) :math:`\hat a = \mathrm{softmax}(g(s, s'))`, its cross-entropy
   (eq. 26) :math:`L_I`; the backward pass of
   :math:`(1 - \beta) L_I + \beta L_F` and the ICM's own Adam step;
3. **total reward** (eq. 20) :math:`R = e_{scale}\, r_e + i_{scale}\, r_i`;
4. **Double DQN target** (eq. 3-4) with the **dueling max head** (eq. 11)
   :math:`Q = V + A - \max_{a'} A`:
   :math:`y = R + \gamma\, Q(s', \arg\max_a Q(s', a; w); w^-)`, and
   :math:`y = R` where the episode terminated;
5. **weighted TD loss** (eq. 24)
   :math:`L = \frac1B \sum_i w_i \tfrac12 (Q(s_i, a_i) - y_i)^2` and its
   backward pass through the dueling head and the trunk;
6. **Adam** (Kingma & Ba 2015) on the Q network;
7. **new priorities** :math:`p_i = (\lvert\delta_i\rvert + \epsilon)^\alpha`;
8. **target copy** :math:`w^- \leftarrow w` every ``target_replace_iter`` updates.

Hyper-parameters come from :class:`~curiousq.agents.AgentConfig` (Adam's
betas and eps are the library's defaults). Configurations with other
components are refused by :func:`check_config`.

>>> from curiousq.agents import make_agent, make_env, train
>>> env = make_env("improved", "20x20-1")
>>> agent = make_agent("improved", env, seed=0)
>>> _ = train(agent, env, 1, eval_every=None, progress=False)
>>> state = ReferenceState.from_agent(agent)  # a copy: weights, Adam, memory
>>> update(state) == agent.update()  # the same losses, exactly (and the same weights)
True
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from curiousq.agents.config import AgentConfig
from curiousq.equations import total_reward

if TYPE_CHECKING:
    from curiousq.agents.agent import Agent
    from curiousq.replay import PrioritizedReplay

ADAM_BETAS = (0.9, 0.999)  # curiousq.nn.Adam's (and PyTorch's) defaults
ADAM_EPS = 1e-8
FLUSH_EVERY = 100  # Adam's moments below 1e8 * tiny become 0 every 100 steps (no slow denormals)

Layer = tuple[np.ndarray, np.ndarray]  # (W of shape (n_in, n_out), b of shape (n_out,)): x W + b

IMPROVED = {"double": True, "dueling": "max", "prioritized": True, "icm": True, "icm_encoder": None}
IMPROVED |= {"count_bonus": None, "huber": None, "grad_clip": None}  # what update implements


def check_config(config: AgentConfig) -> AgentConfig:
    """``config``, or a ``ValueError`` if it has components :func:`update` does not implement."""
    if not isinstance(config, AgentConfig):
        raise TypeError(f"config must be an AgentConfig, got {type(config).__name__}")
    wrong = [k for k, v in IMPROVED.items() if getattr(config, k) != v]
    if wrong:
        got = ", ".join(f"{k}={getattr(config, k)!r} (needs {IMPROVED[k]!r})" for k in wrong)
        why = "the reference update implements the improved preset's components only"
        raise ValueError(f"{why}; this config has {got}")
    return config


@dataclass
class AdamMoments:
    """Adam's state for one flat parameter vector: moments ``m``, ``v`` (its shape), steps ``t``."""

    m: np.ndarray
    v: np.ndarray
    t: int = 0


@dataclass(eq=False)
class ReferenceState:
    """Everything :func:`update` reads and changes: plain arrays, and the replay object.

    A network's weights are one flat vector, its layers' ``(W, b)`` one after
    the other as in the library (``q_layers`` etc. are views into it): the Q
    network ``d -> hidden... -> 1 + n`` (the last layer is the dueling head:
    column 0 is ``V``, the others ``A``); the ICM's forward model
    ``d + n -> icm_hidden -> d``, then its inverse model ``2 d -> icm_hidden -> n``.
    """

    config: AgentConfig
    obs_dim: int
    n_actions: int
    q: np.ndarray  # online Q network, flat
    q_target: np.ndarray  # its lagged copy, flat
    q_adam: AdamMoments
    icm: np.ndarray  # forward model, then inverse model, flat
    icm_adam: AdamMoments
    replay: PrioritizedReplay
    learn_steps: int = 0
    q_grad: np.ndarray = field(init=False)
    icm_grad: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        check_config(self.config)
        d, n, h, dtype = self.obs_dim, self.n_actions, self.config.icm_hidden, self.config.dtype_np
        for name in ("q", "q_target", "icm"):
            if getattr(self, name).dtype != dtype:
                raise ValueError(f"{name} must have the config's dtype {dtype}")
        self.q_grad, self.icm_grad = np.zeros_like(self.q), np.zeros_like(self.icm)
        q_sizes = (d, *self.config.hidden, 1 + n)
        (self.q_layers,) = _views(self.q, q_sizes)
        (self.q_target_layers,) = _views(self.q_target, q_sizes)
        (self.q_grad_layers,) = _views(self.q_grad, q_sizes)
        icm_sizes = (d + n, h, d), (2 * d, h, n)
        self.forward_layers, self.inverse_layers = _views(self.icm, *icm_sizes)
        self.forward_grad_layers, self.inverse_grad_layers = _views(self.icm_grad, *icm_sizes)

    @classmethod
    def from_agent(cls, agent: Agent) -> ReferenceState:
        """A copy of the learning state of an :class:`~curiousq.agents.Agent` (left unchanged)."""
        cfg = check_config(agent.config)
        q_opt, icm_opt = agent.optimizer, agent.icm.optimizer
        # The replay through its state dict (memory, priorities, random state): a deepcopy
        # would cut the sum tree's levels, views into one buffer, from each other.
        replay = type(agent)(agent.obs_dim, agent.n_actions, cfg).replay
        replay.load_state_dict(agent.replay.state_dict())
        return cls(
            cfg,
            agent.obs_dim,
            agent.n_actions,
            agent.online.flat_params.copy(),
            agent.target.flat_params.copy(),
            AdamMoments(q_opt.m.copy(), q_opt.v.copy(), q_opt.t),
            agent.icm.networks.flat_params.copy(),
            AdamMoments(icm_opt.m.copy(), icm_opt.v.copy(), icm_opt.t),
            replay,
            agent.learn_steps,
        )


def update(state: ReferenceState) -> dict[str, float]:
    """One learning step of the improved agent (module docstring), changing ``state`` in place.

    Returns the dict of :meth:`Agent.update <curiousq.agents.Agent.update>`:
    ``td_loss``, ``q_max`` (batch mean of ``max_a Q(s, a)``), ``intrinsic``
    (batch mean of ``r_i``), ``icm_forward`` and ``icm_inverse`` (the ICM's
    losses before its step). Shapes: ``B = batch_size``, ``d = obs_dim``,
    ``n = n_actions``. No input checks: the replay checked the transitions.
    """
    cfg, n = state.config, state.n_actions
    B, dtype = cfg.batch_size, state.q.dtype
    rows = np.arange(B)

    # 1. Prioritized replay: s, s2 (B, d), a (B,) int, r_e (B,), terminated (B,) bool,
    #    the slots drawn idx (B,) and the importance weights w (B,).
    (s, a, r_e, s2, terminated), idx, w = state.replay.sample(B)

    # 2. ICM on the raw state. Forward model (eq. 19): s2_hat = f([s, onehot(a)]), (B, d).
    x_forward = np.concatenate([s, np.eye(n, dtype=dtype)[a]], axis=1)  # (B, d + n)
    s2_hat, forward_inputs = _mlp(state.forward_layers, x_forward)
    diff = s2_hat - s2
    l_forward = 0.5 * np.sum(diff * diff, axis=1)  # eq. 25 per transition, (B,)
    r_i = cfg.eta * l_forward  # eq. 23: the curiosity reward, (B,)
    #    Inverse model (eq. 21): action logits from [s, s2], (B, n); log-softmax, stably.
    logits, inverse_inputs = _mlp(state.inverse_layers, np.concatenate([s, s2], axis=1))
    z = logits - logits.max(axis=1, keepdims=True)
    log_p = z - np.log(np.sum(np.exp(z), axis=1, keepdims=True))
    icm_forward = float(l_forward.sum() / B)  # L_F, the batch mean of eq. 25
    icm_inverse = float((-log_p[rows, a]).sum() / B)  # L_I, eq. 26: cross-entropy
    #    Backward pass of (1 - beta) L_I + beta L_F; the ICM's Adam step. r_i is a number
    #    for the Q network: no gradient flows between the ICM and the Q network.
    g_s2_hat = cfg.beta * (diff / B)  # beta dL_F/ds2_hat
    g_logits = np.exp(log_p)  # dL_I/dlogits = (softmax - onehot(a)) / B
    g_logits[rows, a] -= 1.0
    g_logits /= B
    _mlp_backward(state.forward_layers, state.forward_grad_layers, forward_inputs, g_s2_hat)
    g_logits = (1.0 - cfg.beta) * g_logits
    _mlp_backward(state.inverse_layers, state.inverse_grad_layers, inverse_inputs, g_logits)
    _adam(state.icm, state.icm_grad, state.icm_adam, cfg.lr if cfg.icm_lr is None else cfg.icm_lr)

    # 3. Total reward (eq. 20), (B,); float64 in either dtype, as the library's total_reward.
    R = total_reward(r_e, r_i, cfg.e_scale, cfg.i_scale)

    # 4. Double DQN target (eq. 3-4): the online network picks a* on s2, the target network
    #    values it; no bootstrap where the episode terminated (a truncation bootstraps).
    q_next_online, _, _ = _dueling_q(state.q_layers, s2)
    q_next_target, _, _ = _dueling_q(state.q_target_layers, s2)
    a_star = np.argmax(q_next_online, axis=1)
    y = R + cfg.gamma * np.where(terminated, 0.0, q_next_target[rows, a_star])

    # 5. Weighted TD loss (eq. 24) of Q(s, a) against the constant y.
    q, q_inputs, advantage = _dueling_q(state.q_layers, s)  # (B, n)
    td = q[rows, a] - y  # delta (B,)
    td_loss = float((w * (0.5 * td**2)).sum() / B)
    #    dL/dQ(s_i, a_i) = w_i delta_i / B, zero for the actions not taken; (B, n).
    g_q = np.zeros_like(q)
    g_q[rows, a] = td * w / B
    #    Through eq. 11, Q = V + A - max_a' A: dL/dV = sum_a dL/dQ and
    #    dL/dA = dL/dQ - dL/dV onehot(argmax A) (ties: the first maximal action).
    g_head = np.empty((B, 1 + n), dtype=dtype)  # dL/d[V | A]
    g_head[:, 0] = np.sum(g_q, axis=1)
    g_head[:, 1:] = g_q
    g_head[rows, 1 + np.argmax(advantage, axis=1)] -= g_head[:, 0]
    _mlp_backward(state.q_layers, state.q_grad_layers, q_inputs, g_head)

    # 6. Adam on the Q network.
    _adam(state.q, state.q_grad, state.q_adam, cfg.lr)

    # 7. New priorities p_i = (|delta_i| + eps)^alpha for the slots drawn.
    state.replay.update_priorities(idx, td)

    # 8. Copy the online network into the target network every target_replace_iter updates.
    state.learn_steps += 1
    if state.learn_steps % cfg.target_replace_iter == 0:
        state.q_target[...] = state.q

    return {
        "td_loss": td_loss,
        "q_max": float(q.max(axis=1).mean()),
        "intrinsic": float(np.mean(r_i)),
        "icm_forward": icm_forward,
        "icm_inverse": icm_inverse,
    }


def _mlp(layers: Sequence[Layer], x: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
    """Linear layers with ReLUs between them on ``x`` (B, n_in): the output, each layer's input."""
    inputs = []
    for i, (W, b) in enumerate(layers):
        inputs.append(x)
        x = x @ W
        x += b  # in place, here and below: no new arrays
        if i < len(layers) - 1:
            np.maximum(x, 0.0, out=x)  # ReLU
    return x, inputs


def _mlp_backward(
    layers: Sequence[Layer], grads: Sequence[Layer], inputs: list[np.ndarray], g: np.ndarray
) -> None:
    """Backward pass of :func:`_mlp` from ``g = dL/dy``: ``dL/dW``, ``dL/db`` into ``grads``."""
    for i in reversed(range(len(layers))):
        (W, _), (dW, db), x = layers[i], grads[i], inputs[i]
        dW[...] = x.T @ g  # (n_in, n_out)
        db[...] = np.ones(len(x), dtype=x.dtype) @ g  # 1^T g, as the library (g.sum(0) can differ)
        if i > 0:
            g = g @ W.T
            g *= x > 0  # dL/dx through the ReLU whose output x is


def _dueling_q(
    layers: Sequence[Layer], x: np.ndarray
) -> tuple[np.ndarray, list[np.ndarray], np.ndarray]:
    """Q (B, n) of the dueling network (eq. 11, max), each layer's input, and A (B, n)."""
    out, inputs = _mlp(layers, x)  # [V | A], (B, 1 + n)
    v, advantage = out[:, 0], out[:, 1:]
    return v[:, None] + advantage - advantage.max(axis=1, keepdims=True), inputs, advantage


def _adam(theta: np.ndarray, g: np.ndarray, adam: AdamMoments, lr: float) -> None:
    """One Adam step on the flat vector ``theta`` from its gradient ``g``, in place."""
    b1, b2 = ADAM_BETAS
    adam.t += 1
    adam.m *= b1  # m <- b1 m + (1 - b1) g
    adam.m += (1.0 - b1) * g
    adam.v *= b2  # v <- b2 v + (1 - b2) g^2
    adam.v += (1.0 - b2) * (g * g)
    # theta -= lr m_hat / (sqrt(v_hat) + eps) with m_hat = m / (1 - b1^t) and
    # v_hat = v / (1 - b2^t): the bias corrections folded into scalars, as the library does.
    bc1, bc2 = 1.0 - b1**adam.t, 1.0 - b2**adam.t
    theta -= (lr / bc1) * (adam.m / (np.sqrt(adam.v) / math.sqrt(bc2) + ADAM_EPS))
    if adam.t % FLUSH_EVERY == 0:
        for x in (adam.m, adam.v):
            x[np.abs(x) < 1e8 * float(np.finfo(x.dtype).tiny)] = 0.0


def _views(flat: np.ndarray, *networks: Sequence[int]) -> list[list[Layer]]:
    """For each network of layer widths ``sizes``, its ``(W, b)`` as views into ``flat``."""
    out, i = [], 0
    for sizes in networks:
        layers = []
        for n_in, n_out in itertools.pairwise(sizes):
            W = flat[i : i + n_in * n_out].reshape(n_in, n_out)
            layers.append((W, flat[i + n_in * n_out : i + (n_in + 1) * n_out]))
            i += (n_in + 1) * n_out
        out.append(layers)
    if flat.shape != (i,):
        raise ValueError(f"a flat weight vector of shape {flat.shape} does not fit {networks}")
    return out
