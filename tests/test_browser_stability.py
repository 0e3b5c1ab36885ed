"""Notebook 08's explorer in a real browser (JupyterLab + Chromium), with the fixtures and helpers of
test_browser.py: run the notebook, move the Nr slider with the keyboard, check that the readout shows
the library's numbers, report the latency (key press to new plot) and save a screenshot.

Skips without Chromium, fails on CI (CI=true) as the other browser tests do.
"""
import pytest
from test_browser import (  # noqa: F401 - browser, lab and scratch are fixtures used by name
    ARTIFACTS,
    _assert_shows,
    _fmt,
    _latencies,
    _open_and_run_all,
    _press,
    _report,
    browser,
    lab,
    scratch,
)

from maneuverlib import modified, steady_turn_curve
from maneuverlib.ship import load_ship
from maneuverlib.teach.stability_explorer import loop_height_deg_s

pytestmark = pytest.mark.browser

NOTEBOOK = "08_course_stability.ipynb"


def _readout(curve):
    """Return the texts the explorer's metrics show for a curve: loop width, loop height and folds."""
    folds = [f"{_fmt(f.rudder_deg, 2)}, {_fmt(f.yaw_rate_deg_s, 3)}" for f in curve.folds]
    return [f"{curve.loop_width_deg:.2f}", f"{loop_height_deg_s(curve):.3f}", *folds]


def test_stability_explorer_follows_the_nr_slider(lab, browser):  # noqa: F811 - the imported fixtures
    # The Nr slider (the first) starts at 1.0 with steps of 0.1: ArrowRight makes it 1.1.
    ship = load_ship()
    default, scaled = steady_turn_curve(ship), steady_turn_curve(modified(ship, scale={"Nr": 1.1}))
    assert set(_readout(default)).isdisjoint(_readout(scaled))   # the readout must change
    page = browser.new_page()
    try:
        explorer = _open_and_run_all(page, lab, NOTEBOOK)
        _assert_shows(explorer.locator(".explorer-metrics").inner_text(), _readout(default))
        times = _latencies(page, explorer, 0, ("ArrowRight", "ArrowLeft"))   # 20 moves: back at 1.0
        _, text = _press(page, explorer, 0, "ArrowRight")
        _assert_shows(text, _readout(scaled) + ["Nr × 1.10"])
        _report(f"{NOTEBOOK} (stability_explorer)", times, explorer)
        explorer.evaluate("el => el.scrollIntoView({block: 'start'})")
        page.wait_for_timeout(300)
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "stability_explorer.png"))
    finally:
        page.close()
