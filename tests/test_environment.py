"""Current and wind (docs/model.md §15): the invariances a uniform current and a mirror must keep,
zero wind and current as today's model bit for bit, Isherwood's loads and their signs, bad input."""
import math
import re
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from maneuverlib import circle_test, straight_run, wind, zigzag_test
from maneuverlib.abs_model import prepare
from maneuverlib.environment import Environment, prepare_in
from maneuverlib.ship import default_ship, default_ship_path, load_ship, modified
from maneuverlib.units import KNOT_M_S
from maneuverlib.validate import InputError

CURRENT = Environment(current_kn=3.0, current_to_deg=60.0)
TIGHT = dict(rtol=1e-9, atol=1e-11)  # both runs converged: what remains is the current's effect


@pytest.fixture(scope="module")
def circles():
    return circle_test(duration_s=1200.0, **TIGHT), circle_test(duration_s=1200.0, environment=CURRENT, **TIGHT)


@pytest.mark.parametrize("calm", [Environment(), Environment(current_to_deg=123.0, wind_from_deg=45.0)])
def test_zero_wind_and_current_give_todays_results_bit_for_bit(calm):
    today, now = circle_test(), circle_test(environment=calm)
    assert now.metrics == today.metrics  # exact float equality, every metric
    pd.testing.assert_frame_equal(now.series, today.series, check_exact=True)
    assert zigzag_test(environment=calm).metrics == zigzag_test().metrics


def test_uniform_current_leaves_the_turn_relative_to_the_water_unchanged(circles):
    calm, drifting = (c.metrics for c in circles)
    for key in ("time_to_90_s", "time_to_180_s", "steady_yaw_rate_deg_s", "steady_speed_ratio",
                "steady_drift_deg", "steady_turning_diameter_m", "advance_m", "transfer_m", "tactical_diameter_m"):
        assert drifting[key] == pytest.approx(calm[key], rel=1e-6, abs=1e-9), key


def test_uniform_current_leaves_heading_and_yaw_rate_histories_unchanged(circles):
    calm, drifting = (c.series for c in circles)
    np.testing.assert_allclose(drifting["heading_deg"], calm["heading_deg"], atol=1e-5)
    np.testing.assert_allclose(drifting["r_deg_s"], calm["r_deg_s"], atol=1e-8)


def test_uniform_current_shifts_the_ground_track_by_its_drift(circles):
    calm, drifting = (c.series for c in circles)
    t = calm.index.to_numpy()
    speed = 3.0 * KNOT_M_S
    north, east = speed * math.cos(math.radians(60)), speed * math.sin(math.radians(60))
    np.testing.assert_allclose(drifting["x0_m"] - calm["x0_m"], north * t, atol=1e-3)
    np.testing.assert_allclose(drifting["y0_m"] - calm["y0_m"], east * t, atol=1e-3)
    assert (drifting["y0_m"] - calm["y0_m"]).iloc[-1] > 1000  # the drift is large, not a rounding


def test_zigzag_overshoots_are_unchanged_by_a_current():
    calm = zigzag_test(**TIGHT).metrics
    drifting = zigzag_test(environment=Environment(current_kn=2.0, current_to_deg=270.0), **TIGHT).metrics
    np.testing.assert_allclose(drifting["overshoots_deg"], calm["overshoots_deg"], atol=1e-5)
    np.testing.assert_allclose(drifting["reversal_times_s"], calm["reversal_times_s"], atol=1e-4)


def _mirrored_pair(ship, from_port, from_starboard):
    winds = [Environment(wind_kn=40.0, wind_from_deg=frm) for frm in (from_starboard, from_port)]
    runs = [straight_run(ship, rudder_deg=0.0, duration_s=400.0, environment=w) for w in winds]
    return (r.series for r in runs)


def test_port_and_starboard_winds_mirror_each_other_without_the_single_screw_term():
    symmetric = modified(None, scale={"single_screw": 0.0})
    starboard, port = _mirrored_pair(symmetric, 270.0, 90.0)
    assert abs(starboard["heading_deg"]).max() > 1.0  # the wind turns the ship: the test has teeth
    np.testing.assert_allclose(port["heading_deg"], -starboard["heading_deg"], atol=1e-6)
    np.testing.assert_allclose(port["y0_m"], -starboard["y0_m"], atol=1e-4)
    np.testing.assert_allclose(port["x0_m"], starboard["x0_m"], atol=1e-4)
    np.testing.assert_allclose(port["rudder_deg"], -starboard["rudder_deg"], atol=0)


def test_the_single_screw_term_breaks_the_mirror():
    starboard, port = _mirrored_pair(None, 270.0, 90.0)
    assert abs(port["heading_deg"] + starboard["heading_deg"]).max() > 0.1


def test_wind_loads_mirror_and_point_to_leeward():
    loads = wind.wind_loads(default_ship())
    x_s, y_s, n_s = loads.body_loads(-10.0, -20.0)  # air coming from the starboard bow
    x_p, y_p, n_p = loads.body_loads(-10.0, 20.0)
    assert (x_p, y_p, n_p) == (x_s, -y_s, -n_s)
    assert y_s < 0  # pushed to port, away from the wind
    head = loads.body_loads(-10.0, 0.0)
    assert head[0] < 0 and head[1] == 0 and head[2] == 0  # a head wind only holds the ship back


