"""Test-session set-up shared by ``tests/`` and the notebooks (run by nbmake).

nbclient, which nbmake runs the notebooks with, sometimes misses a kernel reply
after a cell that displays ipywidgets and waits until its timeout (nbclient
issue 312; seen here as a 300-second stall). ``tools/mkdocs_hooks.py`` makes it
wait in one-second slices; the same fix applies to the test session.
"""

import importlib.util
import os
from pathlib import Path

# One BLAS thread for the tests and the notebooks' kernels (they inherit the
# environment): on the library's small matrices it is faster, and on a shared
# 2-core machine several BLAS threads per process slow everything down.
for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")


def _patch_nbclient() -> None:
    try:
        import nbclient  # noqa: F401  (only with the test extra)
    except ImportError:
        return
    path = Path(__file__).parent / "tools" / "mkdocs_hooks.py"
    spec = importlib.util.spec_from_file_location("curiousq_mkdocs_hooks", path)
    hooks = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(hooks)
    hooks.patch_nbclient()


_patch_nbclient()
