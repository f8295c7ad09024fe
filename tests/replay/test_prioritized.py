import doctest
import math

import numpy as np
import pytest
from replay_stats import chi_square_p_value

import curiousq.replay.prioritized as per_module
from curiousq.replay import PrioritizedReplay, annealed_beta, importance_weights, priority


def make_per(capacity, n_added, seed=0, **kwargs):
    """A PER buffer holding n_added transitions; obs[0] = reward = t."""
    per = PrioritizedReplay(capacity, obs_shape=1, seed=seed, **kwargs)
    t = np.arange(n_added)
    per.add_batch(t[:, None].astype(float), t % 3, t.astype(float), t[:, None] + 1.0, t % 7 == 0)
    return per


def draw_counts(per, n_draws, batch_size=256):
    counts = np.zeros(len(per), dtype=np.int64)
    for _ in range(n_draws // batch_size):
        _, idx, _ = per.sample(batch_size)
        counts += np.bincount(idx, minlength=len(per))
    return counts


def brute_force_probabilities(td_errors, alpha, eps):
    p = [(abs(float(d)) + eps) ** alpha for d in td_errors]
    total = math.fsum(p)
    return np.array([x / total for x in p])


def assert_same_state(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])


# Capacities that are and are not powers of the fan-out, with depths 0 to 3.
TREES = [
    (1, 32, 4096),
    (7, 32, 4096),
    (32, 32, 32),
    (33, 32, 32),
    (1024, 32, 32),
    (1000, 32, 32),
    (64, 4, 4),
    (50, 4, 4),
    (2000, 32, 4096),
]


@pytest.mark.parametrize(("capacity", "fanout", "root_width"), TREES)
@pytest.mark.parametrize("wrapped", [False, True])
def test_sampling_frequencies_match_p_alpha_chi_square(capacity, fanout, root_width, wrapped):
    rng = np.random.default_rng(capacity)
    n_added = capacity + 2 * capacity + 5 if wrapped else capacity
    per = make_per(capacity, n_added, seed=1, fanout=fanout, root_width=root_width)
    assert len(per) == capacity
    td = rng.uniform(0.05, 3.0, capacity) * rng.choice([-1, 1], capacity)
    per.update_priorities(np.arange(capacity), td)
    expected = brute_force_probabilities(td, alpha=0.6, eps=1e-6)
    np.testing.assert_allclose(per.probabilities(), expected, rtol=1e-12)
    counts = draw_counts(per, n_draws=max(20_000, 150 * capacity))
    assert chi_square_p_value(counts, expected) > 1e-3
    if capacity > 1:  # the same counts reject a wrong alpha or uniform replay
        assert chi_square_p_value(counts, np.full(capacity, 1 / capacity)) < 1e-6
        assert chi_square_p_value(counts, brute_force_probabilities(td, 1.0, 1e-6)) < 1e-6


def test_partially_filled_buffer_never_returns_an_empty_slot():
    per = make_per(1000, 37, seed=2, fanout=4, root_width=4)
    per.update_priorities(np.arange(37), np.linspace(0, 5, 37))
    for _ in range(200):
        _, idx, _ = per.sample(64)
        assert idx.max() < 37
        assert np.all(np.diff(idx) >= 0)  # stratified queries give sorted slots


def test_alpha_zero_is_uniform_replay_with_unit_weights():
    per = make_per(40, 40, seed=3, alpha=0.0, fanout=4, root_width=4)
    per.update_priorities(np.arange(40), np.random.default_rng(0).normal(0, 10, 40))
    np.testing.assert_array_equal(per.probabilities(), np.full(40, 1 / 40))
    counts = np.zeros(40, dtype=np.int64)
    for _ in range(100):
        _, idx, w = per.sample(200)
        np.testing.assert_array_equal(w, 1.0)
        counts += np.bincount(idx, minlength=40)
    assert chi_square_p_value(counts, np.full(40, 1 / 40)) > 1e-3


