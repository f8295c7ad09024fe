import doctest

import numpy as np
import pytest
from replay_stats import chi_square_p_value

import curiousq.replay.buffer as buffer_module
from curiousq.replay import Batch, ReplayBuffer


def fill(buf: ReplayBuffer, n: int, start: int = 0) -> None:
    """Add n transitions whose fields encode their number t."""
    shape = buf.obs_shape
    for t in range(start, start + n):
        buf.add(
            np.full(shape, t, dtype=float),
            action=t % 4,
            reward=float(t),
            next_obs=np.full(shape, t + 1, dtype=float),
            terminated=t % 5 == 0,
        )


def assert_same_state(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
        assert np.asarray(a[key]).dtype == np.asarray(b[key]).dtype


def test_add_and_sample_shapes_and_dtypes():
    buf = ReplayBuffer(10, obs_shape=(3,), seed=0)
    fill(buf, 4)
    batch = buf.sample(64)
    assert isinstance(batch, Batch)
    assert batch.obs.shape == (64, 3) and batch.obs.dtype == np.float64
    assert batch.next_obs.shape == (64, 3)
    assert batch.action.shape == (64,) and batch.action.dtype == np.int64
    assert batch.reward.shape == (64,) and batch.reward.dtype == np.float64
    assert batch.terminated.shape == (64,) and batch.terminated.dtype == np.bool_
    # Every sampled row is one stored transition, fields consistent.
    t = batch.reward.astype(int)
    assert np.all(t < 4)
    np.testing.assert_array_equal(batch.obs[:, 0], t)
    np.testing.assert_array_equal(batch.next_obs[:, 0], t + 1)
    np.testing.assert_array_equal(batch.action, t % 4)
    np.testing.assert_array_equal(batch.terminated, t % 5 == 0)


def test_float32_storage_and_scalar_and_image_observations():
    buf = ReplayBuffer(5, obs_shape=(), dtype=np.float32, seed=0)
    buf.add(3, 1, 0.5, 4, False)
    batch = buf.sample(2)
    assert batch.obs.shape == (2,) and batch.obs.dtype == np.float32
    assert batch.reward.dtype == np.float32
    img = ReplayBuffer(5, obs_shape=(2, 3, 3), seed=0)
    img.add(np.ones((2, 3, 3)), 0, 1.0, np.zeros((2, 3, 3)), True)
    assert img.sample(4).obs.shape == (4, 2, 3, 3)


def test_ring_buffer_wraps_around_and_keeps_the_newest():
    buf = ReplayBuffer(5, obs_shape=1, seed=0)
    fill(buf, 5)
    assert len(buf) == 5 and buf.pointer == 0
    fill(buf, 3, start=5)  # overwrites slots 0, 1, 2
    assert len(buf) == 5 and buf.pointer == 3
    everything = buf.gather(np.arange(5))
    np.testing.assert_array_equal(everything.reward, [5, 6, 7, 3, 4])
    np.testing.assert_array_equal(everything.obs[:, 0], [5, 6, 7, 3, 4])
    np.testing.assert_array_equal(everything.next_obs[:, 0], [6, 7, 8, 4, 5])
    np.testing.assert_array_equal(everything.terminated, [True, False, False, False, False])


@pytest.mark.parametrize("n", [0, 3, 7, 12, 23])
def test_add_batch_equals_repeated_add(n):
    one, many = ReplayBuffer(7, obs_shape=2, seed=1), ReplayBuffer(7, obs_shape=2, seed=1)
    fill(one, 4)
    fill(many, 4)
    t = np.arange(4, 4 + n)
    fill(one, n, start=4)
    slots = many.add_batch(
        np.repeat(t[:, None], 2, axis=1).astype(float),
        t % 4,
        t.astype(float),
        np.repeat(t[:, None] + 1, 2, axis=1).astype(float),
        t % 5 == 0,
    )
    np.testing.assert_array_equal(slots, (4 + np.arange(n)) % 7)
    assert_same_state(one.state_dict(), many.state_dict())


@pytest.mark.parametrize("capacity", [1, 7, 64])
@pytest.mark.parametrize("extra", [0, 150])  # before and after wrap-around
def test_uniform_sampling_frequencies_chi_square(capacity, extra):
    buf = ReplayBuffer(capacity, obs_shape=1, seed=2)
    fill(buf, capacity + extra)
    n_draws = 400 * capacity
    idx = np.concatenate([buf.sample_indices(200) for _ in range(n_draws // 200)])
    counts = np.bincount(idx, minlength=capacity)
    assert counts.size == capacity
    uniform = np.full(capacity, 1 / capacity)
    assert chi_square_p_value(counts, uniform) > 1e-3
    if capacity > 1:  # and the test can tell a skewed distribution apart
        skew = np.linspace(1, 2, capacity)
        assert chi_square_p_value(counts, skew / skew.sum()) < 1e-6


def test_partially_filled_buffer_samples_only_filled_slots():
    buf = ReplayBuffer(100, obs_shape=1, seed=3)
    fill(buf, 7)
    idx = buf.sample_indices(5000)
    assert idx.min() == 0 and idx.max() == 6
    assert chi_square_p_value(np.bincount(idx, minlength=7), np.full(7, 1 / 7)) > 1e-3


def test_sampling_without_replacement():
    buf = ReplayBuffer(20, obs_shape=1, seed=4)
    fill(buf, 10)
    idx = buf.sample_indices(10, replace=False)
    assert sorted(idx.tolist()) == list(range(10))
    with pytest.raises(ValueError, match="replace=False"):
        buf.sample(11, replace=False)
    assert buf.sample(11).obs.shape == (11, 1)  # with replacement it is fine


def test_same_seed_same_batches_and_external_rng_leaves_own_state():
    a, b = ReplayBuffer(50, 2, seed=5), ReplayBuffer(50, 2, seed=5)
    fill(a, 30)
    fill(b, 30)
    for _ in range(3):
        np.testing.assert_array_equal(a.sample(8).obs, b.sample(8).obs)
    before = a.rng.bit_generator.state
    a.sample(8, rng=np.random.default_rng(0))
    assert a.rng.bit_generator.state == before
    np.testing.assert_array_equal(a.sample(8).reward, b.sample(8).reward)


def test_seed_and_rng_are_exclusive():
    with pytest.raises(ValueError, match="not both"):
        ReplayBuffer(5, 1, seed=0, rng=np.random.default_rng(0))
    with pytest.raises(TypeError, match="Generator"):
        ReplayBuffer(5, 1, rng=np.random.RandomState(0))
    rng = np.random.default_rng(0)
    assert ReplayBuffer(5, 1, rng=rng).rng is rng


@pytest.mark.parametrize(
    ("args", "error", "match"),
    [
        (([1.0, 2.0], 0, 0.0, [1.0], False), ValueError, "next_obs must have shape"),
        (([1.0], 0, 0.0, [1.0, 2.0], False), ValueError, "obs must have shape"),
        (([np.nan, 1.0], 0, 0.0, [1.0, 1.0], False), ValueError, "obs must be finite"),
        (([1.0, 1.0], 0, 0.0, [np.inf, 1.0], False), ValueError, "next_obs must be finite"),
        ((["a", "b"], 0, 0.0, [1.0, 1.0], False), TypeError, "obs must be an array"),
        (([1.0, 1.0], 1.0, 0.0, [1.0, 1.0], False), TypeError, "action"),
        (([1.0, 1.0], True, 0.0, [1.0, 1.0], False), TypeError, "action"),
        (([1.0, 1.0], -1, 0.0, [1.0, 1.0], False), ValueError, "action"),
        (([1.0, 1.0], 0, np.nan, [1.0, 1.0], False), ValueError, "reward"),
        (([1.0, 1.0], 0, "1", [1.0, 1.0], False), TypeError, "reward"),
        (([1.0, 1.0], 0, 0.0, [1.0, 1.0], 1), TypeError, "terminated"),
    ],
)
def test_bad_add_raises_and_leaves_the_buffer_unchanged(args, error, match):
    buf = ReplayBuffer(4, obs_shape=2, seed=6)
    fill(buf, 3)
    before = buf.state_dict()
    with pytest.raises(error, match=match):
        buf.add(*args)
    assert_same_state(before, buf.state_dict())


def test_numpy_scalars_are_accepted():
    buf = ReplayBuffer(4, obs_shape=1, seed=0)
    buf.add([0.0], np.int64(2), np.float32(1.5), [1.0], np.bool_(True))
    buf.add([0.0], np.array(3), np.array(0.5), [1.0], False)
    np.testing.assert_array_equal(buf.gather([0, 1]).action, [2, 3])


@pytest.mark.parametrize(
    ("field", "value", "error"),
    [
        ("obs", np.zeros((3, 3)), ValueError),
        ("next_obs", np.zeros((3, 2)), ValueError),
        ("next_obs", np.zeros((2, 3)), ValueError),
        ("action", np.zeros(3, dtype=int), ValueError),
        ("action", np.zeros(2), TypeError),
        ("action", np.array([0, -1]), ValueError),
        ("reward", np.array([0.0, np.nan]), ValueError),
        ("reward", np.array([True, False]), TypeError),
        ("terminated", np.array([0, 1]), TypeError),
        ("terminated", np.array([True]), ValueError),
    ],
)
def test_bad_add_batch_raises_and_leaves_the_buffer_unchanged(field, value, error):
    buf = ReplayBuffer(4, obs_shape=2, seed=6)
    fill(buf, 3)
    before = buf.state_dict()
    good = {
        "obs": np.zeros((2, 2)),
        "action": np.array([0, 1]),
        "reward": np.array([0.0, 1.0]),
        "next_obs": np.zeros((2, 2)),
        "terminated": np.array([False, True]),
    }
    good[field] = value
    with pytest.raises(error):
        buf.add_batch(**good)
    assert_same_state(before, buf.state_dict())


def test_bad_sampling_requests():
    buf = ReplayBuffer(4, obs_shape=1, seed=0)
    with pytest.raises(ValueError, match="empty"):
        buf.sample(1)
    fill(buf, 2)
    for bad, error in ((0, ValueError), (2.0, TypeError), (True, TypeError)):
        with pytest.raises(error, match="batch_size"):
            buf.sample(bad)
    with pytest.raises(ValueError, match=r"\[0, 2\)"):
        buf.gather([2])  # slot 2 exists but is not filled


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"capacity": 0, "obs_shape": 1}, ValueError),
        ({"capacity": 3.0, "obs_shape": 1}, TypeError),
        ({"capacity": 3, "obs_shape": (0,)}, ValueError),
        ({"capacity": 3, "obs_shape": "a"}, TypeError),
        ({"capacity": 3, "obs_shape": 1.5}, TypeError),
        ({"capacity": 3, "obs_shape": 1, "dtype": np.int32}, TypeError),
        ({"capacity": 3, "obs_shape": 1, "dtype": "nonsense"}, TypeError),
        ({"capacity": 3, "obs_shape": 1, "seed": 1.5}, TypeError),
    ],
)
def test_bad_construction(kwargs, error):
    with pytest.raises(error):
        ReplayBuffer(**kwargs)


