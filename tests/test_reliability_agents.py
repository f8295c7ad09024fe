"""Deep agents at the edges: observe/act input, checkpoints that know their run, divergence."""

import json
import re

import numpy as np
import pytest

from curiousq.agents import (
    DivergenceError,
    NonFiniteError,
    load_checkpoint,
    make_agent,
    make_env,
    run_identity,
    save_checkpoint,
    train,
)
from curiousq.agents.guard import network_state
from curiousq.envs import GridMap, Rewards
from curiousq.nn import Adam, mlp
from curiousq.nn.io import load_arrays

SMALL = GridMap.from_text("S...\n.##.\n....\n#..G\n")
OTHER = GridMap.from_text("S...\n.#..\n..#.\n#..G\n")  # same size, other obstacles
QUICK = {"hidden": (16, 16), "memory": 300, "icm_hidden": 16, "learning_starts": 64}


def _agent(preset="improved", grid=SMALL, env_kw=None, **kwargs):
    env = make_env(preset, grid, **(env_kw or {}))
    return make_agent(preset, env, seed=0, **{**QUICK, **kwargs}), env


def _state_equal(a, b):
    sa, sb = a.state_dict(), b.state_dict()
    assert sorted(sa) == sorted(sb)
    for k in sa:
        np.testing.assert_array_equal(sa[k], sb[k], err_msg=k)


# ----------------------------------------------------------------- observe / act
@pytest.mark.parametrize(
    ("action", "error", "match"),
    [
        (9, ValueError, r"action must be in \[0, 4\), got 9"),
        (4, ValueError, r"action must be in \[0, 4\)"),
        (-1, ValueError, r"action must be in \[0, 4\)"),
        (1.0, TypeError, "action must be an int"),
        (True, TypeError, "action must be an int"),
        ("1", TypeError, "action must be an int"),
    ],
)
def test_observe_refuses_actions_out_of_range_and_stores_nothing(action, error, match):
    agent, _ = _agent()
    obs = np.zeros(agent.obs_dim)
    with pytest.raises(error, match=match):
        agent.observe(obs, action, 0.0, obs, False)
    assert len(agent.replay) == 0 and agent.env_steps == 0
    assert agent.observe(obs, np.int64(3), 0.0, obs, False) is None  # numpy ints are fine
    assert agent.observe(obs, np.array(2), 0.0, obs, False) is None
    assert len(agent.replay) == 2


def test_observe_refuses_bad_rewards_and_observations():
    agent, _ = _agent()
    obs = np.zeros(agent.obs_dim)
    with pytest.raises(TypeError, match="reward must be a real number"):
        agent.observe(obs, 0, "1", obs, False)
    with pytest.raises(NonFiniteError, match="reward is nan"):
        agent.observe(obs, 0, float("nan"), obs, False)
    with pytest.raises(ValueError, match="obs must have shape"):
        agent.observe(np.zeros(agent.obs_dim + 1), 0, 0.0, obs, False)
    with pytest.raises(ValueError, match="next_obs must be finite"):
        agent.observe(obs, 0, 0.0, np.full(agent.obs_dim, np.nan), False)
    assert len(agent.replay) == 0


@pytest.mark.parametrize("epsilon", [1.0, 0.0])  # exploring and greedy steps alike
def test_act_checks_the_observation_on_every_step(epsilon):
    agent, _ = _agent(schedule="constant", epsilon=epsilon)
    state = agent.rng.bit_generator.state
    for bad, error in (
        (np.zeros(agent.obs_dim + 2), ValueError),
        (np.zeros((2, agent.obs_dim)), ValueError),
        (np.zeros((1, 1, agent.obs_dim)), ValueError),
        (np.full(agent.obs_dim, np.inf), ValueError),
        ("abc", TypeError),
        (None, TypeError),
    ):
        with pytest.raises(error, match="observation"):
            agent.act(bad)
    assert agent.rng.bit_generator.state == state  # no random draw was spent
    a = agent.act(np.zeros(agent.obs_dim))
    assert 0 <= a < agent.n_actions
    assert agent.act(np.zeros((1, agent.obs_dim)), explore=False) == agent.act(
        np.zeros(agent.obs_dim), explore=False
    )


# ------------------------------------------------------------------ checkpoints
@pytest.fixture
def checkpoint(tmp_path):
    agent, env = _agent()
    train(agent, env, 3, progress=False, eval_every=None)
    path = save_checkpoint(tmp_path / "run.npz", agent, env)
    return path, agent, env


