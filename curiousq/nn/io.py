"""Saving and loading network parameters as ``.npz`` files, without pickle.

A file holds one array per key of ``module.parameters()`` (``"0.W"``,
``"head.value.b"``, ...). Loading checks, before changing anything, that the
keys are exactly the network's, that every shape matches and that every array
is floating point; files are read with ``allow_pickle=False``, so a file with
an object array (which would run pickle) is refused. Files are written to a
temporary name in the same folder and renamed, so an interrupted save never
leaves half a file.
"""

from __future__ import annotations

import os
import zipfile
import zlib
from pathlib import Path

import numpy as np

from curiousq.files import atomic_write
from curiousq.nn.module import Module


def state_dict(module: Module) -> dict[str, np.ndarray]:
    """Copies of all parameters by name (changing them does not change the network).

    Examples
    --------
    >>> from curiousq.nn import mlp
    >>> sorted(state_dict(mlp([2, 3, 1], seed=0)))
    ['0.W', '0.b', '2.W', '2.b']
    """
    return {name: p.copy() for name, p in module.parameters().items()}


def load_state_dict(
    module: Module, state: dict[str, np.ndarray], *, cast: bool = False, source: str = "state"
) -> None:
    """Set ``module``'s parameters from ``state`` (all checks pass first, or nothing changes).

    Parameters
    ----------
    module : Module
        The network to fill.
    state : dict of str -> ndarray
        Exactly the keys of ``module.parameters()``, each with the same shape.
    cast : bool, default False
        Allow floating arrays of another dtype (say float64 into a float32
        network). By default the dtypes must match, so a round trip is exact.
    source : str
        Name used in error messages (the file name when loading a file).

    Raises
    ------
    ValueError
        For missing or unexpected keys, a wrong shape, a non-float array, or a
        dtype mismatch without ``cast``.
    """
    params = module.parameters()
    missing = sorted(set(params) - set(state))
    unexpected = sorted(set(state) - set(params))
    if missing or unexpected:
        raise ValueError(
            f"{source} does not match the network's parameters: "
            f"missing keys {missing}, unexpected keys {unexpected}"
        )
    for name, p in params.items():
        value = state[name]
        if not isinstance(value, np.ndarray):
            raise ValueError(
                f"{source}[{name!r}] must be a numpy array, got {type(value).__name__}"
            )
        if value.shape != p.shape:
            raise ValueError(
                f"{source}[{name!r}] has shape {value.shape}, the network needs {p.shape}"
            )
        if value.dtype.kind != "f":
            raise ValueError(
                f"{source}[{name!r}] must be a floating array, got dtype {value.dtype}"
            )
        if value.dtype != p.dtype and not cast:
            raise ValueError(
                f"{source}[{name!r}] has dtype {value.dtype}, the network has {p.dtype}; "
                "pass cast=True to convert"
            )
    for name, p in params.items():
        p[...] = state[name]


def save_parameters(module: Module, path: str | os.PathLike[str]) -> Path:
    """Write ``module``'s parameters to ``path`` as an uncompressed ``.npz`` (atomically).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from curiousq.nn import mlp
    >>> net, other = mlp([3, 4, 2], seed=0), mlp([3, 4, 2], seed=1)
    >>> path = save_parameters(net, pathlib.Path(tempfile.mkdtemp()) / "q.npz")
    >>> load_parameters(other, path)
    >>> bool(np.array_equal(net.flat_params, other.flat_params))
    True
    """
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"path must be a file name, got the directory {path}")
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path) as f:
        np.savez(f, **state_dict(module))
    return path


def load_arrays(path: str | os.PathLike[str]) -> dict[str, np.ndarray]:
    """Read every array of an ``.npz`` file, refusing pickled (object) arrays.

    Raises ``ValueError`` naming the file (and the key, where there is one)
    when an array would need pickle, or when the file is not an ``.npz``
    archive: empty, truncated, corrupted (a bad CRC, a broken zip or ``.npy``
    header), or a single ``.npy``. A missing file gives ``FileNotFoundError``.
    """
    path = Path(path)
    if not path.is_file():
        if path.exists():
            raise ValueError(f"{path} is not a file")
        raise FileNotFoundError(f"no such file: {path}")
    try:
        data = np.load(path, allow_pickle=False)
    except ValueError as err:  # a bare .npy holding objects, or not a NumPy file at all
        raise ValueError(f"{path} is not an .npz file that loads without pickle: {err}") from err
    except (OSError, EOFError, zipfile.BadZipFile, zlib.error) as err:
        raise ValueError(
            f"{path} is not a readable .npz file (empty or truncated?): {err}"
        ) from err
    if not isinstance(data, np.lib.npyio.NpzFile):
        raise ValueError(f"{path} is a single .npy array, expected an .npz archive of parameters")
    arrays = {}
    with data:
        for key in data.files:
            try:
                arrays[key] = data[key]
            except ValueError as err:
                if "pickle" not in str(err):
                    raise ValueError(f"{path}[{key!r}] is corrupted: {err}") from err
                raise ValueError(
                    f"{path}[{key!r}] is an object array that would need pickle to load; refused"
                ) from err
            except (OSError, EOFError, KeyError, zipfile.BadZipFile, zlib.error) as err:
                raise ValueError(f"{path}[{key!r}] is corrupted or truncated: {err}") from err
    return arrays


def load_parameters(module: Module, path: str | os.PathLike[str], *, cast: bool = False) -> None:
    """Load parameters saved by `save_parameters` into ``module`` (checked first).

    See `load_state_dict` for the checks and ``cast``.
    """
    load_state_dict(module, load_arrays(path), cast=cast, source=str(path))
