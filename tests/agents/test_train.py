"""train: logs, reproducibility, resume == uninterrupted, the NaN guard, greedy paths, callbacks."""

from itertools import pairwise

import numpy as np
import pytest

from curiousq.agents import (
    EPISODE_KEYS,
    NonFiniteError,
    TrainLog,
    greedy_path,
    load_checkpoint,
    make_agent,
    make_env,
    optimal_length,
    train,
)
from curiousq.envs import GridMap, bfs_path

SMALL = GridMap.from_text("S...\n.##.\n....\n#..G\n")
# Mechanics, not learning, are tested here: a small network and memory keep the tests quick.
QUICK = {"hidden": (16, 16), "memory": 500, "icm_hidden": 16}


def _run(episodes, preset="improved", seed=0, **kwargs):
    env = make_env(preset, SMALL)
    agent = make_agent(preset, env, seed=seed, learning_starts=64, count_bonus="sqrt", **QUICK)
    log = train(agent, env, episodes, eval_every=5, progress=False, **kwargs)
    return agent, env, log


def _same_logs(a: TrainLog, b: TrainLog):
    for key in EPISODE_KEYS:
        if key != "wall_time":  # the only column that is not reproducible
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    for key in a.evals:
        np.testing.assert_array_equal(a.eval(key), b.eval(key), err_msg=key)
    assert a.paths == b.paths


def test_log_columns():
    agent, _, log = _run(6)
    assert len(log) == 6 and log.n_evals == 2
    np.testing.assert_array_equal(log["episode"], np.arange(6))
    assert log["env_steps"][-1] == agent.env_steps == log["length"].sum()
    assert np.all(np.diff(log["wall_time"]) >= 0)
    cfg = agent.config
    np.testing.assert_allclose(
        log["return"], cfg.e_scale * log["extrinsic"] + cfg.i_scale * log["intrinsic"]
    )
    assert np.all(log["intrinsic"] > 0)  # curiosity and count bonus are on
    np.testing.assert_array_equal(log["epsilon"], [0.7, 0.7, 0.7, 0.3, 0.3, 0.05])  # of 6
    assert np.isfinite(log["td_loss"][-1]) and np.isfinite(log["icm_forward"][-1])
    assert set(log.to_dict()["evals"]) == set(log.evals)


def test_same_seed_same_log_other_seed_other_log():
    _, _, a = _run(8, seed=1)
    _, _, b = _run(8, seed=1)
    _same_logs(a, b)
    _, _, c = _run(8, seed=2)
    assert not np.array_equal(a["length"], c["length"])


@pytest.mark.parametrize("preset", ["improved", "dqn", "double_q"])
def test_resume_equals_uninterrupted(tmp_path, preset):
    kwargs = {} if preset == "double_q" else {"count_bonus": "sqrt", **QUICK}

    def fresh():
        env = make_env(preset, SMALL)
        return make_agent(preset, env, seed=3, **kwargs), env

    agent, env = fresh()
    full = train(agent, env, 12, eval_every=4, progress=False)

    path = tmp_path / f"{preset}.npz"
    agent1, env1 = fresh()
    train(
        agent1,
        env1,
        12,
        eval_every=4,
        progress=False,
        checkpoint_path=path,
        checkpoint_every=5,
        callbacks=[lambda log, ag: len(log) == 7],
    )  # "interrupted" at 7
    assert agent1.episode == 7
    agent2, env2 = fresh()  # a new process: new objects, state from the file only
    resumed = train(
        agent2, env2, 12, eval_every=4, progress=False, checkpoint_path=path, resume=True
    )
    _same_logs(full, resumed)
    state, state2 = agent.state_dict(), agent2.state_dict()
    assert state.keys() == state2.keys()
    for key in state:
        np.testing.assert_array_equal(state[key], state2[key], err_msg=key)


def test_checkpoint_is_plain_npz(tmp_path):
    path = tmp_path / "c.npz"
    _, _, log = _run(3, checkpoint_path=path)
    with np.load(path, allow_pickle=False) as data:
        assert all(data[k].dtype != object for k in data.files)
    other_env = make_env("improved", SMALL)
    other = make_agent(
        "improved", other_env, seed=0, learning_starts=64, count_bonus="sqrt", **QUICK
    )
    loaded = load_checkpoint(path, other, other_env)
    _same_logs(log, loaded)
    assert other.episode == 3
    assert not list(tmp_path.glob("*.tmp"))  # the atomic write left nothing behind


class NaNRewardAt:
    """Wraps an env; the reward of one step of one episode is NaN."""

    def __init__(self, env, episode, step):
        self.env, self.episode, self.step_no = env, episode, step
        self.n_episode, self.t = -1, 0

    def __getattr__(self, name):
        return getattr(self.env, name)

    def reset(self, **kwargs):
        self.n_episode += 1
        self.t = 0
        return self.env.reset(**kwargs)

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        if (self.n_episode, self.t) == (self.episode, self.step_no):
            r = float("nan")
        self.t += 1
        return obs, r, term, trunc, info


