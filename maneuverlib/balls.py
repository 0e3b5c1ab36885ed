"""Exercises 1-2: a ball moving through air with quadratic drag.

The drag force is ``F_d = 1/2 rho A Cd |V| V`` against the velocity, with ``A = pi d^2 / 4``
(docs/model.md §1). States are plain numpy arrays: ``[z, w]`` for the vertical drop (z up) and
``[x, z, u, w]`` for the thrown ball. Everything is SI; names carry the unit at the boundary.
"""
import math
import os
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from . import validate
from .datafiles import check_keys, data_dir, entry_value, read_toml

# Tight tolerances are cheap here and make the closed-form comparisons exact to ~1e-9.
RTOL, ATOL = 1e-10, 1e-12
MAX_RELAXATIONS = 1e4  # g h / vt^2 above this: a ball like a feather, too slow to integrate
# Plausible ranges of a ball's inputs: (low, high, unit). Within them every flight ends on the ground.
BALL_RANGES = {
    "mass_kg": (1e-4, 100.0, "kg"),
    "diameter_m": (1e-3, 1.0, "m"),
    "drag_coefficient": (0.01, 5.0, ""),
    "height_m": (0.0, 1000.0, "m"),
    "speed_kmh": (0.1, 500.0, "km/h"),
    "elevation_deg": (0.0, 90.0, "deg"),
}


@dataclass(frozen=True)
class Air:
    """Properties of still air: density (kg/m^3), kinematic viscosity (m^2/s), gravity (m/s^2)."""

    density_kg_m3: float
    kinematic_viscosity_m2_s: float
    g_m_s2: float


@dataclass(frozen=True)
class BallCase:
    """One ball of the exercises: mass (kg), diameter (m), drag coefficient, start height (m)."""

    mass_kg: float
    diameter_m: float
    drag_coefficient: float
    height_m: float
    speed_kmh: float = 0.0
    elevation_deg: float = 0.0

    @property
    def area_m2(self) -> float:
        """Frontal area pi d^2 / 4 in m^2."""
        return math.pi * self.diameter_m**2 / 4


def load_ball_cases(path: str | os.PathLike[str] | None = None) -> tuple[Air, BallCase, BallCase]:
    """Return (air, drop_case, throw_case) read from data/balls.toml (or path)."""
    path = path or data_dir() / "balls.toml"
    doc = read_toml(path)
    check_keys(doc, ["air", "drop", "throw"], path, "top level")
    air_keys = ["density", "kinematic_viscosity", "g"]
    check_keys(doc["air"], air_keys, path, "air")
    air = Air(*(entry_value(doc["air"], key, path) for key in air_keys))
    ball_keys = ["mass", "diameter", "drag_coefficient", "height"]
    check_keys(doc["drop"], ball_keys, path, "drop")
    drop_case = BallCase(*(entry_value(doc["drop"], key, path) for key in ball_keys))
    check_keys(doc["throw"], ball_keys + ["speed", "elevation"], path, "throw")
    throw_case = BallCase(*(entry_value(doc["throw"], key, path)
                            for key in ball_keys + ["speed", "elevation"]))
    return air, drop_case, throw_case


def free_fall_rhs(t: float, state: np.ndarray, m: float, rho: float, A: float, Cd: float, g: float) -> np.ndarray:
    """Return [dz/dt, dw/dt] for a ball falling vertically (z up) with quadratic drag."""
    w = state[1]
    return np.array([w, -g - rho * A * Cd * abs(w) * w / (2 * m)])


def ball_path_rhs(t: float, state: np.ndarray, m: float, rho: float, A: float, Cd: float, g: float) -> np.ndarray:
    """Return [dx/dt, dz/dt, du/dt, dw/dt] for a ball in the vertical x-z plane with quadratic drag."""
    u, w = state[2], state[3]
    drag_per_mass = rho * A * Cd * math.hypot(u, w) / (2 * m)
    return np.array([u, w, -drag_per_mass * u, -g - drag_per_mass * w])


