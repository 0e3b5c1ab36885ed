"""The heading autopilot's controller (docs/model.md §16): a PID on the heading, and its tuning.

The controller, in the course's rudder sign (positive rudder turns to port), with the heading
error e = psi - psi_d wrapped to (-180, 180] deg:

    delta_c = Kp e + Kd r + Ki integral(e dt),   clipped to the gear's limit (35 deg)

and the integral is held while the command is clipped or the error is larger than
INTEGRATION_BAND_DEG: conditional integration (K. J. Astrom and T. Hagglund, Advanced PID Control,
ISA 2006, ch. 3.5), the anti-windup that keeps a course change from winding the integral up.

Tuning: pole placement on the first-order Nomoto model T r' + r = K delta that notebook 03
identifies (T. I. Fossen, Handbook of Marine Craft Hydrodynamics and Motion Control, 2nd ed.,
Wiley 2021, ch. 15, motion control systems: PID pole placement for the Nomoto model). The closed loop
T psi'' + (1 - K Kd) psi' - K Kp (psi - psi_d) = 0 gets the natural frequency w_n and damping zeta:

    Kp = -T w_n^2 / K,   Kd = (1 - 2 zeta w_n T) / K,   Ki = w_n Kp / 10.

For the course-unstable VLCC T < 0: without Kd the damping term 1/T is negative whatever Kp is.
The trial that flies it is :func:`maneuverlib.autopilot.autopilot_test`.
"""
import math
from dataclasses import dataclass

import numpy as np

from . import validate
from .docstrings import shared_doc
from .linear import nomoto
from .ship import Ship, ship_or_default
from .units import knots_to_m_s

# Fossen recommends 0.8 <= zeta <= 1; w_n sets how fast the heading answers. At 0.03 rad/s the
# VLCC at 15 kn gets Kp = 6 (6 deg of rudder per deg of error): course changes of 20 and 90 deg
# settle in about 300 s with overshoots under 0.5 deg, and the gear's rate keeps up.
DEFAULT_NATURAL_FREQUENCY_RAD_S = 0.03
DEFAULT_DAMPING = 1.0
# The integral acts only within this heading error: a 3 deg band left course changes with
# overshoots of 0.1-0.35 deg; integrating all along a 20 deg change overshot by 2.4 deg.
INTEGRATION_BAND_DEG = 3.0
INTEGRATION_BAND_RAD = math.radians(INTEGRATION_BAND_DEG)
TARGET_HEADING_RANGE_DEG = (-180.0, 180.0)
FREQUENCY_RANGE_RAD_S = (1e-3, 0.5)
DAMPING_RANGE = (0.1, 3.0)


@dataclass(frozen=True)
class PIDGains:
    """Gains of the heading PID in the course's sign: rudder (rad) per heading error (rad), per
    yaw rate (rad/s) and per integral of the error (rad s)."""

    kp: float
    kd_s: float
    ki_per_s: float


@shared_doc
def nomoto_gains(ship: Ship | None = None, speed_kn: float = 15.0,
                 natural_frequency_rad_s: float = DEFAULT_NATURAL_FREQUENCY_RAD_S,
                 damping: float = DEFAULT_DAMPING) -> PIDGains:
    """Return the PIDGains placing the closed loop of the first-order Nomoto model at w_n, zeta.

    Parameters
    ----------
    {{ship}}
    {{speed_kn}}
    natural_frequency_rad_s : float, optional
        The closed loop's natural frequency w_n in rad/s, 0.001 to 0.5; default 0.03.
    damping : float, optional
        Its relative damping zeta, 0.1 to 3; default 1.

    Returns
    -------
    PIDGains
        Kp = -T w_n^2 / K, Kd = (1 - 2 zeta w_n T) / K and Ki = w_n Kp / 10.

    Raises
    ------
    InputError
        For an argument outside its range (the message names it, its value and the range).

    Examples
    --------
    >>> round(nomoto_gains().kp, 2)
    6.06
    """
    ship = ship_or_default(ship)
    speed = knots_to_m_s(validate.speed_kn("speed_kn", speed_kn))
    wn = validate.in_range("natural_frequency_rad_s", natural_frequency_rad_s, *FREQUENCY_RANGE_RAD_S, "rad/s")
    zeta = validate.in_range("damping", damping, *DAMPING_RANGE)
    constants = nomoto(ship).in_seconds(speed, ship.L_m)
    K, T = constants.K_per_s, constants.T_s
    kp = -T * wn**2 / K
    return PIDGains(kp=kp, kd_s=(1.0 - 2.0 * zeta * wn * T) / K, ki_per_s=wn * kp / 10.0)


