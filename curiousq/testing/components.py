r"""Component checks: a sum tree, a prioritized replay, a dueling network, a whole learning step.

Each ``check_*`` takes your component (a class, a factory, an adapter object),
drives it and curiousq's reference through the same inputs, and returns a
:class:`~curiousq.testing.Report`. Sampling is judged by Pearson's
chi-square test (0.1 % critical value, Wilson-Hilferty), never draw by draw;
everything else with ``numpy.allclose`` at the dtype's tolerance
(:data:`~curiousq.testing.TOLERANCES`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from curiousq import nn
from curiousq.exercises.engine import same
from curiousq.testing.functions import register_check
from curiousq.testing.report import DTYPES, Report, SubCheck, bad_input, tolerance
from curiousq.testing.runner import (
    AnswerRaised,
    Part,
    Property,
    derived,
    drawn,
    fixed,
    guarded,
    registered,
    run_check,
    to_numpy,
)


def chi_square(counts: np.ndarray, probabilities: np.ndarray) -> tuple[float, float]:
    """Pearson's statistic of ``counts`` against ``probabilities``, and its 0.1 % critical value.

    Cells of probability 0 must have count 0 (else the statistic is ``inf``);
    they are left out of the degrees of freedom.
    """
    from curiousq.exercises.nb05 import chi_square_critical

    counts = np.asarray(counts, dtype=float)
    p = np.asarray(probabilities, dtype=float)
    live = p > 0
    if np.any(counts[~live] > 0):
        return np.inf, chi_square_critical(max(int(live.sum()) - 1, 1))
    expected = counts.sum() * p[live]
    stat = float(np.sum((counts[live] - expected) ** 2 / expected))
    return stat, chi_square_critical(max(int(live.sum()) - 1, 1))


class _Guarded:
    """An object whose methods and attributes mark their exceptions as the user's."""

    def __init__(self, inner: Any, what: str) -> None:
        self._inner, self._what = inner, what

    def __getattr__(self, name: str) -> Any:
        try:
            value = getattr(self._inner, name)
        except Exception as err:
            raise AnswerRaised(err, f"reading {self._what}.{name}") from err
        if callable(value):
            call = guarded(value)

            def method(*args: Any, **kwargs: Any) -> Any:
                try:
                    return call(*args, **kwargs)
                except AnswerRaised as err:
                    err.where = err.where or f"in {self._what}.{name}"
                    raise

            return method
        return value


def guarded_class(cls: Any, what: str) -> Callable[..., Any]:
    """``cls`` as a factory of :class:`_Guarded` objects (construction guarded too)."""

    def make(*args: Any, **kwargs: Any) -> _Guarded:
        try:
            return _Guarded(cls(*args, **kwargs), what)
        except Exception as err:
            raise AnswerRaised(err, f"constructing {what}") from err

    return make


# ------------------------------------------------------------------ the sum tree


def _drive_tree(tree_class: Any, case: dict) -> Any:
    return registered("sum_tree").apply(tree_class, case)


def _tree_parts() -> list[Part]:
    ex = registered("sum_tree")
    edges = list(ex.edge_cases)
    return [
        Part("update and total, find on boundaries and at q = total", fixed(edges[0])),
        Part("repeated indices: the last value wins", fixed(edges[1])),
        Part("empty leaves are never found", fixed(*edges[2:])),
        Part(
            "overwriting a leaf, a capacity of one",
            fixed(
                {
                    "capacity": 3,
                    "updates": [([0, 1, 2], [1.0, 2.0, 3.0]), ([1], [5.0]), ([1], [0.5])],
                    "queries": [0.0, 1.0, 1.25, 1.5, 4.5],
                },
                {"capacity": 1, "updates": [([0], [2.0])], "queries": [0.0, 1.0, 2.0]},
            ),
        ),
        Part("random updates and queries", drawn(ex.cases)),
        Part(
            "sampling frequencies (chi-square)",
            prop=Property(_tree_frequencies),
            message="stratified queries answered by find: chi-square below the 0.1 % value",
        ),
    ]


