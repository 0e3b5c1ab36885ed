"""The steering gear (maneuverlib.rudder): rates, limits and errors."""
import math

import pytest

from maneuverlib.rudder import SteeringGear


def test_default_gear_is_the_solas_rate():
    # 35 deg to one side to 30 deg to the other in 28 s: 65/28 = 2.32 deg/s.
    assert SteeringGear().rate_deg_s == pytest.approx(65 / 28, abs=0.005)
    assert SteeringGear().rate_rad_s == pytest.approx(math.radians(2.32))


def test_instantaneous_gear_has_an_infinite_rate():
    assert math.isinf(SteeringGear(rate_deg_s=None).rate_rad_s)


def test_command_is_converted_to_radians_with_its_sign():
    assert SteeringGear().command_rad(-35) == pytest.approx(-math.radians(35))


def test_rudder_limit_is_named_in_the_error():
    with pytest.raises(ValueError, match="rudder_deg must be between -35 and 35 deg, got 36"):
        SteeringGear().command_rad(36)


@pytest.mark.parametrize("rate", [0, -1, float("nan"), "2"])
def test_bad_rates_are_refused_naming_the_parameter(rate):
    with pytest.raises(ValueError, match="rate_deg_s"):
        SteeringGear(rate_deg_s=rate)
