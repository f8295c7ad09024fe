import copy
import doctest
import importlib

import numpy as np
import pytest

from curiousq.agents import (
    TrainableAgent,
    greedy_path,
    load_checkpoint,
    make_agent,
    reached_goal,
    train,
)
from curiousq.agents import make_env as make_preset_env
from curiousq.envs import GridMap, GridWorld, Rewards, bfs_steps
from curiousq.equations import double_q_update, q_learning_update
from curiousq.explore import UCB, Boltzmann, CountBonus, EpsilonGreedy, LinearSchedule
from curiousq.tabular import DoubleQLearning, QLearning, value_iteration

MAP_4X4 = "S...\n.#..\n..#.\n...G\n"
MAP_5X5 = "S....\n.##..\n...#.\n.#...\n...#G\n"
AGENTS = [QLearning, DoubleQLearning]


def make_env(text, **kwargs):
    kwargs.setdefault("rewards", Rewards(goal=1.0, collision=-0.5, step=-0.05))
    return GridWorld(GridMap.from_text(text), observation="index", **kwargs)


# Deterministic maps, every cell a possible start, alpha 0.8: in a deterministic MDP
# a constant step size still converges to Q* exactly, provided every state-action
# pair keeps being tried (epsilon 0.5 on the 4x4 map, a uniformly random behaviour
# on the 5x5). Stated tolerance: 1e-3 of the largest |Q*|, on every pair. The episode
# budgets are about twice the largest need seen over 6 seeds.
@pytest.mark.parametrize("cls", AGENTS)
@pytest.mark.parametrize(
    ("text", "epsilon", "max_steps", "episodes"),
    [(MAP_4X4, 0.5, 60, 1500), (MAP_5X5, 1.0, 20, 800)],
    ids=["4x4", "5x5"],
)
def test_converges_to_value_iteration(cls, text, epsilon, max_steps, episodes):
    env = make_env(text, random_start=1.0, max_steps=max_steps)
    q_star = value_iteration(env, gamma=0.9)
    agent = cls.for_env(env, alpha=0.8, gamma=0.9, strategy=EpsilonGreedy(epsilon), seed=1)
    train(agent, env, episodes, eval_every=None, progress=False)
    assert np.nanmax(np.abs(agent.q - q_star)) < 1e-3 * np.nanmax(np.abs(q_star))
    path = greedy_path(agent, env)
    d = bfs_steps(env.grid_map.obstacles, env.grid_map.start, 4)
    assert path.reached and path.cells[-1] == env.grid_map.goal
    assert path.steps == len(path.cells) - 1 == d[env.grid_map.goal]
    assert path.cells == greedy_path(agent.q, env).cells  # the same policy, read off the table


@pytest.mark.parametrize("cls", AGENTS)
def test_the_tabular_agents_are_trainable_agents(cls):
    assert isinstance(cls(4, 2), TrainableAgent)
    assert cls(4, 2).name == cls.__name__


@pytest.mark.parametrize("cls", AGENTS)
def test_log(cls):
    env = make_env(MAP_4X4, max_steps=30)
    agent = cls.for_env(env, alpha=0.5, seed=0)
    h = train(agent, env, 60, eval_every=20, progress=False)
    assert h["episode"].tolist() == list(range(60))
    assert h["success"].dtype == bool and h["length"].dtype == np.int64
    assert np.all((h["length"] >= 6) & (h["length"] <= 30))
    # an episode that ends before the limit reached the goal (collisions do not end it)
    assert np.all(h["success"][h["length"] < 30])
    assert h["success"][-10:].all()  # it learns
    assert agent.episode == 60 and agent.state_visits.sum() == h["length"].sum() + 60
    # no bonus, e_scale = i_scale = 1: the return is the environment's
    np.testing.assert_array_equal(h["return"], h["extrinsic"])
    assert np.all(h["intrinsic"] == 0) and np.isnan(h["td_loss"]).all()
    assert agent.env_steps == agent.learn_steps == h["env_steps"][-1] == h["length"].sum()
    np.testing.assert_array_equal(h["epsilon"], 0.1)
    assert h.eval("episode").tolist() == [20, 40, 60] and h.eval("optimal")[-1]