def test_nan_reward_stops_training_naming_episode_and_step():
    env = make_env("improved", SMALL)
    agent = make_agent("improved", env, seed=0, **QUICK)
    with pytest.raises(NonFiniteError, match=r"episode 2 at step 3: .*reward is nan"):
        train(agent, NaNRewardAt(env, episode=2, step=3), 5, progress=False)


@pytest.mark.filterwarnings("ignore:invalid value encountered")
def test_nan_q_values_stop_training():
    env = make_env("improved", SMALL)
    agent = make_agent("improved", env, seed=0, schedule="constant", epsilon=0.0, **QUICK)
    agent.online.flat_params[:] = np.inf
    with pytest.raises(NonFiniteError, match="episode 0 at step 0"):
        train(agent, env, 2, progress=False)


class Scripted:
    """A stand-in agent whose greedy action is given by a function of the cell."""

    def __init__(self, env, policy):
        self.env, self.policy = env, policy

    def act(self, obs, explore=True):
        cell = next(
            c for c in self.env.grid_map.free_cells() if np.array_equal(self.env.observe(c), obs)
        )
        return self.policy(cell)


def test_greedy_path_follows_the_policy_and_detects_loops():
    env = make_env("improved", SMALL)
    shortest = bfs_path(SMALL.obstacles, SMALL.start, SMALL.goal)
    moves = {(1, 0): 2, (0, 1): 1, (-1, 0): 0, (0, -1): 3}
    step_of = {a: moves[(b[0] - a[0], b[1] - a[1])] for a, b in pairwise(shortest)}
    path = greedy_path(Scripted(env, lambda c: step_of.get(c, 0)), env)
    assert path.reached and path.optimal and path.collisions == 0 and not path.loop
    assert path.cells == shortest
    assert path.length == optimal_length(env) == 6.0
    # always north from the start: a collision, the robot stays, the observation repeats
    bump = greedy_path(Scripted(env, lambda c: 0), env)
    assert bump.loop and not bump.reached and bump.collisions == 1 and bump.cells == [(0, 0)]
    # east then west forever: a loop of two cells
    back = greedy_path(Scripted(env, lambda c: 1 if c == (0, 0) else 3), env)
    assert back.loop and not back.reached and back.cells == [(0, 0), (0, 1), (0, 0)]
    assert back.steps == 2 and not back.optimal


def test_greedy_path_with_collision_end_and_8_connectivity():
    env = make_env("paper", SMALL)
    end = greedy_path(Scripted(env, lambda c: 0), env)  # "end": the collision terminates
    assert not end.reached and end.collisions == 1 and not end.loop
    env8 = make_env("improved", SMALL, connectivity=8)
    assert optimal_length(env8) == pytest.approx(4 + np.sqrt(2))  # one diagonal fits


def test_callbacks_see_every_episode_and_can_stop():
    seen = []

    def record(log, agent):
        seen.append((len(log), agent.episode))

    def stop_at_4(log, agent):
        return len(log) == 4

    _, _, log = _run(10, callbacks=[record, stop_at_4])
    assert seen == [(i, i) for i in range(1, 5)] and len(log) == 4
    with pytest.raises(TypeError, match="callbacks"):
        _run(2, callbacks=[3])


def test_training_continues_from_the_agent_episode():
    env = make_env("dqn", SMALL)
    agent = make_agent("dqn", env, seed=0, **QUICK)
    log = train(agent, env, 3, progress=False)
    log = train(agent, env, 5, progress=False, log=log)
    assert len(log) == 5 and agent.episode == 5
    np.testing.assert_array_equal(log["episode"], np.arange(5))


def test_bad_arguments():
    env = make_env("dqn", SMALL)
    agent = make_agent("dqn", env, seed=0)
    with pytest.raises(ValueError, match="episodes"):
        train(agent, env, 0)
    with pytest.raises(ValueError, match="checkpoint_path"):
        train(agent, env, 2, resume=True)
    with pytest.raises(ValueError, match="eval_every"):
        train(agent, env, 2, eval_every=0)
    with pytest.raises(TypeError, match="GridWorld"):
        greedy_path(agent, object())


def test_both_kinds_of_agent_are_trainable_agents():
    from curiousq.agents import TrainableAgent
    from curiousq.tabular import DoubleQLearning

    env = make_env("dqn", SMALL)
    assert isinstance(make_agent("dqn", env, seed=0, **QUICK), TrainableAgent)
    tabular = make_agent("double_q", make_env("double_q", SMALL), seed=0)
    assert isinstance(tabular, DoubleQLearning) and isinstance(tabular, TrainableAgent)
    assert not hasattr(tabular, "icm")  # the loop needs no stand-in for what a table lacks


def test_greedy_path_of_a_q_table_is_that_of_its_greedy_agent():
    env = make_env("double_q", SMALL)
    agent = make_agent("double_q", env, seed=0, lr=0.5)
    train(agent, env, 60, eval_every=None, progress=False)
    by_agent, by_table = greedy_path(agent, env), greedy_path(agent.q, env)
    assert by_agent == by_table and by_agent.optimal
    with pytest.raises(ValueError, match="shape"):
        greedy_path(np.zeros((3, 4)), env)


