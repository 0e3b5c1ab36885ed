"""A uniform, steady current and a steady wind (docs/model.md §15).

Current: the water moves at ``current_kn`` towards ``current_to_deg`` (the direction it sets to,
clockwise from north). The state's u and v are the ship's velocity relative to the water: for a
uniform, steady current the hydrodynamic forces and the equations of motion in u, v, r are the
same as in still water (Fossen 2021, ch. 10.3: an irrotational constant current), and only the
track over ground gains the drift, x0' = u cos psi - v sin psi + V_c cos beta_c and
y0' = u sin psi + v cos psi + V_c sin beta_c.

Wind: the air moves at ``wind_kn`` from ``wind_from_deg`` (the direction it blows from, as a
weather report gives it). Its load acts on the relative wind, the air's velocity minus the ship's
velocity over ground, through :mod:`maneuverlib.wind`. The ABS model is the ship in calm air:
whatever still-air drag its coefficients hold is theirs, so the wind adds the load on the
relative wind minus the load in still air at the same motion. Zero wind is then exactly the calm
model, and the load grows from zero with the wind.

``environment=None`` (every trial's default) is the calm model itself, bit for bit.
"""
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import validate
from .abs_model import Model
from .units import knots_to_m_s
from .wind import WindLoads, wind_loads

MAX_WIND_KN = 100.0    # beyond any sustained wind at sea (hurricane force, Beaufort 12, is 64 kn)
MAX_CURRENT_KN = 10.0  # the strongest tidal streams; a trial also needs it slower than the ship
DIRECTION_RANGE_DEG = (0.0, 360.0)


@dataclass(frozen=True)
class Environment:
    """A uniform current (speed in kn, direction it sets towards) and a wind (kn, from direction)."""

    current_kn: float = 0.0
    current_to_deg: float = 0.0
    wind_kn: float = 0.0
    wind_from_deg: float = 0.0

    def __post_init__(self):
        validate.in_range("current_kn", self.current_kn, 0.0, MAX_CURRENT_KN, "kn")
        validate.in_range("current_to_deg", self.current_to_deg, *DIRECTION_RANGE_DEG, "deg")
        validate.in_range("wind_kn", self.wind_kn, 0.0, MAX_WIND_KN, "kn")
        validate.in_range("wind_from_deg", self.wind_from_deg, *DIRECTION_RANGE_DEG, "deg")

    @property
    def current_north_east_m_s(self) -> tuple[float, float]:
        """The current's velocity over ground (north, east) in m/s."""
        c, to = knots_to_m_s(self.current_kn), math.radians(self.current_to_deg)
        return c * math.cos(to), c * math.sin(to)

    @property
    def wind_north_east_m_s(self) -> tuple[float, float]:
        """The wind's velocity over ground (north, east) in m/s: it blows towards from + 180 deg."""
        w, frm = knots_to_m_s(self.wind_kn), math.radians(self.wind_from_deg)
        return -w * math.cos(frm), -w * math.sin(frm)


def environment_or_none(environment: Environment | None, speed_kn: float | None = None) -> Environment | None:
    """Return environment (an Environment or None), checked against the trial's command speed.

    A current as fast as the ship or faster is refused: the ship could not stem it.

    Parameters
    ----------
    environment : Environment or None
        The current and the wind; None is calm water.
    speed_kn : float or None, optional
        The trial's command speed in kn; None, the default, skips the current's check against it.

    Returns
    -------
    Environment or None
        ``environment`` itself.

    Raises
    ------
    InputError
        If environment is neither an Environment nor None, or its current is not slower than the ship.
    """
    if environment is None:
        return None
    if not isinstance(environment, Environment):
        raise validate.InputError(f"environment must be an Environment(current_kn, current_to_deg, wind_kn, "
                                  f"wind_from_deg) or None, got {validate.shown(environment)}")
    if speed_kn is not None and environment.current_kn >= speed_kn:
        raise validate.InputError(f"current_kn must be below the ship's speed_kn = {speed_kn:g} kn "
                                  f"(0 to < {speed_kn:g} kn), got {environment.current_kn!r}")
    return environment


