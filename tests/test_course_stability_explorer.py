"""Notebook 08's explorer without a browser: the loop opens and closes with the sliders, quickly."""
import matplotlib.pyplot as plt

from maneuverlib import modified, steady_turn_curve
from maneuverlib.ship import load_ship
from maneuverlib.teach import stability_check
from maneuverlib.teach.stability_explorer import StabilityExplorer

SHIP = load_ship()


def test_explorer_shows_the_default_loop_without_pyplot_figures():
    before = plt.get_fignums()
    explorer = StabilityExplorer(SHIP)
    assert plt.get_fignums() == before
    assert f"{steady_turn_curve(SHIP).loop_width_deg:.2f}" in explorer.metrics.value
    assert "unstable" in explorer.metrics.value and explorer.figure.axes
    assert all(c.continuous_update is False for c in explorer.controls.values() if hasattr(c, "continuous_update"))


def test_more_yaw_damping_closes_the_loop_and_back_opens_it():
    explorer = StabilityExplorer(SHIP)
    figure = explorer.figure
    explorer.controls["Nr_scale"].value = 4.0
    assert "loop width [deg]</td><td style='text-align:right'>0.00" in explorer.metrics.value
    assert "(stable)" in explorer.metrics.value
    explorer.controls["Nr_scale"].value = 1.5
    width = steady_turn_curve(modified(SHIP, scale={"Nr": 1.5})).loop_width_deg
    assert width > 0 and f"{width:.2f}" in explorer.metrics.value
    assert explorer.figure is figure


def test_switching_the_single_screw_off_centres_the_folds():
    explorer = StabilityExplorer(SHIP)
    explorer.controls["single_screw"].value = False
    assert "-3.58, -0.134" in explorer.metrics.value and "3.58, 0.134" in explorer.metrics.value


def test_an_update_takes_well_under_half_a_second():
    explorer = StabilityExplorer(SHIP)
    times = []
    for value in (1.1, 1.2, 1.1, 1.2, 1.1):
        explorer.controls["Nr_scale"].value = value
        times.append(explorer.last_update_s)
    assert sorted(times)[2] < 0.5   # the median; a loaded machine may slow one update


def test_the_self_check_accepts_the_reference_and_names_a_mistake(capsys):
    from maneuverlib.course_stability import is_steady
    assert stability_check.is_steady_check(is_steady)

    def signed(t, r, w, tol):
        import numpy as np
        return bool(t[-1] - t[0] >= w and r[-1] - np.interp(t[-1] - w, t, r) < tol)
    result = stability_check.is_steady_check(signed)
    assert not result and "abs()" in result.mistake
