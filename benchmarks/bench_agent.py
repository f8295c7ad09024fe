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
3. **The fused floor**: the same update hand-written as one function on the
   agent's own arrays, with no modules, checks or caches: only the array
   operations the maths needs (:func:`fused_update_factory`, checked to give
   the library's parameters). Its time is what the arithmetic and NumPy's
   per-call cost come to on this machine, so ``numpy / fused`` is what the
   library's structure costs, and ``torch / fused`` is the most any NumPy
   version of this update could gain over PyTorch here.
4. **Training speed**: environment steps per second of ``train`` on the
   20x20-1 map with the ``improved`` preset (acting, the environment step,
   storing, one update per step), and microseconds per environment step.

Both dtypes (float64, float32). Every measurement is repeated; medians are
printed, and the ratios PyTorch / NumPy (> 1: NumPy is faster) and NumPy / fused. NumPy's BLAS
and PyTorch run on one thread.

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

from curiousq.agents import make_agent, make_env, train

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


def fused_update_factory(agent):
    """The agent's update hand-fused: the floor of what NumPy can do for the same maths.

    The same update as :meth:`Agent.update` for the ``improved`` configuration
    (Double DQN, dueling max head, PER, identity-feature ICM, no count bonus),
    written as one function on the agent's own arrays: no modules, no checks,
    no caches, no dicts, every array op that the maths needs and nothing else.
    What it costs is what the arithmetic and NumPy's per-call overhead cost on
    this machine; the library's update is compared against it.
    """
    cfg, icm = agent.config, agent.icm
    assert cfg.double and cfg.dueling == "max" and cfg.prioritized and icm is not None
    assert cfg.count_bonus is None and cfg.huber is None and cfg.grad_clip is None
    assert icm.networks.encoder is None
    B, dtype = cfg.batch_size, agent.dtype
    rows = np.arange(B)
    eye = np.eye(agent.n_actions, dtype=dtype)

    def linears(net):
        return [m for m in net.trunk.layers if hasattr(m, "W")] + [net.head.streams]

    online, target = linears(agent.online), linears(agent.target)
    fwd = [m for m in icm.networks.forward_model.layers if hasattr(m, "W")]
    inv = [m for m in icm.networks.inverse_model.layers if hasattr(m, "W")]
    if len(online) != 3:
        raise SystemExit("the fused update is written for two hidden layers")

    def q_forward(layers, x):
        h1 = x @ layers[0].W
        h1 += layers[0].b
        np.maximum(h1, 0.0, out=h1)
        h2 = h1 @ layers[1].W
        h2 += layers[1].b
        np.maximum(h2, 0.0, out=h2)
        out = np.asfortranarray(h2 @ layers[2].W)
        out += layers[2].b
        adv = out[:, 1:]
        return out[:, :1] + adv - adv.max(axis=1, keepdims=True), (h1, h2, adv)

    def mlp2_backward(layers, x, h, g):  # Linear-ReLU-Linear, no input gradient
        layers[1].dW[...] = h.T @ g
        layers[1].db[...] = g.sum(axis=0)
        gh = g @ layers[1].W.T
        gh *= h > 0
        layers[0].dW[...] = x.T @ gh
        layers[0].db[...] = gh.sum(axis=0)

    def update() -> float:
        (s, a, r, s2, done), idx, w = agent.replay.sample(B)
        # ICM: forward model (eq. 19, 25), inverse model (eq. 21, 26), reward (eq. 23)
        x_f = np.concatenate([s, eye[a]], axis=1)
        h_f = x_f @ fwd[0].W
        h_f += fwd[0].b
        np.maximum(h_f, 0.0, out=h_f)
        diff = h_f @ fwd[1].W
        diff += fwd[1].b
        diff -= s2
        per_sample = 0.5 * np.sum(diff * diff, axis=1)
        x_i = np.concatenate([s, s2], axis=1)
        h_i = x_i @ inv[0].W
        h_i += inv[0].b
        np.maximum(h_i, 0.0, out=h_i)
        z = h_i @ inv[1].W
        z += inv[1].b
        z -= z.max(axis=1, keepdims=True)
        g_z = np.exp(z)
        g_z /= g_z.sum(axis=1, keepdims=True)
        g_z[rows, a] -= 1.0
        g_z *= (1.0 - icm.beta) / B
        mlp2_backward(fwd, x_f, h_f, diff * (icm.beta / B))
        mlp2_backward(inv, x_i, h_i, g_z)
        icm.optimizer.step()
        # Q: eq. 20, Double DQN target (eq. 4), weighted TD loss (eq. 24)
        reward = cfg.e_scale * r + cfg.i_scale * (icm.eta * per_sample)
        q_next, _ = q_forward(online, s2)
        q_next_target, _ = q_forward(target, s2)
        evaluated = q_next_target[rows, q_next.argmax(axis=1)]
        y = reward + cfg.gamma * np.where(done, 0.0, evaluated)
        q, (h1, h2, adv) = q_forward(online, s)
        td = q[rows, a] - y
        g_sa = td * w / B
        g_out = np.zeros((B, 1 + agent.n_actions), dtype=dtype, order="F")
        g_out[:, 0] = g_sa  # dL/dV: one action per row has a gradient
        g_out[rows, 1 + a] = g_sa
        g_out[rows, 1 + adv.argmax(axis=1)] -= g_sa  # through the max of eq. 11
        l0, l1, l2 = online
        l2.dW[...] = h2.T @ g_out
        l2.db[...] = g_out.sum(axis=0)
        g = g_out @ l2.W.T
        g *= h2 > 0
        mlp2_backward([l0, l1], s, h1, g)
        agent.optimizer.step()
        agent.replay.update_priorities_unchecked(idx, td)
        agent.learn_steps += 1
        if agent.learn_steps % cfg.target_replace_iter == 0:
            agent.target.flat_params[...] = agent.online.flat_params
        return float(np.mean(w * 0.5 * td * td))

    return update


def check_fused_numbers(**overrides) -> None:
    """Three float64 updates from the same state: the fused floor computes the same update."""
    ours, _ = filled_agent("float64", **overrides)
    twin, _ = filled_agent("float64", **overrides)
    update = fused_update_factory(twin)
    for _ in range(3):
        ours.update()
        update()
    modules = [(ours.online, twin.online), (ours.target, twin.target)]
    modules.append((ours.icm.networks, twin.icm.networks))
    worst = max(float(np.max(np.abs(a.flat_params - b.flat_params))) for a, b in modules)
    print(f"same numbers: 3 float64 updates, max |theta_library - theta_fused| = {worst:.1e}")
    if worst > 1e-12:
        raise SystemExit("parameters differ between the library and the fused update")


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


def time_calls(f, n: int) -> float:
    start = time.perf_counter()
    for _ in range(n):
        f()
    return (time.perf_counter() - start) / n * 1e6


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
    check_fused_numbers(**overrides)
    if have_torch:
        check_same_numbers(**overrides)

    for dtype in ("float64", "float32"):
        times: dict[str, list[float]] = {"numpy": [], "fused": [], "torch": []}
        for repeat in range(args.repeats):
            agent, _ = filled_agent(dtype, seed=repeat, **overrides)
            twin, _ = filled_agent(dtype, seed=repeat, **overrides)
            calls = {"numpy": agent.update, "fused": fused_update_factory(twin)}
            if have_torch:
                twin, _ = filled_agent(dtype, seed=repeat, **overrides)
                calls["torch"] = torch_update_factory(twin)[0]
            for name, f in calls.items():  # interleaved: both see the same machine load
                time_calls(f, 20)  # warm-up
                times[name].append(time_calls(f, args.updates))
        med = {k: float(np.median(v)) for k, v in times.items() if v}
        line = (
            f"{dtype}: update  numpy {med['numpy']:7.1f} us   fused floor {med['fused']:7.1f} us"
            f"   numpy / fused = {med['numpy'] / med['fused']:.2f}"
        )
        if "torch" in med:
            line += (
                f"\n{dtype}: update  torch {med['torch']:7.1f} us   torch / numpy = "
                f"{med['torch'] / med['numpy']:.2f}   torch / fused = "
                f"{med['torch'] / med['fused']:.2f}"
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