@pytest.mark.parametrize("normalize", ["buffer", "batch", "none"])
@pytest.mark.parametrize("beta", [0.0, 0.4, 0.7, 1.0])
def test_weights_equal_the_formula_by_brute_force(normalize, beta):
    rng = np.random.default_rng(4)
    n = 25
    per = make_per(30, n, seed=5, normalize=normalize, beta_start=beta, fanout=3, root_width=3)
    td = rng.normal(0, 2, n)
    per.update_priorities(np.arange(n), td)
    probs = brute_force_probabilities(td, alpha=0.6, eps=1e-6)
    _, idx, w = per.sample(16)
    raw = [(n * probs[i]) ** -beta for i in idx]
    if normalize == "buffer":
        # the largest weight any stored transition could get: its smallest P
        want = [x / (n * probs.min()) ** -beta for x in raw]
    elif normalize == "batch":
        want = [x / max(raw) for x in raw]
    else:
        want = raw
    np.testing.assert_allclose(w, want, rtol=1e-12)
    if normalize != "none":
        assert np.all(w <= 1.0)


def test_beta_one_corrects_exactly():
    # E_P[w(i) f(i)] over the buffer's distribution equals the uniform mean
    # of f: exactly with the raw weights, and up to the constant N P_min
    # with buffer normalisation.
    rng = np.random.default_rng(6)
    n = 50
    per = make_per(n, n, seed=7, normalize="none", beta_start=1.0)
    per.update_priorities(np.arange(n), rng.exponential(size=n) ** 2)
    probs = per.probabilities()
    f = n * probs + rng.normal(size=n)  # larger where the priority is larger
    w = importance_weights(probs, n, beta=1.0, normalize="none")
    assert math.fsum(probs * w * f) == pytest.approx(f.mean(), rel=1e-12)
    w_buffer = importance_weights(probs, n, 1.0, "buffer", min_probability=probs.min())
    assert math.fsum(probs * w_buffer * f) == pytest.approx(f.mean() * n * probs.min(), rel=1e-12)
    # Monte Carlo through sample(): the weighted mean converges to the uniform
    # mean, while the unweighted mean is biased towards high priorities.
    est, plain = [], []
    for _ in range(400):
        _, idx, wts = per.sample(64)
        est.append(np.mean(wts * f[idx]))
        plain.append(np.mean(f[idx]))
    se = np.std(est) / np.sqrt(len(est))
    assert abs(np.mean(est) - f.mean()) < 4 * se
    biased = math.fsum(probs * f)
    assert abs(np.mean(plain) - biased) < 4 * np.std(plain) / np.sqrt(len(plain))
    assert abs(biased - f.mean()) > 10 * se  # so the check above could fail


def test_beta_below_one_undercorrects():
    probs = np.array([0.7, 0.2, 0.1])
    f = np.array([1.0, 0.0, 0.0])
    for beta in (0.0, 0.5):
        w = importance_weights(probs, 3, beta, normalize="none")
        assert math.fsum(probs * w * f) > f.mean() + 0.05


def test_beta_is_annealed_linearly_per_sample_call():
    per = make_per(10, 10, seed=0, beta_start=0.4, beta_steps=4, normalize="none")
    per.update_priorities(np.arange(10), np.arange(10.0))
    seen = []
    for _ in range(6):
        assert per.beta == annealed_beta(per.step, 0.4, 4)
        _, idx, w = per.sample(3)
        probs = per.probabilities()[idx]
        # invert w = (N P)^-beta for the beta that was used
        seen.append(float(np.log(w[0]) / -np.log(10 * probs[0])))
    np.testing.assert_allclose(seen, [0.4, 0.55, 0.7, 0.85, 1.0, 1.0])
    assert per.step == 6


def test_new_transitions_enter_with_the_maximum_priority_seen_so_far():
    per = make_per(6, 3, seed=0, alpha=0.5, eps=0.0 + 1e-6)
    np.testing.assert_array_equal(per.tree.leaves[:3], 1.0)  # before any update
    per.update_priorities([0, 1], [8.0, 0.5])
    big = (8.0 + 1e-6) ** 0.5
    assert per.max_priority == big
    per.update_priorities([0], [0.0])  # the max is not forgotten
    i = per.add([0.0], 0, 0.0, [1.0], False)
    assert per.tree.get(i)[0] == big
    slots = per.add_batch(np.zeros((4, 1)), [0] * 4, [0.0] * 4, np.zeros((4, 1)), [False] * 4)
    np.testing.assert_array_equal(slots, [4, 5, 0, 1])  # wraps around
    np.testing.assert_array_equal(per.tree.get(slots), big)


def test_weights_and_batch_use_the_buffer_dtype():
    per = make_per(10, 10, seed=0, dtype=np.float32)
    batch, idx, w = per.sample(4)
    assert batch.obs.dtype == np.float32 and w.dtype == np.float32
    assert idx.dtype == np.int64
    np.testing.assert_array_equal(batch.reward, idx)  # reward = t = slot here


