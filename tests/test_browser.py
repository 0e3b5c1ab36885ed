"""Instructor mode in a real browser: JupyterLab and the Voila dashboard in Debian's Chromium (Playwright).

One JupyterLab on 127.0.0.1 (free port, token) serves a temporary copy of the notebooks; each test
opens a notebook, runs all cells, moves the explorer's main sliders with the keyboard, checks that
the metrics show what the library computes and that the plot was redrawn, prints the latencies
(key press to new plot; median and max over 20 moves - reported, not asserted) and saves a 1280x720
screenshot to artifacts/. The Voila test serves demo/dashboard.ipynb as `make demo` does and checks
that the page fetches nothing from outside 127.0.0.1. Without Chromium the tests skip - except on CI
(CI=true), where `.ci/run` installs it and a skip would hide a failure.
"""
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path
from urllib.parse import urlparse

import pytest
from helpers import free_port as _free_port
from offline_browser import CHROMIUM
from offline_browser import require_browser as _require_browser

from maneuverlib import circle_test, knots_to_m_s, modified, straight_run, variants, zigzag_test
from maneuverlib.ship import default_ship

ROOT = Path(__file__).resolve().parent.parent
ARTIFACTS = ROOT / "artifacts"
TOKEN = "maneuverlib-browser-test"
VIEWPORT = {"width": 1280, "height": 720}
MOVES = 20

pytestmark = pytest.mark.browser


def _wait_for_url(url, process, timeout_s=90):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise RuntimeError(f"server exited early with code {process.returncode}")
        try:
            with urllib.request.urlopen(url, timeout=2):
                return
        except urllib.error.HTTPError:   # an answer, even "not found", means the server is up
            return
        except OSError:
            time.sleep(0.3)
    raise TimeoutError(f"{url} did not answer within {timeout_s} s")


def _scratch_env(scratch):
    home = scratch / "home"
    settings = home / ".jupyter" / "lab" / "user-settings" / "@jupyterlab" / "apputils-extension"
    settings.mkdir(parents=True, exist_ok=True)
    (settings / "notification.jupyterlab-settings").write_text(
        json.dumps({"fetchNews": "false", "checkForUpdates": False}))
    # Lab renders only the cells in view by default; the tests look for the last cell's widgets.
    notebook = settings.parent / "notebook-extension"
    notebook.mkdir(exist_ok=True)
    (notebook / "tracker.jupyterlab-settings").write_text(json.dumps({"windowingMode": "none"}))
    (scratch / "tmp").mkdir(exist_ok=True)
    env = dict(os.environ, HOME=str(home), TMPDIR=str(scratch / "tmp"),
               JUPYTERLAB_SETTINGS_DIR=str(home / ".jupyter" / "lab" / "user-settings"))
    env.pop("MPLBACKEND", None)
    return env


def _start(command, env, log_path, url):
    log = open(log_path, "w")  # noqa: SIM115 - the server writes to it until it is killed
    process = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        _wait_for_url(url, process)
    except Exception:
        _stop(process, log)
        raise
    return process, log


def _stop(process, log):
    os.killpg(process.pid, signal.SIGTERM)
    try:
        process.wait(timeout=15)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(timeout=5)
    log.close()


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    _require_browser()
    return tmp_path_factory.mktemp("browser")


@pytest.fixture(scope="module")
def browser(scratch):
    """Yield a Playwright browser context (1280x720) shared by the tests of this module."""
    from playwright.sync_api import sync_playwright
    with sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(scratch / "profile"), executable_path=CHROMIUM, headless=True, viewport=VIEWPORT,
            args=["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"])
        context.set_default_timeout(60_000)
        try:
            yield context
        finally:
            context.close()


@pytest.fixture(scope="module")
def lab(scratch):
    """Yield the port of a JupyterLab serving a copy of the notebooks; stop it after the module."""
    served = scratch / "course"
    shutil.copytree(ROOT / "notebooks", served / "notebooks")
    port = _free_port()
    command = [sys.executable, "-m", "jupyterlab", "--no-browser", "--allow-root", f"--port={port}",
               "--ServerApp.ip=127.0.0.1", f"--IdentityProvider.token={TOKEN}",
               f"--ServerApp.root_dir={served}", "--LabApp.news_url=None", "--ServerApp.open_browser=False"]
    process, log = _start(command, _scratch_env(scratch), scratch / "lab.log",
                          f"http://127.0.0.1:{port}/api/status?token={TOKEN}")
    try:
        yield port
    finally:
        _stop(process, log)


def _image(explorer):
    return explorer.locator("img.explorer-plot")