TREE_PRIORITIES = np.array([0.5, 2.0, 0.05, 0.0, 1.2, 0.3, 3.0, 0.8, 0.1, 1.7, 0.0, 0.6])


def _tree_frequencies(make_tree, dtype, rtol, atol):
    n, batch, batches = len(TREE_PRIORITIES), 32, 400
    tree = make_tree(n)
    tree.update(np.arange(n), TREE_PRIORITIES.copy())
    total = tree.total
    total = float(total() if callable(total) else total)
    rng = np.random.default_rng(2024)
    counts = np.zeros(n)
    for _ in range(batches):
        q = np.minimum((np.arange(batch) + rng.random(batch)) * (total / batch), total)
        leaves = np.asarray(to_numpy(tree.find(q)))
        if leaves.shape != (batch,) or leaves.dtype.kind not in "iu":
            return (f"find must return {batch} integer leaves", {"queries": q}, "(B,) int", leaves)
        if leaves.min() < 0 or leaves.max() >= n:
            return ("find returned a leaf outside [0, capacity)", {"queries": q}, None, leaves)
        counts += np.bincount(leaves, minlength=n)
    p = TREE_PRIORITIES / TREE_PRIORITIES.sum()
    stat, critical = chi_square(counts, p)
    if not stat < critical:
        return (
            f"chi-square {stat:.1f} >= {critical:.1f} (0.1 % critical value): the leaves are not "
            "drawn with probability p_i / total (a leaf of priority 0 drawn gives inf)",
            {"priorities": TREE_PRIORITIES, "draws": int(counts.sum())},
            counts.sum() * p,
            counts,
        )
    return None


def vectorized_tree(tree_class: Any) -> Callable[[int], Any]:
    """A sum tree of scalar methods, ``update(i, p)`` and ``find(q) -> i``, as arrays ones.

    For the textbook tree that updates one leaf and answers one query at a
    time: the result's ``update(indices, values)`` calls yours once per pair
    (in order, so the last value of a repeated index wins) and
    ``find(prefix_sums)`` once per query; ``total`` is passed through.

    >>> check_sum_tree(vectorized_tree(MyScalarTree))  # doctest: +SKIP
    """

    class Vectorized:
        def __init__(self, capacity: int) -> None:
            self.tree = tree_class(capacity)

        @property
        def total(self) -> float:
            total = self.tree.total
            return float(total() if callable(total) else total)

        def update(self, indices, values) -> None:
            for i, v in zip(np.asarray(indices).tolist(), np.asarray(values).tolist(), strict=True):
                self.tree.update(int(i), float(v))

        def find(self, prefix_sums) -> np.ndarray:
            found = [int(self.tree.find(float(q))) for q in np.asarray(prefix_sums).tolist()]
            return np.array(found, dtype=np.int64)

    Vectorized.__name__ = f"vectorized_tree({getattr(tree_class, '__name__', 'tree')})"
    return Vectorized


