"""Checks of user input that fail early with a message naming the parameter, its value and the range."""
import math


def finite(name, value):
    """Return value as a float, or raise ValueError if it is not a finite number."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number, got {value!r}") from None
    if isinstance(value, bool) or not math.isfinite(number):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return number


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
