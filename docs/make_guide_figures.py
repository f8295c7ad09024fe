"""Draw the guide pages' figures to ``docs/images/guide/<page>.png``.

Run from the repository root::

    python docs/make_guide_figures.py [--out docs/images/guide] [--only tabular replay ...]

Every number in a figure is computed here by the library itself (nothing is
typed in), from fixed seeds, so a rerun draws the same pictures. The whole
script takes a few minutes on one core (the agents' figure trains for 300
episodes); each figure is one function below, named after its guide page, and
prints the numbers the page quotes.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from curiousq import equations, nn
from curiousq.agents import make_agent, make_env, train
from curiousq.curiosity import ICM
from curiousq.envs import draw_map, load_map, random_map
from curiousq.explore import paper_schedule
from curiousq.files import atomic_write
from curiousq.planners import any_angle_shortest, astar, dijkstra
from curiousq.replay import SumTree, importance_weights, priority
from curiousq.tabular import maximization_bias

OUT = Path(__file__).parent / "images" / "guide"


def save(fig, path: Path) -> None:
    with atomic_write(path) as f:
        fig.savefig(f, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    print(f"-> {path}")


def tabular(out: Path) -> None:
    """The maximization bias (Sutton & Barto, Example 6.7) with the library's two agents."""
    res = maximization_bias(n_runs=2000, n_episodes=300, n_b_actions=10, seed=0, progress=False)
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    episodes = np.arange(1, 301)
    ax.plot(episodes, 100 * res["q_learning"], label="Q-learning (eq. 1)")
    ax.plot(episodes, 100 * res["double_q"], label="Double Q-learning (eq. 2)")
    ax.axhline(100 * res["optimal"], color="k", ls="--", lw=1, label="optimal (ε / 2)")
    ax.set(xlabel="episode", ylabel="% of runs going left in A", ylim=(0, 100))
    ax.set_title("Maximization bias, 10 actions in B, 2,000 runs")
    ax.legend()
    save(fig, out / "tabular.png")
    q, d = 100 * res["q_learning"], 100 * res["double_q"]
    print(f"  Q-learning peak {q.max():.0f} % (episode {q.argmax() + 1}), last {q[-1]:.0f} %")
    print(f"  Double Q peak {d.max():.0f} %, last {d[-1]:.0f} %")


def exploration(out: Path) -> None:
    """The paper's epsilon schedule, Boltzmann probabilities (eq. 12), UCB widths (eq. 14-15)."""
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4))
    schedule = paper_schedule()
    total = 1000
    axes[0].step(np.arange(total) / total, [schedule(e, total) for e in range(total)], where="post")
    axes[0].set(xlabel="progress (episode / total)", ylabel="ε (random action)", ylim=(0, 0.8))
    axes[0].set_title("paper_schedule(): 0.7, 0.3, 0.05")

    mu = np.array([1.0, 0.5, 0.0, -0.5])
    taus = np.logspace(-2, 1.5, 200)
    probs = np.stack([equations.boltzmann_probabilities(mu, t) for t in taus])
    for i, m in enumerate(mu):
        axes[1].semilogx(taus, probs[:, i], label=f"μ = {m:g}")
    axes[1].set(xlabel="temperature τ", ylabel="p_i", ylim=(0, 1))
    axes[1].set_title("Boltzmann, eq. 12")
    axes[1].legend(fontsize=8)

    counts = np.arange(0, 51)
    for t in (10, 100, 1000):
        axes[2].plot(counts, equations.ucb_uncertainty(t, counts), label=f"eq. 15, t = {t}")
    axes[2].plot(
        counts[1:],
        equations.hoeffding_uncertainty(0.01, counts[1:]),
        "k--",
        label="eq. 14, p = 0.01",
    )
    axes[2].set(xlabel="N(a), times the action was taken", ylabel="U(a)", ylim=(0, 2))
    axes[2].set_title("UCB uncertainty")
    axes[2].legend(fontsize=8)
    fig.tight_layout()
    save(fig, out / "exploration.png")


