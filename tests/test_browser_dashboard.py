"""The class dashboard in a real browser: demo/dashboard.ipynb served as `make demo` serves it (Voila,
pre-heated kernels, culling), in the worker's shared Chromium at 1280x720.

One test, because the server's start is the cost: the first explorer shows within 3 s of navigation;
every tab (04-08) follows its slider with the library's numbers, fits (nothing cut, no label
truncated, the verdicts above the fold) and keeps every text at 16 px or more (presentation mode);
the page fetches nothing from outside 127.0.0.1; a reloaded and a closed page leave no kernel behind
within a minute (only the pre-heated pool stays); and the server's log has no per-page warning.
Without Chromium the test skips - except on CI (CI=true).
"""
import os
import time
from pathlib import Path
from urllib.parse import urlparse

import pytest
from browser_session import ROOT, scratch_env, start, stop
from explorer_pages import (
    assert_fits,
    assert_shows,
    assert_type_floor,
    fmt,
    latencies,
    press,
    report,
    reset,
    screenshot,
)
from test_browser import _circle_duration

from maneuverlib import circle_test, modified, steady_turn_curve, straight_run, variants, zigzag_test
from maneuverlib.ship import default_ship

pytestmark = pytest.mark.browser

FIRST_VIEW_S = 3.0
CLEANUP_S = 60.0
PER_PAGE_WARNINGS = ("not trusted", "without encryption", "_xsrf")


def kernels_of(pid):
    """Return the pids of the kernel processes a server process started (its ipykernel children)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            command = (entry / "cmdline").read_bytes()
        except (OSError, IndexError, ValueError):
            continue
        if ppid == pid and b"ipykernel" in command:
            found.append(int(entry.name))
    return sorted(found)


def cpu_ticks(pids):
    """Return the CPU time (clock ticks) the processes have used so far."""
    total = 0
    for pid in pids:
        try:
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        total += int(fields[11]) + int(fields[12])
    return total


def wait_until_warm(process, log_path, pool, timeout_s=300):
    """Return once the pool's kernels exist and have finished running the dashboard (idle for 2 s)."""
    deadline = time.monotonic() + timeout_s
    last, quiet_since = None, None
    while time.monotonic() < deadline:
        kernels = kernels_of(process.pid)
        if len(kernels) >= pool and "is filled" in log_path.read_text():
            ticks = cpu_ticks(kernels)
            if ticks == last:
                if time.monotonic() - quiet_since >= 2.0:
                    return kernels
            else:
                last, quiet_since = ticks, time.monotonic()
        time.sleep(0.25)
    raise TimeoutError(f"the dashboard's kernel pool was not warm within {timeout_s} s")


def wait_for_kernels(process, count, timeout_s):
    """Return (seconds until the server has count kernels, their pids); raise after timeout_s."""
    start_s = time.monotonic()
    while time.monotonic() - start_s < timeout_s:
        kernels = kernels_of(process.pid)
        if len(kernels) == count:
            return time.monotonic() - start_s, kernels
        time.sleep(0.5)
    raise AssertionError(f"{len(kernels_of(process.pid))} kernels after {timeout_s:.0f} s, expected {count}")


