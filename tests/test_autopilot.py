"""The heading autopilot (docs/model.md §16): Nomoto pole placement, the clipped PID without
wind-up, course keeping in a beam wind (against the solved steady course), course changes."""
import json
import math

import numpy as np
import pytest

from maneuverlib import autopilot as ap
from maneuverlib.cli import main
from maneuverlib.environment import Environment
from maneuverlib.linear import nomoto
from maneuverlib.ship import default_ship
from maneuverlib.units import knots_to_m_s
from maneuverlib.validate import InputError

BEAM_30 = Environment(wind_kn=30.0, wind_from_deg=90.0)
LIMIT = math.radians(35.0)


@pytest.fixture(scope="module")
def keeping():
    return ap.autopilot_test(environment=BEAM_30)


def test_nomoto_gains_place_a_double_pole_at_the_natural_frequency():
    poles = ap.closed_loop_poles()
    np.testing.assert_allclose(poles.real, [-0.03, -0.03], rtol=1e-6)
    assert np.abs(poles.imag).max() < 1e-6  # zeta = 1: critically damped


def test_the_gains_follow_fossens_formulas_in_the_course_sign():
    ship = default_ship()
    c = nomoto(ship).in_seconds(knots_to_m_s(15.0), ship.L_m)
    g = ap.nomoto_gains(natural_frequency_rad_s=0.05, damping=0.8)
    assert g.kp == pytest.approx(-c.T_s * 0.05**2 / c.K_per_s)
    assert g.kd_s == pytest.approx((1 - 2 * 0.8 * 0.05 * c.T_s) / c.K_per_s)
    assert g.ki_per_s == pytest.approx(0.05 * g.kp / 10)
    assert c.T_s < 0 and g.kp > 0 and g.kd_s > 0  # the unstable ship: positive gains in the course's sign


@pytest.mark.parametrize("kp", [0.5, 2.7, 6.0, 20.0])
def test_without_the_derivative_term_the_unstable_ship_is_unstable_for_any_kp(kp):
    poles = ap.closed_loop_poles(gains=ap.PIDGains(kp=kp, kd_s=0.0, ki_per_s=0.0))
    assert poles.real.max() > 0


def test_pid_step_clips_and_holds_the_integral_while_clipped():
    g = ap.PIDGains(kp=6.0, kd_s=450.0, ki_per_s=0.02)
    command, integral = ap.pid_step(g, math.radians(20.0), 0.0, 1.0, 2.0, LIMIT)
    assert command == LIMIT and integral == 1.0
    command, integral = ap.pid_step(g, math.radians(-20.0), 0.0, 1.0, 2.0, LIMIT)
    assert command == -LIMIT and integral == 1.0


def test_pid_step_integrates_a_small_error_and_follows_the_course_sign():
    g = ap.PIDGains(kp=6.0, kd_s=450.0, ki_per_s=0.02)
    e = math.radians(1.0)
    command, integral = ap.pid_step(g, e, 0.0, 0.0, 2.0, LIMIT)
    assert command == pytest.approx(6.0 * e) and integral == pytest.approx(2.0 * e)
    assert command > 0  # heading to starboard of the target: port rudder (positive) brings it back
    assert ap.pid_step(g, 0.0, 1e-3, 0.0, 2.0, LIMIT)[0] == pytest.approx(0.45)  # damping a starboard swing


def test_pid_step_does_not_integrate_far_from_the_target():
    g = ap.PIDGains(kp=0.1, kd_s=0.0, ki_per_s=0.0)
    assert ap.pid_step(g, math.radians(10.0), 0.0, 0.5, 2.0, LIMIT)[1] == 0.5


def test_autopilot_holds_heading_within_half_a_degree_in_a_30_kn_beam_wind(keeping):
    held, why = ap.holds_heading(keeping)
    assert held, why
    assert keeping.metrics["heading_error_deg"] < 0.5


def test_course_keeping_settles_on_the_solved_steady_course(keeping):
    steady = ap.steady_course(environment=BEAM_30)
    m = keeping.metrics
    assert m["steady_rudder_deg"] == pytest.approx(steady.rudder_deg, abs=0.01)
    assert m["steady_drift_deg"] == pytest.approx(steady.drift_deg, abs=0.01)
    assert m["extra_thrust_pct"] == pytest.approx(steady.extra_thrust_pct, abs=0.05)
    calm = ap.steady_course()
    assert steady.rudder_deg - calm.rudder_deg > 0.5  # the wind from starboard needs port rudder


def test_autopilot_says_why_it_cannot_hold_when_the_rudder_is_at_its_limit():
    # At 4 kn in a 64 kn beam wind no rudder within 35 deg holds a straight course.
    storm = Environment(wind_kn=64.0, wind_from_deg=90.0)
    result = ap.autopilot_test(speed_kn=4.0, environment=storm, duration_s=600.0)
    held, why = ap.holds_heading(result)
    assert not held and "rudder is at its limit" in why, why


@pytest.mark.slow
@pytest.mark.parametrize("change", [20.0, 90.0, -90.0])
def test_course_changes_overshoot_little_and_settle(change):
    m = ap.autopilot_test(heading_deg=change, duration_s=800.0).metrics
    assert m["overshoot_deg"] < 1.0
    assert 100.0 < m["settling_time_s"] < 500.0
    assert m["heading_error_deg"] < 0.1


def test_wind_for_15_deg_of_drift_scales_with_the_speed_and_needs_more_rudder_than_there_is():
    at_15, at_5 = ap.wind_for_drift(speed_kn=15.0), ap.wind_for_drift(speed_kn=5.0)
    assert at_15.drift_deg == pytest.approx(15.0)
    assert at_15.wind_kn / 15.0 == pytest.approx(at_5.wind_kn / 5.0, rel=1e-6)  # forces all grow with speed^2
    assert at_15.wind_kn > 100.0 and at_15.rudder_deg > 35.0


def test_a_controller_without_saturation_is_refused_in_one_line():
    def unclipped(gains, e, r, z, dt, limit):
        return 100.0 * e, z
    with pytest.raises(InputError) as error:
        ap.autopilot_test(heading_deg=90.0, duration_s=60.0, controller=unclipped)
    assert "\n" not in str(error.value) and "rudder command" in str(error.value)


def test_cli_autopilot_json_gives_a_heading_error_under_half_a_degree(capsys):
    assert main(["autopilot", "--wind-kn", "30", "--wind-from-deg", "90", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["heading_error_deg"] < 0.5
    assert {"steady_rudder_deg", "steady_drift_deg", "extra_thrust_pct", "verdict"} <= set(out)
    assert out["overshoot_deg"] is None  # no course change: null, not NaN


@pytest.mark.parametrize("args, words", [
    (["autopilot", "--wind-kn", "200"], ["--wind-kn", "0 and 100 kn", "200"]),
    (["circle", "--speed-kn", "5", "--current-kn", "6"], ["current_kn", "speed_kn = 5", "6"]),
    (["zigzag", "--current-to-deg", "361"], ["--current-to-deg", "360", "361"]),
])
def test_cli_bad_wind_or_current_gets_one_line(args, words, capsys):
    try:
        code = main(args)
    except SystemExit as stop:
        code = stop.code
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and all(w in err for w in words), err