def nn_page(out: Path) -> None:
    """The dueling head's streams for one state (eq. 11), and a gradient check of the network."""
    net = nn.DuelingNetwork(3, 4, hidden=(64, 32), aggregation="max", seed=0)
    mean_net = nn.DuelingNetwork(3, 4, hidden=(64, 32), aggregation="mean", seed=0)
    s = np.array([[0.2, -0.5, 0.3]])
    v, a, q = net.streams(s)
    _, _, q_mean = mean_net.streams(s)
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6), gridspec_kw={"width_ratios": [1.1, 1]})
    x = np.arange(4)
    axes[0].bar(x - 0.27, a[0], 0.27, label="A(s, a), advantage stream")
    axes[0].bar(x, q[0], 0.27, label="Q = V + A − max A (eq. 11)")
    axes[0].bar(x + 0.27, q_mean[0], 0.27, label="Q = V + A − mean A")
    axes[0].axhline(float(np.ravel(v)[0]), color="k", ls="--", lw=1, label="V(s), value stream")
    axes[0].set_xticks(x, ["north", "east", "south", "west"])
    axes[0].set_title("an untrained DuelingNetwork(3, 4), one state")
    axes[0].set_ylabel("value")
    axes[0].legend(fontsize=7, loc="lower right")

    rng = np.random.default_rng(1)
    errors = nn.grad_check(net, rng.normal(size=(8, 3)))
    names = list(errors)
    axes[1].barh(names, [max(errors[n], 1e-18) for n in names])
    axes[1].axvline(1e-6, color="r", ls="--", lw=1, label="10⁻⁶: the tests' bound")
    axes[1].set_xscale("log")
    axes[1].set(xlabel="relative error, backward vs central differences (float64)")
    axes[1].set_title("grad_check(DuelingNetwork, x)")
    axes[1].invert_yaxis()
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    save(fig, out / "nn.png")
    print(f"  largest relative error {max(errors.values()):.1e} over {len(errors)} arrays")


def replay(out: Path) -> None:
    """Sum-tree sampling against p / sum p, and the importance weights (Schaul et al. 2016)."""
    rng = np.random.default_rng(0)
    n = 16
    td = np.abs(rng.normal(size=n)) * np.linspace(0.2, 3.0, n)
    p = priority(td, alpha=0.6, eps=1e-6)
    tree = SumTree(n)
    tree.update(np.arange(n), p)
    draws = 200_000
    leaves = np.concatenate([tree.sample(64, rng) for _ in range(draws // 64)])
    freq = np.bincount(leaves, minlength=n) / leaves.size
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.5))
    x = np.arange(n)
    axes[0].bar(x, p / p.sum(), 0.8, color="0.8", label="P(i) = p_i / Σ p")
    axes[0].plot(x, freq, "o", color="C3", ms=4, label=f"SumTree.sample, {leaves.size:,} draws")
    axes[0].set(xlabel="slot i", ylabel="probability")
    axes[0].set_title("p_i = (|δ_i| + ε)^α, α = 0.6")
    axes[0].legend(fontsize=8)

    probs = p / p.sum()
    order = np.argsort(probs)
    for beta in (0.4, 0.7, 1.0):
        w = importance_weights(probs, size=n, beta=beta, normalize="batch")
        axes[1].plot(probs[order], w[order], "o-", ms=3, label=f"β = {beta}")
    axes[1].set(xlabel="P(i)", ylabel="w_i = (N P(i))^-β / max w")
    axes[1].set_title("importance weights")
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    save(fig, out / "replay.png")
    print(f"  largest |frequency - P| {np.abs(freq - probs).max():.4f}")


def curiosity(out: Path) -> None:
    """The curiosity reward fades on the paper's state: an ICM trained on every transition."""
    grid_map = random_map(10, 0.2, seed=0)
    env = make_env("paper", grid_map)
    s, a, s2, bump = [], [], [], []
    for cell in grid_map.free_cells():
        if cell == grid_map.goal:
            continue
        for action in range(env.n_actions):
            nxt, _, _, collided = env.transition(cell, action)
            s.append(env.observe(cell))
            a.append(action)
            s2.append(env.observe(nxt))
            bump.append(collided)
    s, a, s2, bump = np.array(s), np.array(a), np.array(s2), np.array(bump)
    icm = ICM(3, 4, eta=1.0, beta=0.8, lr=1e-3, seed=0)
    rng = np.random.default_rng(0)
    steps, free, hit = [], [], []
    for step in range(3001):
        if step % 50 == 0:
            r = icm.intrinsic_reward(s, a, s2)
            steps.append(step)
            free.append(r[~bump].mean())
            hit.append(r[bump].mean())
        batch = rng.integers(0, len(s), 64)
        icm.update(s[batch], a[batch], s2[batch])
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    ax.semilogy(steps, free, label=f"free moves ({(~bump).sum()})")
    ax.semilogy(steps, hit, label=f"moves into an obstacle or the wall ({bump.sum()})")
    ax.set(xlabel="ICM updates (Adam, batches of 64, lr 1e-3)", ylabel="mean r_int (eq. 23, η = 1)")
    ax.set_title("Curiosity fades on the raw state (x, y, angle), 10×10 map")
    ax.legend(fontsize=8)
    save(fig, out / "curiosity.png")
    print(f"  free: {free[0]:.2e} -> {free[-1]:.2e}; collisions: {hit[0]:.2e} -> {hit[-1]:.2e}")


def agents(out: Path) -> None:
    """What train() logs: a short run of the improved preset on a small map."""
    grid_map = random_map(8, 0.15, seed=3)
    env = make_env("improved", grid_map)
    agent = make_agent("improved", env, seed=0)
    log = train(agent, env, 300, eval_every=10, progress=False)
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.3))
    episodes = log["episode"] + 1
    window = 20
    kernel = np.ones(window) / window
    axes[0].plot(episodes, log["extrinsic"], ".", ms=2, color="0.6", label="per episode")
    axes[0].plot(
        episodes[window - 1 :], np.convolve(log["extrinsic"], kernel, "valid"), label="mean of 20"
    )
    axes[0].set(xlabel="episode", ylabel="Σ r_e")
    axes[0].set_title("environment's return")
    axes[0].legend(fontsize=8)
    axes[1].semilogy(episodes, log["td_loss"], label="TD loss (eq. 24)")
    axes[1].semilogy(episodes, log["icm_forward"], label="ICM forward loss (eq. 25)")
    axes[1].set(xlabel="episode")
    axes[1].set_title("losses, mean over the episode's updates")
    axes[1].legend(fontsize=8)
    eval_episodes = log.eval("episode")  # episodes trained when the evaluation ran
    axes[2].step(eval_episodes, log.eval("reached").astype(float), where="post", label="reached")
    axes[2].step(
        eval_episodes, log.eval("optimal").astype(float) - 0.03, where="post", label="optimal"
    )
    axes[2].plot(episodes, log["epsilon"], color="0.5", lw=1, label="ε")
    axes[2].set(xlabel="episode", ylim=(-0.1, 1.1))
    axes[2].set_title("greedy evaluation every 10 episodes")
    axes[2].legend(fontsize=8)
    fig.suptitle("train(make_agent('improved', env, seed=0), env, 300) on an 8×8 map", y=1.03)
    fig.tight_layout()
    save(fig, out / "agents.png")
    reached, optimal = log.eval("reached"), log.eval("optimal")
    print(f"  greedy path reached the goal in {reached.sum()} of {reached.size} evaluations")
    print(f"  reached after: {eval_episodes[reached].tolist()}")
    print(f"  optimal after: {eval_episodes[optimal].tolist()}")


