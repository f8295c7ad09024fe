"""Implementations the component tests hand to the kit: correct ones and seeded wrong ones.

Written here, independently of curiousq's (except :class:`ReferenceLearner`,
which drives curiousq's own reference update, to test the whole-step check
itself with precisely controlled mistakes).
"""

from __future__ import annotations

import dataclasses

import numpy as np

# ------------------------------------------------------------------ sum trees (cumulative sums)


class CumsumTree:
    """A correct "sum tree" on a flat array: find by binary search in the prefix sums."""

    def __init__(self, capacity):
        self.p = np.zeros(capacity)

    @property
    def total(self):
        return float(self.p.sum())

    def update(self, indices, values):
        for i, v in zip(indices, values, strict=True):  # in order: the last value wins
            self.p[int(i)] = float(v)

    def find(self, prefix_sums):
        c = np.cumsum(self.p)
        leaf = np.searchsorted(c, prefix_sums, side="right")  # first i with c[i] > q
        last_positive = int(np.flatnonzero(self.p > 0)[-1])
        return np.minimum(leaf, last_positive).astype(np.int64)


class BoundaryLeftTree(CumsumTree):
    def find(self, prefix_sums):
        c = np.cumsum(self.p)
        leaf = np.searchsorted(c, prefix_sums, side="left")  # a boundary goes left
        return np.minimum(leaf, int(np.flatnonzero(self.p > 0)[-1])).astype(np.int64)


class AddingTree(CumsumTree):
    def update(self, indices, values):
        for i, v in zip(indices, values, strict=True):
            self.p[int(i)] += float(v)


class FirstWinsTree(CumsumTree):
    def update(self, indices, values):
        seen = set()
        for i, v in zip(indices, values, strict=True):
            if int(i) not in seen:
                self.p[int(i)] = float(v)
                seen.add(int(i))


class RunsOffTree(CumsumTree):
    def find(self, prefix_sums):
        c = np.cumsum(self.p)
        leaf = np.searchsorted(c, prefix_sums, side="right")
        return np.minimum(leaf, len(self.p) - 1).astype(np.int64)  # q = total: the last leaf


# ------------------------------------------------------------------ prioritized replays


class ArrayReplay:
    """A correct prioritized replay on a flat array of priorities (stratified sampling)."""

    def __init__(self, capacity, alpha, beta, eps):
        self.p = np.ones(capacity)
        self.alpha, self.beta, self.eps = alpha, beta, eps

    def priority(self, td):
        return (np.abs(td) + self.eps) ** self.alpha

    def weights(self, P):
        w = (len(self.p) * P) ** -self.beta
        return w / w.max()

    def update_priorities(self, indices, td_errors):
        self.p[indices] = self.priority(np.asarray(td_errors))

    def sample(self, batch_size, rng):
        c = np.cumsum(self.p)
        q = (np.arange(batch_size) + rng.random(batch_size)) * (c[-1] / batch_size)
        idx = np.minimum(np.searchsorted(c, q, side="right"), len(self.p) - 1)
        return idx, self.weights(self.p[idx] / c[-1])


class EpsAfterPowerReplay(ArrayReplay):
    def priority(self, td):
        return np.abs(td) ** self.alpha + self.eps


class PlainErrorReplay(ArrayReplay):
    def priority(self, td):
        return np.abs(td)


class UnnormalisedReplay(ArrayReplay):
    def weights(self, P):
        return (len(self.p) * P) ** -self.beta


class MinNormalisedReplay(ArrayReplay):
    def weights(self, P):
        w = (len(self.p) * P) ** -self.beta
        return w / w.min()


class NeverUpdatedReplay(ArrayReplay):
    def update_priorities(self, indices, td_errors):
        pass


# ------------------------------------------------------------------ a dueling network in NumPy


