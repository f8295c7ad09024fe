"""The examples of docs/guide/testing-your-own.md, run as they are printed.

Each ```python block of the page is executed in order, in one namespace (as a
reader pasting them into one session would). The first is the testing kit
(``curiousq.testing``) as a user's test file has it. The blocks that use PyTorch are
skipped when it is not installed; the others (sum-tree sampling, importance
weights) need NumPy only and always run.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "guide" / "testing-your-own.md"
BLOCKS = re.findall(r"^```python\n(.*?)^```", PAGE.read_text(encoding="utf-8"), re.M | re.S)


def _uses_torch(code: str) -> bool:
    """Whether a block needs PyTorch (it names torch, e.g. torch_twin, or uses F. from torch)."""
    return "torch" in code or re.search(r"\bF\.", code) is not None


@pytest.fixture(scope="module")
def session():
    """One namespace for all blocks, run from the repository root (the page's paths)."""
    here = os.getcwd()
    os.chdir(ROOT)
    yield {"__name__": "testing_your_own"}
    os.chdir(here)


def test_the_page_has_its_examples():
    assert len(BLOCKS) >= 8
    assert any(not _uses_torch(b) for b in BLOCKS), "some examples must run without PyTorch"


def test_the_page_leads_with_the_kit():
    # the first example is curiousq.testing in a user's test file, and it runs without PyTorch
    first = BLOCKS[0]
    assert "from curiousq.testing import assert_double_dqn_target" in first
    assert "def test_" in first and not _uses_torch(first)
    assert PAGE.read_text(encoding="utf-8").index("curiousq.testing") < PAGE.read_text(
        encoding="utf-8"
    ).index("## By hand")


@pytest.mark.parametrize("number", range(len(BLOCKS)))
def test_example(session, number):
    code = BLOCKS[number]
    if _uses_torch(code):
        pytest.importorskip("torch")
    if session.get("_failed") is not None:
        pytest.fail(f"an earlier block ({session['_failed']}) failed; this one depends on it")
    try:
        exec(compile(code, f"{PAGE.name}, block {number + 1}", "exec"), session)
    except BaseException:
        session["_failed"] = number + 1
        raise


def test_the_torch_twin_matches_after_updates_in_both_dtypes_of_the_target():
    # the twin used by benchmarks/bench_agent.py, on its own: a float32 agent runs too
    pytest.importorskip("torch")
    import importlib.util

    import numpy as np

    from curiousq.agents import make_agent, make_env

    spec = importlib.util.spec_from_file_location("torch_twin", ROOT / "docs" / "torch_twin.py")
    twin_module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(twin_module)

    def filled(dtype):
        env = make_env("improved", "20x20-1")
        agent = make_agent("improved", env, seed=1, memory=200, dtype=dtype)
        rng = np.random.default_rng(1)
        obs, _ = env.reset(seed=1)
        while len(agent.replay) < 200:
            action = int(rng.integers(4))
            obs2, r_e, term, trunc, _ = env.step(action)
            agent.replay.add(obs, action, r_e, obs2, term)
            obs = env.reset()[0] if term or trunc else obs2
        return agent

    for dtype, tolerance in (("float64", 1e-10), ("float32", 1e-4)):
        ours, twin = filled(dtype), filled(dtype)
        update, parameters = twin_module.torch_update_factory(twin)
        for _ in range(2):
            ours.update()
            update()
        mine = {**ours.online.parameters(), **ours.icm.networks.parameters()}
        theirs = parameters()
        assert set(theirs) <= set(mine)
        worst = max(float(np.abs(mine[k] - v).max()) for k, v in theirs.items())
        assert worst < tolerance, (dtype, worst)
