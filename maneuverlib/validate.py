"""Checks of user input that fail early with a message naming the parameter, its value and the range.

Every check raises :class:`InputError` (a ValueError), so a caller catches one type. The ranges of
the trial options live here, once, and the library and the command line both use them.
"""
import math
import numbers
from collections.abc import Callable, Sequence
from typing import Any, cast

from .units import MAX_SPEED_KN, MIN_SPEED_KN

# Ranges of the trial options (the command line checks the same ones).
DURATION_RANGE_S = (1.0, 36000.0)  # up to ten hours of simulated time
EXECUTE_RANGE_S = (0.0, 3600.0)
HEADING_RANGE_DEG = (1.0, 90.0)  # check heading of a zig-zag, heading change of the initial turning
RATE_RANGE_DEG_S = (1e-3, 1e3)  # steering-gear rate
SAMPLE_RANGE_S = (0.01, 600.0)
MAX_ROWS = 1_000_000  # a sampled series longer than this is refused (about 70 MB of floats)
RTOL_RANGE = (1e-10, 1e-2)  # below 1e-10 RK45 works at round-off; above 1e-2 metrics are meaningless
ATOL_RANGE = (1e-14, 1e-2)
REVERSALS_RANGE = (1, 20)


class InputError(ValueError):
    """Bad input: the message names the parameter (or file), the value and the allowed range."""


def shown(value: Any) -> str:
    """Return value as shown in a message: repr, cut to one short line."""
    text = repr(value)
    text = text.replace("\n", " ")
    return text if len(text) <= 60 else text[:57] + "..."


def finite(name: str, value: Any) -> float:
    """Return value as a float, or raise InputError if it is not a finite number."""
    # A string such as "15" is refused, not converted: a number typed as text is a caller's mistake.
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise InputError(f"{name} must be a finite number, got {shown(value)}")
    return float(value)


def positive(name: str, value: Any) -> float:
    """Return value as a float, or raise InputError unless it is finite and > 0."""
    number = finite(name, value)
    if number <= 0:
        raise InputError(f"{name} must be > 0, got {shown(value)}")
    return number


def in_range(name: str, value: Any, low: float, high: float, unit: str = "") -> float:
    """Return value as a float, or raise InputError unless low <= value <= high."""
    suffix = f" {unit}" if unit else ""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise InputError(f"{name} must be a finite number between {low:g} and {high:g}{suffix}, "
                         f"got {shown(value)}")
    number = float(value)
    if not low <= number <= high:
        raise InputError(f"{name} must be between {low:g} and {high:g}{suffix}, got {shown(value)}")
    return number


def integer(name: str, value: Any, low: int, high: int) -> int:
    """Return value as an int, or raise InputError unless it is a whole number in [low, high]."""
    # 2.7 is refused rather than truncated; 3.0 (a float with a whole value) is accepted.
    real = cast(float, value)  # used only once value is known to be a numbers.Real
    if isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(real) \
            and float(real) == int(real) and low <= real <= high:
        return int(real)
    raise InputError(f"{name} must be a whole number from {low} to {high}, got {shown(value)}")


def speed_kn(name: str, value: Any) -> float:
    """Return a command speed in knots as a float, or raise InputError outside the course's range."""
    return in_range(name, value, MIN_SPEED_KN, MAX_SPEED_KN, "kn")


def optional(check: Callable[..., Any], name: str, value: Any, *args: Any) -> Any:
    """Return None when value is None, else check(name, value, *args)."""
    return None if value is None else check(name, value, *args)


def sample_s(name: str, value: Any, span_s: float) -> float:
    """Return a sampling interval in s, or raise InputError outside SAMPLE_RANGE_S or when the
    series over span_s seconds would exceed MAX_ROWS rows."""
    low, high = SAMPLE_RANGE_S
    low = max(low, span_s / MAX_ROWS)
    unit = f"s (for this run of {span_s:.0f} s)" if low > SAMPLE_RANGE_S[0] else "s"
    return in_range(name, value, low, high, unit)


def tolerances(rtol: Any, atol: Any) -> tuple[float, float]:
    """Return (rtol, atol) of the integrator as floats, each checked against its range."""
    return (in_range("rtol", rtol, *RTOL_RANGE), in_range("atol", atol, *ATOL_RANGE))


def vector(name: str, value: Any, length: int | None, names: Sequence[str] | None = None,
           max_length: int = 10_000) -> tuple[float, ...]:
    """Return value as a tuple of finite floats, or raise InputError naming the shape.

    ``length`` is the number of items required, or None for any number from 1 to max_length.
    """
    labels = f" ({', '.join(names)})" if names else ""
    count = f"{length} numbers" if length is not None else f"1 to {max_length} numbers"
    items = None
    if not isinstance(value, (str, bytes, dict)) and (isinstance(value, Sequence) or hasattr(value, "__array__")):
        try:
            items = list(value)
        except TypeError:  # a 0-d array
            items = None
    if items is None:
        raise InputError(f"{name} must be a sequence of {count}{labels}, got {shown(value)}")
    if (len(items) != length) if length is not None else not 1 <= len(items) <= max_length:
        raise InputError(f"{name} must hold {count}{labels}, got {len(items)}: {shown(value)}")
    label = names or [f"[{i}]" for i in range(len(items))]
    return tuple(finite(f"{name} {label[i]}" if names else f"{name}{label[i]}", x) for i, x in enumerate(items))


def boolean(name: str, value: Any) -> bool:
    """Return value if it is True or False, else raise InputError."""
    if isinstance(value, bool):
        return value
    raise InputError(f"{name} must be True or False, got {shown(value)}")


def text(name: str, value: Any) -> str:
    """Return value if it is a non-empty string, else raise InputError."""
    if isinstance(value, str) and value.strip():
        return value
    raise InputError(f"{name} must be a non-empty string, got {shown(value)}")
