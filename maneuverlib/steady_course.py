"""A straight course held in a steady wind and current (docs/model.md §16), solved without time
integration: the rudder and the thrust that keep r = 0, and the wind that makes a given drift.
"""
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import fsolve

from . import validate
from .abs_model import Model, ModelValidityError, hull_forces, prepare
from .docstrings import shared_doc
from .environment import Environment, EnvironmentModel
from .heading_pid import TARGET_HEADING_RANGE_DEG
from .ship import Ship, ship_or_default
from .sideslip import reference_resistance
from .trial_base import trial_setup
from .units import KNOT_M_S, knots_to_m_s
from .wind import wind_loads


def extra_thrust_n(model: Model | EnvironmentModel, state: np.ndarray | Sequence[float],
                   u_c: float) -> tuple[float, float]:
    """Return (extra thrust, wind's share) in N at a state: the surge force that the drift, the rudder
    and the wind take from the ship, against a straight run at the same u and propeller setting.

    Parameters
    ----------
    model : Model or EnvironmentModel
        The prepared model (in its environment).
    state : sequence of float
        (u, v, r, x0, y0, psi, delta): m/s, rad/s, m and rad.
    u_c : float
        Command speed in m/s.

    Returns
    -------
    tuple of float
        (extra thrust in N, the wind's surge load in N that is part of it).
    """
    ship = model.ship
    u, v, r, delta = (float(x) for x in (state[0], state[1], state[2], state[6]))
    straight = hull_forces(ship, u, 0.0, 0.0, 0.0, u_c)[0]
    actual = hull_forces(ship, u, v, r, delta, u_c)[0] + ship.mass_kg * v * r
    wind_x = model.wind_body_loads(state)[0] if isinstance(model, EnvironmentModel) and model.loads else 0.0
    return float(straight - actual - wind_x), float(-wind_x)


@dataclass(frozen=True)
class SteadyCourse:
    """A straight course held in a steady wind and current (r = 0): the state and what holds it."""

    u_m_s: float
    v_m_s: float
    rudder_deg: float
    command_speed_kn: float
    wind_kn: float
    extra_thrust_n: float
    resistance_n: float

    @property
    def drift_deg(self) -> float:
        """The drift angle atan2(-v, u) in deg (positive: drifting to port)."""
        return math.degrees(math.atan2(-self.v_m_s, self.u_m_s))

    @property
    def speed_kn(self) -> float:
        """The speed through the water in kn."""
        return math.hypot(self.u_m_s, self.v_m_s) / KNOT_M_S

    @property
    def extra_thrust_pct(self) -> float:
        """The extra thrust in % of the resistance R at u (as notebook 05 measures its penalty)."""
        return 100.0 * self.extra_thrust_n / self.resistance_n


def _accelerations(model, u, v, delta, psi, u_c):
    """Return (u_dot, v_dot, r_dot) of model at r = 0 and heading psi (rad)."""
    return model.rhs(0.0, np.array([u, v, 0.0, 0.0, 0.0, psi, delta]), u_c, 0.0)[:3]


def _solve(residual, guess, what):
    """Return fsolve's solution of residual from guess, or raise InputError naming what failed."""
    try:
        solution, _, ok, message = fsolve(residual, guess, full_output=True, xtol=1e-12)
    except ModelValidityError:  # the iteration went astern: no straight course ahead exists nearby
        ok, message = 0, "the search reached u <= 0, where the model ends"
    if ok != 1 or max(abs(x) for x in residual(solution)) > 1e-6:
        raise validate.InputError(f"no steady straight course found ({what}): {message}")
    return solution