def terminal_speed(m: float, rho: float, A: float, Cd: float, g: float) -> float:
    """Return the terminal speed sqrt(2 m g / (rho A Cd)) in m/s, where drag balances weight."""
    return math.sqrt(2 * m * g / (rho * A * Cd))


def range_without_drag(speed_m_s: float, elevation_deg: float, height_m: float, g: float) -> float:
    """Return the closed-form range (m) of a drag-free throw from height_m back to z = 0."""
    theta = math.radians(elevation_deg)
    u, w = speed_m_s * math.cos(theta), speed_m_s * math.sin(theta)
    flight_time = (w + math.sqrt(w**2 + 2 * g * height_m)) / g
    return u * flight_time


def sphere_drag_coefficient_morrison(reynolds: ArrayLike) -> float | np.ndarray:
    """Return Cd of a smooth sphere from Morrison's (2013) correlation, valid for Re up to 1e6."""
    re = np.asarray(reynolds, dtype=float)
    if np.any(re <= 0) or np.any(re > 1e6) or not np.all(np.isfinite(re)):
        raise validate.InputError(f"reynolds must be in (0, 1e6] for Morrison's correlation, got {reynolds!r}")
    cd = (24 / re
          + 2.6 * (re / 5.0) / (1 + (re / 5.0) ** 1.52)
          + 0.411 * (re / 2.63e5) ** -7.94 / (1 + (re / 2.63e5) ** -8.0)
          + 0.25 * (re / 1e6) / (1 + re / 1e6))
    return cd if cd.ndim else float(cd)


@dataclass(frozen=True)
class DropResult:
    """A vertical drop: fall time (s), terminal speed (m/s), impact speed (m/s) and the time series."""

    fall_time_s: float
    terminal_speed_m_s: float
    impact_speed_m_s: float
    series: pd.DataFrame


@dataclass(frozen=True)
class ThrowResult:
    """A throw: range (m), flight time (s), apex height (m), impact speed (m/s) and the path."""

    range_m: float
    flight_time_s: float
    apex_m: float
    impact_speed_m_s: float
    series: pd.DataFrame


def _ground(t, state, *args):
    """Event function: height above the ground (state index 0 for a drop, 1 for a throw)."""
    return state[0] if len(state) == 2 else state[1]


_ground.terminal = True  # type: ignore[attr-defined]  # solve_ivp reads an event's attributes
_ground.direction = -1  # type: ignore[attr-defined]


def _sampled(solution, t_end, names, points=400):
    """Return the dense solution on an even grid up to t_end as a DataFrame indexed by time."""
    t = np.linspace(0.0, t_end, points)
    frame = pd.DataFrame(solution.sol(t).T, columns=names, index=pd.Index(t, name="t_s"))
    frame.iloc[-1] = solution.y_events[0][0]  # the exact landing state, not an interpolant
    return frame


def _ball(case, mass_kg, diameter_m, drag_coefficient):
    """Return validated (mass, diameter, Cd): the given values, or the case's where None."""
    return (_checked("mass_kg", mass_kg, case.mass_kg),
            _checked("diameter_m", diameter_m, case.diameter_m),
            _checked("drag_coefficient", drag_coefficient, case.drag_coefficient))


def _checked(name, given, default):
    """Return given (or default when None) as a float within BALL_RANGES[name]."""
    return validate.in_range(name, default if given is None else given, *BALL_RANGES[name])


def _air(air, default):
    """Return air (default when None) after checking that it is an Air of positive properties."""
    if air is None:
        return default
    if not isinstance(air, Air):
        raise validate.InputError(f"air must be an Air (see load_ball_cases) or None, got {validate.shown(air)}")
    validate.in_range("air density_kg_m3", air.density_kg_m3, 0.0, 100.0, "kg/m^3")
    validate.positive("air kinematic_viscosity_m2_s", air.kinematic_viscosity_m2_s)
    validate.in_range("air g_m_s2", air.g_m_s2, 0.1, 100.0, "m/s^2")
    return air


