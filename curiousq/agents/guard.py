"""The divergence guard of :func:`~curiousq.agents.train`.

Training stops with :class:`DivergenceError` when the Q-values or the TD loss
grow absurdly large for the rewards seen (see :data:`DIVERGENCE_FACTOR`), or
when a network's parameters or optimiser state stop being finite. A tabular
agent has no networks and reports no updates: its own updates refuse to
overflow.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from curiousq.agents.agent import NonFiniteError
from curiousq.equations import total_reward

DIVERGENCE_FACTOR = 1e4
"""Default of ``train(divergence_factor=...)``: how far past the reward scale is absurd.

The largest |Q| any policy can have with rewards bounded by ``R`` is
``R / (1 - gamma)``. Training stops with :class:`DivergenceError` when the
batch mean of ``max_a Q`` exceeds ``DIVERGENCE_FACTOR`` times that bound, or
the TD loss exceeds its square (the squared error of such a TD error).
"""


class DivergenceError(NonFiniteError):
    """Q-values or the TD loss grew absurdly large, or the optimiser's state stopped being finite.

    A :class:`~curiousq.agents.NonFiniteError` (code that catches that one
    catches this one too): the values are still finite, but training has
    diverged and would only go on to overflow.
    """


class DivergenceGuard:
    """The guard of one :func:`~curiousq.agents.train` call (see its ``divergence_factor``).

    The reward scale ``R`` is the largest ``|e_scale r_e| + |i_scale r_i|``
    (eq. 20 on absolute values) of the steps so far, at least 1;
    ``check_update`` compares an update's statistics with
    ``factor * R / (1 - gamma)``, ``check_state`` the networks' finiteness.

    ``see_reward`` only notes a step's rewards: they are folded into ``R``
    after every episode, and before an update is called diverged. An
    update within the limit of a smaller ``R`` is within that of the true
    one, so the outcome is that of folding every step, without eq. 20 per step.
    """

    def __init__(self, agent: Any, factor: float | None) -> None:
        cfg = agent.config
        self.agent, self.factor = agent, factor
        self.horizon = 1.0 / max(1.0 - float(cfg.gamma), 1e-3)  # R / (1 - gamma) bounds |Q|
        self.e_scale, self.i_scale = abs(float(cfg.e_scale)), abs(float(cfg.i_scale))
        self.reward_scale = 1.0
        self._extrinsic: list[float] = []  # the rewards of the steps not folded in yet
        self._intrinsic: list[float] = []

    def see_reward(self, extrinsic: float, intrinsic: float) -> None:
        """Note the rewards ``r_e``, ``r_i`` of one step."""
        self._extrinsic.append(extrinsic)
        self._intrinsic.append(intrinsic)

    def fold_rewards(self) -> None:
        """Bring the reward scale ``R`` up to date with every step noted so far."""
        if self._extrinsic:
            r = total_reward(
                np.abs(self._extrinsic), np.abs(self._intrinsic), self.e_scale, self.i_scale
            )
            self.reward_scale = float(np.fmax.reduce(r, initial=self.reward_scale))
            self._extrinsic.clear()
            self._intrinsic.clear()

    def _beyond(self, out: dict[str, float]) -> bool:
        limit = self.factor * self.reward_scale * self.horizon  # type: ignore[operator]
        return abs(out["q_max"]) > limit or out["td_loss"] > limit * limit

    def check_update(self, out: dict[str, float], episode: int, step: int) -> None:
        """Scalars of one update against the limit (two comparisons: nothing per batch)."""
        if self.factor is None:
            return
        self.see_reward(0.0, out.get("intrinsic", 0.0))
        if not self._beyond(out):  # with the scale so far, at most the true one
            return
        self.fold_rewards()
        if self._beyond(out):
            limit = self.factor * self.reward_scale * self.horizon
            raise DivergenceError(
                f"training diverged in episode {episode} at step {step}: batch mean max Q "
                f"{out['q_max']:.3g}, TD loss {out['td_loss']:.3g}, beyond the limit |Q| <= "
                f"{limit:.3g} (divergence_factor {self.factor:g} x reward scale "
                f"{self.reward_scale:.3g} / (1 - gamma)); lower lr or turn on grad_clip"
            )

    def check_state(self, episode: int) -> None:
        """After an episode: its rewards folded in, the networks' parameters and moments finite."""
        self.fold_rewards()
        for name, array in network_state(self.agent):
            if not np.isfinite(array).all():
                raise DivergenceError(
                    f"training diverged in episode {episode}: {name} holds NaN or inf"
                )


def network_state(agent: Any) -> list[tuple[str, np.ndarray]]:
    """The parameter and optimiser vectors of a deep agent's networks (``online``,
    ``optimizer``, ``icm``, where present; none for a table)."""
    out = []
    icm = getattr(agent, "icm", None)
    for owner, net, opt in (
        ("Q network", getattr(agent, "online", None), getattr(agent, "optimizer", None)),
        ("ICM", *((icm.networks, icm.optimizer) if icm is not None else (None, None))),
    ):
        if net is not None:
            out.append((f"the {owner}'s parameters", net.flat_params))
        for moment in ("m", "v"):
            if opt is not None and hasattr(opt, moment):
                out.append((f"the {owner}'s Adam state {moment}", getattr(opt, moment)))
    return out