def test_batch_rows_belong_to_the_returned_indices():
    per = make_per(20, 45, seed=8)  # wrapped: slot s holds t = s + 40 or s + 20
    batch, idx, _ = per.sample(32)
    t = batch.reward.astype(int)
    np.testing.assert_array_equal(t % 20, idx)
    np.testing.assert_array_equal(batch.obs[:, 0], t)
    np.testing.assert_array_equal(batch.next_obs[:, 0], t + 1)


def test_same_seed_same_samples_and_rng_argument():
    a, b = make_per(100, 60, seed=9), make_per(100, 60, seed=9)
    for _ in range(5):
        _, ia, wa = a.sample(16)
        _, ib, wb = b.sample(16)
        np.testing.assert_array_equal(ia, ib)
        np.testing.assert_array_equal(wa, wb)
        td = np.sin(ia)
        a.update_priorities(ia, td)
        b.update_priorities(ib, td)
    before = a.rng.bit_generator.state
    a.sample(16, rng=np.random.default_rng(1))
    assert a.rng.bit_generator.state == before


@pytest.mark.parametrize(
    ("indices", "td_errors", "error", "match"),
    [
        ([0, 1], [np.nan, 1.0], ValueError, "finite"),
        ([0, 1], [1.0, np.inf], ValueError, "finite"),
        ([0, 1], [1.0, -np.inf], ValueError, "finite"),
        ([0, 1], [1.0], ValueError, "shape"),
        ([0, 5], [1.0, 1.0], ValueError, r"\[0, 5\)"),  # slot 5 exists but is empty
        ([-1], [1.0], ValueError, r"\[0, 5\)"),
        ([0.5], [1.0], TypeError, "integers"),
        ([0], ["big"], TypeError, "td_errors"),
    ],
)
def test_bad_update_priorities_raise_and_change_nothing(indices, td_errors, error, match):
    per = make_per(10, 5, seed=0, fanout=2, root_width=2)
    per.update_priorities([0, 1, 2], [1.0, 2.0, 3.0])
    per.sample(2)
    before = per.state_dict()
    with pytest.raises(error, match=match):
        per.update_priorities(indices, td_errors)
    assert_same_state(before, per.state_dict())


def test_unchecked_update_gives_the_bits_of_the_checked_one_and_of_priority():
    a, b = make_per(50, 80, seed=4), make_per(50, 80, seed=4)
    for step in range(30):
        _, ia, _ = a.sample(16)
        _, ib, _ = b.sample(16)
        td = np.random.default_rng(step).standard_normal(16) * 10.0 ** (step % 7 - 3)
        a.update_priorities(ia, td)
        b.update_priorities_unchecked(ib, td)
        assert_same_state(a.state_dict(), b.state_dict())
    last = ia.size - 1 - np.unique(ia[::-1], return_index=True)[1]  # each slot's last write
    np.testing.assert_array_equal(a.tree.get(ia[last]), priority(td, alpha=0.6, eps=1e-6)[last])


def test_negative_td_errors_are_fine_and_use_the_absolute_value():
    per = make_per(4, 4, seed=0)
    per.update_priorities([0, 1], [-2.0, 2.0])
    assert per.tree.get(0)[0] == per.tree.get(1)[0] == (2.0 + 1e-6) ** 0.6


def test_bad_add_leaves_buffer_and_tree_unchanged():
    per = make_per(10, 5, seed=0)
    before = per.state_dict()
    with pytest.raises(ValueError):
        per.add([np.nan], 0, 0.0, [1.0], False)
    with pytest.raises(ValueError):
        per.add_batch(np.zeros((2, 1)), [0, 1], [0.0], np.zeros((2, 1)), [False, False])
    assert_same_state(before, per.state_dict())


