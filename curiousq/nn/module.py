"""The module contract that every layer and network in `curiousq.nn` keeps.

A *module* maps a batch of inputs to a batch of outputs and knows how to send
a gradient back through itself. Every module, from `ReLU`
to the whole dueling Q network, has the same five methods:

``forward(x) -> y``
    The output for a batch ``x`` (batch first, shape ``(B, ...)``). The module
    keeps what its backward pass needs, for the **most recent call only**:
    a second ``forward`` overwrites the cache of the first. (So, in a DQN
    update, run the online network on ``s'`` *before* running it on ``s``, then
    call ``backward``.) The returned array is new; the caller may keep it.
    Inputs and outputs are kept *by reference* for the backward pass, so do not
    change them in place between ``forward`` and ``backward``.
``backward(grad_out) -> grad_in``
    Given ``dL/dy`` for the output of the most recent ``forward``, return
    ``dL/dx`` and **add** ``dL/dtheta`` into `gradients`. Adding (rather
    than overwriting) lets two backward passes through one network sum, as
    the chain rule demands when a network is used twice in one loss.
``backward_params(grad_out) -> None``
    ``backward`` for a network whose input needs no gradient (the input is
    data, not the output of a layer that learns): adds the same ``dL/dtheta``
    and skips the first layer's ``G W^T``, one matrix product per step.
``parameters() -> dict[str, ndarray]``
    The trainable arrays by name (``"W"``, ``"b"``; a container prefixes its
    children's names: ``"0.W"``, ``"head.value.b"``). They are writable
    *views*: ``net.parameters()["0.W"][...] = 0`` changes the network.
``gradients() -> dict[str, ndarray]``
    The gradient arrays, same keys and shapes, also views.
``zero_grad()``
    Sets every gradient to zero.

The flat buffers
----------------
All parameters of a module live in one contiguous 1-D array,
``module.flat_params``, and ``parameters()`` hands out reshaped slices of it;
the gradients likewise live in ``module.flat_grads``. When modules are put in a
container (`Sequential`, a dueling network), the container
allocates one buffer for all of them and moves each child's parameters into a
slice of it. Hence an optimiser step, a gradient-norm clip, a copy to the target
network or a Polyak average is *one* vector operation on ``flat_params``
instead of a loop over layers. A module belongs to at most one container.

The dtype of the buffers (float64 by default, float32 when asked) is the dtype
of the network: inputs must have it too, so that nothing is silently up- or
down-cast on the way through.
"""

from __future__ import annotations

import copy
from collections.abc import Iterable

import numpy as np

FLOAT_DTYPES = (np.dtype(np.float32), np.dtype(np.float64))


def check_dtype(dtype: object, name: str = "dtype") -> np.dtype:
    """Return ``np.dtype(dtype)`` if it is float32 or float64, else raise ``ValueError``."""
    try:
        dt = np.dtype(dtype)  # type: ignore[call-overload]
    except TypeError as err:
        raise TypeError(f"{name} must be float32 or float64, got {dtype!r}") from err
    if dt not in FLOAT_DTYPES:
        raise ValueError(f"{name} must be float32 or float64, got {dt}")
    return dt


def check_batch(
    x: object, n_features: int | None, dtype: np.dtype | None, name: str = "x"
) -> np.ndarray:
    """Check that ``x`` is a 2-D floating array ``(batch, n_features)`` of ``dtype``.

    Returns ``x`` unchanged (no copy). Raises ``TypeError`` for a non-array, a
    non-float or a wrong dtype, ``ValueError`` for a wrong shape or a NaN/inf entry.
    """
    if not isinstance(x, np.ndarray):
        raise TypeError(f"{name} must be a numpy array, got {type(x).__name__}")
    if dtype is not None and x.dtype != dtype:
        raise TypeError(
            f"{name} must have dtype {dtype} (the network's dtype), got {x.dtype}; "
            f"convert with {name}.astype(np.{dtype})"
        )
    if dtype is None and x.dtype not in FLOAT_DTYPES:
        raise TypeError(f"{name} must be a float32 or float64 array, got dtype {x.dtype}")
    if x.ndim != 2:
        raise ValueError(
            f"{name} must be 2-D (batch, features), got shape {x.shape}; "
            f"use {name}[None] for a single sample"
        )
    if n_features is not None and x.shape[1] != n_features:
        raise ValueError(f"{name} must have {n_features} features (columns), got shape {x.shape}")
    if not np.isfinite(x).all():  # NaN or inf would propagate silently through every layer
        raise ValueError(f"{name} must be finite, got NaN or inf in the batch")
    return x


