"""The course-stability trials at every speed the command line accepts (issue 24): steadiness is
decided in the ship's own time, so the spiral and the pull-out measure the steady-turn curve at
0.5 kn as at 30 kn. In t' = t V / L and r' = r L / V the model is the same at every speed
(docs/model.md §3): the loop width is one number, and the zero-rudder turns scale with the speed."""
import math

import pytest

from maneuverlib import (
    cli,
    pullout_test,
    reverse_spiral_test,
    spiral_test,
    stability_trials,
    steady_hold,
    steady_turn_curve,
)
from maneuverlib.ship import load_ship
from maneuverlib.units import knots_to_m_s

SHIP = load_ship()
SPEEDS_KN = (0.5, 2.0, 5.0, 15.0, 30.0)
LOOP_WIDTH_DEG = 7.16  # the steady-turn curve's, at 15 kn (test_course_stability pins the curve there)
# Rudder steps that approach both folds gently and cross each in one 0.5 deg step (the folds are
# at -4.47 and +2.69 deg): the first steps past them are -4.5 and 3.0 deg.
STEPS_DEG = (8.0, 4.0, 3.0, 2.5, 1.0, -1.0, -3.0, -4.0, -4.5, -8.0)


@pytest.fixture(scope="module")
def curve_15():
    return steady_turn_curve(SHIP, 15.0)


@pytest.mark.parametrize("speed_kn", SPEEDS_KN)
def test_the_steady_turn_curve_is_the_same_in_ship_units_at_every_speed(curve_15, speed_kn):
    curve = steady_turn_curve(SHIP, speed_kn)
    assert curve.loop_width_deg == pytest.approx(LOOP_WIDTH_DEG, abs=0.005)
    assert curve.loop_width_deg == pytest.approx(curve_15.loop_width_deg, rel=1e-6)
    for here, there in zip(curve.zero_rudder_deg_s, curve_15.zero_rudder_deg_s, strict=True):
        assert here == pytest.approx(there * speed_kn / 15.0, rel=1e-6)


@pytest.mark.parametrize("speed_kn", SPEEDS_KN)
def test_pullout_residuals_are_the_curves_zero_rudder_turns_at_every_speed(curve_15, speed_kn):
    m = pullout_test(SHIP, speed_kn).metrics
    port, _, starboard = (r * speed_kn / 15.0 for r in curve_15.zero_rudder_deg_s)
    assert m["unsteady_points"] == 0
    assert m["residual_yaw_rate_port_deg_s"] == pytest.approx(port, rel=0.01)
    assert m["residual_yaw_rate_starboard_deg_s"] == pytest.approx(starboard, rel=0.01)
    # measured: within 0.02 % at every speed (the old rule in seconds gave +16 % at 0.5 kn, -24 % at 2 kn)
    assert m["residual_yaw_rate_port_deg_s"] == pytest.approx(port, rel=0.001)
    assert m["residual_yaw_rate_starboard_deg_s"] == pytest.approx(starboard, rel=0.001)


def test_the_5_knot_starboard_pullout_no_longer_stops_early(curve_15):
    m = pullout_test(SHIP, 5.0).metrics
    assert m["residual_yaw_rate_starboard_deg_s"] == pytest.approx(0.0761, abs=0.00005)  # not 0.0580


@pytest.mark.parametrize("speed_kn", [pytest.param(s, marks=[] if s == 0.5 else pytest.mark.slow) for s in SPEEDS_KN])
def test_spiral_jumps_one_step_past_the_folds_at_every_speed(speed_kn):
    m = spiral_test(SHIP, speed_kn, rudder_steps_deg=STEPS_DEG).metrics
    assert m["unsteady_points"] == 0
    assert (m["jump_rudder_down_deg"], m["jump_rudder_up_deg"]) == (-4.5, 3.0)
    assert m["loop_width_deg"] == 7.5  # the curve's 7.16 deg, to the step


@pytest.mark.slow
def test_default_spiral_at_half_a_knot_has_the_loop_of_15_knots(curve_15):
    m = spiral_test(SHIP, 0.5).metrics  # the old rule reported a loop of 14.0 deg here
    assert m["loop_width_deg"] == 7.5 and m["unsteady_points"] == 0
    port, _, starboard = curve_15.zero_rudder_deg_s
    assert m["loop_height_deg_s"] == pytest.approx((starboard - port) * 0.5 / 15.0, rel=0.001)


@pytest.mark.slow
@pytest.mark.parametrize("speed_kn", [0.5, 30.0])
def test_reverse_spiral_holds_the_unstable_branch_at_the_extreme_speeds(speed_kn):
    rates = stability_trials.default_reverse_rates_deg_s(speed_kn)[6:9]  # around r = 0, inside the loop
    p = reverse_spiral_test(SHIP, speed_kn, yaw_rates_deg_s=rates).points
    assert p.steady.all()
    on_curve = steady_turn_curve(SHIP, speed_kn, yaw_rates_deg_s=p.r_deg_s.to_numpy()).points
    gap = on_curve.rudder_deg.to_numpy() - p.sort_values("r_deg_s").rudder_deg.to_numpy()
    assert abs(gap).max() < 0.01


def test_default_reverse_rates_are_the_same_turns_at_every_speed():
    assert stability_trials.default_reverse_rates_deg_s(15.0) == stability_trials.DEFAULT_REVERSE_RATES_DEG_S
    assert stability_trials.default_reverse_rates_deg_s(0.5)[0] == pytest.approx(-0.28 / 30, rel=1e-3)


def test_steadiness_window_and_tolerance_are_in_ship_time():
    for speed_kn in SPEEDS_KN:
        u_c = knots_to_m_s(speed_kn)
        window, tol, limit = stability_trials.steadiness(SHIP, u_c)
        l_over_v = SHIP.L_m / u_c
        assert window == pytest.approx(6.6 * l_over_v) and limit == pytest.approx(450 * l_over_v)
        assert tol * l_over_v == pytest.approx(1.6e-4)
    window, tol, _ = stability_trials.steadiness(SHIP, knots_to_m_s(15.0))
    assert window == pytest.approx(299.2, abs=0.1) and math.degrees(tol) == pytest.approx(0.000202, abs=1e-6)


def test_a_trial_that_cannot_become_steady_in_its_time_limit_says_so(capsys, monkeypatch):
    window = stability_trials.steadiness(SHIP, knots_to_m_s(15.0))[0]
    result = pullout_test(SHIP, max_hold_s=window)  # one window: the rudder is still moving in it
    assert result.metrics["unsteady_points"] == 2 and not result.points.steady.any()
    monkeypatch.setattr(steady_hold, "MAX_HOLD_LV", 1.0)
    assert cli.main(["pullout", "--json"]) == 1
    assert capsys.readouterr().err.strip() == (
        "python -m maneuverlib pullout: warning: 2 of 2 sides did not become steady within max_hold_s = 299 s; "
        "their values are not steady turns")


def test_explicit_steadiness_options_are_checked_in_ship_time():
    with pytest.raises(ValueError) as window:
        spiral_test(SHIP, window_s=1.0)
    assert str(window.value) == "window_s must be between 9.0679 and 2266.98 s (0.2 to 50 L/V at 15 kn), got 1.0"
    with pytest.raises(ValueError) as gain:
        reverse_spiral_test(SHIP, gain_s=-1)
    assert str(gain.value) == "gain_s must be between 0.90679 and 9067.9 s (0.02 to 200 L/V), got -1"