class NumpyDueling:
    """A dueling network written out: ReLU trunk, [V | A] head, eq. 11 (max or mean)."""

    def __init__(self, how="max", swap=False, aggregate=True):
        self.how, self.swap, self.aggregate = how, swap, aggregate

    def copy_in(self, params):
        self.layers = [
            (params["trunk.0.W"].copy(), params["trunk.0.b"].copy()),
            (params["trunk.2.W"].copy(), params["trunk.2.b"].copy()),
            (params["head.streams.W"].copy(), params["head.streams.b"].copy()),
        ]

    def _streams(self, x):
        inputs, h = [], x
        for i, (W, b) in enumerate(self.layers):
            inputs.append(h)
            h = h @ W + b
            if i < 2:
                h = np.maximum(h, 0.0)
        v_col = 1 if self.swap else 0
        a_cols = [0, *range(2, h.shape[1])] if self.swap else list(range(1, h.shape[1]))
        return inputs, h[:, v_col], h[:, a_cols], v_col, a_cols

    def forward(self, x):
        _, v, a, _, _ = self._streams(x)
        if not self.aggregate:
            return v[:, None] + a
        sub = a.max(axis=1, keepdims=True) if self.how == "max" else a.mean(1, keepdims=True)
        return v[:, None] + a - sub

    def backward(self, x, grad_q):
        inputs, _, a, v_col, a_cols = self._streams(x)
        s = grad_q.sum(axis=1)
        ga = grad_q.copy()
        if self.how == "max":
            ga[np.arange(len(a)), a.argmax(axis=1)] -= s
        else:
            ga -= s[:, None] / a.shape[1]
        g = np.empty((len(x), 1 + a.shape[1]))
        g[:, v_col], g[:, a_cols] = s, ga
        names = ["trunk.0", "trunk.2", "head.streams"]
        grads = {}
        for i in reversed(range(3)):
            W, _ = self.layers[i]
            grads[f"{names[i]}.W"] = inputs[i].T @ g
            grads[f"{names[i]}.b"] = g.sum(axis=0)
            g = (g @ W.T) * (inputs[i] > 0)
        return grads


# ------------------------------------------------------------------ the whole step


class ReferenceLearner:
    """A "user" whose step is curiousq's reference update, with optional wrong settings.

    ``changes``: fields of the AgentConfig to change (e.g. ``i_scale=0``);
    ``transform``: ``(batch, weights) -> (batch, weights)`` applied to each batch.
    """

    def __init__(self, changes=None, transform=None):
        self.changes, self.transform = changes or {}, transform

    def copy_in(self, weights, config):
        from curiousq.agents.reference import ReferenceState
        from curiousq.testing.step import filled_agent

        agent = filled_agent(
            memory=40,
            batch_size=config.batch_size,
            target_replace_iter=config.target_replace_iter,
            dtype=config.dtype,
        )
        self.state = ReferenceState.from_agent(agent)
        self.state.config = dataclasses.replace(self.state.config, **self.changes)
        self.layout = {k: [(n, a.shape) for n, a in v.items()] for k, v in weights.items()}
        for key, flat in self._flats().items():
            flat[...] = np.concatenate([a.ravel() for a in weights[key].values()])
        self.state.replay = self

    def _flats(self):
        return {"online": self.state.q, "target": self.state.q_target, "icm": self.state.icm}

    def sample(self, batch_size):  # the reference update samples from "its replay": this batch
        from curiousq.replay import Batch

        b = self.batch
        batch = Batch(b["obs"], b["action"], b["reward"], b["next_obs"], b["terminated"])
        w = b["weights"]
        if self.transform is not None:
            batch, w = self.transform(batch, w)
        return batch, np.arange(batch_size), w

    def update_priorities(self, indices, td_errors):
        self.td = np.array(td_errors)

    def step(self, batch):
        from curiousq.agents.reference import update

        self.batch = batch
        update(self.state)
        return self.td

    def copy_out(self):
        out = {}
        for key, flat in self._flats().items():
            named, i = {}, 0
            for name, shape in self.layout[key]:
                size = int(np.prod(shape))
                named[name] = flat[i : i + size].reshape(shape).copy()
                i += size
            out[key] = named
        return out