def test_divergence_guard_folds_the_rewards_in_before_it_calls_an_update_diverged():
    from types import SimpleNamespace

    from curiousq.agents import DivergenceError
    from curiousq.agents.guard import DivergenceGuard

    agent = SimpleNamespace(config=SimpleNamespace(gamma=0.0, e_scale=0.5, i_scale=2.0))
    guard = DivergenceGuard(agent, factor=2.0)
    guard.see_reward(-20.0, 1.0)  # R = 0.5 * 20 + 2 * 1 = 12, not folded in yet
    assert guard.reward_scale == 1.0
    guard.check_update({"q_max": 23.0, "td_loss": 0.0}, 0, 1)  # within 2 x 12
    assert guard.reward_scale == 12.0
    with pytest.raises(DivergenceError, match="reward scale 12"):
        guard.check_update({"q_max": -25.0, "td_loss": 0.0}, 0, 2)
    guard.see_reward(100.0, 0.0)
    guard.check_state(0)  # after an episode: folded in
    assert guard.reward_scale == 50.0


def test_train_needs_episodes_when_the_agent_has_no_default():
    from curiousq.tabular import QLearning

    env = make_env("double_q", SMALL)
    with pytest.raises(TypeError, match="episodes"):
        train(QLearning.for_env(env), env)


def _blas_threads() -> list[int]:
    from threadpoolctl import threadpool_info

    return [pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"]


@pytest.mark.parametrize("preset", ["double_q", "improved"])
def test_train_runs_with_one_blas_thread_unless_told_otherwise(preset):
    from threadpoolctl import threadpool_limits

    if not _blas_threads():
        pytest.skip("threadpoolctl finds no BLAS library in this process")
    env = make_env(preset, SMALL)
    overrides = {} if preset == "double_q" else QUICK

    def seen_by(**kwargs):
        seen = []
        agent = make_agent(preset, env, seed=0, **overrides)
        train(
            agent,
            env,
            2,
            progress=False,
            callbacks=[lambda *_: seen.append(_blas_threads())],
            **kwargs,
        )
        return seen

    with threadpool_limits(limits=2, user_api="blas"):  # the caller's setting, whatever it is
        before = _blas_threads()
        assert seen_by() == [[1] * len(before)] * 2  # every episode, every BLAS library
        assert _blas_threads() == before  # and restored on return
        assert seen_by(blas_threads=None) == [before] * 2  # None: left as it is
        if max(before) >= 2:  # a BLAS that runs two threads on this machine
            with threadpool_limits(limits=1, user_api="blas"):
                assert seen_by(blas_threads=2) == [before] * 2
    with pytest.raises(ValueError, match="blas_threads"):
        train(make_agent(preset, env, seed=0, **overrides), env, 1, blas_threads=0)


def test_a_widget_trains_with_one_blas_thread():
    from threadpoolctl import threadpool_limits

    from curiousq.widgets import train_variant

    if not _blas_threads():
        pytest.skip("threadpoolctl finds no BLAS library in this process")
    seen = []
    with threadpool_limits(limits=2, user_api="blas"):
        train_variant(SMALL, 2, progress=False, callbacks=[lambda *_: seen.append(_blas_threads())])
    assert seen and all(set(threads) == {1} for threads in seen)


def _counting(act, calls):
    return lambda obs, explore=True: calls.append(explore) or act(obs, explore)


@pytest.mark.parametrize("preset", ["improved", "paper"])
def test_a_checked_grid_world_gives_a_deep_agent_the_bits_of_the_checked_steps(preset):
    """train checks a GridWorld once and calls act_unchecked / observe_unchecked: same bits."""
    runs = []
    for replaced in (False, True):
        env = make_env(preset, SMALL)
        agent = make_agent(preset, env, seed=3, learning_starts=64, **QUICK)
        checked = []
        if replaced:  # a replaced act is always called, with its checks
            agent.act = _counting(agent.act, checked)
        episodes = 12 if preset == "improved" else 120  # the paper's episodes are short
        log = train(agent, env, episodes, eval_every=episodes // 3, progress=False)
        runs.append((log, agent.state_dict(), checked.count(True)))
    (fast, state, n_fast), (slow, state_slow, n_slow) = runs
    assert n_fast == 0 and n_slow == slow["length"].sum() > 0
    assert slow["learn_steps"][-1] > 0  # updates happened in both
    _same_logs(fast, slow)
    assert state.keys() == state_slow.keys()
    for key in state:
        np.testing.assert_array_equal(state[key], state_slow[key], err_msg=key)


def test_a_world_of_another_dtype_goes_through_the_checked_steps():
    env = make_env("improved", SMALL, dtype="float32")
    agent = make_agent("improved", env, seed=0, learning_starts=64, **QUICK)
    assert agent.dtype != env.dtype
    seen = []
    observe = agent.observe_unchecked
    agent.observe_unchecked = lambda *t: seen.append(t[0].dtype) or observe(*t)
    train(agent, env, 3, eval_every=None, progress=False)
    assert seen and set(seen) == {agent.dtype}  # observe converted the world's float32
