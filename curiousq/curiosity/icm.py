r"""The Intrinsic Curiosity Module (ICM) of Pathak et al. (2017), as the paper uses it.

Three small networks and one reward (paper section 3.2, eq. 19-23 and 25-26):

- a feature map :math:`\phi`: the **identity** on the raw state by default, as
  in the paper's models (forward model "7 x 64 x 3" = state 3 + one-hot
  action 4 -> 64 -> next state 3; inverse model "6 x 64 x 4" = state 3 +
  next state 3 -> 64 -> 4 action logits), or a learned MLP encoder;
- the **forward model** (eq. 19) :math:`\hat\phi(s_{t+1}) = f(\phi(s_t), a_t)`
  with loss (eq. 25) :math:`L_F = \tfrac12 \lVert \hat\phi(s_{t+1}) - \phi(s_{t+1}) \rVert^2`;
- the **inverse model** (eq. 21-22) :math:`\hat a_t = g(\phi(s_t), \phi(s_{t+1}))`
  with the cross-entropy loss (eq. 26) :math:`L_I = -\log \hat a_{t, a_t}`;
- the overall loss :math:`L = (1 - \beta) L_I + \beta L_F` (the paper's
  "Formula 21" with :math:`\beta = 0.8`, the share of the forward loss);
- the **curiosity reward** (eq. 23)
  :math:`r^{int}_t = \frac{\eta}{2} \lVert \hat\phi(s_{t+1}) - \phi(s_{t+1}) \rVert^2`,
  i.e. ``eta`` times the forward model's per-sample loss.

The reward is a number handed to the agent, not a loss of the Q network:
nothing back-propagates from the Q network into the ICM or the other way
round. The ICM is trained with its own Adam optimiser on the same replayed
batches as the Q network (:meth:`ICM.update`).

The guide's curiosity page says what a learned encoder learns from (the
``train_encoder_with_forward`` switch) and why the curiosity reward fades on
the paper's raw state.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from curiousq import equations
from curiousq.equations import core
from curiousq.nn import Adam, Module, load_state_dict, mlp
from curiousq.nn.module import check_dtype
from curiousq.rng import make_rng
from curiousq.validate import check_nbytes, finite_number, float_array, positive_int


class ICMNetworks(Module):
    """The ICM's networks in one flat parameter buffer (so one Adam serves them all).

    Children, in order: ``"encoder"`` (only when learned), ``"forward"``,
    ``"inverse"``. Parameter keys are prefixed accordingly, e.g.
    ``"forward.0.W"``. This container is not itself a network with a
    ``forward``; :class:`ICM` calls its children.
    """

    def __init__(
        self, encoder: Module | None, forward_model: Module, inverse_model: Module
    ) -> None:
        super().__init__()
        children = [("forward", forward_model), ("inverse", inverse_model)]
        if encoder is not None:
            children.insert(0, ("encoder", encoder))
        self.encoder, self.forward_model, self.inverse_model = encoder, forward_model, inverse_model
        self._own_children(children)


class ICM:
    r"""Intrinsic curiosity module: forward model, inverse model, curiosity reward.

    Parameters
    ----------
    obs_dim : int
        Length of a (vector) observation.
    n_actions : int
        Number of discrete actions.
    encoder : None or sequence of int, default None
        ``None``: :math:`\phi` is the identity (the paper). A sequence of
        widths, e.g. ``(32, 16)``: a learned MLP encoder
        ``obs_dim -> 32 -> 16`` with ReLU between the layers and a linear
        output; the features then have ``encoder[-1]`` entries.
    hidden : int, default 64
        Width of the hidden layer of the forward and inverse models (the
        paper's 64).
    train_encoder_with_forward : bool, default False
        Whether the forward loss also trains the learned encoder (module
        docstring). Ignored without an encoder.
    beta : float in [0, 1], default 0.8
        Share of the forward loss in the overall loss (Table 1).
    eta : float >= 0, default 1.0
        Weight of the curiosity reward (eq. 23). The paper names it but gives
        no value; :class:`curiousq.agents.AgentConfig` chooses one.
    lr : float > 0, default 1e-4
        Adam's step size (the paper's learning rate; the paper gives the ICM
        no separate one).
    dtype : float64 (default) or float32
    seed : int, optional; rng : numpy.random.Generator, optional
        Source of the initial weights (encoder, then forward, then inverse model).

    Attributes
    ----------
    networks : ICMNetworks
        All parameters (``networks.flat_params``) and gradients.
    optimizer : Adam
    feature_dim : int

    Examples
    --------
    >>> icm = ICM(3, 4, seed=0)
    >>> rng = np.random.default_rng(1)
    >>> s, s2 = rng.uniform(-1, 1, (8, 3)), rng.uniform(-1, 1, (8, 3))
    >>> a = rng.integers(0, 4, 8)
    >>> icm.intrinsic_reward(s, a, s2).shape
    (8,)
    >>> losses = icm.update(s, a, s2)
    >>> sorted(losses)
    ['forward', 'inverse', 'total']
    >>> bool(np.isclose(losses["total"], 0.2 * losses["inverse"] + 0.8 * losses["forward"]))
    True
    """

    def __init__(
        self,
        obs_dim: int,
        n_actions: int,
        *,
        encoder: Sequence[int] | None = None,
        hidden: int = 64,
        train_encoder_with_forward: bool = False,
        beta: float = 0.8,
        eta: float = 1.0,
        lr: float = 1e-4,
        dtype: object = np.float64,
        seed: int | None = None,
        rng: np.random.Generator | None = None,
    ) -> None:
        self.obs_dim = positive_int(obs_dim, "obs_dim")
        self.n_actions = positive_int(n_actions, "n_actions")
        self.hidden = positive_int(hidden, "hidden")
        self.dtype = check_dtype(dtype)
        self.beta = finite_number(beta, "beta", low=0.0, high=1.0)
        self.eta = finite_number(eta, "eta", low=0.0)
        if not isinstance(train_encoder_with_forward, bool):
            raise TypeError(
                f"train_encoder_with_forward must be a bool, got {train_encoder_with_forward!r}"
            )
        self.train_encoder_with_forward = train_encoder_with_forward
        generator = make_rng(seed, rng)

        encoder_net = None
        if encoder is not None:
            widths = [positive_int(w, "encoder width") for w in encoder]
            if not widths:
                raise ValueError("encoder must list at least one width, or be None")
            encoder_net = mlp([self.obs_dim, *widths], rng=generator, dtype=self.dtype)
        self.encoder_sizes = None if encoder is None else tuple(widths)
        self.feature_dim = self.obs_dim if encoder is None else widths[-1]
        f, n = self.feature_dim, self.n_actions
        check_nbytes(n * n * self.dtype.itemsize, f"the one-hot table of n_actions={n}")
        forward_model = mlp([f + n, self.hidden, f], rng=generator, dtype=self.dtype)  # eq. 19
        inverse_model = mlp([2 * f, self.hidden, n], rng=generator, dtype=self.dtype)  # eq. 21
        self.networks = ICMNetworks(encoder_net, forward_model, inverse_model)
        self.optimizer = Adam(self.networks, lr=lr)
        self._one_hot = np.eye(n, dtype=self.dtype)

    # ------------------------------------------------------------------ inputs
    def _check(
        self, obs: object, actions: object, next_obs: object
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = self._obs(obs, "obs")
        s2 = self._obs(next_obs, "next_obs")
        a = np.asarray(actions)
        if not np.issubdtype(a.dtype, np.integer):
            raise TypeError(f"actions must be integers, got dtype {a.dtype}")
        if a.shape != (s.shape[0],) or s2.shape != s.shape:
            raise ValueError(
                f"obs (B, {self.obs_dim}), actions (B,) and next_obs (B, {self.obs_dim}) "
                f"must agree, got {s.shape}, {a.shape}, {s2.shape}"
            )
        if a.size and (a.min() < 0 or a.max() >= self.n_actions):
            raise ValueError(f"actions must be in [0, {self.n_actions})")
        return s, a, s2

    def _obs(self, obs: object, name: str) -> np.ndarray:
        return float_array(obs, name, (None, self.obs_dim), dtype=self.dtype)

    # ---------------------------------------------------------------- forward
    def features(self, obs: np.ndarray) -> np.ndarray:
        r""":math:`\phi(s)` of a batch ``(B, obs_dim)``: the observation or the encoder's output."""
        obs = self._obs(obs, "obs")
        return obs if self.networks.encoder is None else self.networks.encoder.forward(obs)

    # The three helpers below take checked arrays (the public methods check them, or a
    # replay memory did when it stored them), so they call the networks through the
    # unchecked passes of the module contract (curiousq.nn.module).
    def _both_features(self, s: np.ndarray, s2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """phi(s) and phi(s') from one encoder pass over the stacked batch (one cache)."""
        if self.networks.encoder is None:
            return s, s2
        phi = self.networks.encoder._forward(np.concatenate([s, s2]))
        return phi[: s.shape[0]], phi[s.shape[0] :]

    def _predict_next(self, phi: np.ndarray, a: np.ndarray) -> np.ndarray:
        x = np.concatenate([phi, self._one_hot[a]], axis=1)
        return self.networks.forward_model._forward(x)

    def _action_logits(self, phi: np.ndarray, phi2: np.ndarray) -> np.ndarray:
        return self.networks.inverse_model._forward(np.concatenate([phi, phi2], axis=1))

    def predict_next(self, obs: np.ndarray, actions: np.ndarray) -> np.ndarray:
        r"""Eq. 19, the forward model: :math:`\hat\phi(s_{t+1})`, shape ``(B, feature_dim)``."""
        s, a, _ = self._check(obs, actions, obs)
        return self._predict_next(self.features(s), a)

    def action_probabilities(self, obs: np.ndarray, next_obs: np.ndarray) -> np.ndarray:
        r"""Eq. 21, the inverse model's action probabilities, shape ``(B, n_actions)``.

        :math:`\hat a_t = \mathrm{softmax}(g(\phi(s_t), \phi(s_{t+1})))`.
        """
        s, s2 = self._obs(obs, "obs"), self._obs(next_obs, "next_obs")
        phi, phi2 = self._both_features(s, s2)
        return np.exp(equations.log_softmax(self._action_logits(phi, phi2)))

    def intrinsic_reward(
        self, obs: np.ndarray, actions: np.ndarray, next_obs: np.ndarray
    ) -> np.ndarray:
        r"""Eq. 23, the curiosity reward of each transition.

        :math:`r^{int}_t = \frac{\eta}{2}\lVert \hat\phi(s_{t+1}) - \phi(s_{t+1})\rVert^2`.

        Parameters
        ----------
        obs, next_obs : array, shape (B, obs_dim)
        actions : int array, shape (B,)

        Returns
        -------
        array, shape (B,), float64
            No gradient is computed or kept; calling this changes nothing.
        """
        return self.intrinsic_reward_unchecked(*self._check(obs, actions, next_obs))

    def intrinsic_reward_unchecked(
        self, obs: np.ndarray, actions: np.ndarray, next_obs: np.ndarray
    ) -> np.ndarray:
        """:meth:`intrinsic_reward` without its checks, for arrays valid by construction.

        ``obs`` and ``next_obs`` must be finite arrays ``(B, obs_dim)`` of the
        ICM's dtype and ``actions`` an int array ``(B,)`` in range. Nothing is
        checked; same result, bit for bit, as :meth:`intrinsic_reward`.
        """
        phi, phi2 = self._both_features(obs, next_obs)
        # eq. 23 as equations.curiosity_reward computes it
        return self.eta * core.forward_loss(self._predict_next(phi, actions), phi2, "none")

    def losses(
        self, obs: np.ndarray, actions: np.ndarray, next_obs: np.ndarray
    ) -> dict[str, float]:
        """The forward (eq. 25), inverse (eq. 26) and overall losses, without gradients."""
        s, a, s2 = self._check(obs, actions, next_obs)
        phi, phi2 = self._both_features(s, s2)
        l_forward = equations.forward_loss(self._predict_next(phi, a), phi2)
        l_inverse = equations.inverse_loss(self._action_logits(phi, phi2), a)
        total = equations.icm_loss(l_inverse, l_forward, self.beta)
        return {"forward": float(l_forward), "inverse": float(l_inverse), "total": float(total)}

    # --------------------------------------------------------------- learning
    def loss_and_grad(
        self, obs: np.ndarray, actions: np.ndarray, next_obs: np.ndarray
    ) -> dict[str, float]:
        r"""The losses of :meth:`losses`; adds :math:`\partial L / \partial\theta` to the gradients.

        ``L = (1 - beta) L_I + beta L_F``. The forward loss trains the forward
        model (and, with ``train_encoder_with_forward``, the encoder through
        both :math:`\phi(s_t)` and :math:`\phi(s_{t+1})`); the inverse loss
        trains the inverse model and the encoder. Call
        ``networks.zero_grad()`` first (as :meth:`update` does).
        """
        losses, _ = self._loss_and_grad(*self._check(obs, actions, next_obs))
        return losses

    def _loss_and_grad(
        self, s: np.ndarray, a: np.ndarray, s2: np.ndarray
    ) -> tuple[dict[str, float], np.ndarray]:
        """:meth:`loss_and_grad` on checked arrays; also returns the per-sample forward error."""
        nets, beta, f = self.networks, self.beta, self.feature_dim
        phi, phi2 = self._both_features(s, s2)
        pred = self._predict_next(phi, a)
        per_sample = core.forward_loss(pred, phi2, "none")  # eq. 25 for each transition
        l_forward = core.reduce(per_sample, "mean")
        g_pred = core.forward_loss_grad(pred, phi2)
        logits = self._action_logits(phi, phi2)
        log_probs = core.log_softmax(logits)
        l_inverse = core.inverse_loss(log_probs, a, "mean")  # eq. 26
        g_logits = core.inverse_loss_grad(log_probs, a).astype(logits.dtype, copy=False)
        # The gradients are ours, of the outputs just computed: the unchecked passes again.
        if nets.encoder is None:  # nothing below the models to train: skip their input gradients
            nets.forward_model._backward_params(beta * g_pred)
            nets.inverse_model._backward_params((1.0 - beta) * g_logits)
        else:
            g_forward_in = nets.forward_model._backward(beta * g_pred)
            g_inverse_in = nets.inverse_model._backward((1.0 - beta) * g_logits)
            g_phi, g_phi2 = g_inverse_in[:, :f], g_inverse_in[:, f:]
            if self.train_encoder_with_forward:
                g_phi = g_phi + g_forward_in[:, :f]  # through the forward model's input
                g_phi2 = g_phi2 - beta * g_pred  # through the target phi(s')
            nets.encoder._backward_params(np.concatenate([g_phi, g_phi2]))
        l_inverse = float(l_inverse)
        total = (1.0 - beta) * l_inverse + beta * l_forward  # equations.icm_loss, on floats
        losses = {"forward": l_forward, "inverse": l_inverse, "total": total}
        return losses, self.eta * per_sample  # eq. 23: eta times the per-sample forward loss

    def update(
        self, obs: np.ndarray, actions: np.ndarray, next_obs: np.ndarray
    ) -> dict[str, float]:
        """One Adam step on the overall ICM loss for this batch; returns the losses before it."""
        return self.reward_and_update(obs, actions, next_obs)[1]

    def reward_and_update(
        self, obs: np.ndarray, actions: np.ndarray, next_obs: np.ndarray
    ) -> tuple[np.ndarray, dict[str, float]]:
        """The curiosity reward of the batch (eq. 23), then one Adam step on it.

        Equal to :meth:`intrinsic_reward` followed by :meth:`update` on the
        same batch, with one forward pass instead of two: the reward is
        computed with the parameters *before* the step.

        Returns
        -------
        reward : array (B,)
        losses : dict with ``"forward"``, ``"inverse"``, ``"total"`` (before the step)
        """
        return self.reward_and_update_unchecked(*self._check(obs, actions, next_obs))

    def reward_and_update_unchecked(
        self, obs: np.ndarray, actions: np.ndarray, next_obs: np.ndarray
    ) -> tuple[np.ndarray, dict[str, float]]:
        """:meth:`reward_and_update` without its checks, for a learner's inner loop.

        ``obs`` and ``next_obs`` must be finite arrays ``(B, obs_dim)`` of the
        ICM's dtype and ``actions`` an int array ``(B,)`` in range, as a replay
        memory that checked each transition when it stored it returns them.
        Nothing is checked. Same result, bit for bit, as :meth:`reward_and_update`.
        """
        s, a, s2 = obs, actions, next_obs
        self.networks.zero_grad()
        losses, reward = self._loss_and_grad(s, a, s2)
        self.optimizer.step()
        return reward, losses

    # ------------------------------------------------------------ checkpoints
    def state_dict(self) -> dict[str, np.ndarray]:
        """Parameters (``"param.<name>"``) and Adam state (``"adam.m"``, ...), plain arrays."""
        state = {f"param.{k}": v.copy() for k, v in self.networks.parameters().items()}
        state.update({f"adam.{k}": v for k, v in self.optimizer.state_dict().items()})
        return state

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        """Restore :meth:`state_dict` (same architecture and dtype, checked first)."""
        params = {k[len("param.") :]: v for k, v in state.items() if k.startswith("param.")}
        adam = {k[len("adam.") :]: v for k, v in state.items() if k.startswith("adam.")}
        load_state_dict(self.networks, params, source="ICM state")
        self.optimizer.load_state_dict(adam)

    def __repr__(self) -> str:
        enc = "identity" if self.encoder_sizes is None else f"mlp{self.encoder_sizes}"
        return (
            f"ICM(obs_dim={self.obs_dim}, n_actions={self.n_actions}, encoder={enc}, "
            f"hidden={self.hidden}, beta={self.beta}, eta={self.eta}, dtype={self.dtype})"
        )