def _check_stiffness(m, d, height_m, speed_m_s, vt, g):
    """Raise InputError when the ball is so light for its size that its flight would take more than
    MAX_RELAXATIONS drag time scales vt/g (the explicit integrator would need millions of steps)."""
    apex = height_m + speed_m_s**2 / (2 * g)
    relaxations = g * apex / vt**2
    if relaxations > MAX_RELAXATIONS:
        raise validate.InputError(
            f"mass_kg = {m:g} kg is too light for diameter_m = {d:g} m: its terminal speed {vt:.3g} m/s "
            f"would stretch the flight over {relaxations:.3g} drag time scales (at most {MAX_RELAXATIONS:g}); "
            f"use a heavier or smaller ball")


def _horizon(height_m, speed_m_s, vt, g):
    """Return a time (s) by which any flight from height_m at speed_m_s has landed (terminal speed vt)."""
    # Up and back at most 2 V/g; down at no less than min(vt, the speed reached) from the apex.
    apex = height_m + speed_m_s**2 / (2 * g)
    return 10.0 * (2 * speed_m_s / g + apex / max(vt, 1e-9) + math.sqrt(2 * apex / g) + vt / g) + 10.0


def drop(mass_kg: float | None = None, diameter_m: float | None = None, drag_coefficient: float | None = None,
         height_m: float | None = None, air: Air | None = None,
         cd_of_reynolds: Callable[[float], float] | None = None) -> DropResult:
    """Return a DropResult for a ball released at rest; defaults are Exercise 1's table-tennis ball.

    Parameters
    ----------
    mass_kg, diameter_m, drag_coefficient, height_m : float or None, optional
        The ball and the drop height (kg, m, nondimensional, m), each within the plausible range of
        data/balls.toml; None takes Exercise 1's value.
    air : Air or None, optional
        Density, viscosity and g; None is the course's air.
    cd_of_reynolds : callable or None, optional
        Cd as a function of the Reynolds number, replacing the constant drag coefficient.

    Returns
    -------
    DropResult
        Fall time, terminal speed, impact speed and the time series.

    Raises
    ------
    InputError
        For a value outside its range (the message names it and the range).
    """
    default_air, case, _ = load_ball_cases()
    air = _air(air, default_air)
    m, d, cd = _ball(case, mass_kg, diameter_m, drag_coefficient)
    z0 = _checked("height_m", height_m, case.height_m)
    if z0 == 0:
        raise validate.InputError(f"height_m must be > 0 for a drop (at most {BALL_RANGES['height_m'][1]:g} m), "
                                  f"got {height_m!r}")
    if cd_of_reynolds is not None and not callable(cd_of_reynolds):
        raise validate.InputError(f"cd_of_reynolds must be a function of the Reynolds number or None, "
                                  f"got {validate.shown(cd_of_reynolds)}")
    rho = air.density_kg_m3
    g, nu, area = air.g_m_s2, air.kinematic_viscosity_m2_s, math.pi * d**2 / 4

    rhs: Callable[..., np.ndarray]
    args: tuple[float, ...]
    if cd_of_reynolds is None:
        rhs = free_fall_rhs
        args = (m, rho, area, cd, g)
    else:
        def rhs(t, state):
            reynolds = max(abs(state[1]) * d / nu, 1e-3)  # at rest the drag is zero anyway
            return free_fall_rhs(t, state, m, rho, area, _cd_value(cd_of_reynolds, reynolds), g)
        args = ()
    vt = terminal_speed(m, rho, area, cd, g) if rho > 0 else math.inf
    _check_stiffness(m, d, z0, 0.0, vt, g)
    solution = solve_ivp(rhs, (0.0, _horizon(z0, 0.0, vt, g)), [z0, 0.0], args=args, events=_ground,
                         dense_output=True, rtol=RTOL, atol=ATOL)
    _landed(solution, "drop")
    fall_time = float(solution.t_events[0][0])
    series = _sampled(solution, fall_time, ["z_m", "w_m_s"])
    return DropResult(fall_time_s=fall_time,
                      terminal_speed_m_s=vt,
                      impact_speed_m_s=abs(float(solution.y_events[0][0][1])),
                      series=series)


