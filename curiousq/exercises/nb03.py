"""Notebook 03 (neural networks by hand): the exercises.

- ``linear_backward``, ``relu_backward``, ``advantage`` (eq. 5 with 8),
  ``optimal_state_value`` (eq. 6), ``q_from_value_and_advantage`` (eq. 7),
  ``identifiable_q`` (eq. 10), ``dueling_forward`` (eq. 11's forward, max and
  mean) and ``dueling_backward`` (write it);
- ``two_layer_mlp`` (build it): a two-layer ReLU network's forward and
  backward pass, compared with ``curiousq.nn.mlp`` on the same weights, then
  judged by a finite-difference check (``curiousq.nn.numerical_gradient``) and
  by fitting a small regression with Adam.
"""

from __future__ import annotations

import numpy as np

from curiousq import equations
from curiousq.exercises.cases import q_table_case
from curiousq.exercises.engine import Exercise
from curiousq.nn import Linear, ReLU, mlp, numerical_gradient, relative_error


def _linear_backward(x, W, b, grad_out):
    layer = Linear(W.shape[0], W.shape[1], seed=0)
    layer.W[...] = W
    layer.b[...] = b
    layer.zero_grad()
    layer.forward(x)
    dx = layer.backward(grad_out)
    return dx, layer.dW.copy(), layer.db.copy()


def _relu_backward(x, grad_out):
    relu = ReLU()
    relu.forward(x)
    return relu.backward(grad_out)


def _dueling_backward(v, a, grad_q):
    # finite differences of sum(grad_q * Q(v, a)), eq. 11 with the max
    v, a = v.copy(), a.copy()

    def loss():
        return float(np.sum(grad_q * equations.dueling_aggregate(v, a, "max")))

    return numerical_gradient(loss, v), numerical_gradient(loss, a)


def _linear_case(rng):
    b, n_in, n_out = (int(rng.integers(1, 6)) for _ in range(3))
    return {
        "x": rng.normal(size=(b, n_in)),
        "W": rng.normal(size=(n_in, n_out)),
        "b": rng.normal(size=n_out),
        "grad_out": rng.normal(size=(b, n_out)),
    }


def _relu_case(rng):
    shape = (int(rng.integers(1, 6)), int(rng.integers(1, 6)))
    return {"x": rng.normal(size=shape), "grad_out": rng.normal(size=shape)}


def _dueling_case(rng):
    b, n = int(rng.integers(1, 5)), int(rng.integers(2, 6))
    return {
        "v": rng.normal(size=b),
        "a": rng.normal(size=(b, n)),
        "grad_q": rng.normal(size=(b, n)),
    }


# ------------------------------------------------------------------ named mistakes and edges


def _linear_db_mean(x, W, b, grad_out):
    return grad_out @ W.T, x.T @ grad_out, grad_out.mean(axis=0)


def _linear_dx_no_transpose(x, W, b, grad_out):
    return grad_out @ W, x.T @ grad_out, grad_out.sum(axis=0)


def _linear_dw_transposed(x, W, b, grad_out):
    return grad_out @ W.T, grad_out.T @ x, grad_out.sum(axis=0)


LINEAR_MISTAKES = {
    "dL/db averaged over the batch (it is the sum: every sample adds its gradient)": (
        _linear_db_mean
    ),
    "dL/dx = G W instead of G W^T": _linear_dx_no_transpose,
    "dL/dW = G^T x, the transpose of x^T G": _linear_dw_transposed,
}

LINEAR_EDGES = [  # a square W, so that a missing or extra transpose keeps the shapes
    {
        "x": np.array([[1.0, -2.0, 0.5], [0.0, 1.0, 3.0]]),
        "W": np.array([[0.5, -1.0, 2.0], [1.0, 0.0, -0.5], [0.25, 3.0, 1.0]]),
        "b": np.array([0.1, -0.2, 0.3]),
        "grad_out": np.array([[1.0, 2.0, -1.0], [0.5, -0.5, 2.0]]),
    },
]

