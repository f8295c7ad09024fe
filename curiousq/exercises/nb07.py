"""Notebook 07 (curiosity, the ICM): the exercises.

Besides the "write it" exercises of eq. 19, 21, 23, 25, 26 and the overall
ICM loss, one that works inside the ICM:

``icm_losses`` (build it)
    The student subclasses :class:`LossSeamICM`, an :class:`~curiousq.curiosity.ICM`
    (identity features, the paper's) whose update takes its two losses and
    their gradients from two overridable methods, ``forward_loss_and_grad``
    (eq. 25) and ``inverse_loss_and_grad`` (eq. 26). The seam: the ICM's public
    ``loss_and_grad`` and ``reward_and_update_unchecked`` (which ``update`` and
    the agent call) are overridden to use them; the networks, the backward
    passes through them and Adam are the library's. The outcome: trained on
    the transitions of a small map, the curiosity reward of those
    transitions falls.
"""

from __future__ import annotations

import numpy as np

from curiousq import equations
from curiousq.agents import make_env
from curiousq.curiosity import ICM
from curiousq.envs import random_map
from curiousq.equations import core
from curiousq.exercises.engine import Exercise


def _forward_case(rng):
    b, d = int(rng.integers(1, 6)), int(rng.integers(1, 6))
    return {"pred": rng.normal(size=(b, d)), "target": rng.normal(size=(b, d))}


def _inverse_case(rng):
    b, n = int(rng.integers(1, 6)), int(rng.integers(2, 6))
    return {"logits": rng.normal(size=(b, n)) * 5, "actions": rng.integers(0, n, size=b)}


def _curiosity_case(rng):
    case = _forward_case(rng)
    return {"phi_next": case["target"], "phi_next_hat": case["pred"], "eta": rng.uniform(0, 2)}


def _icm_case(rng):
    return {
        "l_inverse": rng.exponential(size=3),
        "l_forward": rng.exponential(size=3),
        "beta": float(rng.uniform(0, 1)),
    }


# edge cases: several samples and features (so 1/B and the sum over features show), and
# logits of order 1e3 (a softmax without the max subtracted overflows)
_FORWARD_EDGE = {
    "pred": np.array([[0.5, -1.0, 2.0], [0.0, 0.0, 1.0], [1.0, 2.0, -1.0]]),
    "target": np.array([[0.0, 0.0, 1.0], [1.0, 1.0, 1.0], [1.0, 0.0, 0.0]]),
}
_BIG_LOGITS = np.array([[1000.0, 998.0, 1001.0, -5.0], [3.0, 1.0, 2.0, 0.0], [0.5, 0.0, -0.5, 2.0]])
_INVERSE_EDGE = {"logits": _BIG_LOGITS, "actions": np.array([0, 2, 3])}


def _fl_no_half(pred, target):
    return float(np.mean(np.sum((pred - target) ** 2, axis=-1)))


def _fl_mean_features(pred, target):
    return float(np.mean(0.5 * np.mean((pred - target) ** 2, axis=-1)))


def _fl_sum_batch(pred, target):
    return float(np.sum(0.5 * np.sum((pred - target) ** 2, axis=-1)))


def _naive_log_softmax(logits):
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        e = np.exp(logits)
        return np.log(e / e.sum(axis=-1, keepdims=True))


def _il_naive(logits, actions):
    return float(-np.mean(_naive_log_softmax(logits)[np.arange(len(actions)), actions]))


def _il_sign(logits, actions):
    return -equations.inverse_loss(logits, actions)


def _il_sum(logits, actions):
    return equations.inverse_loss(logits, actions, "sum")


def _il_max_only(logits, actions):  # log-sum-exp replaced by the max
    z = logits - logits.max(axis=-1, keepdims=True)
    return float(-np.mean(z[np.arange(len(actions)), actions]))


def _cr_no_half(phi_next, phi_next_hat, eta):
    return eta * np.sum((phi_next_hat - phi_next) ** 2, axis=-1)


def _cr_no_eta(phi_next, phi_next_hat, eta):
    return 0.5 * np.sum((phi_next_hat - phi_next) ** 2, axis=-1)