@register_check("sum_tree", tuple(p.name for p in _tree_parts()))
def check_sum_tree(tree_class: Any, *, n_cases: int = 10, seed: int = 0) -> Report:
    r"""A sum tree class: ``tree = tree_class(capacity)``, ``update``, ``total``, ``find``.

    ``tree.update(indices, values)`` sets leaves (arrays; a repeated index:
    the last value wins), ``tree.total`` (attribute, property or method) is
    the sum, ``tree.find(prefix_sums)`` returns, for each query ``q`` in
    ``[0, total]``, the leaf ``i`` with ``sum(p[:i]) <= q < sum(p[:i + 1])``
    (so a query on a boundary goes right, and ``q = total`` gives the last
    leaf of positive priority; a leaf of priority 0 is never returned). The
    cases and the named mistakes are notebook 05's ``sum_tree`` exercise's.

    Sub-checks: *update and total, find on boundaries and at q = total*,
    *repeated indices*, *empty leaves are never found*, *overwriting a leaf,
    a capacity of one*, *random updates and queries* (integer priorities:
    exact sums), *sampling frequencies* (12 leaves, 12,800 stratified draws,
    chi-square at 0.1 %). Tolerance: ``rtol=1e-12, atol=1e-12`` on the totals;
    the leaves must be equal. Named mistakes: a boundary query going left, an
    update that adds, ``q = total`` running off to an empty leaf, a repeated
    index keeping its first value. A tree with scalar methods (``update(i,
    p)``, ``find(q)``): pass ``vectorized_tree(YourTree)``.
    """
    if not callable(tree_class):
        return bad_input("sum_tree", f"expected a class tree_class(capacity), got {tree_class!r}")
    base = registered("sum_tree")
    ex = derived(base, "sum_tree", base.signature, base.reference, apply=base.apply)
    parts = _tree_parts()
    return run_check(
        "sum_tree", ex, parts, guarded_class(tree_class, "your tree"), "float64", n_cases, seed
    )


# ------------------------------------------------------------------ prioritized replay


