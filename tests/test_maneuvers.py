"""The trials against docs/model.md §7, and their independence of sampling and tolerance."""
import math

import numpy as np
import pytest

from maneuverlib import circle_test, initial_turning_test, neutral_rudder, straight_run, zigzag_test
from maneuverlib.ship import load_ship

SHIP = load_ship()
L = SHIP.L_m


@pytest.fixture(scope="module")
def port_circle():
    return circle_test()


@pytest.fixture(scope="module")
def zigzag_10():
    return zigzag_test()


def test_spontaneous_port_turn_after_1000_s_matches_model_spec():
    result = straight_run(speed_kn=15, rudder_deg=0, duration_s=1000)
    assert result.metrics["r_deg_s"] == pytest.approx(-0.25, rel=0.05)  # docs/model.md §7


def test_port_circle_matches_model_spec(port_circle):
    m = port_circle.metrics
    assert m["advance_m"] / L == pytest.approx(2.85, rel=0.01)
    assert m["tactical_diameter_m"] / L == pytest.approx(3.57, rel=0.01)
    assert m["steady_speed_ratio"] == pytest.approx(0.47, abs=0.01)
    assert abs(m["steady_drift_deg"]) == pytest.approx(18, abs=0.5)
    assert port_circle.turn_side == "port" and m["steady_yaw_rate_deg_s"] < 0


def test_starboard_circle_is_slightly_larger(port_circle):
    starboard_turn = circle_test(rudder_deg=-35)
    starboard = starboard_turn.metrics
    assert starboard_turn.turn_side == "starboard" and starboard["steady_yaw_rate_deg_s"] > 0
    ratio = starboard["tactical_diameter_m"] / port_circle.metrics["tactical_diameter_m"]
    assert 1.0 < ratio < 1.1


def test_zigzag_10_10_overshoots_match_model_spec(zigzag_10):
    first, second = zigzag_10.metrics["overshoots_deg"][:2]
    assert first == pytest.approx(16.7, rel=0.01)
    assert second == pytest.approx(28.9, rel=0.01)


def test_zigzag_20_20_first_overshoot_matches_model_spec():
    assert zigzag_test(rudder_deg=20, heading_deg=20, reversals=1).metrics["overshoots_deg"][0] == \
        pytest.approx(20.3, rel=0.01)


def test_zigzag_timing_metrics_are_consistent(zigzag_10):
    m = zigzag_10.metrics
    assert m["initial_turning_time_s"] == m["reversal_times_s"][0]
    assert m["period_s"] == pytest.approx(m["reversal_times_s"][2] - m["reversal_times_s"][0])
    assert all(t > 0 for t in m["time_to_check_yaw_s"])
    assert len(m["overshoots_deg"]) == len(m["time_to_check_yaw_s"]) == 4


def test_zigzag_reverses_exactly_at_the_check_heading(zigzag_10):
    for k, t in enumerate(zigzag_10.metrics["reversal_times_s"]):
        mark = zigzag_10.marks[f"reversal_{k + 1}"]
        assert mark.t_s == t and abs(mark.heading_deg) == pytest.approx(10.0, abs=1e-6)


@pytest.mark.parametrize("trial, kwargs", [(circle_test, {}), (zigzag_test, {})])
def test_metrics_do_not_depend_on_output_sampling(trial, kwargs):
    coarse = trial(sample_s=5.0, **kwargs).metrics
    fine = trial(sample_s=0.1, **kwargs).metrics
    for key, value in coarse.items():
        if isinstance(value, list):
            np.testing.assert_allclose(value, fine[key], atol=0.01)
        elif isinstance(value, float):
            assert value == pytest.approx(fine[key], abs=0.01 if key.endswith("deg") else 0.1)


@pytest.mark.parametrize("trial", [circle_test, zigzag_test])
def test_metrics_are_converged_in_solver_tolerance(trial):
    default = trial().metrics
    tight = trial(rtol=1e-8, atol=1e-10).metrics
    for key, value in default.items():
        values, tights = np.atleast_1d(value), np.atleast_1d(tight[key])
        if key.endswith("_change_pct"):  # a residual of order 0.01 %: converged in absolute terms
            np.testing.assert_allclose(values, tights, atol=1e-3, err_msg=key)
        elif values.dtype.kind == "f":
            np.testing.assert_allclose(values, tights, rtol=1e-3, err_msg=key)


def test_instant_rudder_is_faster_than_a_slow_gear():
    instant = circle_test(rate_deg_s=None).metrics["advance_m"]
    slow = circle_test(rate_deg_s=1.0).metrics["advance_m"]
    assert instant < slow


@pytest.mark.parametrize("kwargs, name", [({"rudder_deg": 40}, "rudder_deg"), ({"speed_kn": 0}, "speed_kn"),
                                          ({"execute_s": -1}, "execute_s"), ({"rate_deg_s": 0}, "rate_deg_s"),
                                          ({"speed_kn": float("nan")}, "speed_kn")])
def test_circle_rejects_bad_input_naming_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name):
        circle_test(**kwargs)


def test_zigzag_rejects_starboard_first_and_bad_heading():
    with pytest.raises(ValueError, match="rudder_deg"):
        zigzag_test(rudder_deg=-10)
    with pytest.raises(ValueError, match="heading_deg"):
        zigzag_test(heading_deg=0)


def test_initial_turning_distance_is_a_track_length():
    result = initial_turning_test()
    assert result.metrics["distance_m"] / L == pytest.approx(1.516, abs=0.002)
    series = result.series
    chord = math.hypot(series["x0_m"].iloc[-1], series["y0_m"].iloc[-1])
    assert chord < result.metrics["distance_m"] < chord * 1.001


def test_neutral_rudder_keeps_a_straight_course():
    neutral = neutral_rudder()
    rudder, u, v = neutral.rudder_deg, neutral.u_m_s, neutral.v_m_s
    assert -1.0 < rudder < -0.7
    run = straight_run(rudder_deg=rudder, start=(u, v, 0.0))
    assert abs(run.metrics["r_deg_s"]) < 1e-6


def test_crash_stop_ends_at_rest_with_a_track_reach():
    from maneuverlib.maneuvers import crash_stop_test
    m = crash_stop_test().metrics
    assert m["time_to_stop_s"] > 100
    assert m["track_reach_m"] >= m["head_reach_m"] > 0
