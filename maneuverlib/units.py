"""Unit conversions and the course-wide limits that every module shares (one place each).

Inside the library everything is SI and radians; these constants convert at the boundary.
"""
KNOT_M_S = 1852.0 / 3600.0  # one international knot in m/s

# The steering gear of docs/model.md §6: 35 deg one side to 30 deg the other in 28 s (SOLAS).
DEFAULT_RUDDER_RATE_DEG_S = 2.32
MAX_RUDDER_DEG = 35.0

# Command speeds a trial accepts, in knots (a VLCC's service speed is about 15 kn).
MIN_SPEED_KN = 0.5
MAX_SPEED_KN = 30.0


def knots_to_m_s(speed_kn: float) -> float:
    """Return a speed in knots as m/s.

    Parameters
    ----------
    speed_kn : float or array
        Speed in knots.

    Returns
    -------
    float or array
        Speed in m/s (1 kn = 1852/3600 m/s).
    """
    return speed_kn * KNOT_M_S


def m_s_to_knots(speed_m_s: float) -> float:
    """Return a speed in m/s as knots.

    Parameters
    ----------
    speed_m_s : float or array
        Speed in m/s.

    Returns
    -------
    float or array
        Speed in knots.
    """
    return speed_m_s / KNOT_M_S


def rudder_range_text(limit_deg: float = MAX_RUDDER_DEG) -> str:
    """Return the allowed rudder range as text, e.g. '-35 to 35 deg'."""
    return f"-{limit_deg:g} to {limit_deg:g} deg"

