"""Tabular agents called directly: bad transitions, bad settings and bad files are refused.

Every refusal leaves the agent exactly as it was.
"""

import json

import numpy as np
import pytest

from curiousq.agents import make_agent, make_env
from curiousq.nn.io import load_arrays
from curiousq.tabular import DoubleQLearning, QLearning


def _agents():
    return [QLearning(5, 3, seed=0), DoubleQLearning(5, 3, seed=0)]


def _tables(agent):
    return {k: v.copy() for k, v in agent._tables().items()}


@pytest.mark.parametrize("agent", _agents(), ids=["q", "double_q"])
@pytest.mark.parametrize(
    ("args", "error", "match"),
    [
        ((-1, 0, 1.0, 1, False), ValueError, "state -1 is outside"),
        ((5, 0, 1.0, 1, False), ValueError, "state 5 is outside"),
        ((0, 0, 1.0, 9, False), ValueError, "state 9 is outside"),
        ((0.0, 0, 1.0, 1, False), TypeError, "integer state indices"),
        ((True, 0, 1.0, 1, False), TypeError, "integer state indices"),
        ((0, -1, 1.0, 1, False), ValueError, r"action must be in \[0, 3\)"),
        ((0, 3, 1.0, 1, False), ValueError, r"action must be in \[0, 3\)"),
        ((0, 1.0, 1.0, 1, False), TypeError, "action must be an int"),
        ((0, True, 1.0, 1, False), TypeError, "action must be an int"),
        ((0, 0, float("nan"), 1, False), ValueError, "reward must be finite"),
        ((0, 0, float("inf"), 1, False), ValueError, "reward must be finite"),
        ((0, 0, "1", 1, False), TypeError, "reward must be a real number"),
        ((0, 0, 1.0, 1, "yes"), TypeError, "terminated must be a bool"),
    ],
)
def test_learn_refuses_bad_transitions_and_changes_nothing(agent, args, error, match):
    before, rng_before = _tables(agent), agent.rng.bit_generator.state
    with pytest.raises(error, match=match):
        agent.learn(*args)
    for name, table in _tables(agent).items():
        assert np.array_equal(table, before[name])
    assert agent.rng.bit_generator.state == rng_before  # the Double-Q coin was not drawn


@pytest.mark.filterwarnings("ignore:overflow")
@pytest.mark.parametrize(("cls", "big"), [(QLearning, 1e308), (DoubleQLearning, 8e307)])
def test_learn_refuses_an_overflowing_update(cls, big):
    agent = cls(2, 2, alpha=1.0, gamma=1.0, initial_q=big, seed=0)
    with pytest.raises(ValueError, match="too large"):
        agent.learn(0, 0, big, 1, False)
    assert all(np.all(table == big) for table in agent._tables().values())
    assert np.all(np.isfinite(agent.q))  # DoubleQLearning: the mean of the tables too


def test_initial_values_must_leave_room_for_the_sum_of_two_tables():
    QLearning(2, 2, initial_q=1e308)
    with pytest.raises(ValueError, match="initial_q must be in"):
        DoubleQLearning(2, 2, initial_q=1e308)


def test_a_valid_learn_still_gives_eq_1():
    agent = QLearning(2, 2, alpha=0.5, gamma=0.9, seed=0)
    agent.table[1] = [1.0, 3.0]
    agent.learn(np.int64(0), np.int64(1), 2, np.int64(1), np.bool_(False))
    assert agent.table[0, 1] == 0.5 * (2 + 0.9 * 3.0)


@pytest.mark.parametrize("agent", _agents(), ids=["q", "double_q"])
def test_act_refuses_a_state_out_of_range(agent):
    for bad in (-1, 5):
        with pytest.raises(ValueError, match="outside"):
            agent.act(bad)
    with pytest.raises(TypeError):
        agent.act(1.5)
    assert 0 <= agent.act(4) < 3


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"initial_q": "a"}, TypeError, "initial_q must be a real number"),
        ({"initial_q": float("nan")}, ValueError, "initial_q must be finite"),
        ({"initial_q": None}, TypeError, "initial_q"),
        ({"alpha": True}, TypeError, "alpha"),
        ({"seed": 1.5}, TypeError, "seed must be an int"),
        ({"seed": "0"}, TypeError, "seed must be an int"),
    ],
)
def test_constructor_refuses_bad_settings(kwargs, error, match):
    with pytest.raises(error, match=match):
        QLearning(3, 2, **kwargs)


@pytest.mark.parametrize(
    ("sizes", "error"),
    [((0, 2), ValueError), ((2, -1), ValueError), ((True, 2), TypeError), ((2.0, 2), TypeError)],
)
def test_constructor_refuses_bad_sizes(sizes, error):
    with pytest.raises(error, match=r"n_states|n_actions"):
        DoubleQLearning(*sizes)


def test_constructor_refuses_a_table_larger_than_memory():
    with pytest.raises(ValueError, match="more than the memory"):
        QLearning(10**12, 10**3)