def check_grad_out(grad_out: object, shape: tuple[int, ...], dtype: np.dtype) -> np.ndarray:
    """``grad_out`` must be an array of the last output's ``shape`` and ``dtype``."""
    if not isinstance(grad_out, np.ndarray):
        raise TypeError(f"grad_out must be a numpy array, got {type(grad_out).__name__}")
    if grad_out.shape != shape:
        raise ValueError(
            f"grad_out must have the shape of the last output {shape}, got {grad_out.shape}"
        )
    if grad_out.dtype != dtype:
        raise TypeError(f"grad_out must have dtype {dtype}, got {grad_out.dtype}")
    return grad_out


class Module:
    """Base class of every layer and network; see the module docstring for the contract.

    Subclasses either own parameters (call `_own_parameters` in
    ``__init__``) or hold child modules (call `_own_children`), and
    implement `forward` and `backward`.

    Attributes
    ----------
    flat_params : ndarray, shape (num_parameters,)
        Every parameter of the module, one after the other.
    flat_grads : ndarray, shape (num_parameters,)
        The matching gradients.
    dtype : numpy.dtype or None
        float32 or float64; ``None`` for a module without parameters (an
        activation), which works in the dtype of its input.
    """

    def __init__(self) -> None:
        self.flat_params: np.ndarray = np.zeros(0)
        self.flat_grads: np.ndarray = np.zeros(0)
        self.dtype: np.dtype | None = None
        self._shapes: dict[str, tuple[int, ...]] = {}
        self._children: list[tuple[str, Module]] = []
        self._params: dict[str, np.ndarray] = {}
        self._grads: dict[str, np.ndarray] = {}
        self._in_container = False

    # ----------------------------------------------------------------- contract
    def forward(self, x: np.ndarray) -> np.ndarray:
        """Output for the batch ``x``; keeps what `backward` needs."""
        raise NotImplementedError

    def backward(self, grad_out: np.ndarray) -> np.ndarray:
        """Return ``dL/dx`` for the last forward and add ``dL/dtheta`` to the gradients."""
        raise NotImplementedError

    def backward_params(self, grad_out: np.ndarray) -> None:
        """`backward` without returning ``dL/dx``; layers that can skip computing it do."""
        self.backward(grad_out)

    # Unchecked versions of the three, for containers. A container checks the input
    # once, at its first layer, and the gradient once, at its last; every array in
    # between was made by a layer, so its children skip the checks (a few
    # microseconds each, as much as a small layer's arithmetic). A module without
    # checks to skip inherits these.
    def _forward(self, x: np.ndarray) -> np.ndarray:
        return self.forward(x)

    def _backward(self, grad_out: np.ndarray) -> np.ndarray:
        return self.backward(grad_out)

    def _backward_params(self, grad_out: np.ndarray) -> None:
        self.backward_params(grad_out)

    def parameters(self) -> dict[str, np.ndarray]:
        """Trainable arrays by name: writable views into `flat_params`."""
        return dict(self._params)

    def gradients(self) -> dict[str, np.ndarray]:
        """Gradient arrays with the keys of `parameters`: views into `flat_grads`."""
        return dict(self._grads)

    def zero_grad(self) -> None:
        """Set every gradient to zero (one vector operation)."""
        self.flat_grads.fill(0.0)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self.forward(x)

    # ------------------------------------------------------------------ helpers
    @property
    def num_parameters(self) -> int:
        """Number of scalar parameters."""
        return int(self.flat_params.size)

    def shapes(self) -> dict[str, tuple[int, ...]]:
        """Parameter shapes by name (the layout that save/load and copies check)."""
        return {name: p.shape for name, p in self._params.items()}

    def clone(self) -> Module:
        """An independent deep copy with equal parameters and zero gradients.

        Use it to make a target network: ``target = online.clone()``.
        """
        new = copy.deepcopy(self)
        # deepcopy copies every view on its own, which would cut the link between
        # the views and the flat buffer; rebind them to one fresh buffer.
        new._bind(self.flat_params.copy(), np.zeros_like(self.flat_grads))
        new._in_container = False
        new._clear_cache()
        return new

    def _clear_cache(self) -> None:
        """Forget what the last forward kept (subclasses extend)."""
        for _, child in self._children:
            child._clear_cache()

    # ------------------------------------------------------ buffer bookkeeping
    def _own_parameters(self, values: dict[str, np.ndarray], dtype: np.dtype) -> None:
        """Make ``values`` this module's parameters, stored in one new flat buffer."""
        self.dtype = check_dtype(dtype)
        self._shapes = {name: tuple(v.shape) for name, v in values.items()}
        flat = np.concatenate([np.ravel(v) for v in values.values()]).astype(self.dtype)
        self._bind(flat, np.zeros_like(flat))

    def _own_children(
        self, children: Iterable[tuple[str, Module]], dtype: object | None = None
    ) -> None:
        """Adopt ``children``: one flat buffer for all of their parameters, in order.

        The dtype is the children's common dtype (float64 when no child has
        parameters and ``dtype`` is not given); mixed dtypes are an error.
        """
        children = list(children)
        for name, child in children:
            if not isinstance(child, Module):
                raise TypeError(f"child {name!r} must be a Module, got {type(child).__name__}")
            if child._in_container:
                raise ValueError(
                    f"child {name!r} ({child!r}) already belongs to a container; "
                    "build a new module (or use .clone()) for each container"
                )
        dtypes = {child.dtype for _, child in children if child.dtype is not None}
        if dtype is not None:
            dtypes.add(check_dtype(dtype))
        if len(dtypes) > 1:
            raise ValueError(
                f"all children must have the same dtype, got {sorted(map(str, dtypes))}"
            )
        self.dtype = dtypes.pop() if dtypes else np.dtype(np.float64)
        self._children = children
        for _, child in children:
            child._in_container = True
        parts = [child.flat_params for _, child in children]
        flat = np.concatenate(parts) if parts else np.zeros(0, dtype=self.dtype)
        self._bind(flat.astype(self.dtype, copy=False), np.zeros(flat.size, dtype=self.dtype))

    def _bind(self, flat_params: np.ndarray, flat_grads: np.ndarray) -> None:
        """Point every parameter (own, then the children's) at slices of the given buffers."""
        self.flat_params, self.flat_grads = flat_params, flat_grads
        self._params, self._grads = {}, {}
        offset = 0
        for name, shape in self._shapes.items():
            size = int(np.prod(shape))
            self._params[name] = flat_params[offset : offset + size].reshape(shape)
            self._grads[name] = flat_grads[offset : offset + size].reshape(shape)
            offset += size
        for prefix, child in self._children:
            size = child.flat_params.size
            child._bind(flat_params[offset : offset + size], flat_grads[offset : offset + size])
            for name in child._params:
                self._params[f"{prefix}.{name}"] = child._params[name]
                self._grads[f"{prefix}.{name}"] = child._grads[name]
            offset += size
        if offset != flat_params.size:
            raise ValueError(f"buffer has {flat_params.size} entries, the layout needs {offset}")
