"""The instructor explorers without a browser: initial render, updates, errors, one reused figure."""
import matplotlib.pyplot as plt
import pytest

from maneuverlib import circle_test
from maneuverlib.teach import explorers as widgets


@pytest.mark.parametrize("cls", [widgets.RunExplorer, widgets.CircleExplorer, widgets.ZigzagExplorer,
                                 widgets.VariantExplorer])
def test_explorer_renders_its_initial_state_without_pyplot_figures(cls):
    before = plt.get_fignums()
    explorer = cls()
    assert explorer.metrics.value and "Cannot run" not in explorer.metrics.value
    assert explorer.figure.axes
    assert plt.get_fignums() == before   # the explorer's Figure is not registered with pyplot
    assert all(c.continuous_update is False for c in explorer.controls.values()
               if hasattr(c, "continuous_update"))


def test_circle_explorer_metrics_follow_the_slider():
    explorer = widgets.CircleExplorer()
    figure = explorer.figure
    explorer.controls["rudder_deg"].value = 20
    m = circle_test(rudder_deg=20, duration_s=960.0, sample_s=2.0).metrics
    assert f"{m['advance_m']:.1f} m" in explorer.metrics.value
    assert explorer.figure is figure   # one figure, redrawn


def test_starboard_toggle_turns_to_starboard():
    explorer = widgets.CircleExplorer()
    explorer.controls["side"].value = "starboard"
    m = circle_test(rudder_deg=-35, duration_s=960.0, sample_s=2.0).metrics
    assert f"{m['tactical_diameter_m']:.1f} m" in explorer.metrics.value


def test_impossible_setting_shows_a_message_not_a_traceback():
    explorer = widgets.VariantExplorer()
    explorer.controls["off_rudder"].value = True
    assert "Cannot run this setting" in explorer.metrics.value
    assert "Traceback" not in explorer.metrics.value
    explorer.controls["off_rudder"].value = False
    assert "change %" in explorer.metrics.value


def test_zigzag_explorer_shows_imo_verdict_only_for_standard_tests():
    explorer = widgets.ZigzagExplorer()
    assert "10/10 first overshoot" in explorer.metrics.value and "pass" in explorer.metrics.value
    explorer.controls["heading_deg"].value = 15
    assert "set for the 10/10 and 20/20" in explorer.metrics.value
