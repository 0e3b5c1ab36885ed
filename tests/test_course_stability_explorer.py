"""Notebook 08's explorer without a browser: the loop opens and closes with the sliders, quickly,
with the conventions of the other explorers (fixed-size PNG, reset, keep in grey, placeholder)."""

import matplotlib.pyplot as plt
import numpy as np
from helpers import png_size

from maneuverlib import modified, steady_turn_curve
from maneuverlib.linear import stability_index
from maneuverlib.ship import load_ship
from maneuverlib.teach import stability_check
from maneuverlib.teach import stability_explorer as module
from maneuverlib.teach.explorers import KEPT_COLOR
from maneuverlib.teach.stability_explorer import StabilityExplorer, loop_height_deg_s

SHIP = load_ship()
CELL = "<td style='text-align:right'>"


def test_explorer_shows_the_default_loop_without_pyplot_figures():
    before = plt.get_fignums()
    explorer = StabilityExplorer(SHIP)
    assert plt.get_fignums() == before
    curve = steady_turn_curve(SHIP)
    assert f"loop width [deg]</td>{CELL}{curve.loop_width_deg:.2f}<" in explorer.metrics.value
    assert f"loop height [deg/s]</td>{CELL}{loop_height_deg_s(curve):.3f}<" in explorer.metrics.value
    assert "(unstable)" in explorer.metrics.value and explorer.figure.axes
    assert explorer.image.value[:8] == b"\x89PNG\r\n\x1a\n"
    assert png_size(explorer.image.value) == explorer.size_px
    assert explorer.placeholder.layout.display == "none"
    sliders = [c for c in explorer.controls.values() if hasattr(c, "continuous_update")]
    assert len(sliders) == 2 and all(c.continuous_update for c in sliders)   # updates coalesce while dragging


def test_loop_height_is_the_distance_of_the_outer_zero_rudder_turns():
    curve = steady_turn_curve(SHIP)
    assert loop_height_deg_s(curve) == max(curve.zero_rudder_deg_s) - min(curve.zero_rudder_deg_s)
    assert abs(loop_height_deg_s(curve) - 0.482) < 0.0005   # notebook 08: -0.254 and +0.228 deg/s
    # Nr x 2: the loop lies beside zero rudder; the ship has one straight-ish steady turn there.
    offset = steady_turn_curve(modified(SHIP, scale={"Nr": 2.0}))
    assert len(offset.folds) == 2 and len(offset.zero_rudder_deg_s) == 1 and loop_height_deg_s(offset) == 0.0


def test_more_yaw_damping_closes_the_loop_and_back_opens_it():
    explorer = StabilityExplorer(SHIP)
    figure = explorer.figure
    explorer.controls["Nr_scale"].value = 4.0
    assert f"loop width [deg]</td>{CELL}0.00<" in explorer.metrics.value
    assert f"loop height [deg/s]</td>{CELL}0.000<" in explorer.metrics.value
    assert "(stable)" in explorer.metrics.value and stability_index(modified(SHIP, scale={"Nr": 4.0})) > 0
    assert not explorer.loop_span.get_visible() and not explorer.height_arrow.get_visible()
    assert len(explorer.fold_marks.get_xdata()) == 0
    explorer.controls["Nr_scale"].value = 1.5
    curve = steady_turn_curve(modified(SHIP, scale={"Nr": 1.5}))
    assert curve.loop_width_deg > 0 and f"{curve.loop_width_deg:.2f}" in explorer.metrics.value
    assert explorer.loop_span.get_visible()
    assert explorer.loop_span.get_x() == min(f.rudder_deg for f in curve.folds)
    assert np.isclose(explorer.loop_span.get_width(), curve.loop_width_deg)
    assert explorer.figure is figure


def test_the_curve_is_drawn_to_port_solid_where_stable_and_dashed_where_not():
    explorer = StabilityExplorer(SHIP)
    p = steady_turn_curve(SHIP).points
    stable = p["stable"].to_numpy(dtype=bool)
    x, y = explorer.stable_line.get_data()
    # The curve within the rudder axis, and where it leaves the axis a point on its edge, interpolated.
    lim = explorer.rudder_lim_deg
    inside = np.abs(p["rudder_deg"].to_numpy()) <= lim
    edge = np.abs(x) == lim
    assert edge.sum() == np.count_nonzero(inside[1:] != inside[:-1]) >= 1   # the curve runs past an end
    assert np.array_equal(x[~edge], p["rudder_deg"].to_numpy()[inside])
    assert np.array_equal(np.isnan(y[~edge]), ~stable[inside])
    assert np.allclose(y[~edge][stable[inside]], -p["r_deg_s"].to_numpy()[inside & stable])   # to port: -r
    for k in np.flatnonzero(edge):   # between its neighbours on the curve
        j = k - 1 if k else k + 1
        curve_y = -p["r_deg_s"].to_numpy()
        nearest = np.flatnonzero(p["rudder_deg"].to_numpy() == x[j])[0]
        outside = nearest + (1 if k > j else -1)
        assert min(curve_y[nearest], curve_y[outside]) <= y[k] <= max(curve_y[nearest], curve_y[outside])
    _, dashed = explorer.unstable_line.get_data()
    assert (~np.isnan(dashed)).sum() == (~stable).sum() + 2   # one point into each stable branch: no gap
    folds = steady_turn_curve(SHIP).folds
    assert np.allclose(explorer.fold_marks.get_xdata(), [f.rudder_deg for f in folds])


