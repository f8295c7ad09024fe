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


# The module contract of curiousq.nn (documented in curiousq/nn/module.py): a container
# checks its input once and calls its children through these unchecked methods.
MODULE_PROTOCOL = {"_forward", "_backward", "_backward_params", "_bind", "_clear_cache"}


def private_calls(source: str, where: str) -> list[str]:
    """Calls of another object's private method, ``x._name(...)`` with ``x`` not ``self``."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)):
            continue
        owner, name = node.func.value, node.func.attr
        if not _private(name) or name in MODULE_PROTOCOL:
            continue
        if isinstance(owner, ast.Name) and owner.id in ("self", "cls"):
            continue
        if isinstance(owner, ast.Call) and ast.unparse(owner) == "super()":
            continue
        found.append(f"{where}:{node.lineno}: {ast.unparse(node.func)}")
    return found


def test_no_object_calls_a_private_method_of_another():
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        found += private_calls(path.read_text(), path.relative_to(PACKAGE.parent).as_posix())
    assert not found, "private methods called on other objects:\n" + "\n".join(found)


def test_the_call_walk_finds_a_private_call_on_another_object():
    source = (
        "self._mine()\n"
        "super()._setup()\n"
        "layer._forward(x)\n"  # the nn module contract
        "self.replay._update(i)\n"
        "np.random._seed()\n"
    )
    assert private_calls(source, "m.py") == [
        "m.py:4: self.replay._update",
        "m.py:5: np.random._seed",
    ]