RELU_MISTAKES = {
    "the mask x >= 0 (the subgradient at 0 is 0, not 1)": lambda x, grad_out: grad_out * (x >= 0),
    "the mask alone, without multiplying by grad_out": lambda x, grad_out: (x > 0) * 1.0,
    "grad_out times the input instead of times the mask": lambda x, grad_out: grad_out * x,
}

RELU_EDGES = [
    {
        "x": np.array([[0.0, -1.0, 2.0], [0.5, 0.0, -0.0]]),
        "grad_out": np.array([[1.0, 2.0, 3.0], [-1.0, 4.0, 5.0]]),
    }
]

ADVANTAGE_MISTAKES = {
    "Q minus the mean over actions (the mean aggregation's baseline, not V = max Q)": (
        lambda q: q - q.mean(axis=1, keepdims=True)
    ),
    "the max over states (axis 0) instead of over actions": lambda q: q - q.max(axis=0),
    "Q minus the min over actions": lambda q: q - q.min(axis=1, keepdims=True),
}

SQUARE_Q = np.array([[1.0, 3.0, 3.0], [-2.0, -1.0, -5.0], [0.0, 4.0, 0.5]])
ADVANTAGE_EDGES = [{"q": SQUARE_Q}]


def _policy_values_case(rng):
    return {"policy_values": rng.normal(size=(int(rng.integers(2, 6)), int(rng.integers(1, 7))))}


OPTIMAL_MISTAKES = {
    "the max over states (axis 1) instead of over policies (axis 0)": lambda policy_values: (
        policy_values.max(axis=1)
    ),
    "the mean over policies instead of the best one": lambda policy_values: policy_values.mean(
        axis=0
    ),
    "the index of the best policy (argmax) instead of its value": lambda policy_values: (
        policy_values.argmax(axis=0)
    ),
}

OPTIMAL_EDGES = [{"policy_values": SQUARE_Q}]  # square: the wrong axis keeps the shape


def _streams_case(rng):
    b, n = int(rng.integers(1, 6)), int(rng.integers(2, 6))
    return {"v": rng.normal(size=b), "a": rng.normal(size=(b, n))}


SQUARE_STREAMS = {"v": np.array([1.0, -2.0, 0.5]), "a": SQUARE_Q}

Q_FROM_MISTAKES = {
    "v + a without v[:, None]: v[j] is added to column j instead of to row j": lambda v, a: v + a,
    "V minus A (eq. 7 is the sum)": lambda v, a: v[:, None] - a,
    "V times A (eq. 7 is the sum)": lambda v, a: v[:, None] * a,
}


def _identifiable_q(v, a):
    return equations.dueling_aggregate(v, a, "max")


IDENTIFIABLE_MISTAKES = {
    "the naive sum V + A, without subtracting the max (not identifiable)": lambda v, a: (
        v[:, None] + a
    ),
    "the mean subtracted instead of the max (that is the mean aggregation of eq. 11)": (
        lambda v, a: v[:, None] + a - a.mean(axis=1, keepdims=True)
    ),
    "the max over the batch (axis 0) instead of over the actions": lambda v, a: (
        v[:, None] + a - a.max(axis=0)
    ),
}


def _dueling_forward_case(rng):
    case = _streams_case(rng)
    case["how"] = str(rng.choice(["max", "mean"]))
    return case


def _dueling_forward(v, a, how):
    return equations.dueling_aggregate(v, a, how)


def _max_always(v, a, how):
    return v[:, None] + a - a.max(axis=1, keepdims=True)


def _mean_always(v, a, how):
    return v[:, None] + a - a.mean(axis=1, keepdims=True)


def _mean_over_batch(v, a, how):
    base = a.max(axis=1, keepdims=True) if how == "max" else a.mean(axis=0)
    return v[:, None] + a - base