def throw(drag: bool = True, mass_kg: float | None = None, diameter_m: float | None = None,
          drag_coefficient: float | None = None, height_m: float | None = None, speed_kmh: float | None = None,
          elevation_deg: float | None = None, air: Air | None = None) -> ThrowResult:
    """Return a ThrowResult for a ball thrown from height_m; defaults are Exercise 2's ball.

    Parameters
    ----------
    drag : bool, optional
        With air drag (default) or in vacuum.
    mass_kg, diameter_m, drag_coefficient, height_m : float or None, optional
        The ball and the launch height (kg, m, nondimensional, m); None takes Exercise 2's value.
    speed_kmh, elevation_deg : float or None, optional
        Launch speed in km/h and elevation in deg, within data/balls.toml's ranges.
    air : Air or None, optional
        Density, viscosity and g; None is the course's air.

    Returns
    -------
    ThrowResult
        Range, flight time, apex and the time series.

    Raises
    ------
    InputError
        For a value outside its range.
    """
    default_air, _, case = load_ball_cases()
    drag = validate.boolean("drag", drag)
    air = _air(air, default_air)
    m, d, cd = _ball(case, mass_kg, diameter_m, drag_coefficient)
    z0 = _checked("height_m", height_m, case.height_m)
    speed = _checked("speed_kmh", speed_kmh, case.speed_kmh) / 3.6
    elevation = _checked("elevation_deg", elevation_deg, case.elevation_deg)
    rho = air.density_kg_m3
    theta = math.radians(elevation)
    state0 = [0.0, z0, speed * math.cos(theta), speed * math.sin(theta)]
    args = (m, rho if drag else 0.0, math.pi * d**2 / 4, cd, air.g_m_s2)
    if z0 == 0.0:
        state0[1] = 1e-12  # start just above the ground so the landing event is not the launch
    vt = terminal_speed(m, rho, args[2], cd, air.g_m_s2) if drag and rho > 0 else math.inf
    _check_stiffness(m, d, z0, speed, vt, air.g_m_s2)
    solution = solve_ivp(ball_path_rhs, (0.0, _horizon(z0, speed, vt, air.g_m_s2)), state0, args=args,
                         events=_ground, dense_output=True, rtol=RTOL, atol=ATOL)
    _landed(solution, "throw")
    flight_time = float(solution.t_events[0][0])
    landing = solution.y_events[0][0]
    series = _sampled(solution, flight_time, ["x_m", "z_m", "u_m_s", "w_m_s"])
    # The apex is where w = 0; find it on the dense output rather than on the samples.
    apex_t = _apex_time(solution, flight_time)
    return ThrowResult(range_m=float(landing[0]), flight_time_s=flight_time,
                       apex_m=float(solution.sol(apex_t)[1]),
                       impact_speed_m_s=math.hypot(landing[2], landing[3]),
                       series=series)


def _cd_value(cd_of_reynolds, reynolds):
    """Return cd_of_reynolds(reynolds) as a float, or raise InputError unless it is finite and > 0."""
    return validate.in_range(f"cd_of_reynolds({reynolds:.3g})", cd_of_reynolds(reynolds), 1e-6, 1e6)


def _landed(solution, what):
    """Raise InputError unless the integration of a ball's flight reached the ground."""
    if solution.status == -1 or not len(solution.t_events[0]):
        raise validate.InputError(f"the {what} did not reach the ground within {solution.t[-1]:.3g} s: "
                                  f"{solution.message}")


def _apex_time(solution, flight_time):
    """Return the time (s) at which the vertical speed of a throw crosses zero."""
    def w(t):
        return solution.sol(t)[3]

    return brentq(w, 0.0, flight_time, xtol=1e-12) if w(0.0) > 0 else 0.0