@pytest.mark.parametrize("cls", AGENTS)
def test_same_seed_same_bits(cls):
    runs = []
    for _ in range(2):
        env = make_env(MAP_4X4, random_start=0.5, slip=0.1, max_steps=30)
        agent = cls.for_env(env, seed=42)
        h = train(agent, env, 30, progress=False)
        runs.append((h["return"], agent.q))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])
    env = make_env(MAP_4X4, random_start=0.5, slip=0.1, max_steps=30)
    other = train(cls.for_env(env, seed=43), env, 30, progress=False)
    assert not np.array_equal(other["return"], runs[0][0])


@pytest.mark.parametrize("cls", AGENTS)
def test_training_on_gives_the_bits_of_one_call(cls):
    def fresh():
        env = make_env(MAP_4X4, random_start=0.5, slip=0.1, max_steps=30)
        return cls.for_env(env, seed=4, bonus=CountBonus("sqrt", 0.1)), env

    agent, env = fresh()
    once = train(agent, env, 20, progress=False)
    agent2, env2 = fresh()
    log = train(agent2, env2, 8, progress=False)
    log = train(agent2, env2, 20, progress=False, log=log)
    np.testing.assert_array_equal(log["length"], once["length"])
    np.testing.assert_array_equal(log["return"], once["return"])
    np.testing.assert_array_equal(agent2.q, agent.q)
    np.testing.assert_array_equal(agent2.state_visits, agent.state_visits)


@pytest.mark.parametrize("cls", AGENTS)
def test_resume_from_a_checkpoint_equals_uninterrupted(tmp_path, cls):
    def fresh():
        env = make_env(MAP_5X5, random_start=0.5, max_steps=40)
        bonus = CountBonus("inverse", 0.2)
        return cls.for_env(env, alpha=0.5, seed=2, bonus=bonus, e_scale=0.5, i_scale=2.0), env

    agent, env = fresh()
    full = train(agent, env, 15, eval_every=4, progress=False)
    path = tmp_path / "tabular.npz"
    agent1, env1 = fresh()
    train(
        agent1,
        env1,
        15,
        eval_every=4,
        progress=False,
        checkpoint_path=path,
        callbacks=[lambda log, ag: len(log) == 6],
    )
    agent2, env2 = fresh()
    resumed = train(
        agent2, env2, 15, eval_every=4, progress=False, checkpoint_path=path, resume=True
    )
    for key in ("return", "extrinsic", "intrinsic", "length", "success", "epsilon"):
        np.testing.assert_array_equal(resumed[key], full[key], err_msg=key)
    assert resumed.paths == full.paths
    state, state2 = agent.state_dict(), agent2.state_dict()
    assert state.keys() == state2.keys()
    for key in state:
        np.testing.assert_array_equal(state[key], state2[key], err_msg=key)
    # eq. 20 with the agent's weights: R = 0.5 r + 2 r_i
    np.testing.assert_allclose(full["return"], 0.5 * full["extrinsic"] + 2.0 * full["intrinsic"])
    # a checkpoint fits only an agent with the same settings; a refusal changes nothing
    other = cls.for_env(env, alpha=0.3, seed=2, bonus=CountBonus("inverse", 0.2))
    before = other.state_dict()
    with pytest.raises(ValueError, match="other settings"):
        load_checkpoint(path, other, env)
    assert all(np.array_equal(v, other.state_dict()[k]) for k, v in before.items())


@pytest.mark.parametrize("terminated", [False, True])
def test_q_learning_updates_give_the_bits_of_eq_1(terminated):
    # the table's update is plain Python: every entry it writes is q_learning_update's
    agent = QLearning(6, 3, alpha=0.3, gamma=0.9, seed=0)
    rng = np.random.default_rng(1)
    agent.table[...] = rng.normal(size=(6, 3))
    for _ in range(200):
        s, a, s2, r = int(rng.integers(6)), int(rng.integers(3)), int(rng.integers(6)), rng.normal()
        before = agent.table.copy()
        agent.learn(s, a, r, s2, terminated)
        expected = before.copy()
        expected[s, a] = q_learning_update(before[s, a], r, before[s2], 0.3, 0.9, terminated)
        assert np.array_equal(agent.table, expected) and agent.table[s, a] == expected[s, a]


