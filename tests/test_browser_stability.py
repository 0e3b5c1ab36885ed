"""Notebook 08's explorer in a real browser (JupyterLab + Chromium at 1280x720, file browser open), with
the shared Lab and browser of browser_session: run the lesson's explorer cell
(explorer_pages.explorer_notebook), move the Nr slider with the keyboard, check that the readout shows
the library's numbers, report the latency (key press to new plot), then check the layout in both modes
(test_browser.check_layout_in_both_modes).

Skips without Chromium, fails on CI (CI=true) as the other browser tests do.
"""
import pytest
from explorer_pages import (
    assert_drags,
    assert_shows,
    explorer_notebook,
    fmt,
    latencies,
    open_and_run_all,
    press,
    report,
)
from test_browser import check_layout_in_both_modes

from maneuverlib import modified, steady_turn_curve
from maneuverlib.ship import load_ship
from maneuverlib.teach.stability_explorer import loop_height_deg_s

pytestmark = pytest.mark.browser

NOTEBOOK = "08_course_stability.ipynb"


def _readout(curve):
    """Return the texts the explorer's metrics show for a curve: loop width, loop height and folds."""
    folds = [f"{fmt(f.rudder_deg, 2)}, {fmt(f.yaw_rate_deg_s, 3)}" for f in curve.folds]
    return [f"{curve.loop_width_deg:.2f}", f"{loop_height_deg_s(curve):.3f}", *folds]


def test_stability_explorer_follows_the_nr_slider(lab, browser):
    # The Nr slider (the first) starts at 1.0 with steps of 0.1: ArrowRight makes it 1.1.
    ship = load_ship()
    default, scaled = steady_turn_curve(ship), steady_turn_curve(modified(ship, scale={"Nr": 1.1}))
    assert set(_readout(default)).isdisjoint(_readout(scaled))   # the readout must change
    page = browser.new_page()
    try:
        explorer = open_and_run_all(page, lab, explorer_notebook(lab, NOTEBOOK))
        assert_shows(explorer.locator(".explorer-metrics").inner_text(), _readout(default))
        times = latencies(page, explorer, 0, ("ArrowRight", "ArrowLeft"))   # six moves: back at 1.0
        _, text = press(page, explorer, 0, "ArrowRight")
        assert_shows(text, _readout(scaled) + ["Nr × 1.10"])
        report(f"{NOTEBOOK} (stability_explorer) in the Lab", times, explorer)
        check_layout_in_both_modes(page, explorer, "stability_explorer")
        assert_drags(page, explorer, "stability_explorer")
    finally:
        page.close()
        lab.shutdown_kernels()