DUELING_FORWARD_MISTAKES = {
    "the max subtracted whatever `how` says (how='mean' subtracts the mean)": _max_always,
    "the mean subtracted whatever `how` says (how='max' subtracts the max)": _mean_always,
    "the mean over the batch (axis 0) instead of over the actions": _mean_over_batch,
}

DUELING_FORWARD_EDGES = [dict(SQUARE_STREAMS, how="max"), dict(SQUARE_STREAMS, how="mean")]


def _dueling_backward_mean(v, a, grad_q):
    s = grad_q.sum(axis=1)
    return s, grad_q - s[:, None] / a.shape[1]


def _dueling_backward_no_max_term(v, a, grad_q):
    return grad_q.sum(axis=1), grad_q.copy()


def _dueling_backward_v_mean(v, a, grad_q):
    s = grad_q.sum(axis=1)
    first = np.arange(a.shape[1]) == a.argmax(axis=1)[:, None]
    return grad_q.mean(axis=1), grad_q - s[:, None] * first


DUELING_BACKWARD_MISTAKES = {
    "the mean aggregation's gradient G - S/n (eq. 11 subtracts the max)": _dueling_backward_mean,
    "dL/dA = G, without the -S at the arg-max action": _dueling_backward_no_max_term,
    "dL/dV as the mean of G over the actions (it is the sum S)": _dueling_backward_v_mean,
}

# ------------------------------------------------------------------ the two-layer MLP (build it)


def _mlp_from(W1, b1, W2, b2):
    net = mlp([W1.shape[0], W1.shape[1], W2.shape[1]], seed=0)
    params = net.parameters()
    params["0.W"][...], params["0.b"][...] = W1, b1
    params["2.W"][...], params["2.b"][...] = W2, b2
    return net


def library_mlp(W1, b1, W2, b2):
    """``curiousq.nn.mlp`` with these weights (a copy: the tests compare it with the reference)."""
    return _mlp_from(W1, b1, W2, b2)


class TwoLayerMLP:
    """The reference: ``y = relu(x W1 + b1) W2 + b2`` on the arrays it is given.

    It reads ``W1, b1, W2, b2`` themselves (not copies), so changing them in
    place changes the network; ``backward(grad_out)`` returns ``dL/dx`` and
    sets :attr:`grads`, the gradients of the four arrays for this batch. The
    same numbers as ``curiousq.nn.mlp([n_in, hidden, n_out])`` with these
    weights (:func:`library_mlp`; the tests check it).
    """

    def __init__(self, W1, b1, W2, b2):
        self.W1, self.b1, self.W2, self.b2 = W1, b1, W2, b2
        self.grads: dict[str, np.ndarray] = {}

    def mask(self) -> np.ndarray:
        return self.z > 0  # the subgradient 0 at z = 0

    def forward(self, x):
        self.x, self.z = x, x @ self.W1 + self.b1
        self.h = np.maximum(self.z, 0.0)
        return self.h @ self.W2 + self.b2

    def backward(self, grad_out):
        dz = (grad_out @ self.W2.T) * self.mask()
        self.grads = {
            "W1": self.x.T @ dz,
            "b1": dz.sum(axis=0),
            "W2": self.h.T @ grad_out,
            "b2": grad_out.sum(axis=0),
        }
        return dz @ self.W1.T


def _mlp_case(rng):
    b, n_in, h, n_out = (int(rng.integers(1, 6)) for _ in range(4))
    return {
        "W1": rng.normal(size=(n_in, h)),
        "b1": rng.normal(size=h),
        "W2": rng.normal(size=(h, n_out)),
        "b2": rng.normal(size=n_out),
        "x": rng.normal(size=(b, n_in)),
        "grad_out": rng.normal(size=(b, n_out)),
    }


