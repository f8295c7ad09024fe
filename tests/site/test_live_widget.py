"""A live widget round trip: a course notebook served by Voila with a real kernel, in Chromium.

The site's widgets are snapshots; this checks that the same notebook is alive
when it runs with a kernel: moving its slider redraws the figure. Voila runs
the notebook top to bottom (``CURIOUSQ_QUICK=1``), Playwright drives Debian's
Chromium. Skipped, with the reason, when Playwright, Chromium or Voila is not
installed (CI installs all three: see ``.ci/run`` and the ``test`` extra).
"""

import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOK = "00_gridworld.ipynb"  # a map dropdown and a step slider over one episode
START_TIMEOUT = 120  # seconds for Voila to answer
RUN_TIMEOUT = 240_000  # ms for the notebook to run and its widget to show


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def voila(tmp_path):
    """Voila serving a copy of the notebook; yields its page's URL, stops it afterwards."""
    pytest.importorskip("voila", reason="voila is not installed (pip install voila)")
    shutil.copy(ROOT / "notebooks" / NOTEBOOK, tmp_path / NOTEBOOK)
    port = _free_port()
    env = {
        **os.environ,
        "CURIOUSQ_QUICK": "1",
        "MPLBACKEND": "module://matplotlib_inline.backend_inline",
    }
    log = (tmp_path / "voila.log").open("w")
    proc = subprocess.Popen(
        [
            sys.executable, "-m", "voila", NOTEBOOK, "--no-browser", f"--port={port}",
            "--Voila.ip=127.0.0.1", "--show_tracebacks=True",
        ],
        cwd=tmp_path, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
    )  # fmt: skip
    url = f"http://127.0.0.1:{port}/"
    try:
        deadline = time.monotonic() + START_TIMEOUT
        while True:
            try:  # any answer, even an error status, means the server is up
                urllib.request.urlopen(url + "favicon.ico", timeout=2)
                break
            except urllib.error.HTTPError:
                break
            except OSError:
                if proc.poll() is not None or time.monotonic() > deadline:
                    log.flush()
                    pytest.fail("voila did not start:\n" + (tmp_path / "voila.log").read_text())
                time.sleep(0.5)
        yield url
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        log.close()


def test_moving_the_slider_redraws_the_figure(chromium, voila, check_site):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=chromium, args=check_site.CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        errors = []
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.goto(voila, timeout=RUN_TIMEOUT)
        handle = page.locator(".widget-slider .noUi-handle").first
        handle.wait_for(state="visible", timeout=RUN_TIMEOUT)
        output = page.locator(".widget-interact .widget-output").first
        figure = output.locator("img").first
        figure.wait_for(state="visible", timeout=RUN_TIMEOUT)
        readout = page.locator(".widget-slider .widget-readout").first
        before_value = readout.inner_text()
        before_figure = figure.get_attribute("src")

        handle.focus()
        for _ in range(5):
            page.keyboard.press("ArrowRight")
        page.wait_for_function(
            "([el, old]) => { const img = el.querySelector('img');"
            " return img && img.getAttribute('src') !== old; }",
            arg=[output.element_handle(), before_figure],
            timeout=RUN_TIMEOUT,
        )
        after_value = readout.inner_text()
        after_figure = output.locator("img").first.get_attribute("src")
        browser.close()
    assert before_value == "0" and after_value == "5", (before_value, after_value)
    assert after_figure != before_figure and after_figure.startswith("data:image/png")
    assert not errors, errors