@shared_doc
def closed_loop_poles(ship: Ship | None = None, speed_kn: float = 15.0, gains: PIDGains | None = None,
                      order: int = 1) -> np.ndarray:
    """Return the roots (1/s) of the PD loop on Nomoto's model of the given order (1 or 2).

    First order: T s^2 + (1 - K Kd) s - K Kp = 0. Second order, r/delta = K (1 + T3 s) /
    ((1 + T1 s)(1 + T2 s)): T1 T2 s^3 + (T1 + T2 - K Kd T3) s^2 + (1 - K Kp T3 - K Kd) s - K Kp = 0.

    Parameters
    ----------
    {{ship}}
    {{speed_kn}}
    gains : PIDGains or None, optional
        The gains (their Ki is left out); None, the default, is :func:`nomoto_gains`.
    order : int, optional
        The order of Nomoto's model, 1 or 2; default 1.

    Returns
    -------
    numpy.ndarray
        The roots in 1/s (complex): 2 of them for order 1, 3 for order 2.

    Raises
    ------
    InputError
        For an argument outside its range, or gains that are not a PIDGains of finite numbers.
    """
    ship = ship_or_default(ship)
    gains = nomoto_gains(ship, speed_kn) if gains is None else check_gains(gains)
    order = validate.integer("order", order, 1, 2)
    c = nomoto(ship).in_seconds(knots_to_m_s(validate.speed_kn("speed_kn", speed_kn)), ship.L_m)
    K, kp, kd = c.K_per_s, gains.kp, gains.kd_s
    if order == 1:
        return np.roots([c.T_s, 1.0 - K * kd, -K * kp])
    return np.roots([c.T1_s * c.T2_s, c.T1_s + c.T2_s - K * kd * c.T3_s, 1.0 - K * kp * c.T3_s - K * kd, -K * kp])


def pid_step(gains: PIDGains, error_rad: float, yaw_rate_rad_s: float, integral_rad_s: float, dt_s: float,
             limit_rad: float) -> tuple[float, float]:
    """Return (command in rad, next integral in rad s): one step of the clipped PID, no wind-up.

    The integral grows by error * dt only while the command is inside the limit and the error within
    INTEGRATION_BAND_DEG (conditional integration).

    Parameters
    ----------
    gains : PIDGains
        Kp (rad/rad), Kd (s) and Ki (1/s), in the course's sign.
    error_rad : float
        Heading error psi - psi_d in rad, wrapped to [-pi, pi).
    yaw_rate_rad_s : float
        Yaw rate r in rad/s.
    integral_rad_s : float
        The integral of the error so far, in rad s.
    dt_s : float
        The controller's step in s.
    limit_rad : float
        The rudder limit in rad (> 0).

    Returns
    -------
    tuple of float
        (rudder command in rad, within +-limit_rad; the next integral in rad s).

    Examples
    --------
    >>> pid_step(PIDGains(kp=6.0, kd_s=450.0, ki_per_s=0.02), 0.01, 0.0, 0.0, 2.0, 0.61)
    (0.06, 0.02)
    """
    command = gains.kp * error_rad + gains.kd_s * yaw_rate_rad_s + gains.ki_per_s * integral_rad_s
    if abs(command) >= limit_rad:
        return math.copysign(limit_rad, command), integral_rad_s
    if abs(error_rad) > INTEGRATION_BAND_RAD:
        return command, integral_rad_s
    return command, integral_rad_s + error_rad * dt_s


def wrap_rad(angle: float) -> float:
    """Return angle (rad) wrapped to [-pi, pi).

    Parameters
    ----------
    angle : float
        An angle in rad.

    Returns
    -------
    float
        The same direction, in [-pi, pi).
    """
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def check_gains(gains: PIDGains) -> PIDGains:
    """Return gains, or raise InputError unless it is a PIDGains of finite numbers (each within +-1e6)."""
    if not isinstance(gains, PIDGains):
        raise validate.InputError(f"gains must be a PIDGains(kp, kd_s, ki_per_s) or None, got {validate.shown(gains)}")
    for name in ("kp", "kd_s", "ki_per_s"):
        validate.in_range(f"gains.{name}", getattr(gains, name), -1e6, 1e6)
    return gains
