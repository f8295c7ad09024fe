"""PyTorch adapters for the checks; PyTorch is imported only when one is used.

``import curiousq.testing`` never imports torch; this module imports it on
first use, inside the functions, so that it can be imported (and documented)
without PyTorch installed.

- :func:`numpy_function` turns a function of tensors into a function of NumPy
  arrays, for the function checks.
- :class:`TorchNetwork` turns a ``torch.nn.Module`` and its two weight-copy
  functions into the ``copy_in`` / ``forward`` / ``backward`` object of
  :func:`~curiousq.testing.check_dueling_network`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np


def _torch():
    try:
        import torch
    except ImportError as err:  # pragma: no cover - depends on the environment
        raise ImportError(
            "curiousq.testing.torch_adapter needs PyTorch (pip install torch)"
        ) from err
    return torch


def to_tensor(value: Any) -> Any:
    """A NumPy array as a tensor of the same dtype; anything else unchanged."""
    torch = _torch()
    if isinstance(value, np.ndarray):
        return torch.from_numpy(np.ascontiguousarray(value))
    return value


def to_array(value: Any) -> Any:
    """A tensor (or a tuple of them) as NumPy arrays, detached; other values unchanged."""
    if isinstance(value, tuple | list):
        return tuple(to_array(v) for v in value)
    if hasattr(value, "detach"):
        return value.detach().cpu().numpy()
    return value


def numpy_function(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``fn`` (a function of tensors) as a function of NumPy arrays, for the function checks.

    Array arguments become tensors of the same dtype (booleans stay
    booleans, integers int64), scalars are passed as they are, and the
    result (a tensor, a float, or a tuple of tensors) comes back as NumPy.
    The wrapper keeps ``fn``'s signature, so the checks call it by keyword.

    >>> import torch  # doctest: +SKIP
    >>> def my_target(reward, q_online_next, q_target_next, gamma, terminated): ...
    >>> check_double_dqn_target(numpy_function(my_target))  # doctest: +SKIP
    """
    import functools

    @functools.wraps(fn)
    def call(*args: Any, **kwargs: Any) -> Any:
        args = tuple(to_tensor(a) for a in args)
        kwargs = {k: to_tensor(v) for k, v in kwargs.items()}
        return to_array(fn(*args, **kwargs))

    return call


class TorchNetwork:
    """A ``torch.nn.Module`` as the network of :func:`~curiousq.testing.check_dueling_network`.

    Parameters
    ----------
    module : torch.nn.Module
        Your network: ``module(x)`` returns Q of shape ``(B, n_actions)``.
    copy_in : callable ``(module, params) -> None``
        Your weight-copy adapter: copies curiousq's parameters (a dict name
        -> array, e.g. ``params["trunk.0.W"]`` of shape ``(n_in, n_out)``,
        whose transpose is ``torch.nn.Linear.weight``) into ``module``.
    copy_out : callable ``module -> dict``
        The other direction: ``module``'s weights in curiousq's layout.
        It must be *linear* in the weights (transposes, slices,
        concatenations, as every layout change is): the gradients are read
        by applying it to the module with each parameter's ``.grad`` in place
        of its value.
    """

    def __init__(
        self,
        module: Any,
        copy_in: Callable[[Any, Mapping[str, np.ndarray]], Any],
        copy_out: Callable[[Any], Mapping[str, Any]],
    ) -> None:
        self.module, self._copy_in, self._copy_out = module, copy_in, copy_out

    def copy_in(self, params: Mapping[str, np.ndarray]) -> None:
        """curiousq's parameters into the module (your ``copy_in``)."""
        self._copy_in(self.module, params)

    def forward(self, x: np.ndarray) -> np.ndarray:
        """Q of the states ``x`` (B, d), as NumPy."""
        torch = _torch()
        with torch.no_grad():
            return to_array(self.module(to_tensor(x)))

    def backward(self, x: np.ndarray, grad_q: np.ndarray) -> dict[str, np.ndarray]:
        """The gradients of ``sum(grad_q * module(x))`` in curiousq's layout (via ``copy_out``)."""
        self.module.zero_grad()
        q = self.module(to_tensor(x))
        q.backward(to_tensor(grad_q))
        return self.gradients()

    def gradients(self) -> dict[str, np.ndarray]:
        """The module's ``.grad`` in curiousq's layout: ``copy_out`` applied to the gradients."""
        torch = _torch()
        params = list(self.module.parameters())
        saved = [p.detach().clone() for p in params]
        with torch.no_grad():
            for p in params:
                p.copy_(p.grad if p.grad is not None else torch.zeros_like(p))
            try:
                out = {k: np.array(to_array(v)) for k, v in self._copy_out(self.module).items()}
            finally:
                for p, value in zip(params, saved, strict=True):
                    p.copy_(value)
        return out
