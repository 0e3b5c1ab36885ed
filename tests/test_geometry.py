"""Trial geometry (maneuverlib.geometry) on hand-made points."""
import math

import pytest

from maneuverlib.geometry import along_across, overshoot_angles, turning_geometry


def test_along_across_rotates_into_the_heading():
    # Heading east (90 deg): a point 100 m east is 100 m along; 50 m south is 50 m to starboard.
    along, across = along_across(0.0, 0.0, math.radians(90), -50.0, 100.0)
    assert along == pytest.approx(100.0) and across == pytest.approx(50.0)


def test_a_port_circle_of_radius_r_has_advance_and_transfer_r():
    # Heading north from the origin, turning to port on a circle of radius 500 m about (0, -500):
    # at 90 deg the ship is at (500, -500), at 180 deg at (0, -1000).
    g = turning_geometry(0.0, 0.0, 0.0, 500.0, -500.0, 0.0, -1000.0, turn=-1)
    assert g == {"advance_m": pytest.approx(500.0), "transfer_m": pytest.approx(500.0),
                 "tactical_diameter_m": pytest.approx(1000.0)}


def test_geometry_is_measured_from_the_execute_point_and_heading():
    psi = math.radians(30)
    c, s = math.cos(psi), math.sin(psi)

    def to_earth(along, across):  # a point given in the approach frame, offset by (100, 200)
        return 100 + along * c - across * s, 200 + along * s + across * c

    g = turning_geometry(100, 200, psi, *to_earth(900, 400), *to_earth(50, 1100), turn=1)
    assert g["advance_m"] == pytest.approx(900) and g["transfer_m"] == pytest.approx(400)
    assert g["tactical_diameter_m"] == pytest.approx(1100)


def test_overshoots_are_how_far_the_heading_goes_past_the_check():
    extremes = [math.radians(-16.65), math.radians(38.9)]
    assert overshoot_angles(extremes, 0.0, math.radians(10)) == [pytest.approx(6.65), pytest.approx(28.9)]
