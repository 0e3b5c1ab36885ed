"""Checks of user input that fail early with a message naming the parameter, its value and the range."""
import math
import numbers

from .units import MAX_SPEED_KN, MIN_SPEED_KN


def finite(name, value):
    """Return value as a float, or raise ValueError if it is not a finite number."""
    # A string such as "15" is refused, not converted: a number typed as text is a caller's mistake.
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return float(value)


def positive(name, value):
    """Return value as a float, or raise ValueError unless it is finite and > 0."""
    number = finite(name, value)
    if number <= 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return number


def in_range(name, value, low, high, unit=""):
    """Return value as a float, or raise ValueError unless low <= value <= high."""
    number = finite(name, value)
    if not low <= number <= high:
        suffix = f" {unit}" if unit else ""
        raise ValueError(f"{name} must be between {low:g} and {high:g}{suffix}, got {value!r}")
    return number


def speed_kn(name, value):
    """Return a command speed in knots as a float, or raise ValueError outside the course's range."""
    return in_range(name, value, MIN_SPEED_KN, MAX_SPEED_KN, "kn")
