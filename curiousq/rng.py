"""The seed rule every part of curiousq follows.

Randomness only comes from a `numpy.random.Generator` that is passed in
(``rng=``) or made from a ``seed``; NumPy's global state is never used, so the
same seed gives the same bits. This module is at the bottom of the import
order (like :mod:`curiousq.equations`): any layer may use it. A generator's
state goes into checkpoints with :func:`rng_state_array` and comes back with
:func:`set_rng_state`.
"""

from __future__ import annotations

import json

import numpy as np

from curiousq.validate import is_int


def make_rng(
    seed: int | None = None, rng: np.random.Generator | None = None
) -> np.random.Generator:
    """The Generator to draw from: ``rng`` if given, else ``default_rng(seed)``.

    With neither, the Generator is seeded from the operating system (not
    reproducible); pass ``seed`` for the same bits every run.

    Raises
    ------
    ValueError
        Both ``seed`` and ``rng`` are given.
    TypeError
        ``rng`` is not a Generator, or ``seed`` is not an int.

    Examples
    --------
    >>> int(make_rng(seed=0).integers(100)) == int(make_rng(seed=0).integers(100))
    True
    """
    if rng is not None:
        if seed is not None:
            raise ValueError("pass either seed or rng, not both")
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        return rng
    if seed is not None and not is_int(seed):
        raise TypeError(f"seed must be an int or None, got {type(seed).__name__}")
    return np.random.default_rng(seed)


def rng_state_array(rng: np.random.Generator) -> np.ndarray:
    """The generator's state as a 0-d string array (JSON), storable in ``.npz``.

    Examples
    --------
    >>> rng = make_rng(seed=0)
    >>> state = rng_state_array(rng)
    >>> first = rng.random()
    >>> set_rng_state(rng, state)
    >>> rng.random() == first
    True
    """
    return np.array(json.dumps(rng.bit_generator.state))


def set_rng_state(rng: np.random.Generator, state: object) -> None:
    """Restore a state saved by :func:`rng_state_array` into ``rng`` (in place).

    Raises
    ------
    ValueError
        ``state`` is not such a state, or is for another kind of bit generator.
    """
    try:
        value = json.loads(str(np.asarray(state)))
        name = value["bit_generator"]
    except (ValueError, TypeError, KeyError):
        raise ValueError("rng_state must be the JSON of a numpy bit generator state") from None
    if name != type(rng.bit_generator).__name__:
        raise ValueError(
            f"rng_state is for a {name} generator, this one is {type(rng.bit_generator).__name__}"
        )
    rng.bit_generator.state = value