@pytest.mark.parametrize("n", [3, 13])  # before and after wrap-around
def test_state_dict_round_trips_through_npz_and_resumes_bit_identically(tmp_path, n):
    buf = ReplayBuffer(8, obs_shape=(2,), dtype=np.float32, seed=7)
    fill(buf, n)
    buf.sample(5)  # move the generator away from its seed
    path = tmp_path / "buffer.npz"
    np.savez(path, **buf.state_dict())
    with np.load(path, allow_pickle=False) as data:
        restored = ReplayBuffer(8, obs_shape=(2,), dtype=np.float32, seed=123)
        restored.load_state_dict(data)
    assert len(restored) == len(buf) and restored.pointer == buf.pointer
    for _ in range(3):
        a, b = buf.sample(6), restored.sample(6)
        for x, y in zip(a, b, strict=True):
            np.testing.assert_array_equal(x, y)
    fill(buf, 4, start=100)
    fill(restored, 4, start=100)
    assert_same_state(buf.state_dict(), restored.state_dict())


def test_load_state_dict_rejects_a_mismatch_and_changes_nothing():
    src = ReplayBuffer(8, obs_shape=2, seed=0)
    fill(src, 5)
    state = src.state_dict()
    dst = ReplayBuffer(8, obs_shape=2, seed=1)
    fill(dst, 2)
    before = dst.state_dict()
    bad_states = [
        {k: v for k, v in state.items() if k != "reward"},
        {**state, "capacity": np.array(9)},
        {**state, "obs_shape": np.array([3])},
        {**state, "dtype": np.array("float32")},
        {**state, "obs": state["obs"][:4]},
        {**state, "action": state["action"].astype(np.int32)},
        {**state, "pointer": np.array(2)},
        {**state, "size": np.array(20)},
        {**state, "rng_state": np.array("not json")},
    ]
    for bad in bad_states:
        with pytest.raises(ValueError):
            dst.load_state_dict(bad)
        assert_same_state(before, dst.state_dict())


def test_module_doctests():
    assert doctest.testmod(buffer_module).failed == 0


@pytest.mark.parametrize("prioritized", [False, True])
def test_add_unchecked_stores_what_add_stores(prioritized):
    from curiousq.replay import PrioritizedReplay

    def make():
        if prioritized:
            return PrioritizedReplay(5, 2, rng=np.random.default_rng(0))
        return ReplayBuffer(5, 2, rng=np.random.default_rng(0))

    checked, unchecked = make(), make()
    rng = np.random.default_rng(1)
    for step in range(8):  # past the capacity: the ring wraps
        obs, next_obs = rng.normal(size=2), rng.normal(size=2)
        args = (obs, step % 3, float(rng.normal()), next_obs, step % 4 == 0)
        assert checked.add(*args) == unchecked.add_unchecked(*args)
    a, b = checked.state_dict(), unchecked.state_dict()
    assert sorted(a) == sorted(b)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