def test_sampling_an_empty_buffer_raises():
    per = PrioritizedReplay(10, obs_shape=1, seed=0)
    with pytest.raises(ValueError, match="empty"):
        per.sample(4)
    with pytest.raises(ValueError):
        per.update_priorities([0], [1.0])
    per.add([0.0], 0, 0.0, [0.0], False)
    with pytest.raises(ValueError, match="batch_size"):
        per.sample(0)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"alpha": 1.5}, ValueError, "alpha"),
        ({"alpha": -0.1}, ValueError, "alpha"),
        ({"alpha": np.nan}, ValueError, "alpha"),
        ({"alpha": "0.5"}, TypeError, "alpha"),
        ({"beta_start": 1.01}, ValueError, "beta_start"),
        ({"beta_start": -1.0}, ValueError, "beta_start"),
        ({"beta_steps": 0}, ValueError, "beta_steps"),
        ({"beta_steps": 10.0}, TypeError, "beta_steps"),
        ({"eps": 0.0}, ValueError, "eps"),
        ({"eps": -1e-3}, ValueError, "eps"),
        ({"eps": np.inf}, ValueError, "eps"),
        ({"normalize": "max"}, ValueError, "normalize"),
        ({"fanout": 1}, ValueError, "fanout"),
    ],
)
def test_bad_settings(kwargs, error, match):
    with pytest.raises(error, match=match):
        PrioritizedReplay(10, obs_shape=1, **kwargs)


def test_formula_functions_validate_their_input():
    with pytest.raises(ValueError, match="alpha"):
        priority([1.0], alpha=2.0)
    with pytest.raises(ValueError, match="finite"):
        priority([np.nan])
    with pytest.raises(ValueError, match="beta"):
        importance_weights([0.5], 2, beta=1.5, normalize="none")
    with pytest.raises(ValueError, match="min_probability"):
        importance_weights([0.5], 2, beta=1.0, normalize="buffer")
    with pytest.raises(ValueError, match="min_probability"):
        importance_weights([0.1], 2, beta=1.0, normalize="buffer", min_probability=0.5)
    with pytest.raises(ValueError, match=r"\(0, 1\]"):
        importance_weights([0.0, 0.5], 2, beta=1.0, normalize="batch")
    with pytest.raises(ValueError, match="size"):
        importance_weights([0.5], 0, beta=1.0, normalize="none")


@pytest.mark.parametrize("normalize", ["buffer", "batch"])
def test_state_dict_round_trips_through_npz_and_resumes_bit_identically(tmp_path, normalize):
    a = make_per(64, 150, seed=10, normalize=normalize, fanout=4, root_width=4, beta_steps=50)
    for _ in range(20):
        _, idx, _ = a.sample(16)
        a.update_priorities(idx, np.cos(idx * 1.7) * 3)
    path = tmp_path / "per.npz"
    np.savez(path, **a.state_dict())
    b = PrioritizedReplay(
        64, obs_shape=1, seed=99, normalize=normalize, fanout=4, root_width=4, beta_steps=50
    )
    with np.load(path, allow_pickle=False) as data:
        b.load_state_dict(data)
    for level_a, level_b in zip(
        a.tree._levels + a.tree._mins, b.tree._levels + b.tree._mins, strict=True
    ):
        np.testing.assert_array_equal(level_a, level_b)
    for k in range(20):
        ba, ia, wa = a.sample(16)
        bb, ib, wb = b.sample(16)
        np.testing.assert_array_equal(ia, ib)
        np.testing.assert_array_equal(wa, wb)
        np.testing.assert_array_equal(ba.obs, bb.obs)
        a.update_priorities(ia, np.sin(ia + k))
        b.update_priorities(ib, np.sin(ib + k))
        a.add([float(k)], 0, 0.0, [0.0], False)
        b.add([float(k)], 0, 0.0, [0.0], False)
    assert_same_state(a.state_dict(), b.state_dict())


def test_load_state_dict_rejects_other_settings_and_changes_nothing():
    src = make_per(16, 10, seed=0)
    state = src.state_dict()
    dst = make_per(16, 3, seed=1)
    before = dst.state_dict()
    for bad in (
        {**state, "alpha": np.array(0.7)},
        {**state, "normalize": np.array("buffer")},
        {**state, "fanout": np.array(8)},
        {**state, "priorities": state["priorities"][:5]},
        {**state, "priorities": np.where(np.arange(10) == 3, -1.0, state["priorities"])},
        {**state, "step": np.array(-1)},
        {k: v for k, v in state.items() if k != "max_priority"},
        {**state, "obs": state["obs"][:2]},  # caught by the ReplayBuffer
    ):
        with pytest.raises(ValueError):
            dst.load_state_dict(bad)
        assert_same_state(before, dst.state_dict())


def test_module_doctests():
    assert doctest.testmod(per_module).failed == 0