def _press(page, explorer, index, key, timeout_s=30):
    """Press a key on the index-th slider of an explorer; return (seconds to the new plot, metrics text)."""
    image, metrics = _image(explorer), explorer.locator(".explorer-metrics")
    old_src = image.get_attribute("src")
    handle = explorer.locator(".widget-slider").nth(index).locator(".noUi-handle")
    handle.focus()
    started = time.perf_counter()
    page.keyboard.press(key)
    page.wait_for_function("([img, old]) => img.src !== old", arg=[image.element_handle(), old_src],
                           polling="raf", timeout=timeout_s * 1000)
    latency = time.perf_counter() - started
    return latency, metrics.inner_text()


def _latencies(page, explorer, index, keys):
    """Move a slider MOVES times (alternating keys); return the latencies in ms."""
    times = []
    for k in range(MOVES):
        latency, _ = _press(page, explorer, index, keys[k % 2])
        times.append(1e3 * latency)
    return times


def _report(name, times, explorer):
    status = explorer.locator(".explorer-status").inner_text()
    line = (f"{name}: browser latency over {len(times)} moves median {statistics.median(times):.0f} ms, "
            f"max {max(times):.0f} ms; kernel, last: {status}")
    print("\n" + line)
    ARTIFACTS.mkdir(exist_ok=True)
    with open(ARTIFACTS / "browser_latencies.txt", "a") as out:
        out.write(line + "\n")


def _assert_shows(text, expected):
    for value in expected:
        assert value in text, f"{value!r} not in the explorer's metrics:\n{text}"


def _run_all(page):
    page.get_by_role("menuitem", name="Run", exact=True).click()
    page.locator('li[data-command="runmenu:run-all"]').click()


def _open_and_run_all(page, port, notebook):
    # `reset`: a fresh Lab layout, so the earlier tests' notebooks are not restored beside this one and
    # "Run All" can only mean this notebook.
    page.goto(f"http://127.0.0.1:{port}/lab/tree/notebooks/{notebook}?token={TOKEN}&reset", timeout=60_000)
    page.locator(".jp-NotebookPanel .jp-Cell").first.wait_for(timeout=60_000)
    page.locator(".jp-StatusBar-Widget", has_text="Idle").first.wait_for(timeout=60_000)
    from playwright.sync_api import TimeoutError as PlaywrightTimeout
    explorer = page.locator(".maneuver-explorer").first
    # Lab renders cells out of view lazily: wait for the explorer to exist, then bring it into view.
    # A click that lands while the Lab is still settling can be lost: ask once more before giving up.
    for attempt in range(2):
        _run_all(page)
        try:
            explorer.locator(".explorer-metrics table").wait_for(state="attached", timeout=90_000)
            break
        except PlaywrightTimeout:
            if attempt:
                raise
    page.locator(".jp-StatusBar-Widget", has_text="Idle").first.wait_for(timeout=120_000)
    if page.locator("#jp-left-stack").is_visible():   # an instructor closes the file browser
        page.keyboard.press("Control+b")
    explorer.evaluate("el => el.scrollIntoView({block: 'start'})")
    _image(explorer).wait_for(timeout=30_000)
    return explorer


def _fmt(x, decimals):
    return f"{x:.{decimals}f}".replace("-", "−")


def _exercise(page, explorer, name, keys, expected):
    """Move the main slider MOVES times and once more; check the numbers; report the latencies."""
    times = _latencies(page, explorer, 0, keys)
    _, text = _press(page, explorer, 0, keys[0])
    _assert_shows(text, expected)
    _report(name, times, explorer)


def _drive_notebook(browser, port, notebook, name, keys, first_expected, speed_index, second_expected):
    page = browser.new_page()
    try:
        explorer = _open_and_run_all(page, port, notebook)
        _exercise(page, explorer, f"{notebook} ({name})", keys, first_expected)
        _, text = _press(page, explorer, speed_index, "ArrowRight")   # the speed slider: 15 -> 15.5 kn
        _assert_shows(text, second_expected)
        explorer.evaluate("el => el.scrollIntoView({block: 'start'})")
        page.wait_for_timeout(300)
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / f"{name}.png"))
    finally:
        page.close()


def test_run_explorer_in_lab(lab, browser):
    # Rudder 0 -> 0.01 deg (ArrowRight), then speed 15 -> 15.5 kn.
    r1 = straight_run(rudder_deg=0.01).metrics["r_deg_s"]
    r2 = straight_run(rudder_deg=0.01, speed_kn=15.5).metrics["r_deg_s"]
    _drive_notebook(browser, lab, "04_nonlinear_abs_model.ipynb", "run_explorer", ("ArrowRight", "ArrowLeft"),
                    [_fmt(r1, 3)], 1, [_fmt(r2, 3)])


