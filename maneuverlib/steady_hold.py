"""The steadiness rule of the course-stability trials (docs/model.md §11), in the ship's own time:
how long a rudder is held until the yaw rate is steady, and the sampled rule of notebook 08's
exercise (:func:`is_steady`).
"""
import math

import numpy as np
from numpy.typing import ArrayLike

from . import validate
from .abs_model import Model
from .environment import EnvironmentModel
from .rudder import SteeringGear
from .ship import Ship
from .simulate import Phase, Trajectory, run_phase
from .units import m_s_to_knots

# The steadiness criterion of every course-stability trial, in the ship's own time (docs/model.md §3: in
# t' = t V / L and r' = r L / V the motion is the same at every speed, so a rule in seconds and
# deg/s would be 30 times too short and too loose at 0.5 kn): the yaw rate is steady when it stays
# within STEADY_TOL_PRIME (in r') over the whole of the last STEADY_WINDOW_LV ship lengths, checked
# on the dense output. At 15 kn (L/V = 45.3 s) that is 0.0002 deg/s over 300 s. The slowest mode of
# the VLCC's steady turns is a surge-yaw oscillation decaying in 3-14 L/V; the whole window must
# stay in the band, so a turning point of that oscillation does not pass for steadiness.
STEADY_WINDOW_LV = 6.6
STEADY_TOL_PRIME = 1.6e-4
MAX_HOLD_LV = 450.0  # a step that is not steady after this long is recorded as not steady
WINDOW_RANGE_LV = (0.2, 50.0)  # explicit window_s values, in L/V
BAND_SAMPLES = 25  # points of the dense output that the band is checked at, per window


def is_steady(t_s: ArrayLike, r_deg_s: ArrayLike, window_s: float = 300.0, tol_deg_s: float = 0.0002) -> bool:
    """Return True if a sampled yaw rate is steady: |r(t_end) - r(t_end - window_s)| < tol_deg_s.

    The value window_s before the last sample is interpolated linearly between samples; a record
    shorter than window_s is never steady. This is the rule of notebook 08's exercise, in seconds
    and deg/s (the defaults are the trials' criterion at 15 kn); the trials themselves apply the
    stricter band rule of :func:`steadiness` in the ship's own time.

    Parameters
    ----------
    t_s : array_like of float
        Sample times in s, increasing.
    r_deg_s : array_like of float
        Yaw rate at those times in deg/s.
    window_s : float, optional
        The window in s (> 0); default 300.
    tol_deg_s : float, optional
        The tolerance in deg/s (> 0); default 0.0002.

    Returns
    -------
    bool
        Whether the yaw rate changed by less than ``tol_deg_s`` over the last ``window_s``.

    Examples
    --------
    >>> from maneuverlib import is_steady
    >>> is_steady([0.0, 300.0, 600.0], [0.1, 0.1, 0.1])
    True
    """
    t = np.asarray(t_s, dtype=float)
    r = np.asarray(r_deg_s, dtype=float)
    if t[-1] - t[0] < window_s:
        return False
    then = np.interp(t[-1] - window_s, t, r)
    return bool(abs(r[-1] - then) < tol_deg_s)


def steadiness(ship: Ship, u_c: float, window_s: float | None = None, tol_deg_s: float | None = None,
               max_hold_s: float | None = None, tol_prime: float = STEADY_TOL_PRIME) -> tuple[float, float, float]:
    """Return (window in s, tolerance in rad/s, time limit in s) of the steadiness rule at u_c (m/s).

    None means the ship-time default: STEADY_WINDOW_LV L/V, tol_prime in r' (STEADY_TOL_PRIME, i.e.
    0.0002 deg/s at 15 kn) and MAX_HOLD_LV L/V. Given values are checked against ranges in L/V.

    Parameters
    ----------
    ship : Ship
        The ship; its length sets L/V.
    u_c : float
        Command speed in m/s (> 0).
    window_s : float or None, optional
        Window in s, 0.2 to 50 L/V; None, the default, is 6.6 L/V.
    tol_deg_s : float or None, optional
        Band of the yaw rate in deg/s, 1e-7 to 0.1; None, the default, is ``tol_prime`` in r'.
    max_hold_s : float or None, optional
        Longest hold in s, one window to 1800 L/V; None, the default, is 450 L/V.
    tol_prime : float, optional
        The default band in r' = r L / V; default 1.6e-4.

    Returns
    -------
    tuple of float
        (window in s, band in rad/s, longest hold in s, at least one window).

    Raises
    ------
    InputError
        For a value outside its range (the message names it, its value and the range).
    """
    l_over_v = ship.L_m / u_c
    low, high = (x * l_over_v for x in WINDOW_RANGE_LV)
    at = f"s ({WINDOW_RANGE_LV[0]:g} to {WINDOW_RANGE_LV[1]:g} L/V at {m_s_to_knots(u_c):.4g} kn)"
    window = STEADY_WINDOW_LV * l_over_v if window_s is None else validate.in_range("window_s", window_s, low,
                                                                                    high, at)
    tol = tol_prime / l_over_v if tol_deg_s is None else math.radians(
        validate.in_range("tol_deg_s", tol_deg_s, 1e-7, 0.1, "deg/s"))
    top = 4 * MAX_HOLD_LV * l_over_v
    limit = MAX_HOLD_LV * l_over_v if max_hold_s is None else validate.in_range(
        "max_hold_s", max_hold_s, window, top, f"s (one window to {4 * MAX_HOLD_LV:g} L/V)")
    return window, tol, max(limit, window)


def hold_until_steady(model: Model | EnvironmentModel, trajectory: Trajectory, t: float, state: np.ndarray, u_c: float,
                      command: float, gear: SteeringGear, window: float, tol: float, max_hold: float, rtol: float,
                      atol: float) -> tuple[float, np.ndarray, float, bool]:
    """Hold a rudder command until the yaw rate is steady; return (t, state, time held, steady).

    Steady: over one whole window after the rudder has reached its command, the yaw rate stayed
    within a band ``tol`` (rad/s) wide (max - min of the dense output at BAND_SAMPLES instants).

    Parameters
    ----------
    model : Model or EnvironmentModel
        The prepared model (``trial_base.trial_setup``).
    trajectory : Trajectory
        The run so far; the hold's pieces are appended to it.
    t : float
        Start of the hold in s.
    state : numpy.ndarray
        State at ``t`` (u, v, r, x0, y0, psi, delta; SI and rad).
    u_c : float
        Command speed in m/s.
    command : float
        Rudder command in rad (positive to port).
    gear : SteeringGear
        The steering gear.
    window, tol, max_hold : float
        The rule of :func:`steadiness`: window (s), band (rad/s), longest hold (s).
    rtol, atol : float
        Tolerances of the integrator.

    Returns
    -------
    tuple
        (t in s, state, time held in s, whether the yaw rate became steady).
    """
    start, was_at_command = t, False
    while t - start < max_hold:
        piece = Trajectory()
        t, state, _ = run_phase(model, piece, t, state, Phase(t + window, u_c, command, gear), rtol=rtol, atol=atol)
        trajectory.pieces.extend(piece.pieces)
        at_command = abs(state[6] - command) < 1e-12
        if at_command and was_at_command:
            _, states = piece.states_at(np.linspace(t - window, t, BAND_SAMPLES))
            if np.ptp(states[:, 2]) < tol:
                return t, state, t - start, True
        was_at_command = at_command
    return t, state, t - start, False