def test_dashboard_starts_warm_fits_follows_the_sliders_and_cleans_up(scratch, browser):
    pytest.importorskip("voila", reason="the demo extra is not installed (pip install -e '.[demo]')")
    from maneuverlib.course import demo
    ship = default_ship()
    variant = variants.trial_metrics(modified(ship, scale={"Nv": 1.05}))
    circle = circle_test(rudder_deg=34, duration_s=_circle_duration(15.0)).metrics
    zigzag = zigzag_test(rudder_deg=11, heading_deg=10, reversals=3).metrics
    run = straight_run(rudder_deg=0.01).metrics
    curve = steady_turn_curve(modified(ship, scale={"Nr": 1.1}))
    tabs = [("04 fixed rudder", ("ArrowRight", "ArrowLeft"), [fmt(run["r_deg_s"], 3)]),
            ("05 derivatives", ("ArrowRight", "ArrowLeft"),
             [fmt(variant["tactical_diameter_L"], 2), fmt(variant["overshoot_1_deg"], 1)]),
            ("06 turning circle", ("ArrowLeft", "ArrowRight"), [f"{circle['advance_m']:.0f} m"]),
            ("07 zig-zag", ("ArrowRight", "ArrowLeft"), [f"{x:.1f}" for x in zigzag["overshoots_deg"]]),
            ("08 course stability", ("ArrowRight", "ArrowLeft"), [f"{curve.loop_width_deg:.2f}"])]
    from browser_session import free_port
    port, folder = free_port(), scratch / "voila"
    notebook = ROOT / "demo" / "dashboard.ipynb"
    command, env = demo.voila_command(notebook, port, folder)
    env.update({k: v for k, v in scratch_env(scratch).items() if k in ("HOME", "TMPDIR")})
    demo.sign(notebook, folder)   # as `make demo` does before it starts Voila
    log_path = scratch / "voila.log"
    process, log = start(command, env, log_path, f"http://127.0.0.1:{port}/voila/static/")
    page = browser.new_page()
    outside = []
    page.on("request", lambda request: outside.append(request.url)
            if urlparse(request.url).hostname not in ("127.0.0.1", "localhost") and
            not request.url.startswith(("data:", "blob:")) else None)
    try:
        wait_until_warm(process, log_path, demo.POOL_SIZE)
        load = os.getloadavg()[0]
        started = time.perf_counter()
        page.goto(f"http://127.0.0.1:{port}/", timeout=120_000)
        page.locator(".maneuver-explorer img.explorer-plot").first.wait_for(state="visible", timeout=120_000)
        first_view_s = time.perf_counter() - started
        print(f"\ndashboard: first explorer {first_view_s:.2f} s after navigation (load average {load:.1f})")
        # 3 s on CI and on a machine with a core to spare; on a shared machine loaded beyond its cores
        # (this course's: 2 cores, 8 engineers) the bar grows with the load per core, and says so.
        limit = FIRST_VIEW_S if os.environ.get("CI") else FIRST_VIEW_S * max(1.0, load / os.cpu_count())
        assert first_view_s <= limit, (f"first explorer after {first_view_s:.2f} s, limit {limit:.1f} s "
                                       f"(load average {load:.1f} on {os.cpu_count()} cores)")
        bar = page.locator(".maneuver-tabs .lm-TabBar, .maneuver-tabs .p-TabBar").first
        truncated = bar.evaluate("el => [...el.querySelectorAll('.lm-TabBar-tabLabel, .p-TabBar-tabLabel')]"
                                 ".filter(n => n.scrollWidth > n.clientWidth + 1).map(n => n.textContent)")
        assert not truncated, f"tab titles cut: {truncated}"
        assert_type_floor(page, bar, "dashboard tabs")
        for k, (title, keys, expected) in enumerate(tabs):
            page.get_by_role("tab", name=title).click()
            explorer = page.locator(".maneuver-explorer").nth(k)
            explorer.wait_for(state="visible")
            times = latencies(page, explorer, 0, keys)
            _, text = press(page, explorer, 0, keys[0])
            assert_shows(text, expected)
            report(f"dashboard {title}", times, explorer)
            reset(page, explorer)
            geometry = assert_fits(page, explorer, f"dashboard {title}")
            assert_type_floor(page, explorer, f"dashboard {title}", plot_scale=geometry["plot_scale"])
            screenshot(page, f"dashboard_{title.split()[0]}")
        # A reload and a close: each page's kernel is shut down; the pool of pre-heated ones stays.
        page.reload(timeout=120_000)
        page.locator(".maneuver-explorer img.explorer-plot").first.wait_for(state="visible", timeout=120_000)
        page.close()
        cleanup_s, _ = wait_for_kernels(process, demo.POOL_SIZE, CLEANUP_S)
        print(f"dashboard: the closed pages' kernels were shut down {cleanup_s:.1f} s after the close")
    finally:
        if not page.is_closed():
            page.close()
        kernels = kernels_of(process.pid)
        stop(process, log)
        for pid in kernels:   # a kernel the server did not stop in time
            try:
                os.kill(pid, 9)
            except ProcessLookupError:
                pass
    assert not outside, f"the dashboard fetched from outside 127.0.0.1: {outside}"
    text = log_path.read_text()
    warned = [line for line in text.splitlines() if any(w in line for w in PER_PAGE_WARNINGS)]
    assert not warned, f"per-page warnings in the dashboard's log: {warned[:3]}"