def _rewrite(path, **changes):
    """Save ``path`` again with some arrays replaced, changed by a function, or removed (None)."""
    arrays = load_arrays(path)
    arrays.update({k: v(arrays[k]) if callable(v) else v for k, v in changes.items()})
    np.savez(path, **{k: v for k, v in arrays.items() if v is not None})


def test_checkpoint_round_trip_restores_everything(checkpoint):
    path, agent, env = checkpoint
    other, other_env = _agent()
    log = load_checkpoint(path, other, other_env)
    assert len(log) == 0  # saved without a log
    _state_equal(agent, other)
    assert other_env.np_random.bit_generator.state == env.np_random.bit_generator.state


def test_checkpoint_records_its_run(checkpoint):
    path, agent, env = checkpoint
    with np.load(path, allow_pickle=False) as data:
        ident = json.loads(str(data["identity"]))
    assert ident == run_identity(agent, env)
    assert ident["preset"] == "improved" and ident["dtype"] == "float64"
    assert ident["env"]["shape"] == [4, 4] and len(ident["env"]["map"]) == 64


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: _agent(grid=OTHER), "env.map"),  # another map of the same size
        (
            lambda: _agent(env_kw={"rewards": Rewards(goal=1.0, collision=-1.0)}),
            "env.rewards",
        ),
        (lambda: _agent(env_kw={"max_steps": 7}), "env.max_steps"),
        (lambda: _renamed(_agent(), "dqn"), "preset"),
        (lambda: _agent(dtype="float32"), "dtype"),
        (lambda: _agent(gamma=0.5), "another config"),
    ],
)
def test_checkpoint_refuses_to_resume_into_another_run(checkpoint, make, match):
    path, _, _ = checkpoint
    _refused_and_unchanged(path, *make(), match)


def _refused_and_unchanged(path, agent, env, match):
    """Loading ``path`` fails with a ValueError naming it; agent and env keep their state."""
    before, rng = agent.state_dict(), env.np_random.bit_generator.state
    with pytest.raises(ValueError, match=match) as info:
        load_checkpoint(path, agent, env)
    assert "run.npz" in str(info.value)
    after = agent.state_dict()
    for k in before:
        np.testing.assert_array_equal(before[k], after[k], err_msg=k)
    assert env.np_random.bit_generator.state == rng


def _renamed(agent_env, name):
    agent_env[0].name = name
    return agent_env


def _poison(array):
    out = array.copy()
    out.flat[0] = np.nan
    return out


@pytest.mark.parametrize(
    "changes",
    [
        {"agent.online.trunk.0.W": _poison},
        {"agent.adam.v": lambda v: np.full_like(v, np.inf)},
        {"agent.replay.obs": _poison},
        {"agent.epsilon": np.array(np.nan)},
    ],
)
def test_checkpoint_with_nan_or_inf_is_refused(checkpoint, changes):
    path, _, _ = checkpoint
    _rewrite(path, **changes)
    other, other_env = _agent()
    before = other.state_dict()
    with pytest.raises(ValueError, match="NaN or inf"):
        load_checkpoint(path, other, other_env)
    np.testing.assert_array_equal(
        before["online.trunk.0.W"], other.state_dict()["online.trunk.0.W"]
    )


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"version": np.array(1)}, "version 1"),
        ({"version": None}, "not a curiousq checkpoint"),
        ({"identity": None}, "run identity"),
        ({"agent.counters": None}, "counters"),  # fails after the networks were loaded
        ({"agent.rng": np.array("{}")}, "rng_state"),
        ({"env_rng": np.array("not json")}, "rng_state"),
        ({"log.paths": None}, "paths"),
    ],
)
def test_checkpoint_with_a_bad_part_changes_nothing(checkpoint, changes, match):
    path, _, _ = checkpoint
    _rewrite(path, **changes)
    _refused_and_unchanged(path, *_agent(), match)


@pytest.mark.parametrize("cut", [0, 50, 0.5, -30])
def test_truncated_or_empty_checkpoint_is_a_value_error(checkpoint, cut):
    path, _, _ = checkpoint
    raw = path.read_bytes()
    n = int(len(raw) * cut) if isinstance(cut, float) else (cut if cut >= 0 else len(raw) + cut)
    path.write_bytes(raw[:n])
    other, other_env = _agent()
    with pytest.raises(ValueError, match=r"run\.npz"):
        load_checkpoint(path, other, other_env)