def _saved(tmp_path, cls=QLearning):
    agent = cls(4, 2, seed=0)
    for name, table in agent._tables().items():
        table[...] = np.arange(8.0).reshape(4, 2) + (name == "q_b")
    agent.state_visits[:] = [1, 2, 3, 4]
    agent.episode = 7
    path = tmp_path / "agent.npz"
    agent.save(path)
    return path


def _rewrite(path, **changes):
    """Save ``path`` again with some arrays replaced (None: removed)."""
    arrays = {**load_arrays(path), **changes}
    np.savez(path, **{k: v for k, v in arrays.items() if v is not None})


@pytest.mark.parametrize("cls", [QLearning, DoubleQLearning])
def test_load_round_trip(tmp_path, cls):
    path = _saved(tmp_path, cls)
    fresh = cls(4, 2, alpha=0.3, seed=1)
    fresh.load(path)
    assert fresh.episode == 7 and fresh.alpha == 0.1
    assert fresh.state_visits.tolist() == [1, 2, 3, 4]
    assert fresh.q[3, 1] == (7.0 if cls is QLearning else 7.5)


META = {"class": "QLearning", "alpha": 0.1, "gamma": 0.9, "episode": 7}


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"state_visits": np.zeros(3, np.int64)}, "state_visits"),
        ({"state_visits": np.full(4, -1)}, "negative"),
        ({"state_visits": np.zeros(4)}, "state_visits"),
        ({"meta": None}, "missing keys"),
        ({"table": None}, "missing keys"),
        ({"extra": np.zeros(1)}, "unexpected keys"),
        ({"table": np.full((4, 2), np.nan)}, "NaN or inf"),
        ({"table": np.zeros((4, 3))}, "shape"),
        ({"table": np.zeros((4, 2), np.int64)}, "table"),
        ({"meta": np.array("{not json")}, "agent.npz"),
        ({"meta": np.array("[1, 2]")}, "JSON object"),
        ({"meta": np.array(json.dumps({**META, "class": "DoubleQLearning"}))}, "DoubleQLearning"),
        ({"meta": np.array(json.dumps({**META, "alpha": 2.0}))}, "alpha"),
        ({"meta": np.array(json.dumps({**META, "episode": -1}))}, "episode"),
        ({"meta": np.array(json.dumps({k: v for k, v in META.items() if k != "gamma"}))}, "gamma"),
    ],
)
def test_load_is_atomic_and_names_the_file(tmp_path, changes, match):
    path = _saved(tmp_path)
    _rewrite(path, **changes)
    agent = QLearning(4, 2, alpha=0.5, seed=3)
    agent.table[:] = -1.0
    agent.state_visits[:] = 9
    with pytest.raises(ValueError, match=match) as info:
        agent.load(path)
    assert "agent.npz" in str(info.value)
    assert np.all(agent.table == -1.0) and np.all(agent.state_visits == 9)
    assert agent.alpha == 0.5 and agent.episode == 0


@pytest.mark.parametrize("content", [b"", b"PK\x03\x04broken", b"not a zip at all"])
def test_load_of_a_corrupted_file_is_a_value_error(tmp_path, content):
    path = _saved(tmp_path)
    path.write_bytes(content)
    with pytest.raises(ValueError, match=r"agent\.npz"):
        QLearning(4, 2).load(path)


def test_load_of_a_truncated_file_is_a_value_error(tmp_path):
    path = _saved(tmp_path)
    raw = path.read_bytes()
    for cut in (10, len(raw) // 2, len(raw) - 10):
        path.write_bytes(raw[:cut])
        with pytest.raises(ValueError, match=r"agent\.npz"):
            QLearning(4, 2).load(path)


def test_tabular_preset_refuses_replay_and_network_options():
    env = make_env("double_q", "20x20-1")
    with pytest.raises(ValueError, match="no replay memory"):
        make_agent("double_q", env, prioritized=True)
    with pytest.raises(ValueError, match="no network head"):
        make_agent("double_q", env, dueling="max")
    with pytest.raises(ValueError, match="no ICM"):
        make_agent("double_q", env, icm=True)


def test_training_stops_when_a_return_overflows():
    # rewards of +-1e308 are finite, but two of them do not add up in float64
    from curiousq.agents import NonFiniteError, train
    from curiousq.envs import GridMap, Rewards

    env = make_env(
        "double_q",
        GridMap.from_text("S...\n.##.\n....\n#..G\n"),
        rewards=Rewards(goal=1e308, collision=-1e308, step=0.0),
    )
    agent = make_agent("double_q", env, seed=0)
    with pytest.raises(NonFiniteError, match=r"episode 0 at step 1: .* -inf .* too large"):
        train(agent, env, 200, progress=False)
    assert agent.episode == 0 and np.isfinite(agent.q).all()  # stopped in episode 0, tables finite