def _cr_mean(phi_next, phi_next_hat, eta):
    return float(np.mean(eta / 2 * np.sum((phi_next_hat - phi_next) ** 2, axis=-1)))


def _icm_swapped(l_inverse, l_forward, beta):
    return beta * l_inverse + (1 - beta) * l_forward


def _icm_no_complement(l_inverse, l_forward, beta):
    return l_inverse + beta * l_forward


# ------------------------------------------------------------------ eq. 19 and eq. 21


class LinearNet:
    """A stand-in network for eq. 19 and 21: ``x -> x @ W + b`` (any callable works)."""

    def __init__(self, W: np.ndarray, b: np.ndarray) -> None:
        self.W, self.b = np.asarray(W, dtype=np.float64), np.asarray(b, dtype=np.float64)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] != self.W.shape[0]:
            raise ValueError(f"this network takes inputs (B, {self.W.shape[0]}), got {x.shape}")
        return x @ self.W + self.b

    def __repr__(self) -> str:
        return f"LinearNet({self.W.shape[0]} -> {self.W.shape[1]})"


def _forward_model_case(rng):
    b, d, n = int(rng.integers(1, 6)), int(rng.integers(1, 5)), int(rng.integers(2, 6))
    f = LinearNet(rng.normal(size=(d + n, d)), rng.normal(size=d))
    return {
        "f": f,
        "phi": rng.normal(size=(b, d)),
        "actions": rng.integers(0, n, size=b),
        "n_actions": n,
    }


_FM_EDGE = {  # distinct actions, a network that tells every input apart
    "f": LinearNet(np.arange(1.0, 22.0).reshape(7, 3) / 7, np.array([0.5, -0.5, 0.0])),
    "phi": np.array([[0.2, -0.4, 1.0], [0.0, 0.5, -1.0], [1.0, 1.0, 1.0]]),
    "actions": np.array([3, 0, 1]),
    "n_actions": 4,
}


def _fm_action_column(f, phi, actions, n_actions):  # the index, not the one-hot vector
    x = np.concatenate(
        [phi, actions[:, None].astype(float), np.zeros((len(phi), n_actions - 1))], 1
    )
    return f(x)


def _fm_one_hot_first(f, phi, actions, n_actions):
    return f(np.concatenate([np.eye(n_actions)[actions], phi], axis=1))


def _fm_no_network(f, phi, actions, n_actions):  # the identity dynamics s' = s
    return phi.copy()


def _inverse_model_case(rng):
    b, d, n = int(rng.integers(1, 6)), int(rng.integers(1, 5)), int(rng.integers(2, 6))
    g = LinearNet(rng.normal(size=(2 * d, n)) * 3, rng.normal(size=n))
    return {"g": g, "phi": rng.normal(size=(b, d)), "phi_next": rng.normal(size=(b, d))}


_IM_EDGE = {  # logits of order 1e3: the softmax must subtract the max
    "g": LinearNet(
        np.array(
            [[400.0, -300.0, 10.0], [0.0, 500.0, -20.0], [100.0, 0.0, 300.0], [5.0, 1.0, 0.0]]
        ),
        np.array([0.0, 1.0, -1.0]),
    ),
    "phi": np.array([[1.0, 1.0], [2.0, 0.5]]),
    "phi_next": np.array([[2.0, 0.0], [1.0, 3.0]]),
}
_IM_SMALL = {  # small logits, so the order of the two inputs shows
    "g": LinearNet(
        np.array([[0.4, -0.3, 0.1], [0.0, 0.5, -0.2], [0.1, 0.0, 0.3], [0.5, 0.1, 0.0]]),
        np.array([0.0, 0.1, -0.1]),
    ),
    "phi": np.array([[1.0, -1.0], [0.5, 0.5]]),
    "phi_next": np.array([[0.0, 2.0], [-1.0, 1.0]]),
}


def _im_swapped(g, phi, phi_next):
    z = g(np.concatenate([phi_next, phi], axis=1))
    return np.exp(core.log_softmax(z))