def test_corrupted_checkpoint_bytes_are_a_value_error(checkpoint):
    path, _, _ = checkpoint
    raw = bytearray(path.read_bytes())
    raw[len(raw) // 3 : len(raw) // 3 + 64] = b"\xff" * 64  # inside the data of an array
    path.write_bytes(bytes(raw))
    other, other_env = _agent()
    with pytest.raises(ValueError, match=r"run\.npz"):
        load_checkpoint(path, other, other_env)


def test_a_diverged_state_is_not_saved(tmp_path):
    agent, env = _agent()
    path = save_checkpoint(tmp_path / "run.npz", agent, env)
    good = path.read_bytes()
    agent.optimizer.v[:] = np.inf  # Adam's second moment overflowed
    with pytest.raises(DivergenceError, match=r"adam\.v"):
        save_checkpoint(path, agent, env)
    assert path.read_bytes() == good


# -------------------------------------------------------------------- divergence
@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize("lr", [1e3, 1e8, 1e30])
def test_huge_learning_rates_stop_with_a_divergence_error(lr):
    agent, env = _agent(lr=lr, icm=False)
    with pytest.raises(NonFiniteError, match=r"diverged|non-finite|not finite") as info:
        train(agent, env, 40, progress=False, eval_every=None)
    assert "episode" in str(info.value)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_finite_but_absurd_values_are_caught_before_they_overflow():
    agent, env = _agent(lr=1e3, icm=False)
    with pytest.raises(DivergenceError, match="beyond the limit") as info:
        train(agent, env, 40, progress=False, eval_every=None)
    assert "divergence_factor" in str(info.value)


def test_divergence_factor_is_configurable():
    agent, env = _agent()
    with pytest.raises(DivergenceError, match="beyond the limit"):
        # limit = 1 x reward scale / (1 - gamma): a fresh network on +500 goal rewards exceeds
        # it only if Q grows; force it by scaling the output layer.
        agent.online.flat_params[:] *= 1e6
        train(agent, env, 5, progress=False, eval_every=None, divergence_factor=1.0)
    for bad, error in ((0.5, ValueError), ("big", TypeError), (float("nan"), ValueError)):
        with pytest.raises(error, match="divergence_factor"):
            train(agent, env, 5, progress=False, divergence_factor=bad)


def test_divergence_guard_off_still_checks_finiteness():
    agent, env = _agent()
    log = train(agent, env, 3, progress=False, eval_every=None, divergence_factor=None)
    assert len(log) == 3
    agent.optimizer.v[0] = np.inf  # overflowed: the step divides by it, the parameters stay finite
    with pytest.raises(
        DivergenceError, match=r"episode 3 at step \d+: the Q network's Adam state v"
    ):
        train(agent, env, 4, progress=False, eval_every=None, divergence_factor=None)


def test_a_healthy_run_is_not_stopped_and_gives_the_same_bits():
    a, env_a = _agent()
    b, env_b = _agent()
    log_a = train(a, env_a, 6, progress=False, eval_every=None)
    log_b = train(b, env_b, 6, progress=False, eval_every=None, divergence_factor=None)
    np.testing.assert_array_equal(log_a["td_loss"], log_b["td_loss"])
    _state_equal(a, b)


DEEP_PRESETS = ("paper", "improved", "dqn", "double_dqn", "dueling_double_dqn")
ICM_LOSS_OR_REWARD = "the ICM diverged: batch mean curiosity reward"
ABSURD_Q = "batch mean max Q"


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize(
    ("preset", "blow_up", "what"),
    [
        ("dqn", {"lr": 1e3}, ABSURD_Q),
        ("double_dqn", {"lr": 1e3}, ABSURD_Q),
        ("dueling_double_dqn", {"lr": 1e3}, ABSURD_Q),
        # lr is also the ICM's step size unless icm_lr is given: the ICM diverges first
        ("improved", {"lr": 1e3}, ICM_LOSS_OR_REWARD),
        ("improved", {"lr": 1e8}, ICM_LOSS_OR_REWARD),
        ("improved", {"lr": 1e30, "huber": 1.0, "grad_clip": 10.0}, ICM_LOSS_OR_REWARD),
        ("improved", {"lr": 1e3, "icm_lr": 1e-4}, ABSURD_Q),  # the Q network alone
        ("improved", {"icm_lr": 1e30}, ICM_LOSS_OR_REWARD),  # the ICM alone
        ("paper", {"lr": 1e3}, ICM_LOSS_OR_REWARD),
        ("paper", {"lr": 1e3, "icm_lr": 1e-4}, ABSURD_Q),
        ("paper", {"icm_lr": 1e30}, ICM_LOSS_OR_REWARD),
    ],
)
def test_a_forced_blow_up_of_every_deep_preset_stops_naming_episode_and_step(preset, blow_up, what):
    agent, env = _agent(preset, **blow_up)
    episodes = 400 if preset == "paper" else 40  # the paper's episodes end at the first wall
    with pytest.raises(
        DivergenceError, match=r"training diverged in episode \d+ at step \d+: "
    ) as info:
        train(agent, env, episodes, progress=False, eval_every=None)
    message = str(info.value)
    assert what in message and "divergence_factor" in message
    episode = int(message.split("episode ")[1].split(" ")[0])
    assert episode == agent.episode < episodes - 1  # the episode it stopped in, early
    # Stopped on finite values, before anything overflowed.
    assert all(np.isfinite(array).all() for _, array in network_state(agent))


@pytest.mark.parametrize("preset", DEEP_PRESETS)
def test_an_overflowed_adam_state_names_the_episode_and_the_step_of_every_preset(preset):
    agent, env = _agent(preset)
    episodes = 0
    while agent.learn_steps == 0:  # until the updates have begun
        episodes += 1
        train(agent, env, episodes, progress=False, eval_every=None, divergence_factor=None)
    agent.optimizer.v[0] = np.inf  # the step divides by it: the parameters stay finite
    with pytest.raises(DivergenceError) as info:
        train(agent, env, episodes + 1, progress=False, eval_every=None, divergence_factor=None)
    assert re.search(
        rf"in episode {episodes} at step \d+: the Q network's Adam state v holds NaN or inf",
        str(info.value),
    )


@pytest.mark.parametrize("preset", DEEP_PRESETS)
def test_the_guard_never_stops_normal_training_and_changes_no_bit(preset):
    a, env_a = _agent(preset)
    b, env_b = _agent(preset)
    episodes = 120 if preset == "paper" else 6
    log_a = train(a, env_a, episodes, progress=False, eval_every=None)
    log_b = train(b, env_b, episodes, progress=False, eval_every=None, divergence_factor=None)
    assert a.learn_steps > 0
    np.testing.assert_array_equal(log_a["td_loss"], log_b["td_loss"])
    _state_equal(a, b)


def test_the_curiosity_reward_does_not_raise_the_reward_scale():
    from types import SimpleNamespace

    from curiousq.agents.guard import DivergenceGuard

    config = SimpleNamespace(gamma=0.9, e_scale=0.4, i_scale=0.6)
    guard = DivergenceGuard(SimpleNamespace(config=config), factor=10.0)
    guard.see_reward(-50.0, 0.0)  # R = 0.4 x 50 = 20
    stats = {"q_max": 1.0, "td_loss": 1.0, "icm_forward": 1.0, "icm_inverse": 1.0}
    guard.check_update({**stats, "intrinsic": 300.0}, 0, 5)  # 0.6 x 300 <= 10 x 20
    with pytest.raises(DivergenceError, match="episode 0 at step 6: the ICM diverged"):
        guard.check_update({**stats, "intrinsic": 400.0}, 0, 6)  # 240 > 200
    assert guard.reward_scale == 20.0  # the curiosity reward did not move it
    with pytest.raises(DivergenceError, match="ICM losses forward 5e\\+06"):
        guard.check_update({**stats, "intrinsic": 0.0, "icm_forward": 5e6}, 0, 7)  # > (2000)^2
    guard.check_update({**stats, "q_max": -2000.0, "intrinsic": 0.0}, 0, 8)  # |Q| <= 10 x 20 / 0.1
    with pytest.raises(DivergenceError, match=r"max Q -2\.01e\+03.*\|Q\| <= 2e\+03"):
        guard.check_update({**stats, "q_max": -2010.0, "intrinsic": 0.0}, 0, 9)


# ------------------------------------------------------------- silently accepted
def test_adam_refuses_a_bool_learning_rate():
    net = mlp([2, 3, 1], seed=0)
    with pytest.raises(TypeError, match="lr must be a real number"):
        Adam(net, lr=True)
    with pytest.raises(TypeError, match="lr must be a real number"):
        Adam(net, lr="0.1")
    with pytest.raises(TypeError, match="betas"):
        Adam(net, betas=("a", 0.9))