def test_switching_the_single_screw_off_centres_the_folds():
    explorer = StabilityExplorer(SHIP)
    explorer.controls["single_screw"].value = False
    assert "−3.58, −0.134" in explorer.metrics.value and "3.58, 0.134" in explorer.metrics.value
    assert "single screw off" in explorer.metrics.value


def test_reset_keep_and_clear_kept():
    explorer = StabilityExplorer(SHIP)
    explorer.set_values(Nr_scale=1.5, Nv_scale=0.8, single_screw=False)
    explorer.keep()
    kept = steady_turn_curve(modified(SHIP, scale={"Nr": 1.5, "Nv": 0.8, "single_screw": 0.0}))
    grey = explorer.kept_curve.lines[0]
    assert grey.get_visible() and grey.get_color() == KEPT_COLOR
    shown = np.abs(grey.get_xdata()) < explorer.rudder_lim_deg   # the curve within the axis, edges aside
    within = np.abs(kept.points["rudder_deg"].to_numpy()) < explorer.rudder_lim_deg
    assert np.allclose(grey.get_ydata()[shown], -kept.points["r_deg_s"].to_numpy()[within])
    explorer.reset()
    assert explorer.values() == {"Nr_scale": 1.0, "Nv_scale": 1.0, "single_screw": True}
    value = explorer.metrics.value
    assert f"{kept.loop_width_deg:.2f}" in value and f"{steady_turn_curve(SHIP).loop_width_deg:.2f}" in value
    assert "kept" in value and grey.get_visible()
    explorer.clear_kept()
    assert not grey.get_visible() and "kept" not in explorer.metrics.value


def test_a_setting_the_model_cannot_solve_shows_a_placeholder_with_the_reason(monkeypatch):
    explorer = StabilityExplorer(SHIP)
    solve = module.steady_turn_curve

    def failing(ship, **kwargs):
        if ship.derivatives.Nr != SHIP.derivatives.Nr:
            raise ValueError("yaw_rates_deg_s: no steady turn at r = 0.1 deg/s")
        return solve(ship, **kwargs)
    monkeypatch.setattr(module, "steady_turn_curve", failing)
    explorer.controls["Nr_scale"].value = 2.0
    assert "Cannot run this setting" in explorer.metrics.value and "Traceback" not in explorer.metrics.value
    assert explorer.image.layout.display == "none" and explorer.placeholder.layout.display == "flex"
    assert "no steady turn at r = 0.1 deg/s" in explorer.placeholder.value
    explorer.keep()   # nothing to keep
    assert explorer.kept is None
    explorer.reset()
    assert explorer.image.layout.display == "" and explorer.placeholder.layout.display == "none"
    assert "loop width [deg]" in explorer.metrics.value


def test_presentation_mode_uses_larger_type_and_keeps_the_plot_size():
    explorer = StabilityExplorer(SHIP, present=True)
    assert explorer.present and explorer.rc["font.size"] > StabilityExplorer(SHIP).rc["font.size"]
    assert png_size(explorer.image.value) == explorer.size_px
    assert "present" in explorer.widget._dom_classes and explorer.projector.value


def test_an_update_keeps_the_background():
    # How long an update takes is measured by `make bench` and the browser latency test, not here.
    explorer = StabilityExplorer(SHIP)
    redraws = explorer.full_redraws
    for value in (1.1, 1.2, 1.1, 1.2, 1.1, 0.5, 4.0):
        explorer.controls["Nr_scale"].value = value
        assert explorer.result is not None
    assert explorer.full_redraws == redraws   # fixed axes: only the moving artists are drawn


def test_the_self_check_accepts_a_right_answer_refuses_the_reference_and_names_a_mistake(capsys):
    from maneuverlib.stability_trials import is_steady
    assert stability_check.is_steady_check(is_steady).mistake == "delegation"   # the library's own: scores 0

    def right(t, r, w, tol):
        t, r = np.asarray(t, dtype=float), np.asarray(r, dtype=float)
        return bool(t[-1] - t[0] >= w and abs(r[-1] - np.interp(t[-1] - w, t, r)) < tol)
    assert stability_check.is_steady_check(right)

    def signed(t, r, w, tol):
        return bool(t[-1] - t[0] >= w and r[-1] - np.interp(t[-1] - w, t, r) < tol)
    result = stability_check.is_steady_check(signed)
    assert not result and "abs()" in result.mistake