MLP_EDGES = [  # hidden unit 1 sits exactly on the kink (pre-activation 0): subgradient 0
    {
        "W1": np.array([[1.0, 0.0, -1.0], [0.5, 0.0, 2.0]]),
        "b1": np.array([0.1, 0.0, -0.2]),
        "W2": np.array([[1.0, -1.0], [2.0, 0.5], [-0.5, 1.0]]),
        "b2": np.array([0.0, 0.3]),
        "x": np.array([[1.0, 2.0], [-1.0, 0.5], [0.3, -0.4]]),
        "grad_out": np.array([[1.0, -1.0], [0.5, 2.0], [-1.0, 0.25]]),
    },
]


def _drive_mlp(cls, case):
    """Forward and backward once; returns (y, dx, dW1, db1, dW2, db2)."""
    net = cls(case["W1"], case["b1"], case["W2"], case["b2"])
    y = net.forward(case["x"])
    dx = net.backward(case["grad_out"])
    g = net.grads
    return (np.asarray(y), np.asarray(dx), *(np.asarray(g[k]) for k in ("W1", "b1", "W2", "b2")))


class _MaskGe(TwoLayerMLP):
    def mask(self):
        return self.z >= 0


class _NoMask(_MaskGe):
    def mask(self):
        return np.ones_like(self.z, dtype=bool)


class _MeanGrads(TwoLayerMLP):
    def backward(self, grad_out):
        dx = super().backward(grad_out)
        n = len(grad_out)
        self.grads = {k: v / n for k, v in self.grads.items()}
        return dx


MLP_MISTAKES = {
    "the ReLU mask z >= 0 on the hidden pre-activation (the subgradient at 0 is 0)": _MaskGe,
    "no ReLU mask in the backward pass (the gradient flows through units that were off)": (_NoMask),
    "every gradient divided by the batch size (the loss's 1/B belongs in grad_out)": (_MeanGrads),
}

FIT_STEPS, FIT_HIDDEN, FIT_TOLERANCE = 1500, 32, 0.02


def _adam_fit(net, params, x, y, steps, lr=0.01, seed=0):
    """Adam (Kingma & Ba) on ``params`` (the arrays ``net`` reads) for the squared error."""
    m = {k: np.zeros_like(v) for k, v in params.items()}
    v2 = {k: np.zeros_like(v) for k, v in params.items()}
    losses = []
    for t in range(1, steps + 1):
        pred = net.forward(x)
        diff = pred - y
        losses.append(float(np.mean(0.5 * np.sum(diff**2, axis=1))))
        net.backward(diff / len(x))
        for k, p in params.items():
            g = np.asarray(net.grads[k])
            m[k] = 0.9 * m[k] + 0.1 * g
            v2[k] = 0.999 * v2[k] + 0.001 * g**2
            p -= lr * (m[k] / (1 - 0.9**t)) / (np.sqrt(v2[k] / (1 - 0.999**t)) + 1e-8)
    return losses