def _im_logits(g, phi, phi_next):
    return g(np.concatenate([phi, phi_next], axis=1))


def _im_naive(g, phi, phi_next):
    z = g(np.concatenate([phi, phi_next], axis=1))
    with np.errstate(over="ignore", invalid="ignore"):
        e = np.exp(z)
        return e / e.sum(axis=1, keepdims=True)


# ------------------------------------------------------------------ the ICM's losses, built


class LossSeamICM(ICM):
    """An :class:`~curiousq.curiosity.ICM` whose two losses and gradients are overridable methods.

    Identity features only (the paper's ICM: ``encoder=None``). Override

    - ``forward_loss_and_grad(pred, target) -> (L_F, dL_F/dpred)``: eq. 25,
      ``pred`` and ``target`` of shape ``(B, d)``, the loss a float (the mean
      over the batch of half the squared error summed over features), the
      gradient ``(B, d)``;
    - ``inverse_loss_and_grad(logits, actions) -> (L_I, dL_I/dlogits)``: eq. 26,
      ``logits`` ``(B, n_actions)``, ``actions`` ints ``(B,)``, the loss the mean
      cross-entropy, the gradient ``(B, n_actions)``.

    The defaults are curiousq's. :meth:`loss_and_grad` and
    :meth:`reward_and_update_unchecked` (so :meth:`update`,
    :meth:`reward_and_update` and an agent using this ICM) back-propagate the
    two gradients, weighted ``beta`` and ``1 - beta``, through the library's
    forward and inverse models, and Adam makes the step. The curiosity reward
    stays eq. 23 of the library.
    """

    def __init__(self, obs_dim: int, n_actions: int, **options) -> None:
        if options.get("encoder") is not None:
            raise ValueError("LossSeamICM has the paper's identity features: encoder must be None")
        super().__init__(obs_dim, n_actions, **options)

    def forward_loss_and_grad(self, pred: np.ndarray, target: np.ndarray):
        """Eq. 25 and its gradient with respect to ``pred`` (curiousq's)."""
        return core.forward_loss(pred, target, "mean"), core.forward_loss_grad(pred, target)

    def inverse_loss_and_grad(self, logits: np.ndarray, actions: np.ndarray):
        """Eq. 26 and its gradient with respect to ``logits`` (curiousq's)."""
        log_probs = core.log_softmax(logits)
        return core.inverse_loss(log_probs, actions, "mean"), core.inverse_loss_grad(
            log_probs, actions
        )

    def _seam_loss_and_grad(self, s, a, s2):
        nets, beta = self.networks, self.beta
        pred = nets.forward_model.forward(np.concatenate([s, np.eye(self.n_actions)[a]], axis=1))
        logits = nets.inverse_model.forward(np.concatenate([s, s2], axis=1))
        l_forward, g_pred = self.forward_loss_and_grad(pred.copy(), s2.copy())
        l_inverse, g_logits = self.inverse_loss_and_grad(logits.copy(), a.copy())
        g_pred, g_logits = np.asarray(g_pred, dtype=float), np.asarray(g_logits, dtype=float)
        if g_pred.shape != pred.shape or g_logits.shape != logits.shape:
            raise ValueError(
                f"the gradients must have the shapes of pred {pred.shape} and logits "
                f"{logits.shape}, got {g_pred.shape} and {g_logits.shape}"
            )
        nets.forward_model.backward_params((beta * g_pred).astype(self.dtype))
        nets.inverse_model.backward_params(((1.0 - beta) * g_logits).astype(self.dtype))
        l_forward, l_inverse = float(l_forward), float(l_inverse)
        total = float(equations.icm_loss(l_inverse, l_forward, beta))
        reward = equations.curiosity_reward(s2, pred, self.eta)
        return {"forward": l_forward, "inverse": l_inverse, "total": total}, reward

    def loss_and_grad(self, obs, actions, next_obs):
        """The losses from the two methods; adds their gradients to ``networks``' gradients."""
        return self._seam_loss_and_grad(*self._check(obs, actions, next_obs))[0]

    def reward_and_update_unchecked(self, obs, actions, next_obs):
        """The curiosity reward (eq. 23) of the batch, then one Adam step on the two losses."""
        self.networks.zero_grad()
        losses, reward = self._seam_loss_and_grad(obs, actions, next_obs)
        self.optimizer.step()
        return reward, losses


