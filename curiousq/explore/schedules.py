r"""Schedules: a parameter (epsilon, tau) as a function of training progress.

A schedule is any callable ``schedule(episode, total) -> float`` where
``episode`` counts from 0 and ``total`` is the number of training episodes, so
the progress is ``episode / total`` (the paper's ``i_episode / TOTAL``). The
three below are small frozen dataclasses; a plain function with the same
signature works everywhere a schedule is accepted.

Examples
--------
>>> s = paper_schedule()
>>> [s(0, 100), s(41, 100), s(81, 100)]
[0.7, 0.3, 0.05]
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from curiousq.validate import finite_number, integer

Schedule = Callable[[int, int], float]


def _check_value(name: str, value: float, hi: float | None = None) -> float:
    return finite_number(value, name, low=0.0, high=hi, allow_inf=True)


def progress(episode: int, total: int) -> float:
    """Training progress ``episode / total``, validated.

    Parameters
    ----------
    episode : int in [0, total)
        The current episode, counting from 0.
    total : int >= 1
        The number of training episodes.
    """
    integer(episode, "episode")
    integer(total, "total")
    if total < 1:
        raise ValueError(f"total must be >= 1, got {total}")
    if not 0 <= episode < total:
        raise ValueError(f"episode must be in [0, total={total}), got {episode}")
    return episode / total


@dataclass(frozen=True)
class ConstantSchedule:
    """The same value for every episode."""

    value: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "value", _check_value("value", self.value))

    def __call__(self, episode: int, total: int) -> float:
        progress(episode, total)
        return self.value


@dataclass(frozen=True)
class LinearSchedule:
    r"""Linear decay from ``start`` to ``end`` over the first ``fraction`` of training.

    .. math:: v = v_0 + (v_1 - v_0)\,\min(1, \tfrac{\text{episode}/\text{total}}{f})

    Examples
    --------
    >>> LinearSchedule(1.0, 0.1, fraction=0.5)(25, 100)
    0.55
    """

    start: float
    end: float
    fraction: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _check_value("start", self.start))
        object.__setattr__(self, "end", _check_value("end", self.end))
        f = _check_value("fraction", self.fraction, hi=1.0)
        if f == 0.0:
            raise ValueError("fraction must be in (0, 1], got 0")
        object.__setattr__(self, "fraction", f)

    def __call__(self, episode: int, total: int) -> float:
        x = min(1.0, progress(episode, total) / self.fraction)
        return self.start + (self.end - self.start) * x


@dataclass(frozen=True)
class StepSchedule:
    """Piecewise constant: ``start``, then each ``value`` once ``episode / total > threshold``.

    The comparison is strict, as in the paper's pseudo-code
    (``i_episode / TOTAL > 0.4``): at exactly 40 % the old value still holds.

    Parameters
    ----------
    start : float >= 0
    steps : sequence of (threshold, value)
        Thresholds strictly increasing in [0, 1).
    """

    start: float
    steps: Sequence[tuple[float, float]] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _check_value("start", self.start))
        checked = []
        for i, pair in enumerate(self.steps):
            try:
                threshold, value = pair
            except (TypeError, ValueError):
                raise TypeError(f"steps[{i}] must be a (threshold, value) pair") from None
            threshold = _check_value(f"steps[{i}] threshold", threshold, hi=1.0)
            if checked and threshold <= checked[-1][0]:
                raise ValueError("step thresholds must be strictly increasing")
            checked.append((threshold, _check_value(f"steps[{i}] value", value)))
        object.__setattr__(self, "steps", tuple(checked))

    def __call__(self, episode: int, total: int) -> float:
        p = progress(episode, total)
        value = self.start
        for threshold, v in self.steps:
            if p > threshold:
                value = v
        return value


def paper_schedule() -> StepSchedule:
    """The paper's dynamic epsilon (Section 4.2): 0.7, 0.3 after 40 %, 0.05 after 80 %.

    Here epsilon is the probability of a *random* action (NOTES.md, Table 1).

    Examples
    --------
    >>> paper_schedule()(40, 100), paper_schedule()(80, 100)
    (0.7, 0.3)
    """
    return StepSchedule(0.7, ((0.4, 0.3), (0.8, 0.05)))


def as_schedule(value: float | Schedule, name: str = "value") -> Schedule:
    """A number becomes a :class:`ConstantSchedule`; a callable is returned as it is."""
    if callable(value):
        return value
    try:
        return ConstantSchedule(value)
    except (TypeError, ValueError) as err:
        raise type(err)(f"{name}: {err}") from None
