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


def test_every_check_raises_the_one_input_error_type():
    assert issubclass(validate.InputError, ValueError)
    with pytest.raises(validate.InputError):
        validate.in_range("x", "1", 0, 2)


@pytest.mark.parametrize("value", [2.7, "3", True, float("nan"), 0, 21])
def test_integer_refuses_fractions_text_and_out_of_range(value):
    with pytest.raises(validate.InputError, match=r"^reversals must be a whole number from 1 to 20, got "):
        validate.integer("reversals", value, 1, 20)


def test_integer_accepts_whole_floats_and_numpy_ints():
    assert validate.integer("n", 3.0, 1, 20) == 3 and validate.integer("n", np.int64(4), 1, 20) == 4


def test_vector_names_the_shape_and_the_bad_item():
    with pytest.raises(validate.InputError, match=r"^start must hold 3 numbers \(u, v, r\), got 2"):
        validate.vector("start", (1, 2), 3, ("u", "v", "r"))
    with pytest.raises(validate.InputError, match=r"^start v must be a finite number, got 'x'$"):
        validate.vector("start", (1, "x", 2), 3, ("u", "v", "r"))
    assert validate.vector("b", np.array([1, 2]), None) == (1.0, 2.0)


def test_sample_interval_lower_bound_follows_the_run_length():
    assert validate.sample_s("sample_s", 0.01, 100.0) == 0.01
    with pytest.raises(validate.InputError, match=r"between 0\.1 and 600 s \(for this run of 100000 s\)"):
        validate.sample_s("sample_s", 0.05, 1e5)