def _losses_of(icm_class, pred, target, logits, actions):
    """Both methods of an ICM class on one case: ``(L_F, dL_F/dpred, L_I, dL_I/dlogits)``."""
    icm = icm_class(pred.shape[1], logits.shape[1], seed=0)
    l_f, g_f = icm.forward_loss_and_grad(pred, target)
    l_i, g_i = icm.inverse_loss_and_grad(logits, actions)
    return float(l_f), np.asarray(g_f), float(l_i), np.asarray(g_i)


def _apply_losses(icm_class, case):
    if not (isinstance(icm_class, type) and issubclass(icm_class, LossSeamICM)):
        raise TypeError("icm_losses: pass your class, a subclass of nb07.LossSeamICM")
    return _losses_of(icm_class, **case)


def _losses_case(rng):
    b, d, n = int(rng.integers(2, 6)), int(rng.integers(1, 5)), int(rng.integers(2, 6))
    return {
        "pred": rng.normal(size=(b, d)),
        "target": rng.normal(size=(b, d)),
        "logits": rng.normal(size=(b, n)) * 3,
        "actions": rng.integers(0, n, size=b),
    }


_LOSSES_EDGE = {
    "pred": _FORWARD_EDGE["pred"],
    "target": _FORWARD_EDGE["target"],
    "logits": _BIG_LOGITS,
    "actions": _INVERSE_EDGE["actions"],
}


def _variant(forward=None, inverse=None, name="Variant"):
    """A LossSeamICM subclass with one of its methods replaced (a named mistake)."""
    methods = {}
    if forward is not None:
        methods["forward_loss_and_grad"] = lambda self, pred, target: forward(pred, target)
    if inverse is not None:
        methods["inverse_loss_and_grad"] = lambda self, logits, actions: inverse(logits, actions)
    return type(name, (LossSeamICM,), methods)


def _f_no_half(pred, target):
    return _fl_no_half(pred, target), 2 * (pred - target) / len(pred)


def _f_grad_no_mean(pred, target):
    return core.forward_loss(pred, target, "mean"), pred - target


def _f_grad_sign(pred, target):
    return core.forward_loss(pred, target, "mean"), (target - pred) / len(pred)


def _i_naive(logits, actions):
    log_p = _naive_log_softmax(logits)
    grad = np.exp(log_p)
    grad[np.arange(len(actions)), actions] -= 1
    return _il_naive(logits, actions), grad / len(actions)


def _i_grad_sign(logits, actions):
    log_p = core.log_softmax(logits)
    return core.inverse_loss(log_p, actions, "mean"), -core.inverse_loss_grad(log_p, actions)


def _i_grad_softmax_only(logits, actions):
    log_p = core.log_softmax(logits)
    return core.inverse_loss(log_p, actions, "mean"), np.exp(log_p) / len(actions)


def _i_grad_no_mean(logits, actions):
    log_p = core.log_softmax(logits)
    return core.inverse_loss(log_p, actions, "mean"), core.inverse_loss_grad(log_p, actions) * len(
        actions
    )


OUTCOME_STEPS = 400
"""Adam steps of the outcome (a fraction of a second)."""


def visited_transitions(size: int = 8, seed: int = 0):
    """``(s, a, s')`` of every move out of every free cell of a small map, paper observation."""
    env = make_env("paper", random_map(size, 0.2, seed=seed))
    s, a, s2 = [], [], []
    for cell in env.grid_map.free_cells():
        if cell == env.grid_map.goal:
            continue
        for action in range(env.n_actions):
            nxt = env.transition(cell, action)[0]
            s.append(env.observe(cell))
            a.append(action)
            s2.append(env.observe(nxt))
    return np.array(s), np.array(a), np.array(s2)