@dataclass(frozen=True)
class EnvironmentModel:
    """A prepared Model (abs_model.prepare) in a current and a wind: the calm right-hand side plus
    the wind's accelerations and the current's drift of the track."""

    base: Model
    current_n: float
    current_e: float
    wind_n: float
    wind_e: float
    loads: WindLoads | None  # None without wind

    def __getattr__(self, name: str) -> Any:
        # Everything else (ship, L_m, mass_kg, ...) is the calm model's.
        if name == "base":
            raise AttributeError(name)
        return getattr(self.base, name)

    def wind_body_loads(self, state: np.ndarray | Sequence[float]) -> tuple[float, float, float]:
        """Return the wind's (X, Y, N) in N, N, N m at a state: the relative-wind load minus the still-air one.

        Parameters
        ----------
        state : sequence of float
            (u, v, r, x0, y0, psi, delta): m/s, rad/s, m and rad.

        Returns
        -------
        tuple of float
            X (N), Y (N), N (N m) in body axes.
        """
        if self.loads is None:  # no wind: no load
            return 0.0, 0.0, 0.0
        u, v, psi = state[0], state[1], state[5]
        cos_psi, sin_psi = math.cos(psi), math.sin(psi)
        # The ship over ground, in body axes: its velocity through the water plus the current.
        ug = u + self.current_n * cos_psi + self.current_e * sin_psi
        vg = v - self.current_n * sin_psi + self.current_e * cos_psi
        wu = self.wind_n * cos_psi + self.wind_e * sin_psi
        wv = -self.wind_n * sin_psi + self.wind_e * cos_psi
        x1, y1, n1 = self.loads.body_loads(wu - ug, wv - vg)
        x0, y0, n0 = self.loads.body_loads(-ug, -vg)
        return x1 - x0, y1 - y0, n1 - n0

    def rhs(self, t: float, state: np.ndarray, u_c: float, delta_rate: float) -> np.ndarray:
        """Return d(state)/dt: the calm model's, with the wind's loads and the current's drift added.

        Parameters
        ----------
        t : float
            Time in s.
        state : numpy.ndarray
            (u, v, r, x0, y0, psi, delta): m/s, rad/s, m and rad.
        u_c : float
            Command speed in m/s.
        delta_rate : float
            The steering gear's rudder rate in rad/s.

        Returns
        -------
        numpy.ndarray
            The seven derivatives, SI and rad.
        """
        d = self.base.rhs(t, state, u_c, delta_rate)
        if self.loads is not None:
            fx, fy, fn = self.wind_body_loads(state)
            i = self.base.inverse_mass
            d[0] += i[0] * fx
            d[1] += i[4] * fy + i[5] * fn
            d[2] += i[7] * fy + i[8] * fn
        d[3] += self.current_n
        d[4] += self.current_e
        return d


def prepare_in(model: Model, environment: Environment | None) -> Model | EnvironmentModel:
    """Return model (abs_model.prepare(ship)) in environment: the model itself when environment is None.

    Parameters
    ----------
    model : Model
        The prepared calm model, ``abs_model.prepare(ship)``.
    environment : Environment or None
        The current and the wind; None is calm water.

    Returns
    -------
    Model or EnvironmentModel
        ``model`` itself in calm water, else the model in the current and the wind.

    Raises
    ------
    InputError
        If there is a wind and the ship has no windage.
    """
    if environment is None:
        return model
    # Only a wind needs the ship's windage.
    loads = wind_loads(model.ship) if environment.wind_kn > 0 else None
    cn, ce = environment.current_north_east_m_s
    wn, we = environment.wind_north_east_m_s
    return EnvironmentModel(base=model, current_n=cn, current_e=ce, wind_n=wn, wind_e=we, loads=loads)


def through_water(model: Model | EnvironmentModel, t: float, x0: float, y0: float) -> tuple[float, float]:
    """Return the position (m) relative to the water at t (s): the ground position minus the drift
    the current has given since t = 0; unchanged without a current.

    Parameters
    ----------
    model : Model or EnvironmentModel
        The model the run was made with.
    t : float
        Time since the start in s.
    x0, y0 : float
        Position over ground in m (north, east).

    Returns
    -------
    tuple of float
        (x, y) in m relative to the water that was at the start point at t = 0.
    """
    if not isinstance(model, EnvironmentModel):
        return x0, y0
    return x0 - model.current_n * t, y0 - model.current_e * t
