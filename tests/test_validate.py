"""Input validation (maneuverlib.validate): one error type, a message naming name, value and range."""
import math

import numpy as np
import pytest

from maneuverlib import validate


@pytest.mark.parametrize("value", ["15", None, True, float("nan"), float("inf"), [1.0], object()])
def test_finite_refuses_anything_but_a_finite_number(value):
    with pytest.raises(ValueError, match=r"speed must be a finite number, got"):
        validate.finite("speed", value)


@pytest.mark.parametrize("value", [3, 2.5, np.float64(1.5), np.int32(4)])
def test_finite_accepts_numbers_of_every_kind(value):
    assert validate.finite("x", value) == float(value)


def test_in_range_names_the_range_and_unit():
    with pytest.raises(ValueError, match=r"^speed_kn must be between 0.5 and 30 kn, got 31$"):
        validate.speed_kn("speed_kn", 31)
    assert validate.in_range("a", 1, 1, 2) == 1.0


def test_positive_refuses_zero():
    with pytest.raises(ValueError, match="must be > 0, got 0"):
        validate.positive("mass_kg", 0)
    assert validate.positive("mass_kg", 1e-9) == pytest.approx(1e-9)
    assert not math.isnan(validate.positive("x", 2))
