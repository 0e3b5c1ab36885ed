"""Exercises 1-2: the balls against closed forms and docs/model.md §1."""
import math

import numpy as np
import pytest

from maneuverlib import balls


def test_terminal_speed_matches_model_spec():
    result = balls.drop()
    assert result.terminal_speed_m_s == pytest.approx(8.38, abs=0.005)  # docs/model.md §1


def test_fall_time_matches_closed_form():
    result = balls.drop()
    g, vt = 9.81, result.terminal_speed_m_s
    exact = vt / g * math.acosh(math.exp(g * 10.0 / vt**2))
    assert result.fall_time_s == pytest.approx(exact, rel=1e-8)
    assert result.impact_speed_m_s == pytest.approx(vt * math.tanh(g * exact / vt), rel=1e-8)


def test_range_without_drag_matches_closed_form():
    result = balls.throw(drag=False)
    assert result.range_m == pytest.approx(balls.range_without_drag(60 / 3.6, 45, 1.5, 9.81), rel=1e-9)
    assert result.range_m == pytest.approx(29.74, abs=0.005)  # docs/model.md §1
    assert result.apex_m == pytest.approx(1.5 + (60 / 3.6 * math.sin(math.pi / 4))**2 / (2 * 9.81), rel=1e-9)


def test_range_with_drag_matches_guide():
    result = balls.throw(drag=True)
    assert 15.6 < result.range_m < 15.7  # the guide: about 15.7 m
    assert result.range_m == pytest.approx(15.65, abs=0.005)  # docs/model.md §1, 4 digits


def test_range_with_drag_is_converged():
    loose = balls.throw(drag=True).range_m
    assert loose == pytest.approx(15.6506, abs=5e-5)


def test_free_fall_rhs_at_rest_is_gravity():
    out = balls.free_fall_rhs(0, [3.0, 0.0], 0.0027, 1.2, 0.001, 0.5, 9.81)
    assert out.tolist() == [0.0, -9.81]


def test_ball_path_rhs_drag_opposes_velocity():
    out = balls.ball_path_rhs(0, [0, 1, 3.0, -4.0], 0.1, 1.2, 0.01, 1.0, 0.0)
    assert out[2] < 0 and out[3] > 0
    assert out[3] / out[2] == pytest.approx(-4 / 3)


def test_morrison_correlation_matches_stokes_at_low_reynolds():
    assert balls.sphere_drag_coefficient_morrison(0.01) == pytest.approx(24 / 0.01, rel=0.01)
    assert 0.35 < balls.sphere_drag_coefficient_morrison(2e4) < 0.5


def test_reynolds_dependent_drag_shortens_the_drop():
    constant = balls.drop()
    varying = balls.drop(cd_of_reynolds=balls.sphere_drag_coefficient_morrison)
    assert -0.05 < varying.fall_time_s / constant.fall_time_s - 1 < -0.03


@pytest.mark.parametrize("name, value", [("mass_kg", 0.0), ("diameter_m", -0.1),
                                         ("drag_coefficient", float("nan")), ("height_m", float("inf"))])
def test_drop_rejects_bad_input_naming_the_parameter(name, value):
    with pytest.raises(ValueError, match=name):
        balls.drop(**{name: value})


@pytest.mark.parametrize("name, value", [("speed_kmh", 0.0), ("mass_kg", -1.0), ("elevation_deg", 120.0),
                                         ("height_m", -2.0)])
def test_throw_rejects_bad_input_naming_the_parameter(name, value):
    with pytest.raises(ValueError, match=name):
        balls.throw(**{name: value})


def test_drop_series_ends_on_the_ground():
    series = balls.drop().series
    assert series["z_m"].iloc[-1] == pytest.approx(0.0, abs=1e-9)
    assert np.all(np.diff(series.index) > 0)