def curiosity_fall(icm_class, steps: int = OUTCOME_STEPS, seed: int = 0) -> tuple[float, float]:
    """Mean curiosity of the visited transitions before and after ``steps`` updates of the ICM.

    The ICM (``icm_class(3, 4, lr=1e-3, seed=seed)``) is trained with
    :meth:`~curiousq.curiosity.ICM.update` on random batches of 64 of the
    transitions of :func:`visited_transitions`.
    """
    s, a, s2 = visited_transitions()
    icm = icm_class(3, 4, lr=1e-3, seed=seed)
    before = float(icm.intrinsic_reward(s, a, s2).mean())
    draw = np.random.default_rng(seed)
    for _ in range(steps):
        batch = draw.integers(0, len(s), size=64)
        icm.update(s[batch], a[batch], s2[batch])
    return before, float(icm.intrinsic_reward(s, a, s2).mean())


def _falls(icm_class) -> tuple[bool, str]:
    before, after = curiosity_fall(icm_class)
    ref_before, ref_after = curiosity_fall(LossSeamICM)
    message = (
        f"trained {OUTCOME_STEPS} steps with your losses, the curiosity of the visited "
        f"transitions went from {before:.2e} to {after:.2e} "
        f"(a fall by a factor {before / after:.1f}; "
        f"curiousq's losses: {ref_before / ref_after:.1f})"
    )
    return bool(after < 0.25 * before), message


