"""curiousq.validate: each validator accepts what it documents and names the argument otherwise."""

import doctest

import numpy as np
import pytest

import curiousq.validate as v


def test_docstring_examples_run():
    assert doctest.testmod(v).failed == 0


@pytest.mark.parametrize("good", [1, 7, np.int8(3), np.uint64(2**40)])
def test_positive_int_accepts_python_and_numpy_ints(good):
    out = v.positive_int(good, "n")
    assert out == int(good) and type(out) is int


@pytest.mark.parametrize(
    ("bad", "error"),
    [
        (True, TypeError),
        (np.bool_(True), TypeError),
        (1.0, TypeError),
        ("3", TypeError),
        (None, TypeError),
        (0, ValueError),
        (-5, ValueError),
    ],
)
def test_positive_int_refuses_with_the_name(bad, error):
    with pytest.raises(error, match="capacity"):
        v.positive_int(bad, "capacity")


def test_non_negative_int_and_integer_bounds():
    assert v.non_negative_int(0, "k") == 0
    with pytest.raises(ValueError, match="k must be a non-negative int"):
        v.non_negative_int(-1, "k")
    with pytest.raises(TypeError, match="k must be an int, got bool"):
        v.non_negative_int(False, "k")
    assert v.integer(-3, "x", minimum=-3, maximum=3) == -3
    with pytest.raises(ValueError, match=r"x must be an int in \[-3, 3\], got 4"):
        v.integer(4, "x", minimum=-3, maximum=3)
    with pytest.raises(ValueError, match=r"\[-inf, 2\]"):
        v.integer(5, "x", maximum=2)


def test_is_int():
    assert [v.is_int(x) for x in (1, np.int64(1), True, np.bool_(False), 1.0, "1")] == [
        True,
        True,
        False,
        False,
        False,
        False,
    ]


def test_finite_number():
    assert v.finite_number(3, "lr") == 3.0
    assert v.finite_number(np.float32(0.5), "lr", low=0, high=1) == 0.5
    assert v.finite_number(np.array(0.25), "lr") == 0.25
    assert v.finite_number(0.0, "tau", low=0.0) == 0.0
    with pytest.raises(ValueError, match=r"tau must be in \(0.0, 1.0\], got 0.0"):
        v.finite_number(0.0, "tau", low=0.0, high=1.0, low_open=True)
    with pytest.raises(ValueError, match=r"tau must be in \[0.0, 1.0\), got 1.0"):
        v.finite_number(1.0, "tau", low=0.0, high=1.0, high_open=True)
    with pytest.raises(ValueError, match=r"lr must be in \(-inf, 2\]"):
        v.finite_number(3.0, "lr", high=2)
    for bad in (float("nan"), float("inf"), -np.inf):
        with pytest.raises(ValueError, match="lr must be finite"):
            v.finite_number(bad, "lr")
    for bad in (True, "abc", None, 1j, [1.0], np.array([1.0])):
        with pytest.raises(TypeError, match="lr must be a real number"):
            v.finite_number(bad, "lr")


def test_float_array():
    out = v.float_array([[1, 2, 3]], "obs", (None, 3))
    assert out.dtype == np.float64 and out.shape == (1, 3)
    assert v.float_array(np.zeros(2, np.float32), "x", (2,), dtype=np.float32).dtype == np.float32
    with pytest.raises(ValueError, match=r"obs must have shape \(n, 3\), got \(2, 2\)"):
        v.float_array(np.zeros((2, 2)), "obs", (None, 3))
    with pytest.raises(ValueError, match=r"obs must have shape \(3,\), got \(\)"):
        v.float_array(1.0, "obs", (3,))
    with pytest.raises(ValueError, match="obs must be finite"):
        v.float_array([1.0, np.nan], "obs")
    assert np.isnan(v.float_array([np.nan], "obs", finite=False)).all()
    for bad in (["a", "b"], [True, False], [1j], [object()]):
        with pytest.raises(TypeError, match="obs must hold real numbers"):
            v.float_array(bad, "obs")
    with pytest.raises(ValueError, match="obs must be finite"):  # overflows float32
        v.float_array([1e300], "obs", dtype=np.float32)


def test_index_array():
    assert v.index_array(2, "a", 3).tolist() == [2]
    assert v.index_array([], "a", 3).tolist() == []
    assert v.index_array(np.array([0, 2], np.uint8), "a", 3).dtype == np.int64
    with pytest.raises(ValueError, match=r"a must lie in \[0, 3\), got values from -1 to 0"):
        v.index_array([-1, 0], "a", 3)
    with pytest.raises(ValueError, match=r"a must lie in \[0, 3\)"):
        v.index_array([3], "a", 3)
    with pytest.raises(TypeError, match="a must hold integers"):
        v.index_array([1.5], "a", 3)
    with pytest.raises(TypeError, match="a must hold integers"):
        v.index_array([True], "a", 3)
    with pytest.raises(ValueError, match="a must be 1-D"):
        v.index_array([[1]], "a", 3)


def test_one_of():
    assert v.one_of("huber", "loss", ("mse", "huber")) == "huber"
    with pytest.raises(ValueError, match="loss must be one of 'mse', 'huber'; got 'l1'"):
        v.one_of("l1", "loss", ("mse", "huber"))
    with pytest.raises(ValueError, match="conn"):  # True == 1, but it is not the int 1
        v.one_of(True, "conn", (1, 4))
    assert v.one_of(4, "conn", (4, 8)) == 4


def test_memory_limit_and_check_nbytes(monkeypatch):
    monkeypatch.delenv(v.MEMORY_LIMIT_ENV, raising=False)
    ram = v.memory_limit()
    assert ram > 2**20
    v.check_nbytes(1024, "small")
    with pytest.raises(ValueError, match=r"Huge\(\) needs about .* more than the memory"):
        v.check_nbytes(ram + 1, "Huge()")
    monkeypatch.setenv(v.MEMORY_LIMIT_ENV, "1000")
    assert v.memory_limit() == 1000
    v.check_nbytes(1000, "x")
    with pytest.raises(ValueError, match="CURIOUSQ_MEMORY_LIMIT"):
        v.check_nbytes(1001, "x")
    monkeypatch.setenv(v.MEMORY_LIMIT_ENV, "lots")
    with pytest.raises(ValueError, match="must be a number of bytes"):
        v.memory_limit()
    monkeypatch.setenv(v.MEMORY_LIMIT_ENV, "-4")
    with pytest.raises(ValueError, match="must be positive"):
        v.memory_limit()


def test_finite_number_allow_inf_accepts_an_infinite_limit_but_never_nan():
    assert v.finite_number(np.inf, "tau", low=0.0, allow_inf=True) == np.inf
    with pytest.raises(ValueError, match=r"tau must be in \[0.0, inf\)"):
        v.finite_number(-np.inf, "tau", low=0.0, allow_inf=True)
    with pytest.raises(ValueError, match="tau must be finite"):
        v.finite_number(np.nan, "tau", low=0.0, allow_inf=True)
    with pytest.raises(ValueError, match="tau must be finite"):
        v.finite_number(np.inf, "tau", low=0.0)
