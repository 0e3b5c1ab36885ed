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
from urllib.parse import urlparse

import pytest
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


def test_dashboard_starts_warm_fits_follows_the_sliders_and_cleans_up(dashboard, browser):
    ship = default_ship()
    variant = variants.trial_metrics(modified(ship, scale={"Nv": 1.02}))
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
    page = browser.new_page()
    outside = []
    page.on("request", lambda request: outside.append(request.url)
            if urlparse(request.url).hostname not in ("127.0.0.1", "localhost") and
            not request.url.startswith(("data:", "blob:")) else None)
    try:
        dashboard.wait_until_warm()
        load = os.getloadavg()[0]
        started = time.perf_counter()
        page.goto(dashboard.url, timeout=120_000)
        page.locator(".maneuver-explorer img.explorer-plot").first.wait_for(state="visible", timeout=120_000)
        first_view_s = time.perf_counter() - started
        print(f"\ndashboard: first explorer {first_view_s:.2f} s after navigation (load average {load:.1f})")
        # 3 s on a machine with a core to spare; where it is loaded beyond its cores (CI runs the
        # suite's other worker beside this test) the bar grows with the load per core, and says so.
        limit = FIRST_VIEW_S * max(1.0, load / os.cpu_count())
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
        # Closed as a user closes a tab: the page's unload handlers run (Playwright skips them by default,
        # and the kernel then waited ~30 s for the culler, which tests/test_demo_kernels.py tests).
        # The pool (refilled a second after the page took its kernel) and the open page's kernel, settled:
        serving = dashboard.settled_kernels(dashboard.pool_size + 1, CLEANUP_S)
        page.close(run_before_unload=True)
        cleanup_s = dashboard.wait_for_kernels(dashboard.pool_size, CLEANUP_S)
        gone, kept = serving - set(dashboard.kernels()), set(dashboard.kernels()) - serving
        assert len(gone) == 1 and not kept, f"expected the page's one kernel to go, the pool to stay: {gone}, {kept}"
        print(f"dashboard: the closed pages' kernels were shut down {cleanup_s:.1f} s after the close")
    finally:
        if not page.is_closed():
            page.close()
    assert not outside, f"the dashboard fetched from outside 127.0.0.1: {outside}"
    text = dashboard.log_path.read_text()
    warned = [line for line in text.splitlines() if any(w in line for w in PER_PAGE_WARNINGS)]
    assert not warned, f"per-page warnings in the dashboard's log: {warned[:3]}"