def planners(out: Path) -> None:
    """A* in both motion models against the any-angle optimum, and what A* saves over Dijkstra."""
    grid_map = load_map("20x20-1")
    a4, a8 = astar(grid_map, 4), astar(grid_map, 8)
    best = any_angle_shortest(grid_map)
    d8 = dijkstra(grid_map, 8)
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.2))
    draw_map(
        grid_map,
        {
            f"A*, 4-connected ({a4.length:.2f})": a4.path,
            f"A*, 8-connected ({a8.length:.2f})": a8.path,
            f"any-angle optimum ({best.length:.2f})": best.path,
        },
        ax=axes[0],
        title="20x20-1: three motion models",
    )
    draw_map(grid_map, ax=axes[1], legend=False, title="cells expanded (8-connected)")
    for result, colour, size in ((d8, "C1", 7), (a8, "C0", 3.5)):  # A*'s cells on top
        order = np.asarray(result.order, dtype=float)
        label = f"{result.method}: {result.expanded} cells expanded"
        centre = order + 0.5  # cell (r, c) is the square [r, r + 1] x [c, c + 1]
        axes[1].plot(centre[:, 1], centre[:, 0], "s", ms=size, color=colour, label=label)
    axes[1].legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=2)
    fig.tight_layout()
    save(fig, out / "planners.png")
    print(f"  lengths 4: {a4.length:.3f}, 8: {a8.length:.3f}, any-angle: {best.length:.3f}")
    print(f"  expanded: A* {a8.expanded}, Dijkstra {d8.expanded}")


FIGURES = {
    "tabular": tabular,
    "exploration": exploration,
    "nn": nn_page,
    "replay": replay,
    "curiosity": curiosity,
    "agents": agents,
    "planners": planners,
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument("--only", nargs="*", choices=sorted(FIGURES), default=sorted(FIGURES))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for name in args.only:
        print(name)
        FIGURES[name](args.out)


if __name__ == "__main__":
    main()
