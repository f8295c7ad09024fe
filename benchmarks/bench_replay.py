"""Benchmark: prioritized sampling with the sum trees vs ``Generator.choice(p=...)``.

One operation = what a prioritized DQN does to its priorities per learning
step: draw 64 transitions in proportion to their priorities, then write 64
new priorities. The new priorities are drawn before timing (a pool of rows,
used in turn by every variant): computing ``(|delta| + eps) ** alpha`` is the
same line in every variant and is not sampling or updating, so it is left out
of the tree and choice rows. The PER rows put it back.

- ``choice``: ``rng.choice(n, 64, p=prio / prio.sum())`` then ``prio[idx] = new``,
  on the same priorities, timed in the same run (the baseline).
- ``tree``: ``WideSumTree.sample(64, rng)`` (stratified) then
  ``WideSumTree.update``, the public, validated methods. Also with the
  defaults: ``find`` on queries built outside the tree (``find`` checks them),
  and ``sample`` with ``update_unchecked``, to show what the input checks cost.
- ``binary``: the same with the textbook binary ``SumTree``.
- ``fused floor``: the same work hand-fused into one function on the tree's
  arrays, without checks, guards or method calls (checked to leave the tree
  exactly as the library does): the most any NumPy version of it could gain.
- ``PER`` rows compare the whole public path, ``PrioritizedReplay.sample(64)``
  + ``update_priorities`` (batch gather, importance weights, priority formula,
  checks), with the same path written around ``choice``; their ratio is
  against that choice path.

Also a sweep of the wide tree's fan-out (2 to 64) and root width. Times are
medians of many repeats, interleaved in rounds so that a busy machine slows
every variant alike. Goals: the wide tree >= 1.5x faster than choice at 2,000
(issue 5); the PER path >= 50x faster than its choice version at 1,000,000
(issue 15).

Run::

    python benchmarks/bench_replay.py            # about a minute
    python benchmarks/bench_replay.py --quick    # a few seconds, noisier
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from curiousq.replay import PrioritizedReplay, SumTree, WideSumTree

B = 64
ALPHA, EPS, BETA = 0.6, 1e-6, 0.4


def median_us(ops: dict, visits: int, calls: dict) -> dict:
    """Median time per call in microseconds.

    The ops take turns (``visits`` times round-robin, ``calls[name]`` calls
    per turn), so that load from other processes hits every op alike.
    """
    samples = {name: [] for name in ops}
    for _ in range(visits):
        for name, fn in ops.items():
            for _ in range(calls[name]):
                t0 = time.perf_counter()
                fn()
                samples[name].append(time.perf_counter() - t0)
    return {name: 1e6 * float(np.median(s)) for name, s in samples.items()}


def td_errors(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.standard_normal(n)


class PriorityPool:
    """New priorities drawn before timing: ``next()`` gives the next row of 64."""

    def __init__(self, rng: np.random.Generator, rows: int = 512):
        self.rows = (np.abs(td_errors(rng, rows * B).reshape(rows, B)) + EPS) ** ALPHA
        self.k = 0

    def next(self) -> np.ndarray:
        self.k = (self.k + 1) % len(self.rows)
        return self.rows[self.k]


def tree_op(tree, rng: np.random.Generator, pool: PriorityPool, variant: str = "sample"):
    """``sample`` + ``update`` on a ``SumTree`` or a ``WideSumTree``.

    ``"find"``: queries built here, checked by ``find``; ``"unchecked"``:
    ``update_unchecked`` (wide tree only).
    """
    strata = np.arange(B)

    def op():
        tree.update(tree.sample(B, rng), pool.next())

    def op_find():
        q = (strata + rng.random(B)) * (tree.total / B)
        tree.update(tree.find(q), pool.next())

    def op_unchecked():
        tree.update_unchecked(tree.sample(B, rng), pool.next())

    return {"sample": op, "find": op_find, "unchecked": op_unchecked}[variant]


def fused_op(tree: WideSumTree, rng: np.random.Generator, pool: PriorityPool):
    """``sample`` + ``update_unchecked`` hand-fused: the floor of what NumPy can do here.

    The same array operations on the tree's own arrays (a stratified descent,
    the leaf writes, the parents recomputed, the root's running sum), written
    as one function: no input checks, no guard against a query at or past a
    row's sum, no check for repeated indices, no method calls. Its time is
    what the arithmetic and NumPy's per-call cost come to here; the distance
    from the library's row is what the checks and guards cost.
    """
    levels, flats, fanout, depth = tree._levels, tree._flat_levels, tree.fanout, tree.depth
    prefix = tree._prefix()  # [0, running sums of the root's children]
    strata = np.arange(B)
    before_row = np.arange(-1, B * fanout - 1, fanout)

    def op():
        q = (strata + rng.random(B)) * (prefix[-1] / B)
        node = prefix[1:].searchsorted(q, side="right")
        if depth:
            q = q - prefix.take(node)
        for d in range(1, depth + 1):
            rows = np.add.accumulate(levels[d].take(node, axis=0), axis=1)
            child = (rows > q[:, None]).argmax(axis=1)
            node = node * fanout + child
            if d < depth:
                q = q - np.where(child > 0, rows.take(before_row + child), 0.0)
        flats[-1][node] = pool.next()
        for d in range(depth, 0, -1):
            node = node // fanout
            flats[d - 1][node] = np.add.reduce(levels[d].take(node, axis=0), axis=1)
        np.add.accumulate(levels[0], out=prefix[1:])

    return op


def check_fused_matches_the_library(n: int, prio: np.ndarray) -> None:
    """The fused op leaves the tree exactly as ``sample`` + ``update`` do (same seed)."""
    trees = [WideSumTree(n), WideSumTree(n)]
    pools = [PriorityPool(np.random.default_rng(1)), PriorityPool(np.random.default_rng(1))]
    rngs = [np.random.default_rng(2), np.random.default_rng(2)]
    for tree in trees:
        tree.update(np.arange(n), prio)
    library, fused = tree_op(trees[0], rngs[0], pools[0]), fused_op(trees[1], rngs[1], pools[1])
    for _ in range(20):
        library()
        fused()
    for a, b in zip(trees[0]._levels, trees[1]._levels, strict=True):
        assert np.array_equal(a, b), "the fused op does not match the library"
    assert trees[0].total == trees[1]._prefix()[-1]


def choice_op(prio: np.ndarray, rng: np.random.Generator, pool: PriorityPool):
    n = prio.size

    def op():
        idx = rng.choice(n, B, p=prio / prio.sum())
        prio[idx] = pool.next()

    return op


def per_op(per: PrioritizedReplay, rng: np.random.Generator):
    def op():
        _batch, idx, _weights = per.sample(B)
        per.update_priorities(idx, td_errors(rng, B))

    return op


def per_choice_op(per: PrioritizedReplay, prio: np.ndarray, rng: np.random.Generator):
    """The same public path written around Generator.choice (no tree)."""
    store = per.buffer
    n = prio.size

    def op():
        total = prio.sum()
        idx = rng.choice(n, B, p=prio / total)
        _batch = store.gather(idx)
        _weights = (n * prio[idx] / total) ** -BETA
        _weights /= _weights.max()  # normalize='batch', the default
        td = td_errors(rng, B)
        if not np.all(np.isfinite(td)):
            raise ValueError
        prio[idx] = (np.abs(td) + EPS) ** ALPHA

    return op


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, noisier")
    args = parser.parse_args()
    visits = 20 if args.quick else 100
    per_names = ("PER path written with choice", "PER sample+update_priorities (defaults)")

    print(f"numpy {np.__version__}; batch {B}; load average {os.getloadavg()[0]:.2f}")
    print(f"medians over {visits} turns; microseconds per (sample 64 + update 64)")
    print("ratio = choice time / variant time (> 1: faster than choice)\n")
    for n in (2_000, 100_000, 1_000_000):
        rng = np.random.default_rng(0)
        prio0 = (np.abs(td_errors(rng, n)) + EPS) ** ALPHA
        pool = PriorityPool(rng)
        ops = {"choice": choice_op(prio0.copy(), rng, pool)}
        configs = [(k, 4096) for k in (2, 4, 8, 16, 32, 64)]
        configs += [(32, r) for r in (32, 1024, 16384)]
        for k, r in configs:
            tree = WideSumTree(n, fanout=k, root_width=r)
            tree.update(np.arange(n), prio0)
            ops[f"tree fanout={k} root_width={r} (depth {tree.depth})"] = tree_op(tree, rng, pool)
        binary = SumTree(n)
        binary.update(np.arange(n), prio0)
        ops[f"binary SumTree (depth {binary.depth})"] = tree_op(binary, rng, pool)

        for variant, label in [("find", "own queries through find"), ("unchecked", "unchecked")]:
            tree = WideSumTree(n)
            tree.update(np.arange(n), prio0)
            ops[f"tree defaults, {label}"] = tree_op(tree, rng, pool, variant)
        check_fused_matches_the_library(n, prio0)
        tree = WideSumTree(n)
        tree.update(np.arange(n), prio0)
        ops["fused floor (no checks, guards, methods)"] = fused_op(tree, rng, pool)

        per = PrioritizedReplay(n, obs_shape=3, beta_start=BETA, seed=0)
        zeros = np.zeros((n, 3))
        per.add_batch(zeros, np.zeros(n, dtype=np.int64), np.zeros(n), zeros, np.zeros(n, bool))
        per.update_priorities(np.arange(n), td_errors(rng, n))
        ops[per_names[0]] = per_choice_op(per, prio0.copy(), rng)
        ops[per_names[1]] = per_op(per, rng)

        # Calls per turn: about 10 ms of a choice path, 10 calls of the others.
        calls = {name: max(1, 200_000 // n) if "choice" in name else 10 for name in ops}
        med = median_us(ops, visits, calls)
        print(f"capacity {n:,}")
        for name, us in med.items():
            if name not in per_names:
                print(f"  {name:<44s} {us:10.1f} us   x{med['choice'] / us:7.1f}")
        for name in per_names:
            print(f"  {name:<44s} {med[name]:10.1f} us   x{med[per_names[0]] / med[name]:7.1f}")
        print()


if __name__ == "__main__":
    main()
