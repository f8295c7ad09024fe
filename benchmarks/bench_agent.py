"""Benchmark: the improved agent's learning update, NumPy vs PyTorch CPU, and training speed.

What is timed
-------------
1. **One learning update** with every component on (the ``improved`` preset:
   Double DQN target, dueling head with max aggregation, prioritized replay,
   ICM on the 7-number observation), batch 64, as
   :meth:`curiousq.agents.Agent.update` does it: PER sample -> ICM curiosity
   reward and ICM Adam step -> total reward (eq. 20) -> Double-DQN target
   (eq. 4) -> weighted TD loss (eq. 24), backward, Adam -> priorities ->
   target copy every 200 updates.
2. **The same update written in PyTorch** (CPU, one thread; the twin lives in
   ``docs/torch_twin.py``, where the docs explain it and the tests run it), with the same
   networks, sharing the same NumPy prioritized replay code, so that only the
   network and loss work differs. Before timing, three float64 updates from
   the same state are checked to give the same parameters in both (Q network
   and ICM), number for number.
3. **The reference update**: :func:`curiousq.agents.reference.update`, the
   same update written out as one function on plain arrays, with no
   modules, checks or caches, checked first to give the library's numbers
   bit for bit (losses, Q and ICM parameters, priorities; float64 and
   float32). Its time is close to what the arithmetic and NumPy's per-call
   cost come to on this machine, so ``numpy / reference`` is what the
   library's structure costs, and ``torch / reference`` about the most a
   NumPy version of this update could gain over PyTorch here.
4. **Training speed**: environment steps per second of ``train`` on the
   20x20-1 map with the ``improved`` preset (acting, the environment step,
   storing, one update per step), and microseconds per environment step.

Both dtypes (float64, float32). Every measurement is repeated; medians are
printed, and the ratios PyTorch / NumPy (> 1: NumPy is faster) and NumPy /
reference. NumPy's BLAS and PyTorch run on one thread.

Run::

    python benchmarks/bench_agent.py            # full
    python benchmarks/bench_agent.py --quick    # fewer repeats
    python benchmarks/bench_agent.py --hidden 64 32   # the paper's 3-64-32-4 sizes
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import importlib.util
from pathlib import Path

import numpy as np

from curiousq.agents import make_agent, make_env, reference, train

MAP = "20x20-1"


def _torch_twin():
    """docs/torch_twin.py, the PyTorch update documented and tested with the docs."""
    path = Path(__file__).resolve().parent.parent / "docs" / "torch_twin.py"
    spec = importlib.util.spec_from_file_location("torch_twin", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


torch_update_factory = _torch_twin().torch_update_factory


def filled_agent(dtype: str, seed: int = 0, **overrides):
    """An ``improved`` agent whose memory holds 2000 transitions of random play on the map."""
    env = make_env("improved", MAP)
    agent = make_agent("improved", env, seed=seed, dtype=dtype, **overrides)
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    while len(agent.replay) < agent.config.memory:
        a = int(rng.integers(env.action_space.n))
        obs2, r, term, trunc, _ = env.step(a)
        agent.replay.add(obs, a, r, obs2, term)
        obs = obs2
        if term or trunc:
            obs, _ = env.reset()
    return agent, env


def reference_update_factory(agent):
    """:func:`curiousq.agents.reference.update` on a copy of the agent's learning state."""
    state = reference.ReferenceState.from_agent(agent)
    return lambda: reference.update(state)


def check_reference_numbers(**overrides) -> None:
    """Three updates from the same state, both dtypes: the reference gives the library's bits."""
    for dtype in ("float64", "float32"):
        ours, _ = filled_agent(dtype, **overrides)
        state = reference.ReferenceState.from_agent(ours)
        same = all(ours.update() == reference.update(state) for _ in range(3))  # the losses
        pairs = [(ours.online.flat_params, state.q), (ours.target.flat_params, state.q_target)]
        pairs += [(ours.icm.networks.flat_params, state.icm)]
        pairs += [(ours.replay.state_dict()["priorities"], state.replay.state_dict()["priorities"])]
        same = same and all(np.array_equal(a, b) for a, b in pairs)
        print(f"same numbers: 3 {dtype} updates, library == reference bit for bit: {same}")
        if not same:
            raise SystemExit("the library and the reference update compute different numbers")


