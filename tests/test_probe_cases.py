"""The cases where an independent probe agreed with the course (issue 24, "Why"), each checked here
against a reference the trial does not compute itself: the steady-turn curve (solved without time
integration) where it reaches, and convergence (a far tighter integrator) for the transients."""
import numpy as np
import pytest

from maneuverlib import circle_test, modified, pullout_test, steady_turn_curve, zigzag_test
from maneuverlib.ship import load_ship

SHIP = load_ship()
TIGHT = {"rtol": 1e-9, "atol": 1e-11}
CONVERGED_DEG = 0.005  # the default integrator's accuracy on an overshoot (measured: 0.0026 deg at most)


@pytest.mark.parametrize("speed_kn, rate_deg_s", [(6.0, 2.32), (25.0, 2.32), (15.0, 1.0)])
def test_circle_metrics_are_converged(speed_kn, rate_deg_s):
    loose = circle_test(SHIP, speed_kn=speed_kn, rate_deg_s=rate_deg_s).metrics
    tight = circle_test(SHIP, speed_kn=speed_kn, rate_deg_s=rate_deg_s, **TIGHT).metrics
    for key in ("advance_m", "tactical_diameter_m", "steady_yaw_rate_deg_s"):
        assert loose[key] == pytest.approx(tight[key], rel=1e-4), key


@pytest.mark.parametrize("kwargs", [dict(speed_kn=12.0, rudder_deg=15, heading_deg=15),
                                    dict(rudder_deg=10, heading_deg=10, first_rudder="starboard")])
def test_zigzag_overshoots_are_converged(kwargs):
    loose = zigzag_test(SHIP, reversals=3, **kwargs).metrics
    tight = zigzag_test(SHIP, reversals=3, **kwargs, **TIGHT).metrics
    np.testing.assert_allclose(loose["overshoots_deg"], tight["overshoots_deg"], atol=CONVERGED_DEG)


@pytest.mark.parametrize("speed_kn", [10.0, 20.0])
def test_steady_turn_curve_at_10_and_20_knots_is_the_15_knot_curve_scaled(speed_kn):
    here, there = steady_turn_curve(SHIP, speed_kn), steady_turn_curve(SHIP, 15.0)
    np.testing.assert_allclose(here.zero_rudder_deg_s, np.array(there.zero_rudder_deg_s) * speed_kn / 15, rtol=1e-6)
    np.testing.assert_allclose([f.rudder_deg for f in here.folds], [f.rudder_deg for f in there.folds], atol=1e-6)


def test_pullout_at_10_knots_ends_on_the_zero_rudder_turns():
    m = pullout_test(SHIP, 10.0).metrics
    port, _, starboard = steady_turn_curve(SHIP, 10.0).zero_rudder_deg_s
    assert m["residual_yaw_rate_port_deg_s"] == pytest.approx(port, rel=1e-3)
    assert m["residual_yaw_rate_starboard_deg_s"] == pytest.approx(starboard, rel=1e-3)


def test_a_modified_ship_is_converged_too():
    ship = modified(SHIP, scale={"Nr": 1.5, "Yv": 0.8})
    loose, tight = circle_test(ship).metrics, circle_test(ship, **TIGHT).metrics
    assert loose["tactical_diameter_m"] == pytest.approx(tight["tactical_diameter_m"], rel=1e-4)