class ReferenceReplay:
    """curiousq's :class:`~curiousq.replay.PrioritizedReplay`, for :func:`check_prioritized_replay`.

    ``capacity`` dummy transitions are stored, each with priority 1; beta is
    held at ``beta`` (no annealing).
    """

    def __init__(self, capacity: int, alpha: float, beta: float, eps: float) -> None:
        from curiousq.replay import PrioritizedReplay

        self.per = PrioritizedReplay(capacity, 1, alpha=alpha, beta_start=beta, eps=eps, seed=0)
        zeros = np.zeros((capacity, 1))
        n = capacity
        self.per.add_batch(zeros, np.zeros(n, int), np.zeros(n), zeros, np.zeros(n, bool))

    def update_priorities(self, indices: np.ndarray, td_errors: np.ndarray) -> None:
        self.per.update_priorities(indices, td_errors)

    def sample(self, batch_size: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        self.per.step = 0  # beta held at beta_start
        _, indices, weights = self.per.sample(batch_size, rng)
        return indices, weights


PER_CAPACITY, PER_ALPHA, PER_BETA, PER_EPS = 16, 0.6, 0.4, 0.01
PER_TD = np.array(
    [0.5, -2.0, 0.0, 1.2, -0.3, 3.0, 0.8, 0.1, -1.7, 0.0, 0.6, 2.2, 0.05, -0.9, 1.0, 4.0]
)
PER_BATCH, PER_BATCHES = 32, 300


def _draw(replay, rng) -> tuple[np.ndarray, np.ndarray]:
    out = replay.sample(PER_BATCH, rng)
    if not isinstance(out, tuple | list) or len(out) not in (2, 3):
        raise AnswerRaised(
            TypeError(f"sample returned {type(out).__name__}; expected (indices, weights)"),
            "in sample",
        )
    indices, weights = (np.asarray(to_numpy(v)) for v in out[-2:])
    if indices.shape != (PER_BATCH,) or weights.shape != (PER_BATCH,):
        raise AnswerRaised(
            ValueError(
                f"sample({PER_BATCH}, rng) returned indices {indices.shape} and weights "
                f"{weights.shape}; expected ({PER_BATCH},) each"
            ),
            "in sample",
        )
    return indices.astype(np.int64), weights.astype(float)


def _per_probabilities(td: np.ndarray) -> np.ndarray:
    from curiousq.replay import priority

    p = priority(td, PER_ALPHA, PER_EPS)
    return p / p.sum()


def _distribution_diagnosis(counts: np.ndarray, td: np.ndarray) -> str:
    for label, variant in registered("sampling_probabilities").mistakes.items():
        try:
            with np.errstate(all="ignore"):
                p = np.asarray(variant(td_errors=td, alpha=PER_ALPHA, eps=PER_EPS), dtype=float)
            if not (np.all(np.isfinite(p)) and p.min() >= 0 and p.sum() > 0):
                continue
            p = p / p.sum()
            if np.allclose(p, _per_probabilities(td), rtol=1e-6, atol=0):
                continue  # the same distribution: explains nothing
            stat, critical = chi_square(counts, p)
        except Exception:
            continue
        if stat < critical:
            return f"likely mistake: {label}"
    if np.allclose(counts / counts.sum(), 1 / len(counts), atol=0.02):
        return "likely mistake: the priorities never change the sampling (still uniform)"
    return ""


def _per_sampling(td_sequence: list[tuple[np.ndarray, np.ndarray]]):
    """A property: after the updates, frequencies and weights match P(i) of the last priorities."""

    def test(make, dtype, rtol, atol):
        from curiousq.replay import importance_weights

        replay = make(PER_CAPACITY, alpha=PER_ALPHA, beta=PER_BETA, eps=PER_EPS)
        td = np.ones(PER_CAPACITY) * np.nan  # nan: never updated (priority 1 from the start)
        for idx, errors in td_sequence:
            replay.update_priorities(idx.copy(), errors.copy())
            td[idx] = errors
        if np.all(np.isnan(td)):
            p = np.full(PER_CAPACITY, 1.0 / PER_CAPACITY)
        else:
            p = _per_probabilities(td)
        rng = np.random.default_rng(99)
        counts = np.zeros(PER_CAPACITY)
        weights_bad = None
        for _ in range(PER_BATCHES):
            idx, w = _draw(replay, rng)
            if idx.min() < 0 or idx.max() >= PER_CAPACITY:
                return ("sample returned an index outside the buffer", {}, None, idx)
            counts += np.bincount(idx, minlength=PER_CAPACITY)
            expected = importance_weights(p[idx], PER_CAPACITY, PER_BETA)
            if weights_bad is None and not same(expected, w, rtol, atol):
                weights_bad = (idx, expected, w)
        stat, critical = chi_square(counts, p)
        case = {"td_errors": td, "alpha": PER_ALPHA, "eps": PER_EPS, "draws": int(counts.sum())}
        if not stat < critical:
            why = _distribution_diagnosis(counts, td) if not np.all(np.isnan(td)) else ""
            message = (
                f"the sampling frequencies fail the chi-square test ({stat:.1f} >= {critical:.1f}"
                f", 0.1 %) against P(i) = p_i / sum p, p_i = (|delta_i| + eps)^alpha"
            )
            return (message + (f"; {why}" if why else ""), case, counts.sum() * p, counts)
        if weights_bad is not None:
            idx, expected, w = weights_bad
            why = ""
            for label, variant in registered("importance_weights").mistakes.items():
                with np.errstate(all="ignore"):
                    wrong = variant(probabilities=p[idx], size=PER_CAPACITY, beta=PER_BETA)
                if same(wrong, w, rtol, atol) and not same(expected, wrong, rtol, atol):
                    why = f"likely mistake: {label}"
                    break
            message = "the importance weights are not (N P(i))^-beta / max_j w_j"
            wcase = {"probabilities": p[idx], "size": PER_CAPACITY, "beta": PER_BETA}
            return (message + (f"; {why}" if why else ""), wcase, expected, w)
        return None

    return test


def _per_parts() -> list[Part]:
    everyone = np.arange(PER_CAPACITY)
    some = np.array([1, 5, 15, 2])
    return [
        Part(
            "equal priorities at the start: uniform, weights 1",
            prop=Property(_per_sampling([])),
            message="uniform frequencies (chi-square) and unit weights before any update",
        ),
        Part(
            "priorities (|delta| + eps)^alpha: frequencies and weights",
            prop=Property(_per_sampling([(everyone, PER_TD)])),
            message="frequencies pass chi-square against P(i); weights (N P(i))^-beta / max",
        ),
        Part(
            "priority updates replace the old priorities",
            prop=Property(
                _per_sampling([(everyone, PER_TD), (some, np.array([0.0, 0.2, 0.01, 5.0]))])
            ),
            message="after a second update of 4 slots, frequencies and weights follow it",
        ),
    ]


def _with_diagnosis(sub: SubCheck) -> SubCheck:
    # a property's message may carry "; likely mistake: ..." -> the report's diagnosis
    if sub.passed or "; likely mistake: " not in sub.message:
        return sub
    message, why = sub.message.split("; likely mistake: ", 1)
    return dataclasses.replace(sub, message=message, diagnosis=f"likely mistake: {why}")


@register_check("prioritized_replay", tuple(p.name for p in _per_parts()))
def check_prioritized_replay(make_replay: Any, *, seed: int = 0) -> Report:
    r"""A prioritized replay: its sampling distribution, importance weights and priority updates.

    ``replay = make_replay(capacity, alpha=, beta=, eps=)`` must return a
    replay already holding ``capacity`` transitions (any content), all of the
    same priority, with ``beta`` held constant; then
    ``replay.update_priorities(indices, td_errors)`` sets
    :math:`p_i = (\lvert\delta_i\rvert + \epsilon)^\alpha` and
    ``replay.sample(batch_size, rng)`` (``rng`` a ``numpy.random.Generator``
    to draw from, or ignore) returns ``(indices, weights)`` or
    ``(batch, indices, weights)``, slot ``i`` drawn with probability
    :math:`P(i) = p_i / \sum_k p_k` and
    :math:`w_i = (N P(i))^{-\beta} / \max_j w_j` over the batch.
    :class:`ReferenceReplay` shows the protocol on curiousq's own. Drawing
    from ``rng`` makes the verdict the same every run; a correct replay that
    draws from a generator of its own fails a frequency sub-check with
    probability 0.1 % (the test's level).

    Sub-checks: *equal priorities at the start*, *priorities
    (|delta| + eps)^alpha: frequencies and weights*, *priority updates
    replace the old priorities*. Capacity 16, alpha 0.6, beta 0.4, eps 0.01,
    9,600 draws per sub-check, chi-square at 0.1 %. Tolerance: weights at
    ``rtol=1e-12, atol=1e-12``. Named mistakes: the sampling-probability
    and importance-weight mistakes of notebook 05 (weights not normalised by
    their max, eps after the power, ...).
    """
    if not callable(make_replay):
        return bad_input("prioritized_replay", f"expected a factory, got {make_replay!r}")
    ex = derived(None, "prioritized_replay", "capacity, alpha, beta, eps", ReferenceReplay)
    make = guarded_class(make_replay, "your replay")
    report = run_check("prioritized_replay", ex, _per_parts(), make, "float64", 1, seed)
    return dataclasses.replace(report, subchecks=tuple(map(_with_diagnosis, report.subchecks)))


# ------------------------------------------------------------------ the dueling network


@dataclass(frozen=True)
class NetworkFunctions:
    """A network given as functions: ``copy_in(params)``, ``forward(x)``, ``backward(x, grad_q)``.

    ``copy_in`` receives curiousq's parameters (a dict name -> array, the
    layout of :meth:`curiousq.nn.DuelingNetwork.parameters`: ``W`` of shape
    ``(n_in, n_out)``, the head ``head.streams`` with column 0 the value and
    columns 1.. the advantages) and copies them into your network;
    ``forward(x)`` returns Q ``(B, n_actions)``; ``backward(x, grad_q)``
    returns the gradients of ``sum(grad_q * Q(x))`` for every parameter, in
    the same layout (a dict with the same keys).
    """

    copy_in: Callable[[Mapping[str, np.ndarray]], Any]
    forward: Callable[[np.ndarray], Any]
    backward: Callable[[np.ndarray, np.ndarray], Mapping[str, Any]] | None = None


def curiousq_network(net: nn.DuelingNetwork) -> NetworkFunctions:
    """A curiousq :class:`~curiousq.nn.DuelingNetwork` as :class:`NetworkFunctions`."""

    def copy_in(params):
        for k, v in net.parameters().items():
            v[...] = params[k]

    def backward(x, grad_q):
        net.zero_grad()
        net.forward(x)
        net.backward(grad_q)
        return {k: g.copy() for k, g in net.gradients().items()}

    return NetworkFunctions(copy_in, lambda x: net.forward(x).copy(), backward)


def _network_variant(net: nn.DuelingNetwork, how: str | None, permute: bool, plain: bool):
    """A wrong network: another aggregation, V and A swapped, or no aggregation at all."""
    ref = curiousq_network(net)

    def copy_in(params):
        params = {k: v.copy() for k, v in params.items()}
        if permute:
            for key in ("head.streams.W", "head.streams.b"):
                p = params[key]
                p[..., [0, 1]] = p[..., [1, 0]]
        ref.copy_in(params)
        if how is not None:
            net.aggregation = how

    def forward(x):
        if plain:
            v, a, _ = net.streams(x)
            return v[:, None] + a
        return ref.forward(x)

    return NetworkFunctions(copy_in, forward, ref.backward)


def _network_apply(network: Any, case: dict) -> Any:
    network.copy_in({k: v.copy() for k, v in case["params"].items()})
    x = case["x"]
    if "grad_q" not in case:
        return np.asarray(to_numpy(network.forward(x.copy())))
    grads = network.backward(x.copy(), case["grad_q"].copy())
    if not isinstance(grads, Mapping):
        raise AnswerRaised(
            TypeError(f"backward returned {type(grads).__name__}, expected a dict name -> grad")
        )
    missing = sorted(set(case["params"]) - set(grads))
    if missing:
        raise AnswerRaised(KeyError(f"backward's dict lacks {missing} (curiousq's names)"))
    return tuple(np.asarray(to_numpy(grads[k])) for k in case["params"])


class _GuardedNetwork:
    def __init__(self, network: Any) -> None:
        self.network = network

    def copy_in(self, params):
        try:
            return self.network.copy_in(params)
        except Exception as err:
            shapes = {k: v.shape for k, v in params.items()}
            raise AnswerRaised(err, f"in copy_in; curiousq's parameters are {shapes}") from err

    def forward(self, x):
        return guarded(self.network.forward)(x)

    def backward(self, x, grad_q):
        return guarded(self.network.backward)(x, grad_q)


def check_dueling_network(
    network: Any,
    *,
    obs_dim: int = 3,
    n_actions: int = 4,
    hidden: tuple[int, ...] = (64, 32),
    how: str = "max",
    dtype: str = "float64",
    seed: int = 0,
) -> Report:
    r"""A dueling Q network (eq. 5-11) with curiousq's weights: Q and the parameter gradients.

    ``network`` has ``copy_in(params)``, ``forward(x)`` and, optionally,
    ``backward(x, grad_q)``: a :class:`NetworkFunctions` for a
    forward/backward pair, or :class:`curiousq.testing.torch_adapter.TorchNetwork`
    for a PyTorch module with its weight-copy functions. The reference is
    ``curiousq.nn.DuelingNetwork(obs_dim, n_actions, hidden, how)`` (ReLU
    trunk, the head ``[V | A]``), its weights drawn from ``seed``.

    Sub-checks: *forward: a batch of states* (64), *forward: one state*,
    *backward: parameter gradients* (``grad_q`` random), *backward: a
    TD-loss gradient* (one action per row; from :func:`curiousq.nn.td_loss`).
    Without ``backward`` the last two are skipped (reported as passed with a
    note). Tolerance: values for Q (``1e-12``/``1e-5``), gradients for the
    gradients (``1e-10``/``1e-4``). Named mistakes: the advantage mean where
    the max was asked (and the reverse), the value and advantage columns
    swapped, V + A without the aggregation.
    """
    if dtype not in DTYPES:
        return bad_input("dueling_network", f"dtype must be one of {DTYPES}, got {dtype!r}")
    if how not in ("max", "mean"):
        return bad_input("dueling_network", f"how must be 'max' or 'mean', got {how!r}", dtype)
    for attr in ("copy_in", "forward"):
        if not callable(getattr(network, attr, None)):
            return bad_input(
                "dueling_network",
                f"the network needs a {attr}() (see NetworkFunctions), "
                f"got {type(network).__name__}",
                dtype,
            )
    np_dtype = np.dtype(dtype)

    def build(aggregation=how):
        return nn.DuelingNetwork(obs_dim, n_actions, hidden, aggregation, seed=seed, dtype=np_dtype)

    params = {k: v.copy() for k, v in build().parameters().items()}
    rng = np.random.default_rng([seed, 5])
    x = rng.normal(size=(64, obs_dim)).astype(np_dtype)
    ref = curiousq_network(build())
    other = "mean" if how == "max" else "max"
    mistakes = {
        f"the advantage {other} where the {how} was asked": _network_variant(
            build(), other, False, False
        ),
        "the value and advantage columns swapped (column 0 of head.streams is V)": (
            _network_variant(build(), None, True, False)
        ),
        "V + A without subtracting the max or mean (no aggregation)": _network_variant(
            build(), None, False, True
        ),
    }
    ex = derived(None, "dueling_network", "network", ref, mistakes, apply=_network_apply)
    q_ref = ref.forward(x)
    actions = rng.integers(0, n_actions, size=64)
    _, g_td = nn.td_loss(q_ref, rng.normal(size=64).astype(np_dtype), actions=actions)
    forward_parts = [
        Part("forward: a batch of states", fixed({"params": params, "x": x})),
        Part("forward: one state", fixed({"params": params, "x": x[:1].copy()})),
    ]
    g_rtol, g_atol = tolerance("gradient", dtype)
    said = f"every parameter's gradient agrees (rtol={g_rtol:g}, atol={g_atol:g})"
    backward_parts = [
        Part(
            "backward: parameter gradients",
            fixed({"params": params, "x": x, "grad_q": rng.normal(size=(64, n_actions))}),
            message=said,
        ),
        Part(
            "backward: a TD-loss gradient",
            fixed({"params": params, "x": x, "grad_q": g_td}),
            message=said,
        ),
    ]
    mine = _GuardedNetwork(network)
    first = run_check("dueling_network", ex, forward_parts, mine, dtype, 1, seed, guard=False)
    if getattr(network, "backward", None) is None:
        skipped = tuple(
            SubCheck(p.name, True, "not checked: the network has no backward")
            for p in backward_parts
        )
        return dataclasses.replace(first, subchecks=(*first.subchecks, *skipped))
    second = run_check(
        "dueling_network", ex, backward_parts, mine, dtype, 1, seed, "gradient", guard=False
    )
    named = tuple(_named_gradients(sub, params) for sub in second.subchecks)
    return Report("dueling_network", (*first.subchecks, *named), dtype, first.tolerance)


def _named_gradients(sub: SubCheck, params: Mapping[str, np.ndarray]) -> SubCheck:
    """A failed backward sub-check with its gradients shown by parameter name."""
    if sub.passed or not isinstance(sub.expected, tuple) or not isinstance(sub.got, tuple):
        return sub
    names = list(params)
    if len(sub.expected) != len(names) or len(sub.got) != len(names):
        return sub
    return dataclasses.replace(
        sub,
        expected=dict(zip(names, sub.expected, strict=True)),
        got=dict(zip(names, sub.got, strict=True)),
    )


check_dueling_network = register_check(
    "dueling_network",
    (
        "forward: a batch of states",
        "forward: one state",
        "backward: parameter gradients",
        "backward: a TD-loss gradient",
    ),
)(check_dueling_network)
