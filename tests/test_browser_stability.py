"""Notebook 08's explorer in a real browser (JupyterLab + Chromium), with the helpers of test_browser.py.

Skips without Chromium, fails on CI (CI=true) as the other browser tests do.
"""
import pytest
from test_browser import _drive, lab  # noqa: F401 - lab is a fixture used by name

from maneuverlib import modified, steady_turn_curve
from maneuverlib.ship import load_ship

pytestmark = pytest.mark.browser


def test_stability_explorer_follows_the_nr_slider(lab):  # noqa: F811 - the imported fixture
    # The Nr slider starts at 1.0 with steps of 0.1: ArrowRight makes it 1.1.
    curve = steady_turn_curve(modified(load_ship(), scale={"Nr": 1.1}))
    expected = [f"{curve.loop_width_deg:.2f}"] + [f"{f.rudder_deg:.2f}, {f.yaw_rate_deg_s:.3f}" for f in curve.folds]
    _drive(lab, "08_course_stability.ipynb", 0, "ArrowRight", expected, "stability_explorer.png")
