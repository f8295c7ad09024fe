"""The package's modules use each other only through public names.

Private names (``_name``) are a module's own business: no module of curiousq
imports one from another module, and no module calls another module's
private function through an attribute (``equations._check_range(...)``). The
unchecked cores that hot paths call are public, in ``curiousq.equations.core``.
"""

import ast
from pathlib import Path

import curiousq

PACKAGE = Path(curiousq.__file__).parent


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def private_uses(source: str, where: str) -> list[str]:
    """The private names of other curiousq modules that ``source`` imports or calls."""
    tree = ast.parse(source)
    found, modules = [], set()  # modules: local names bound to curiousq modules
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("curiousq"):
            for alias in node.names:
                if _private(alias.name):
                    found.append(f"{where}:{node.lineno}: from {node.module} import {alias.name}")
                else:
                    modules.add(alias.asname or alias.name)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("curiousq"):
                    if any(_private(part) for part in alias.name.split(".")[1:]):
                        found.append(f"{where}:{node.lineno}: import {alias.name}")
                    modules.add(alias.asname or alias.name.split(".")[0])
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and _private(node.attr)
            and isinstance(node.value, ast.Name)
            and node.value.id in modules
        ):
            found.append(f"{where}:{node.lineno}: {node.value.id}.{node.attr}")
    return found


def test_no_module_uses_a_private_name_of_another():
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        found += private_uses(path.read_text(), path.relative_to(PACKAGE.parent).as_posix())
    assert not found, "private names used across modules:\n" + "\n".join(found)


def test_the_walk_finds_private_imports_and_calls():
    source = (
        "import numpy as np\n"
        "from curiousq.equations import _check, core\n"
        "from curiousq import nn\n"
        "import curiousq.replay._tree\n"
        "nn._x()\n"
        "core.td_loss()\n"
        "np._private()\n"  # not a curiousq module
    )
    assert private_uses(source, "m.py") == [
        "m.py:2: from curiousq.equations import _check",
        "m.py:4: import curiousq.replay._tree",
        "m.py:5: nn._x",
    ]