@shared_doc
def steady_course(ship: Ship | None = None, speed_kn: float = 15.0, heading_deg: float = 0.0,
                  environment: Environment | None = None) -> SteadyCourse:
    """Return the SteadyCourse at command speed_kn on heading_deg in environment (solved, not simulated).

    Parameters
    ----------
    {{ship}}
    {{speed_kn}}
    heading_deg : float, optional
        The heading in deg clockwise from north, -180 to 180; default 0.
    {{environment}}

    Returns
    -------
    SteadyCourse
        The state (u, v), the rudder that holds the course, and the extra thrust against the resistance.

    Raises
    ------
    InputError
        For an argument outside its range, or when no steady straight course exists (the message
        says what failed).

    Examples
    --------
    >>> round(steady_course().rudder_deg, 2)  # calm water: the neutral rudder
    -0.87
    """
    ship, model, u_c, _ = trial_setup(ship, speed_kn, None, environment)
    psi = math.radians(validate.in_range("heading_deg", heading_deg, *TARGET_HEADING_RANGE_DEG, "deg"))
    scale = np.array([100 / u_c, 100 / u_c, 100 * ship.L_m / u_c])

    def residual(x):
        return list(_accelerations(model, x[0] * u_c, x[1] * u_c, x[2], psi, u_c) * scale)

    x = _solve(residual, [1.0, 0.0, 0.0], f"speed_kn = {speed_kn!r}, heading_deg = {heading_deg!r}")
    u, v, delta = x[0] * u_c, x[1] * u_c, x[2]
    state = np.array([u, v, 0.0, 0.0, 0.0, psi, delta])
    wind = 0.0 if environment is None else environment.wind_kn
    return SteadyCourse(u, v, math.degrees(delta), speed_kn, wind, extra_thrust_n(model, state, u_c)[0],
                        reference_resistance(ship, u))


@shared_doc
def wind_for_drift(ship: Ship | None = None, speed_kn: float = 15.0, drift_deg: float = 15.0,
                   wind_from_deg: float = 90.0) -> SteadyCourse:
    """Return the SteadyCourse of a ship heading north at u = speed_kn with drift_deg of drift, held
    by a true wind from wind_from_deg: the wind speed, rudder and propeller command solved for.

    As in notebook 05 the drift is set by v = -u tan(drift). The wind found may exceed any wind at
    sea (environment.MAX_WIND_KN): it is what the wind-load model says, not a trial's input.

    Parameters
    ----------
    {{ship}}
    speed_kn : float, optional
        The surge speed u in knots, 0.5 to 30 kn; default 15.
    drift_deg : float, optional
        The drift angle in deg, -30 to 30 (positive: v < 0); default 15.
    wind_from_deg : float, optional
        The direction the wind blows from, deg clockwise from north, 0 to 360; default 90.

    Returns
    -------
    SteadyCourse
        The wind speed, the rudder and the command speed that hold that drift, and the extra thrust.

    Raises
    ------
    InputError
        For an argument outside its range, or when no such steady course is found.
    """
    ship = ship_or_default(ship)
    u = knots_to_m_s(validate.speed_kn("speed_kn", speed_kn))
    beta = math.radians(validate.in_range("drift_deg", drift_deg, -30.0, 30.0, "deg"))
    frm = math.radians(validate.in_range("wind_from_deg", wind_from_deg, 0.0, 360.0, "deg"))
    v = -u * math.tan(beta)
    base, loads = prepare(ship), wind_loads(ship)
    scale = np.array([100 / u, 100 / u, 100 * ship.L_m / u])

    def model_for(wind_m_s):
        return EnvironmentModel(base=base, current_n=0.0, current_e=0.0, wind_n=-wind_m_s * math.cos(frm),
                                wind_e=-wind_m_s * math.sin(frm), loads=loads)

    def residual(x):
        return list(_accelerations(model_for(x[0] * u), u, v, x[1], 0.0, x[2] * u) * scale)

    what = f"drift_deg = {drift_deg!r} at speed_kn = {speed_kn!r} with the wind from {wind_from_deg!r} deg"
    x = _solve(residual, [5.0, 0.0, 1.05], what)
    wind_m_s, delta, u_c = x[0] * u, x[1], x[2] * u
    state = np.array([u, v, 0.0, 0.0, 0.0, 0.0, delta])
    return SteadyCourse(u, v, math.degrees(delta), u_c / KNOT_M_S, wind_m_s / KNOT_M_S,
                        extra_thrust_n(model_for(wind_m_s), state, u_c)[0], reference_resistance(ship, u))