EXERCISES: list[Exercise] = [
    Exercise(
        "forward_loss",
        "07",
        "pred, target",
        equations.forward_loss,
        _forward_case,
        edge_cases=[_FORWARD_EDGE],
        mistakes={
            "the factor 1/2 of eq. 25 is missing": _fl_no_half,
            "the mean over the features instead of their sum": _fl_mean_features,
            "the sum over the batch instead of the mean": _fl_sum_batch,
        },
        hints=(
            "Eq. 25 is half the squared distance between the predicted and the true next "
            "features, one number per transition, then averaged over the batch.",
            "pred and target are (B, d): sum over axis -1 (features), then mean over the B rows.",
            "L_F = mean_i of 0.5 * sum_j (pred_ij - target_ij)^2.",
        ),
    ),
    Exercise(
        "inverse_loss",
        "07",
        "logits, actions",
        equations.inverse_loss,
        _inverse_case,
        edge_cases=[_INVERSE_EDGE],
        mistakes={
            "the softmax without subtracting the max (it overflows at logits of order 1e3)": (
                _il_naive
            ),
            "the wrong sign (a cross-entropy is -log p, never negative)": _il_sign,
            "the sum over the batch instead of the mean": _il_sum,
            "the max subtracted but the log-sum-exp left out": _il_max_only,
        },
        hints=(
            "The cross-entropy of a one-hot target keeps one term: minus the log-probability "
            "of the action actually taken, averaged over the batch.",
            "log p = logits - logsumexp(logits) row by row, (B, n); pick column actions[i] "
            "of row i with [np.arange(B), actions].",
            "logsumexp(z) = m + log(sum(exp(z - m))) with m the row's max: exp never overflows.",
        ),
    ),
    Exercise(
        "curiosity_reward",
        "07",
        "phi_next, phi_next_hat, eta",
        equations.curiosity_reward,
        _curiosity_case,
        edge_cases=[
            {
                "phi_next": _FORWARD_EDGE["target"],
                "phi_next_hat": _FORWARD_EDGE["pred"],
                "eta": 0.3,
            }
        ],
        mistakes={
            "the factor 1/2 of eq. 23 is missing": _cr_no_half,
            "the weight eta is missing": _cr_no_eta,
            "averaged over the batch (the reward is one number per transition)": _cr_mean,
        },
        hints=(
            "The reward is the forward model's error on each transition, weighted by eta: "
            "one reward per sample, not a batch mean.",
            "phi_next and phi_next_hat are (B, d); the answer is (B,).",
            "r_i = eta / 2 * sum_j (phi_next_hat_ij - phi_next_ij)^2.",
        ),
    ),
    Exercise(
        "icm_loss",
        "07",
        "l_inverse, l_forward, beta",
        equations.icm_loss,
        _icm_case,
        edge_cases=[
            {"l_inverse": np.array([1.0, 2.0]), "l_forward": np.array([3.0, 0.5]), "beta": 0.8}
        ],
        mistakes={
            "the roles of beta swapped (beta is the share of the forward loss)": _icm_swapped,
            "the inverse loss without its weight 1 - beta": _icm_no_complement,
        },
        hints=(
            "The overall loss mixes the two losses; beta = 0.8 is the share of the forward loss.",
            "Both losses may be arrays of the same shape; combine them entry by entry.",
            "L = (1 - beta) L_I + beta L_F.",
        ),
    ),
    Exercise(
        "forward_model",
        "07",
        "f, phi, actions, n_actions",
        equations.forward_model,
        _forward_model_case,
        edge_cases=[_FM_EDGE],
        mistakes={
            "the action fed as its index, not as a one-hot vector": _fm_action_column,
            "the one-hot action before the features (eq. 19's input is [phi | one-hot])": (
                _fm_one_hot_first
            ),
            "phi(s) returned as the prediction: the network f is never called": _fm_no_network,
        },
        hints=(
            "Eq. 19 fixes what the forward network sees: the state's features and the action, "
            "side by side; the network f does the rest.",
            "phi is (B, d); a one-hot action is (B, n_actions), np.eye(n_actions)[actions]; "
            "f takes (B, d + n_actions) and returns (B, d).",
            "return f(np.concatenate([phi, one_hot], axis=1)).",
        ),
    ),
    Exercise(
        "inverse_model",
        "07",
        "g, phi, phi_next",
        equations.inverse_model,
        _inverse_model_case,
        edge_cases=[_IM_EDGE, _IM_SMALL],
        mistakes={
            "the softmax without subtracting the max (it overflows at logits of order 1e3)": (
                _im_naive
            ),
            "the inputs in the wrong order (eq. 21's input is [phi(s) | phi(s')])": _im_swapped,
            "the logits returned instead of their softmax": _im_logits,
        },
        hints=(
            "Eq. 21: from the features of s and s', the inverse network guesses which action "
            "led from one to the other; its output is a probability for each action.",
            "g takes (B, 2 d) and returns logits (B, n_actions); each row of the answer sums to 1.",
            "softmax(z) = exp(z - max z) / sum(exp(z - max z)), row by row.",
        ),
    ),
    Exercise(
        "icm_losses",
        "07",
        "class MyICM(nb07.LossSeamICM): forward_loss_and_grad(pred, target), "
        "inverse_loss_and_grad(logits, actions)",
        LossSeamICM,
        _losses_case,
        kind="build",
        edge_cases=[_LOSSES_EDGE],
        mistakes={
            "the forward loss without its 1/2 (and a gradient twice as large)": _variant(
                forward=_f_no_half
            ),
            "the forward gradient without the 1/B of the batch mean": _variant(
                forward=_f_grad_no_mean
            ),
            "the forward gradient with the wrong sign (target - pred)": _variant(
                forward=_f_grad_sign
            ),
            "the softmax without subtracting the max (it overflows at logits of order 1e3)": (
                _variant(inverse=_i_naive)
            ),
            "the inverse gradient with the wrong sign (onehot - softmax)": _variant(
                inverse=_i_grad_sign
            ),
            "the inverse gradient without the one-hot subtracted (softmax / B only)": _variant(
                inverse=_i_grad_softmax_only
            ),
            "the inverse gradient without the 1/B of the batch mean": _variant(
                inverse=_i_grad_no_mean
            ),
        },
        hints=(
            "Each method returns the loss and its gradient with respect to the network's "
            "output; the ICM back-propagates that gradient through its layers for you.",
            "forward: grad has the shape of pred (B, d); inverse: grad has the shape of "
            "logits (B, n). Both losses are means over the batch, so both gradients carry a 1/B.",
            "d L_F / d pred = (pred - target) / B;  d L_I / d logits = (softmax(logits) - "
            "onehot(actions)) / B.",
        ),
        apply=_apply_losses,
        outcome=_falls,
    ),
]