def _circle_duration(speed_kn):
    return 60.0 + 20 * default_ship().L_m / knots_to_m_s(speed_kn)


def test_circle_explorer_in_lab(lab, browser):
    # The rudder slider starts at 35 deg (its maximum): ArrowLeft moves it to 34 deg; then 15.5 kn.
    m1 = circle_test(rudder_deg=34, duration_s=_circle_duration(15.0)).metrics
    m2 = circle_test(rudder_deg=34, speed_kn=15.5, duration_s=_circle_duration(15.5)).metrics
    _drive_notebook(browser, lab, "06_circle_test.ipynb", "circle_explorer", ("ArrowLeft", "ArrowRight"),
                    [f"{m1['advance_m']:.0f} m", f"{m1['tactical_diameter_m']:.0f} m"], 1,
                    [f"{m2['advance_m']:.0f} m", f"{m2['tactical_diameter_m']:.0f} m"])


def test_zigzag_explorer_in_lab(lab, browser):
    # The rudder slider starts at 10 deg: ArrowRight moves it to 11 deg (an 11/10 zig-zag); then 15.5 kn.
    m1 = zigzag_test(rudder_deg=11, heading_deg=10, reversals=3).metrics
    m2 = zigzag_test(rudder_deg=11, heading_deg=10, reversals=3, speed_kn=15.5).metrics
    _drive_notebook(browser, lab, "07_zigzag_test.ipynb", "zigzag_explorer", ("ArrowRight", "ArrowLeft"),
                    [f"{x:.1f}" for x in m1["overshoots_deg"]], 2, [f"{x:.1f}" for x in m2["overshoots_deg"]])


def test_dashboard_in_voila_is_offline_and_follows_the_sliders(scratch, browser):
    # All four explorers in presentation mode, as `make demo` serves them; the 05 explorer is
    # driven only here (its lesson notebook takes long to run in Lab).
    pytest.importorskip("voila", reason="the demo extra is not installed (pip install -e '.[demo]')")
    from maneuverlib.teach.demo import voila_command
    ship = default_ship()
    variant = variants.trial_metrics(modified(ship, scale={"Nv": 1.05}))
    circle = circle_test(rudder_deg=34, duration_s=_circle_duration(15.0)).metrics
    zigzag = zigzag_test(rudder_deg=11, heading_deg=10, reversals=3).metrics
    run = straight_run(rudder_deg=0.01).metrics
    tabs = [("04 fixed rudder", ("ArrowRight", "ArrowLeft"), [_fmt(run["r_deg_s"], 3)]),
            ("05 derivatives", ("ArrowRight", "ArrowLeft"),
             [_fmt(variant["tactical_diameter_L"], 2), _fmt(variant["overshoot_1_deg"], 1)]),
            ("06 turning circle", ("ArrowLeft", "ArrowRight"), [f"{circle['advance_m']:.0f} m"]),
            ("07 zig-zag", ("ArrowRight", "ArrowLeft"), [f"{x:.1f}" for x in zigzag["overshoots_deg"]])]
    port = _free_port()
    command, env = voila_command(ROOT / "demo" / "dashboard.ipynb", port, scratch / "voila")
    env.update({k: v for k, v in _scratch_env(scratch).items() if k in ("HOME", "TMPDIR")})
    process, log = _start(command, env, scratch / "voila.log", f"http://127.0.0.1:{port}/voila/static/")
    page = browser.new_page()
    outside = []
    page.on("request", lambda request: outside.append(request.url)
            if urlparse(request.url).hostname not in ("127.0.0.1", "localhost") and
            not request.url.startswith(("data:", "blob:")) else None)
    try:
        page.goto(f"http://127.0.0.1:{port}/", timeout=120_000)
        page.locator(".maneuver-explorer img.explorer-plot").first.wait_for(timeout=120_000)
        ARTIFACTS.mkdir(exist_ok=True)
        for k, (title, keys, expected) in enumerate(tabs):
            page.get_by_role("tab", name=title).click()
            explorer = page.locator(".maneuver-explorer").nth(k)
            explorer.wait_for(state="visible")
            _exercise(page, explorer, f"dashboard {title}", keys, expected)
            page.screenshot(path=str(ARTIFACTS / f"dashboard_{title.split()[0]}.png"))
    finally:
        page.close()
        _stop(process, log)
    assert not outside, f"the dashboard fetched from outside 127.0.0.1: {outside}"
