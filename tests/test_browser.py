"""Instructor mode in a real browser: JupyterLab + Debian's Chromium driven by Playwright.

Each test starts its own JupyterLab on 127.0.0.1 (free port, token) serving a temporary copy of the
notebooks, runs all cells, moves a slider with the keyboard and checks that the metrics and the
plot changed to what the library computes. Without Chromium the tests skip - except on CI
(CI=true), where `.ci/run` installs it and a skip would hide a failure.
"""
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from maneuverlib import circle_test, zigzag_test

ROOT = Path(__file__).resolve().parent.parent
ARTIFACTS = ROOT / "artifacts"
CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)
TOKEN = "maneuverlib-browser-test"

pytestmark = pytest.mark.browser


def _require_browser():
    reason = None
    if CHROMIUM is None:
        reason = "Debian's Chromium (/usr/bin/chromium) is not installed: apt-get install chromium"
    else:
        try:
            import playwright.sync_api  # noqa: F401
        except ImportError:
            reason = "Python Playwright is not installed (pip install -e '.[test]')"
    if reason:
        if os.environ.get("CI"):
            pytest.fail(f"browser test cannot run on CI: {reason}")
        pytest.skip(reason)


def _free_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _wait_for_status(port, process, timeout_s=60):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise RuntimeError(f"JupyterLab exited early with code {process.returncode}")
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/status?token={TOKEN}", timeout=2):
                return
        except OSError:
            time.sleep(0.3)
    raise TimeoutError("JupyterLab did not answer within 60 s")


@pytest.fixture
def lab(tmp_path):
    """Yield (port, scratch folder) of a JupyterLab serving a copy of the notebooks; stop it after."""
    _require_browser()
    served = tmp_path / "course"
    shutil.copytree(ROOT / "notebooks", served / "notebooks")
    home = tmp_path / "home"
    settings = home / ".jupyter" / "lab" / "user-settings" / "@jupyterlab" / "apputils-extension"
    settings.mkdir(parents=True)
    (settings / "notification.jupyterlab-settings").write_text(
        json.dumps({"fetchNews": "false", "checkForUpdates": False}))
    (tmp_path / "tmp").mkdir()
    env = dict(os.environ, HOME=str(home), TMPDIR=str(tmp_path / "tmp"),
               JUPYTERLAB_SETTINGS_DIR=str(home / ".jupyter" / "lab" / "user-settings"))
    env.pop("MPLBACKEND", None)
    port = _free_port()
    log = open(tmp_path / "lab.log", "w")  # noqa: SIM115 - the server writes to it until it is killed
    process = subprocess.Popen(
        [sys.executable, "-m", "jupyterlab", "--no-browser", "--allow-root", f"--port={port}",
         "--ServerApp.ip=127.0.0.1", f"--IdentityProvider.token={TOKEN}",
         f"--ServerApp.root_dir={served}", "--LabApp.news_url=None", "--ServerApp.open_browser=False"],
        env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        _wait_for_status(port, process)
        yield port, tmp_path
    finally:
        os.killpg(process.pid, signal.SIGTERM)
        try:
            process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=5)
        log.close()


def _open_and_run_all(page, port, notebook):
    page.goto(f"http://127.0.0.1:{port}/lab/tree/notebooks/{notebook}?token={TOKEN}", timeout=60_000)
    page.locator(".jp-StatusBar-Widget", has_text="Idle").first.wait_for(timeout=60_000)
    page.get_by_role("menuitem", name="Run", exact=True).click()
    page.locator('li[data-command="runmenu:run-all"]').click()
    page.locator(".maneuver-explorer .explorer-metrics table").first.wait_for(timeout=90_000)
    page.locator(".jp-StatusBar-Widget", has_text="Idle").first.wait_for(timeout=90_000)


def _press_on_slider(page, index, key):
    """Focus the handle of the index-th slider of the explorer and press a key; return (before, after) readouts."""
    slider = page.locator(".maneuver-explorer .widget-slider").nth(index)
    before = slider.locator(".widget-readout").inner_text()
    slider.locator(".noUi-handle").focus()
    started = time.perf_counter()
    page.keyboard.press(key)
    return before, started


def _wait_for_change(page, selector, old, timeout_s=30):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        text = page.locator(selector).first.inner_text()
        if text != old and "updated" not in text:
            return text
        page.wait_for_timeout(50)
    raise AssertionError(f"{selector} did not change within {timeout_s} s")


def _drive(lab, notebook, slider_index, key, expected, screenshot):
    from playwright.sync_api import sync_playwright
    port, scratch = lab
    with sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(scratch / "profile"), executable_path=CHROMIUM, headless=True,
            viewport={"width": 1400, "height": 1000},
            args=["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"])
        try:
            page = context.pages[0] if context.pages else context.new_page()
            page.set_default_timeout(60_000)
            _open_and_run_all(page, port, notebook)
            metrics = ".maneuver-explorer .explorer-metrics"
            image = ".maneuver-explorer .explorer-plot img"
            page.locator(image).first.wait_for(timeout=30_000)
            page.locator(".maneuver-explorer").first.scroll_into_view_if_needed()
            old_text = page.locator(metrics).first.inner_text()
            old_src = page.locator(image).first.get_attribute("src")
            before, started = _press_on_slider(page, slider_index, key)
            new_text = _wait_for_change(page, metrics, old_text)
            latency_s = time.perf_counter() - started
            page.wait_for_function(
                "([sel, old]) => { const i = document.querySelector(sel); return i && i.src !== old; }",
                arg=[image, old_src], timeout=30_000)
            new_src = page.locator(image).first.get_attribute("src")
            ARTIFACTS.mkdir(exist_ok=True)
            page.screenshot(path=str(ARTIFACTS / screenshot), full_page=False)
            status = page.locator(".maneuver-explorer .explorer-status").first.inner_text()
        finally:
            context.close()
    for value in expected:
        assert value in new_text, f"{value!r} not in the explorer's metrics:\n{new_text}"
    assert new_src != old_src
    print(f"\n{notebook}: slider {before} -> changed; browser latency {latency_s:.2f} s; kernel {status}")
    return latency_s


def test_circle_explorer_follows_the_rudder_slider(lab):
    # The rudder slider starts at 35 deg (its maximum): ArrowLeft moves it to 34 deg.
    m = circle_test(rudder_deg=34, duration_s=960.0, sample_s=2.0).metrics
    expected = [f"{m['advance_m']:.1f} m", f"{m['tactical_diameter_m']:.1f} m"]
    _drive(lab, "06_circle_test.ipynb", 0, "ArrowLeft", expected, "circle_explorer.png")


def test_zigzag_explorer_follows_the_rudder_slider(lab):
    # The rudder slider starts at 10 deg: ArrowRight moves it to 11 deg (an 11/10 zig-zag).
    m = zigzag_test(rudder_deg=11, heading_deg=10, reversals=3, sample_s=2.0).metrics
    expected = [f"{x:.2f}" for x in m["overshoots_deg"]]
    _drive(lab, "07_zigzag_test.ipynb", 0, "ArrowRight", expected, "zigzag_explorer.png")