def test_double_q_updates_each_table_about_half_the_time(monkeypatch):
    env = make_env(MAP_4X4, max_steps=40)
    agent = DoubleQLearning.for_env(env, alpha=0.5, seed=3)
    updated = []
    real_update = agent.update

    def recording_update(state, action, reward, next_state, terminated):
        # the coin the update is about to draw, read from a copy of the generator
        in_a = copy.deepcopy(agent.rng).random() < 0.5
        qa, qb = agent.q_a.copy(), agent.q_b.copy()
        real_update(state, action, reward, next_state, terminated)
        # the table being updated selects (its own row), the other one evaluates: eq. 2,
        # the bits of curiousq.equations.double_q_update; the other table is unchanged
        (first, second), (new, same) = (
            ((qa, qb), (agent.q_a, agent.q_b)) if in_a else ((qb, qa), (agent.q_b, agent.q_a))
        )
        expected = double_q_update(
            first[state, action],
            reward,
            first[next_state],
            second[next_state],
            0.5,
            0.9,
            terminated,
        )
        assert new[state, action] == expected
        first[state, action] = expected
        assert np.array_equal(new, first) and np.array_equal(same, second)
        updated.append("a" if in_a else "b")

    monkeypatch.setattr(agent, "update", recording_update)
    h = train(agent, env, 300, progress=False)
    assert len(updated) == h["length"].sum() > 1500
    assert abs(updated.count("a") / len(updated) - 0.5) < 0.04  # a fair coin
    # it acts on the sum of both tables
    s = env.cell_index((0, 1))
    np.testing.assert_array_equal(agent.action_values(s), agent.q_a[s] + agent.q_b[s])
    np.testing.assert_array_equal(agent.q, 0.5 * (agent.q_a + agent.q_b))


def test_schedule_sees_the_episode_and_resume():
    seen = []

    def schedule(episode, total):
        seen.append((episode, total))
        return 0.2

    env = make_env(MAP_4X4, max_steps=20)
    agent = QLearning.for_env(env, strategy=EpsilonGreedy(schedule), seed=0)
    train(agent, env, 10, progress=False)
    h = train(agent, env, 20, progress=False)  # goes on from agent.episode
    assert seen[1:] == [(e, 10) for e in range(10)] + [(e, 20) for e in range(10, 20)]
    assert h["episode"].tolist() == list(range(10, 20)) and agent.episode == 20


def test_callback_sees_every_episode():
    env = make_env(MAP_4X4, max_steps=20)
    agent = DoubleQLearning.for_env(env, seed=0)
    seen = []

    def record(log, agent_):
        assert agent_ is agent and agent.episode == log["episode"][-1] + 1 == len(log)
        seen.append((log["episode"][-1], log["length"][-1], agent.q[0].max()))

    h = train(agent, env, 12, progress=False, callbacks=[record])
    assert [e for e, _, _ in seen] == list(range(12))
    assert [n for _, n, _ in seen] == h["length"].tolist()


def test_ctrl_c_stops_cleanly():
    env = make_env(MAP_4X4, max_steps=20)
    agent = QLearning.for_env(env, seed=0)
    real_step, calls = env.step, {"n": 0}

    def step(action):
        calls["n"] += 1
        if calls["n"] == 50:
            raise KeyboardInterrupt
        return real_step(action)

    env.step = step
    h = train(agent, env, 100, progress=False)
    assert len(h["episode"]) == agent.episode < 100
    assert h["length"].sum() < 50


@pytest.mark.parametrize(
    "strategy", [Boltzmann(0.1), UCB(4, c=0.5), EpsilonGreedy(LinearSchedule(1.0, 0.05))]
)
def test_other_strategies_learn_the_map(strategy):
    env = make_env(MAP_4X4, max_steps=40)
    agent = QLearning.for_env(env, alpha=0.5, strategy=strategy, seed=0)
    h = train(agent, env, 300, progress=False)
    assert h["success"][-20:].mean() > 0.8


def test_ucb_counts_per_state():
    env = make_env(MAP_4X4, max_steps=40)
    ucb = UCB(4)
    agent = QLearning.for_env(env, strategy=ucb, seed=0)
    h = train(agent, env, 5, progress=False)
    counted = sum(ucb.counts(s).sum() for s in range(env.n_cells))
    assert counted == h["length"].sum()


