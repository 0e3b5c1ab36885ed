"""Trial metrics from positions and headings - shared by the simulator and by measured records.

Angles in radians, positions in metres (x0 north, y0 east), as everywhere inside the library.
"""
import math


def turning_geometry(x_e, y_e, psi_e, x_90, y_90, x_180, y_180, turn):
    """Return advance, transfer and tactical diameter (m) from the execute point and heading and the
    positions at 90 and 180 deg of heading change; ``turn`` is -1 for port, +1 for starboard.

    Advance is measured along the approach heading; transfer and tactical diameter across it,
    positive towards the side of the turn.
    """
    along, across = math.cos(psi_e), math.sin(psi_e)
    dx90, dy90 = x_90 - x_e, y_90 - y_e
    dx180, dy180 = x_180 - x_e, y_180 - y_e
    return {
        "advance_m": dx90 * along + dy90 * across,
        "transfer_m": turn * (-dx90 * across + dy90 * along),
        "tactical_diameter_m": turn * (-dx180 * across + dy180 * along),
    }


def overshoot_angles(extreme_headings, psi0, check):
    """Return the overshoot angles (deg) of a zig-zag from the heading extremes (rad) after each
    reversal, the initial heading psi0 (rad) and the check angle (rad)."""
    return [math.degrees(abs(psi - psi0) - check) for psi in extreme_headings]
