"""The divergence guard of :func:`~curiousq.agents.train`.

Training stops with :class:`DivergenceError` when an update's statistics grow
absurdly large for the rewards seen (see :data:`DIVERGENCE_FACTOR`), or when
a network's parameters or optimiser state stop being finite. The statistics
are the scalars every update returns anyway (the batch mean of ``max_a Q``,
the TD loss, the curiosity reward and the ICM's losses), so the check costs
a few comparisons per update; the finiteness scan of the parameters and
Adam's moments runs once per episode. A tabular agent has no networks and
reports no updates: its own updates refuse to overflow.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from curiousq.agents.agent import NonFiniteError

DIVERGENCE_FACTOR = 1e4
"""Default of ``train(divergence_factor=...)``: how far past the reward scale is absurd.

The largest |Q| any policy can have with rewards bounded by ``R`` is
``R / (1 - gamma)``. Training stops with :class:`DivergenceError` when the
batch mean of ``max_a Q`` exceeds ``limit = DIVERGENCE_FACTOR * R / (1 - gamma)``,
the TD loss or one of the ICM's losses exceeds ``limit ** 2`` (the squared
error of such an error), or the curiosity reward of a step, ``i_scale r_i``,
exceeds ``DIVERGENCE_FACTOR * R``.
"""


class DivergenceError(NonFiniteError):
    """Q-values or a loss grew absurdly large, or the optimiser's state stopped being finite.

    A :class:`~curiousq.agents.NonFiniteError` (code that catches that one
    catches this one too): the values are still finite, but training has
    diverged and would only go on to overflow.
    """


class DivergenceGuard:
    """The guard of one :func:`~curiousq.agents.train` call (see its ``divergence_factor``).

    The reward scale ``R`` is the largest ``|e_scale r_e| + |i_scale b|``
    (eq. 20 on absolute values) of the steps so far, at least 1, with ``r_e``
    the environment's reward and ``b`` the count bonus (eq. 18): both are
    bounded by the environment and the config. The curiosity reward (eq. 23)
    is not part of ``R``: it is a network's output, and it grows without
    bound when the ICM diverges (a scale that grew with it would let every
    other check pass). It is checked against ``factor * R`` instead.

    ``check_update`` compares an update's statistics with the limits,
    ``check_state`` the networks' finiteness after an episode.

    ``see_reward`` only notes a step's rewards: they are folded into ``R``
    after every episode, and before an update is called diverged. An
    update within the limits of a smaller ``R`` is within those of the true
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
        self.last_update: tuple[int, int] | None = None  # (episode, step) of the last update
        self.state = network_state(agent)  # the vectors check_state scans, found once

    def see_reward(self, extrinsic: float, intrinsic: float) -> None:
        """Note the rewards ``r_e`` and ``b`` (the count bonus) of one step."""
        self._extrinsic.append(extrinsic)
        self._intrinsic.append(intrinsic)

    def fold_rewards(self) -> None:
        """Bring the reward scale ``R`` up to date with every step noted so far."""
        e, i = self.e_scale, self.i_scale
        for r_e, b in zip(self._extrinsic, self._intrinsic, strict=True):
            self.reward_scale = max(self.reward_scale, e * abs(r_e) + i * abs(b))  # eq. 20
        self._extrinsic.clear()
        self._intrinsic.clear()

    def _beyond(self, out: dict[str, float]) -> str | None:
        """What in the statistics ``out`` of one update is past its limit (None: nothing)."""
        reward_limit = self.factor * self.reward_scale  # type: ignore[operator]
        limit = reward_limit * self.horizon  # of |Q|; its square bounds the losses
        # The ICM first: a diverged curiosity reward also inflates the TD target.
        curiosity = self.i_scale * abs(out.get("intrinsic", 0.0))
        forward, inverse = out.get("icm_forward", 0.0), out.get("icm_inverse", 0.0)
        icm = curiosity > reward_limit or max(forward, inverse) > limit * limit
        if not icm and abs(out["q_max"]) <= limit and out["td_loss"] <= limit * limit:
            return None
        why = f"divergence_factor {self.factor:g} x reward scale {self.reward_scale:.3g}"
        if icm:
            return (
                f"the ICM diverged: batch mean curiosity reward i_scale r_i {curiosity:.3g}, "
                f"ICM losses forward {forward:.3g} and inverse {inverse:.3g}, beyond the limits "
                f"{reward_limit:.3g} for a reward ({why}) and {limit * limit:.3g} for a loss; "
                "lower icm_lr (or lr)"
            )
        return (
            f"batch mean max Q {out['q_max']:.3g}, TD loss {out['td_loss']:.3g}, beyond the "
            f"limit |Q| <= {limit:.3g} ({why} / (1 - gamma)); lower lr or turn on grad_clip"
        )

    def check_update(self, out: dict[str, float], episode: int, step: int) -> None:
        """Scalars of one update against the limits (a few comparisons: nothing per batch)."""
        self.last_update = (episode, step)
        if self.factor is None or self._beyond(out) is None:  # with the scale so far
            return
        self.fold_rewards()  # the true scale, at least the one so far
        what = self._beyond(out)
        if what is not None:
            raise DivergenceError(f"training diverged in episode {episode} at step {step}: {what}")

    def check_state(self, episode: int) -> None:
        """After an episode: its rewards folded in, the networks' parameters and moments finite.

        The message names the step of the episode's last update, the first
        moment the state could have stopped being finite.
        """
        self.fold_rewards()
        for name, array in self.state:
            if not np.isfinite(array).all():
                where = f"episode {episode}"
                if self.last_update is not None:
                    last_episode, step = self.last_update
                    where += f" at step {step}" if last_episode == episode else " (no update in it)"
                raise DivergenceError(
                    f"training diverged in {where}: {name} holds NaN or inf after the update "
                    "(lower lr or icm_lr, or turn on grad_clip)"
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