def check_same_numbers(**overrides) -> None:
    """Three float64 updates from the same state: same parameters in NumPy and PyTorch."""
    ours, _ = filled_agent("float64", **overrides)
    twin, _ = filled_agent("float64", **overrides)  # same seed: the same weights and memory
    update, parameters = torch_update_factory(twin)
    for _ in range(3):
        ours.update()
        update()
    theirs = parameters()
    mine = {**ours.online.parameters(), **ours.icm.networks.parameters()}
    worst = max(float(np.max(np.abs(mine[k] - v))) for k, v in theirs.items())
    print(f"same numbers: 3 float64 updates, max |theta_numpy - theta_torch| = {worst:.1e}")
    if worst > 1e-10:
        raise SystemExit("parameters differ between NumPy and PyTorch")


def time_calls(f, n: int, clock=time.perf_counter) -> float:
    """Microseconds per call of ``f()`` over ``n`` calls (``clock``: e.g. ``time.process_time``)."""
    start = clock()
    for _ in range(n):
        f()
    return (clock() - start) / n * 1e6


def training_speed(dtype: str, episodes: int, seed: int, **overrides) -> tuple[float, int]:
    """Microseconds per environment step of ``train`` on the map (after 5 warm-up episodes)."""
    env = make_env("improved", MAP)
    agent = make_agent("improved", env, seed=seed, dtype=dtype, **overrides)
    train(agent, env, 5, eval_every=None, progress=False)
    steps0 = agent.env_steps
    start = time.perf_counter()
    train(agent, env, 5 + episodes, eval_every=None, progress=False)
    steps = agent.env_steps - steps0
    return (time.perf_counter() - start) / steps * 1e6, steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--updates", type=int, default=300, help="timed updates per repeat")
    parser.add_argument("--repeats", type=int, default=9)
    parser.add_argument("--episodes", type=int, default=10, help="timed training episodes")
    parser.add_argument("--quick", action="store_true", help="3 repeats of 100 updates")
    parser.add_argument(
        "--hidden",
        type=int,
        nargs=2,
        default=None,
        metavar=("H1", "H2"),
        help="hidden sizes of the Q network (default: the preset's 128 64; the paper's: 64 32)",
    )
    args = parser.parse_args()
    overrides = {} if args.hidden is None else {"hidden": tuple(args.hidden)}
    if args.quick:
        args.updates, args.repeats, args.episodes = 100, 3, 4
    try:
        import torch

        have_torch, version = True, torch.__version__
    except ImportError:
        have_torch, version = False, "not installed"
    hidden = overrides.get("hidden", "preset")
    print(
        f"numpy {np.__version__}, torch {version}, map {MAP}, preset improved, batch 64, "
        f"hidden {hidden}"
    )
    print(f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}, load {os.getloadavg()}")
    check_reference_numbers(**overrides)
    if have_torch:
        check_same_numbers(**overrides)

    for dtype in ("float64", "float32"):
        times: dict[str, list[float]] = {"numpy": [], "reference": [], "torch": []}
        for repeat in range(args.repeats):
            agent, _ = filled_agent(dtype, seed=repeat, **overrides)
            twin, _ = filled_agent(dtype, seed=repeat, **overrides)
            calls = {"numpy": agent.update, "reference": reference_update_factory(twin)}
            if have_torch:
                twin, _ = filled_agent(dtype, seed=repeat, **overrides)
                calls["torch"] = torch_update_factory(twin)[0]
            for name, f in calls.items():  # interleaved: both see the same machine load
                time_calls(f, 20)  # warm-up
                times[name].append(time_calls(f, args.updates))
        med = {k: float(np.median(v)) for k, v in times.items() if v}
        line = (
            f"{dtype}: update  numpy {med['numpy']:7.1f} us   reference {med['reference']:7.1f} us"
            f"   numpy / reference = {med['numpy'] / med['reference']:.2f}"
        )
        if "torch" in med:
            line += (
                f"\n{dtype}: update  torch {med['torch']:7.1f} us   torch / numpy = "
                f"{med['torch'] / med['numpy']:.2f}   torch / reference = "
                f"{med['torch'] / med['reference']:.2f}"
            )
        print(line)
        speeds = [training_speed(dtype, args.episodes, seed, **overrides) for seed in range(3)]
        us = float(np.median([s for s, _ in speeds]))
        print(
            f"{dtype}: training {us:7.1f} us per env step = {1e6 / us:7.0f} env steps/s "
            f"(median of 3 runs of {args.episodes} episodes, {speeds[0][1]} steps in the first)"
        )


if __name__ == "__main__":
    main()
