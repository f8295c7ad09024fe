"""Load the docs tools (``tools/`` is not a package) as modules for the tests."""

import importlib.util
import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def load_tool(name: str):
    path = ROOT / "tools" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"curiousq_tools_{name}", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while it loads
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def check_site():
    return load_tool("check_site")


@pytest.fixture(scope="session")
def markup():
    return load_tool("docstring_markup")


@pytest.fixture(scope="session")
def site_hooks():
    return load_tool("site_hooks")


@pytest.fixture
def chromium() -> str:
    """The Chromium executable for Playwright, or a skip naming what is missing."""
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        pytest.skip("the python package 'playwright' is not installed (pip install playwright)")
    chromium = load_tool("check_site").CHROMIUM
    if shutil.which(chromium) is None:
        pytest.skip(f"no Chromium at {chromium} (apt-get install -y chromium)")
    return chromium