def test_count_bonus_is_learned_from_and_logged_as_intrinsic():
    env = make_env(MAP_5X5, rewards=Rewards(goal=1.0, collision=-0.25), max_steps=40)
    bonus = CountBonus("sqrt", scale=0.5)
    agent = QLearning.for_env(env, alpha=0.5, bonus=bonus, strategy=EpsilonGreedy(0.2), seed=0)
    learned, env_rewards, real_update, real_step = [], [], agent.update, env.step

    def step(action):
        out = real_step(action)
        env_rewards.append(out[1])
        return out

    def update(state, action, reward, next_state, terminated):  # what observe learns from
        learned.append((reward, next_state))
        real_update(state, action, reward, next_state, terminated)

    env.step, agent.update = step, update
    h = train(agent, env, 20, progress=False)
    # the agent learns from r + scale / sqrt(N(s')), counting the visit of s' first
    seen: dict[int, int] = {}
    for (reward, s2), r_env in zip(learned, env_rewards, strict=True):
        seen[s2] = seen.get(s2, 0) + 1
        assert reward == pytest.approx(r_env + 0.5 / np.sqrt(seen[s2]))
    assert all(bonus.count(s2) == n for s2, n in seen.items())
    # ... and logs the environment's return and the bonus apart
    np.testing.assert_allclose(h["extrinsic"].sum(), np.sum(env_rewards))
    np.testing.assert_allclose(
        h["intrinsic"].sum(),
        sum(r - r_env for (r, _), r_env in zip(learned, env_rewards, strict=True)),
    )
    np.testing.assert_allclose(h["return"], h["extrinsic"] + h["intrinsic"])


def test_works_with_a_gymnasium_env():
    gym = pytest.importorskip("gymnasium")
    env = gym.make("FrozenLake-v1", is_slippery=False)
    agent = QLearning.for_env(env, alpha=0.5, gamma=0.9, strategy=EpsilonGreedy(0.3), seed=0)
    h = train(agent, env, 400, eval_every=None, progress=False)
    assert h.n_evals == 1 and np.isfinite(h.eval("return")[0])  # one greedy episode
    assert h["success"][-50:].mean() > 0.5
    env.close()


def test_reached_goal():
    class NoMap:
        pass

    assert reached_goal(NoMap(), True, {}) is True
    assert reached_goal(NoMap(), True, {"is_success": False}) is False
    env = make_env(MAP_4X4)
    assert reached_goal(env, True, {"cell": (3, 3)}) is True
    assert reached_goal(env, True, {"cell": (0, 1)}) is False  # e.g. collision="end"


def test_save_and_load(tmp_path):
    env = make_env(MAP_4X4, max_steps=20)
    for cls in AGENTS:
        agent = cls.for_env(env, alpha=0.3, seed=0)
        train(agent, env, 20, progress=False)
        path = tmp_path / f"{cls.__name__}.npz"
        agent.save(path)
        fresh = cls.for_env(env)
        fresh.load(path)
        np.testing.assert_array_equal(fresh.q, agent.q)
        np.testing.assert_array_equal(fresh.state_visits, agent.state_visits)
        assert (fresh.alpha, fresh.episode) == (0.3, 20)
        assert list(tmp_path.glob("tmp*")) == []  # no temporary file left behind
    with pytest.raises(ValueError, match="QLearning"):
        DoubleQLearning.for_env(env).load(tmp_path / "QLearning.npz")
    with pytest.raises(ValueError, match="shape"):
        QLearning(3, 4).load(tmp_path / "QLearning.npz")


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (lambda: QLearning(4, 4, alpha=0.0), ValueError, "alpha"),
        (lambda: QLearning(4, 4, alpha=1.2), ValueError, "alpha"),
        (lambda: DoubleQLearning(4, 4, gamma=-0.1), ValueError, "gamma"),
        (lambda: QLearning(4, 4, gamma=1.5), ValueError, "gamma"),
        (lambda: QLearning(0, 4), ValueError, "n_states"),
        (lambda: QLearning(4, 0), ValueError, "n_actions"),
        (lambda: QLearning(4, 2.0), TypeError, "n_actions"),
        (lambda: QLearning(4, 4, strategy="greedy"), TypeError, "strategy"),
        (lambda: QLearning(4, 4, bonus=1.0), TypeError, "bonus"),
        (lambda: QLearning(4, 4, initial_q=np.inf), ValueError, "initial_q"),
        (lambda: QLearning.for_env(GridWorld(GridMap.from_text("SG\n"))), ValueError, "discrete"),
        (lambda: train(QLearning(5, 4), make_env(MAP_4X4), 5), ValueError, "outside"),
        (lambda: train(QLearning(16, 4), make_env(MAP_4X4), 0), ValueError, "episodes"),
        (lambda: train(QLearning(16, 4), make_env(MAP_4X4)), TypeError, "episodes"),
        (lambda: QLearning(4, 4, env_seed=-1), ValueError, "env_seed"),
        (lambda: QLearning(4, 4, e_scale=-1.0), ValueError, "e_scale"),
        (lambda: QLearning(16, 4).state_index(np.array([0.5, 1.0])), TypeError, "observations"),
        (lambda: QLearning(16, 4).state_index(16), ValueError, "state"),
    ],
)
def test_bad_inputs(call, error, match):
    with pytest.raises(error, match=match):
        call()


