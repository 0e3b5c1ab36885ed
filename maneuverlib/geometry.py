"""Trial geometry from positions and headings - shared by the simulator and by measured records.

Angles in radians, positions in metres (x0 north, y0 east), as everywhere inside the library.
"""
import math
from collections.abc import Iterable


def along_across(x_e: float, y_e: float, psi_e: float, x: float, y: float) -> tuple[float, float]:
    """Return (along, across) in m: the offset of point (x, y) from the execute point (x_e, y_e),
    along the heading psi_e and across it (positive to starboard of that heading)."""
    dx, dy = x - x_e, y - y_e
    c, s = math.cos(psi_e), math.sin(psi_e)
    return dx * c + dy * s, -dx * s + dy * c


def turning_geometry(x_e: float, y_e: float, psi_e: float, x_90: float, y_90: float, x_180: float, y_180: float,
                     turn: float) -> dict[str, float]:
    """Return advance, transfer and tactical diameter (m) from the execute point and heading and the
    positions at 90 and 180 deg of heading change; ``turn`` is -1 for port, +1 for starboard.

    Advance is measured along the approach heading; transfer and tactical diameter across it,
    positive towards the side of the turn.
    """
    advance, across_90 = along_across(x_e, y_e, psi_e, x_90, y_90)
    _, across_180 = along_across(x_e, y_e, psi_e, x_180, y_180)
    return {
        "advance_m": advance,
        "transfer_m": turn * across_90,
        "tactical_diameter_m": turn * across_180,
    }


def overshoot_angles(extreme_headings: Iterable[float], psi0: float, check: float) -> list[float]:
    """Return the overshoot angles (deg) of a zig-zag from the heading extremes (rad) after each
    reversal, the initial heading psi0 (rad) and the check angle (rad)."""
    return [math.degrees(abs(psi - psi0) - check) for psi in extreme_headings]