def test_isherwood_coefficients_at_a_table_angle_follow_the_regression():
    s = default_ship()
    w = s.windage
    cx, cy, cn = wind.coefficient_table(w, s.L_m, s.B_m)
    # gamma = 90 deg by hand: C_Y = B0 + B2 2A_T/B^2 + B5 C/L, C_N = C0 + C5 C/L (Isherwood 1972)
    at, cl = 2 * w.frontal_area_m2 / s.B_m**2, w.centroid_from_bow_m / s.L_m
    assert cy[9] == pytest.approx(0.889 + 0.138 * at - 0.66 * cl)
    assert cn[9] == pytest.approx(0.2627 - 0.508 * w.centroid_from_bow_m / s.L_m)
    assert cn[9] < 0  # the superstructure aft: a beam wind turns the bow into the wind


def test_beam_wind_load_equals_the_formula():
    s = default_ship()
    loads = wind.wind_loads(s)
    _, cy, _ = wind.coefficient_table(s.windage, s.L_m, s.B_m)
    x, y, n = loads.body_loads(0.0, -20.0)  # 20 m/s of relative wind exactly from starboard
    assert y == pytest.approx(-cy[9] * 0.5 * s.windage.rho_air_kg_m3 * 20.0**2 * s.windage.lateral_area_m2)


def test_the_wind_model_of_zero_wind_is_the_calm_model():
    model = prepare(default_ship())
    assert prepare_in(model, None) is model
    assert prepare_in(model, Environment(current_kn=1.0)).loads is None


def test_the_still_air_load_is_not_counted_twice():
    model = prepare_in(prepare(default_ship()), Environment(wind_kn=1e-9, wind_from_deg=90.0))
    state = np.array([7.7, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert max(abs(f) for f in model.wind_body_loads(state)) < 1e-3  # N: a vanishing wind, a vanishing load


@pytest.mark.parametrize("kwargs, words", [
    (dict(wind_kn=200.0), ["wind_kn", "0 and 100 kn", "200"]),
    (dict(current_kn=-1.0), ["current_kn", "-1"]),
    (dict(wind_from_deg=400.0), ["wind_from_deg", "400", "360"]),
])
def test_bad_environment_gets_one_line_naming_parameter_value_and_range(kwargs, words):
    with pytest.raises(InputError) as error:
        Environment(**kwargs)
    message = str(error.value)
    assert "\n" not in message and all(w in message for w in words), message


def test_a_current_faster_than_the_ship_is_refused_in_one_line():
    with pytest.raises(InputError) as error:
        circle_test(speed_kn=5.0, environment=Environment(current_kn=6.0))
    message = str(error.value)
    assert "\n" not in message and "current_kn" in message and "6" in message and "speed_kn = 5" in message


def test_windage_is_read_with_units_and_unknown_keys_are_refused(tmp_path):
    w = default_ship().windage
    assert w.lateral_area_m2 == 4300.0 and w.superstructure_area_m2 < w.lateral_area_m2
    default_ship_text = _vlcc_path().read_text()
    extra = 'draught = { value = 20.0, unit = "m", source = "estimate" }\n'
    text = default_ship_text.replace("rho_air = {", extra + "rho_air = {")
    path = tmp_path / "ship.toml"
    path.write_text(text)
    with pytest.raises(InputError, match="unknown key.*draught"):
        load_ship(path)
    area = 'A_L = { value = 4300.0, unit = "m^2"'
    path.write_text(default_ship_text.replace(area, area.replace("m^2", "m"), 1))
    with pytest.raises(InputError, match="A_L.*area"):
        load_ship(path)
    assert "windage" in tomllib.loads(default_ship_text)


def test_a_ship_without_windage_runs_in_a_current_but_says_it_needs_windage_for_wind(tmp_path):
    doc = _vlcc_path().read_text()
    path = tmp_path / "bare.toml"
    path.write_text(doc[:doc.index("[windage]")])
    bare = load_ship(path)
    assert bare.windage is None
    straight_run(bare, duration_s=10.0, environment=Environment(current_kn=1.0))
    with pytest.raises(InputError, match="no windage"):
        straight_run(bare, duration_s=10.0, environment=Environment(wind_kn=10.0))


def _vlcc_path():
    return Path(default_ship_path())


def test_the_isherwood_table_in_the_docs_is_the_one_the_code_uses():
    text = (Path(__file__).resolve().parent.parent / "docs" / "model.md").read_text()
    section = text[text.index("## 15. Current and wind"):]
    rows = [line for line in section.splitlines() if re.fullmatch(r"\| \d+° \|.*", line)]
    found = [tuple(float(x) for x in line.strip("| ").split(" | ")[1:]) for line in rows]
    assert found == list(wind.ISHERWOOD_A) + list(wind.ISHERWOOD_B) + list(wind.ISHERWOOD_C)