@pytest.mark.parametrize(
    "module", ["base", "q_learning", "double_q", "value_iteration", "maximization_bias", "plots"]
)
def test_docstring_examples_run(module):
    mod = importlib.import_module(f"curiousq.tabular.{module}")
    result = doctest.testmod(mod)
    assert result.attempted > 0 and result.failed == 0


def test_the_double_q_preset_is_double_q_learning():
    env = make_preset_env("double_q", GridMap.from_text(MAP_4X4))
    agent = make_agent("double_q", env, seed=0, count_bonus="sqrt")
    assert isinstance(agent, DoubleQLearning) and agent.name == "double_q"
    assert agent.config.count_bonus == "sqrt" and agent.bonus.kind == "sqrt"
    assert agent.alpha == agent.config.lr and agent.gamma == agent.config.gamma
    log = train(agent, env, 5, progress=False)
    assert np.all(log["intrinsic"] > 0)
    np.testing.assert_allclose(
        log["return"],
        agent.config.e_scale * log["extrinsic"] + agent.config.i_scale * log["intrinsic"],
    )


class SteppedWorld(GridWorld):
    """A GridWorld with a step of its own: train steps it and checks every transition."""

    def step(self, action):
        return super().step(action)


@pytest.mark.parametrize("cls", AGENTS)
def test_checking_the_world_once_gives_the_bits_of_checking_every_step(cls):
    runs = []
    for world in (GridWorld, SteppedWorld):
        env = world(
            GridMap.from_text(MAP_5X5),
            observation="index",
            rewards=Rewards(goal=1.0, collision=-0.25, step=-0.05),
            random_start=0.5,
            max_steps=40,
        )
        agent = cls.for_env(
            env, alpha=0.5, strategy=EpsilonGreedy(0.3), bonus=CountBonus("sqrt", 0.1), seed=1
        )
        checked, real_check = [], agent._check_transition

        def check(*transition, real_check=real_check, checked=checked):
            checked.append(transition)
            return real_check(*transition)

        agent._check_transition = check
        log = train(agent, env, 150, eval_every=25, progress=False)
        runs.append((log, agent.state_dict(), len(checked)))
    (fast, state, n_fast), (slow, state_slow, n_slow) = runs
    # a GridWorld of the table's size is checked once: no transition is checked again;
    # a world with another step is checked at every step
    assert n_fast == 0 and n_slow == slow["length"].sum() > 1000
    for key in ("return", "extrinsic", "intrinsic", "length", "success", "collisions", "epsilon"):
        np.testing.assert_array_equal(fast[key], slow[key], err_msg=key)
    assert fast.paths == slow.paths
    assert state.keys() == state_slow.keys()
    for key in state:
        np.testing.assert_array_equal(state[key], state_slow[key], err_msg=key)


def test_an_agent_with_its_own_observe_is_called_at_every_step():
    env = make_env(MAP_4X4, max_steps=20)
    seen = []

    class Logging(QLearning):
        def observe(self, obs, action, reward, next_obs, terminated):
            seen.append(int(next_obs))
            return super().observe(obs, action, reward, next_obs, terminated)

    h = train(Logging.for_env(env, seed=0), env, 5, progress=False)
    assert len(seen) == h["length"].sum() > 0
    agent, replaced = QLearning.for_env(env, seed=0), []
    real_act = agent.act
    agent.act = lambda obs, explore=True: replaced.append(explore) or real_act(obs, explore)
    h = train(agent, env, 5, progress=False)
    assert replaced.count(True) == h["length"].sum() > 0  # (False: the greedy evaluation)