def _mlp_outcome(answer):
    rng = np.random.default_rng(0)
    # 1. the gradient check: every parameter and the input against finite differences
    W1, b1 = rng.normal(size=(3, 5)), rng.normal(size=5)
    W2, b2 = rng.normal(size=(5, 2)), rng.normal(size=2)
    x, R = rng.normal(size=(4, 3)), rng.normal(size=(4, 2))
    params = {"W1": W1, "b1": b1, "W2": W2, "b2": b2}
    net = answer(W1, b1, W2, b2)

    def loss():
        return float(np.sum(R * net.forward(x)))

    net.forward(x)
    dx = np.asarray(net.backward(R))
    errors = {"x": relative_error(dx, numerical_gradient(loss, x))}
    analytic = {k: np.asarray(net.grads[k]).copy() for k in params}
    for k, p in params.items():
        errors[k] = relative_error(analytic[k], numerical_gradient(loss, p))
    worst = max(errors, key=errors.get)
    if errors[worst] > 1e-6:
        return False, f"the gradient check fails for {worst}: relative error {errors[worst]:.1e}"
    # 2. fit y = sin(x) on [-3, 3] with Adam, the weights being the arrays your class holds
    xs = np.linspace(-3, 3, 64)[:, None]
    ys = np.sin(xs)
    init = np.random.default_rng(1)
    fit = {
        "W1": init.normal(size=(1, FIT_HIDDEN)),
        "b1": init.uniform(-3, 3, size=FIT_HIDDEN),
        "W2": init.normal(size=(FIT_HIDDEN, 1)) / np.sqrt(FIT_HIDDEN),
        "b2": np.zeros(1),
    }
    net = answer(**fit)
    losses = _adam_fit(net, fit, xs, ys, FIT_STEPS)
    if not losses[-1] < FIT_TOLERANCE * losses[0]:
        return False, (
            f"fitting sin(x) with Adam: the loss went from {losses[0]:.3g} to {losses[-1]:.3g} "
            f"in {FIT_STEPS} steps (needed below {FIT_TOLERANCE:.0%} of the start); does your "
            "class use the arrays it was given (not copies)?"
        )
    return True, (
        f"gradient check: largest relative error {errors[worst]:.0e}; fitting sin(x): the loss "
        f"fell from {losses[0]:.3g} to {losses[-1]:.2g} in {FIT_STEPS} Adam steps"
    )


