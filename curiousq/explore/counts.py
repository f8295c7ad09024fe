r"""Count-based intrinsic reward, eq. 18.

.. math:: r_i = \frac{1}{N(s_t)} \quad\text{(eq. 18)} \qquad\text{or}\qquad
          r_i = \frac{1}{\sqrt{N(s_t)}} \quad\text{(the paper's pseudo-code)}

:class:`CountBonus` keeps the visit counter ``N`` and turns a visit into a
reward with :func:`curiousq.equations.count_bonus`. The current visit is
counted first, so the first visit of a state gives the largest bonus, 1.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from curiousq.equations import count_bonus
from curiousq.explore._common import as_key
from curiousq.validate import finite_number, positive_int


class CountBonus:
    """A visit counter that pays ``scale / N(s)`` or ``scale / sqrt(N(s))`` per visit.

    Parameters
    ----------
    kind : {"inverse", "sqrt"}
        ``1 / N`` (eq. 18) or ``1 / sqrt(N)`` (pseudo-code).
    scale : float >= 0
        Multiplies the bonus (e.g. ``i_scale`` of eq. 20).

    Notes
    -----
    Keys are any hashable state (numpy arrays are converted to tuples), so a
    deep agent can count discretised states with the same object.

    A positive bonus with a table initialised at 0 can trap a greedy agent:
    the first moves it tries earn a bonus while untried moves stay at 0, so
    it keeps revisiting the few states it knows. Explore in the action choice
    as well, or start optimistically (``initial_q = scale / (1 - gamma)``).

    Examples
    --------
    >>> bonus = CountBonus("sqrt")
    >>> [bonus.visit(3) for _ in range(4)]
    [1.0, 0.7071067811865475, 0.5773502691896258, 0.5]
    >>> bonus.count(3)
    4
    """

    def __init__(self, kind: str = "inverse", scale: float = 1.0) -> None:
        if kind not in ("inverse", "sqrt"):
            raise ValueError(f"kind must be 'inverse' or 'sqrt', got {kind!r}")
        self.kind = kind
        self.scale = finite_number(scale, "scale", low=0.0)
        self._counts: dict[object, int] = {}

    def __repr__(self) -> str:
        return f"CountBonus(kind={self.kind!r}, scale={self.scale})"

    @property
    def counts(self) -> Mapping[object, int]:
        """The visits so far, ``{key: N(key)}`` (a read-only view)."""
        return MappingProxyType(self._counts)

    def load_counts(self, counts: Mapping[object, int]) -> None:
        """Replace every count by ``counts`` (e.g. from a checkpoint); each must be an int >= 1."""
        self._counts = {as_key(k): positive_int(n, f"counts[{k!r}]") for k, n in counts.items()}

    def count(self, key: object) -> int:
        """How often ``key`` was visited so far."""
        return self._counts.get(as_key(key), 0)

    def visit(self, key: object) -> float:
        """Count a visit of ``key`` and return its bonus ``scale * r_i`` (eq. 18)."""
        k = as_key(key)
        n = self._counts.get(k, 0) + 1
        self._counts[k] = n
        return self.scale * count_bonus(n, self.kind)

    def reset(self) -> None:
        """Forget all counts."""
        self._counts.clear()
