"""The examples in the docstrings of curiousq.envs run and print what they say."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = [
    "curiousq.envs.gridmap",
    "curiousq.envs.moves",
    "curiousq.envs.generate",
    "curiousq.envs.shipped",
    "curiousq.envs.settings",
    "curiousq.envs.gridworld",
    "curiousq.envs.spaces",
    "curiousq.envs.draw",
    "curiousq.envs.gym_adapter",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    if name.endswith("gym_adapter"):
        pytest.importorskip("gymnasium")
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0
    assert result.failed == 0


def test_importing_envs_needs_neither_matplotlib_nor_gymnasium():
    import subprocess
    import sys

    code = (
        "import sys, curiousq.envs; print('matplotlib' in sys.modules, 'gymnasium' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]