EXERCISES: list[Exercise] = [
    Exercise(
        "linear_backward",
        "03",
        "x, W, b, grad_out",
        _linear_backward,
        _linear_case,
        edge_cases=LINEAR_EDGES,
        mistakes=LINEAR_MISTAKES,
        hints=(
            "y = x W + b: each output sums over the inputs, and W and b are shared by every "
            "sample of the batch, so their gradients sum over the batch.",
            "x (B, n_in), W (n_in, n_out), b (n_out,), grad_out (B, n_out): dL/dx has the "
            "shape of x, dL/dW of W, dL/db of b. Let the shapes pick the transposes.",
            "dL/dx = grad_out W^T, dL/dW = x^T grad_out, dL/db = the sum of grad_out over axis 0.",
        ),
    ),
    Exercise(
        "relu_backward",
        "03",
        "x, grad_out",
        _relu_backward,
        _relu_case,
        edge_cases=RELU_EDGES,
        mistakes=RELU_MISTAKES,
        hints=(
            "ReLU passes its input where the input is positive and blocks it elsewhere; the "
            "gradient flows back through the same gate. At exactly 0 take the subgradient 0.",
            "x and grad_out have the same shape, and so does the answer; (x > 0) is a boolean "
            "array of that shape.",
            "dL/dx = grad_out * (x > 0)  (strictly greater: 0 at x = 0).",
        ),
    ),
    Exercise(
        "advantage",
        "03",
        "q",
        equations.advantage,
        q_table_case,
        edge_cases=ADVANTAGE_EDGES,
        mistakes=ADVANTAGE_MISTAKES,
        hints=(
            "The advantage says how much better an action is than the state's value; with "
            "V = max_a Q (eq. 8) the best action's advantage is 0 (eq. 9).",
            "q is (B, n); V is one number per row, kept as a column (keepdims=True) so that it "
            "broadcasts over the actions.",
            "A = q - q.max(axis=1, keepdims=True).",
        ),
    ),
    Exercise(
        "optimal_state_value",
        "03",
        "policy_values",
        equations.optimal_state_value,
        _policy_values_case,
        edge_cases=OPTIMAL_EDGES,
        mistakes=OPTIMAL_MISTAKES,
        hints=(
            "Eq. 6 defines V*(s) as the best value any policy reaches in s, state by state: "
            "different states may be best served by different policies.",
            "policy_values has shape (n_policies, n_states): row i is V_pi_i; the answer has "
            "shape (n_states,).",
            "the maximum over the policies: policy_values.max(axis=0).",
        ),
    ),
    Exercise(
        "q_from_value_and_advantage",
        "03",
        "v, a",
        equations.q_from_value_and_advantage,
        _streams_case,
        edge_cases=[SQUARE_STREAMS],
        mistakes=Q_FROM_MISTAKES,
        hints=(
            "Eq. 7: an action's value is the state's value plus the action's advantage.",
            "v has shape (B,), a (B, n): V must be added to every action of its own row, so "
            "make it a column first.",
            "Q = v[:, None] + a.",
        ),
    ),
    Exercise(
        "identifiable_q",
        "03",
        "v, a",
        _identifiable_q,
        _streams_case,
        edge_cases=[SQUARE_STREAMS],
        mistakes=IDENTIFIABLE_MISTAKES,
        hints=(
            "Eq. 10: Q* = V* + A* - max_a A*. Subtracting the largest advantage makes the "
            "greedy action's Q equal V, whatever constant the advantages carry.",
            "v (B,), a (B, n); the max runs over the actions of each row (axis=1, keepdims=True).",
            "Q = v[:, None] + a - a.max(axis=1, keepdims=True).",
        ),
    ),
    Exercise(
        "dueling_forward",
        "03",
        "v, a, how",
        _dueling_forward,
        _dueling_forward_case,
        edge_cases=DUELING_FORWARD_EDGES,
        mistakes=DUELING_FORWARD_MISTAKES,
        hints=(
            "Eq. 11 is the dueling head's forward pass: the value stream plus the advantage "
            "stream minus a baseline of the advantages, the max (the paper) or the mean "
            "(Wang et al.).",
            "v (B,), a (B, n), how 'max' or 'mean'; the baseline is one number per row.",
            "Q = v[:, None] + a - baseline, with baseline = a.max(axis=1, keepdims=True) or "
            "a.mean(axis=1, keepdims=True).",
        ),
    ),
    Exercise(
        "dueling_backward",
        "03",
        "v, a, grad_q",
        _dueling_backward,
        _dueling_case,
        1e-5,
        1e-7,
        mistakes=DUELING_BACKWARD_MISTAKES,
        hints=(
            "Every Q(s, a) contains V once, so V collects all of the upstream gradient; every "
            "Q also contains -max A, which, where the arg-max is unique, is one advantage.",
            "S = grad_q.sum(axis=1) has shape (B,), the shape of dL/dv; dL/da has the shape of "
            "a. The arg-max (first maximal index) of each row gets the extra term.",
            "dL/dv = S; dL/da = grad_q - S[:, None] * (np.arange(n) == a.argmax(axis=1)[:, None]).",
        ),
    ),
    Exercise(
        "two_layer_mlp",
        "03",
        "class MyMLP(W1, b1, W2, b2): forward(x) -> y; backward(grad_out) -> dx, sets .grads",
        TwoLayerMLP,
        _mlp_case,
        kind="build",
        edge_cases=MLP_EDGES,
        mistakes=MLP_MISTAKES,
        apply=_drive_mlp,
        outcome=_mlp_outcome,
        hints=(
            "Forward: z = x W1 + b1, h = relu(z), y = h W2 + b2; keep x, z and h for the "
            "backward pass. Backward: the chain rule read from y back to x, one layer at a time "
            "(sections 1-2: a Linear layer, then the ReLU mask).",
            "grad_out is (B, n_out); dL/dh = grad_out W2^T is (B, hidden); the mask is z > 0 "
            "(strictly); dL/dz feeds both W1's gradient and dL/dx. Use the arrays W1, b1, W2, "
            "b2 you were given (no copies): the fit changes them in place.",
            "grads = {'W2': h^T grad_out, 'b2': sum of grad_out over axis 0, 'W1': x^T dz, "
            "'b1': sum of dz over axis 0} with dz = (grad_out W2^T) * (z > 0); return dz W1^T.",
        ),
    ),
]
