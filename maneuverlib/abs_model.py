"""The nonlinear ABS maneuvering model (docs/model.md §3-5): hull forces and equations of motion.

State vector (SI, radians): ``[u, v, r, x0, y0, psi, delta]`` - surge and sway speed (m/s), yaw
rate (rad/s), north and east position (m), heading (rad, clockwise from north) and rudder angle
(rad, positive turns the ship to port). Inputs: the command speed ``u_c`` (m/s) and the rudder rate
(rad/s) of the steering gear during the current phase of a maneuver.
"""
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from . import validate
from .units import MAX_SPEED_KN, knots_to_m_s
from .validate import InputError

if TYPE_CHECKING:  # ship.py needs no import of the model at run time
    from .ship import Derivatives, Ship

STATE_NAMES = ("u", "v", "r", "x0", "y0", "psi", "delta")


class ModelValidityError(InputError):
    """Raised when a state leaves the model's range of validity (the model needs u > 0): the input
    (ship, speed, rudder) drove the ship out of it."""


def coefficient_set(eta: float) -> int:
    """Return the index 0-3 of the thrust-resistance set for eta = u_c/u (docs/model.md §5)."""
    if eta >= 2.0:
        return 0
    if eta >= 0.0:
        return 1
    if eta >= -1.0:
        return 2
    return 3


def hull_forces_prime(d: "Derivatives", vp: float, rp: float, delta: float, eta: float) -> tuple[float, float, float]:
    """Return (X', Y', N'), the nondimensional hull forces of docs/model.md §5.

    ``d`` is a :class:`~maneuverlib.ship.Derivatives`; ``vp = v/u``, ``rp = r L/u``, ``delta`` in
    rad, ``eta = u_c/u``.
    """
    return prime_force_function(d)(vp, rp, delta, eta)


@functools.lru_cache(maxsize=64)
def prime_force_function(d: "Derivatives") -> Callable[[float, float, float, float], tuple[float, float, float]]:
    """Return f(vp, rp, delta, eta) -> (X', Y', N') for the derivatives d (the formula of §5).

    The derivatives are bound once as local constants of the returned function: the right-hand
    side calls it about a thousand times per trial, and a lookup of 40 attributes per call was a
    third of its time. Terms named with ``n`` carry ``e = eta - 1`` (``nn``: ``e^2``).
    """
    a, b, c = d.a, d.b, d.c
    Xvr, Xvv, Xrr, Xdd, Xvvn, Xddnn = d.Xvr, d.Xvv, d.Xrr, d.Xdd, d.Xvvn, d.Xddnn
    Ys, Yv, Yr, Yvv, Yvr, Yd, Ydr = d.Ys, d.Yv, d.Yr, d.Yvv, d.Yvr, d.Yd, d.Ydr
    Ysn, Yvn, Yrn, Yvvn, Ydn = d.Ysn, d.Yvn, d.Yrn, d.Yvvn, d.Ydn
    Ns, Nv, Nr, Nvv, Nrr, Nvr, Nd, Ndr = d.Ns, d.Nv, d.Nr, d.Nvv, d.Nrr, d.Nvr, d.Nd, d.Ndr
    Nsn, Nvn, Nrn, Nvvn, Ndn = d.Nsn, d.Nvn, d.Nrn, d.Nvvn, d.Ndn

    def forces(vp, rp, delta, eta):
        e = eta - 1.0
        i = coefficient_set(eta)
        avp, arp, adelta = abs(vp), abs(rp), abs(delta)
        x = (a[i] + b[i] * eta + c[i] * eta * eta
             + Xvr * vp * rp + Xvv * vp * vp + Xrr * rp * rp + Xdd * delta * delta
             + Xvvn * vp * vp * e + Xddnn * delta * delta * e * e)
        y = (Ys + Yv * vp + Yr * rp + Yvv * vp * avp + Yvr * vp * arp + Yd * delta
             + Ydr * adelta * rp
             + (Ysn + Yvn * vp + Yrn * rp + Yvvn * vp * avp + Ydn * delta) * e)
        n = (Ns + Nv * vp + Nr * rp + Nvv * vp * avp + Nrr * rp * arp + Nvr * avp * rp
             + Nd * delta + Ndr * adelta * rp
             + (Nsn + Nvn * vp + Nrn * rp + Nvvn * vp * avp + Ndn * delta) * e)
        return x, y, n

    return forces


def force_scale(ship: "Ship", u: float) -> float:
    """Return (rho/2) L^2 u^2 in N: a prime force times this is a force; a moment takes one more L."""
    return 0.5 * ship.rho_kg_m3 * ship.L_m * ship.L_m * u * u


def hull_forces(ship: "Ship", u: float, v: float, r: float, delta: float,
                u_c: float) -> tuple[float, float, float]:
    """Return the dimensional hull forces (X_H in N, Y_H in N, N_H in N m) at one state (docs/model.md §4-5).

    Parameters
    ----------
    ship : Ship
        The ship.
    u, v : float
        Surge and sway speed in m/s (u > 0).
    r : float
        Yaw rate in rad/s.
    delta : float
        Rudder angle in rad, positive to port.
    u_c : float
        Command speed in m/s (sets eta = u_c / u).

    Returns
    -------
    tuple of float
        (X_H in N, Y_H in N, N_H in N m).

    Raises
    ------
    ModelValidityError
        If u <= 0 (the model's range of validity).
    """
    if not u > 0:
        raise ModelValidityError(f"surge speed u = {u!r} m/s is outside the model's validity "
                                 f"(the ABS model needs u > 0)")
    L = ship.L_m
    xp, yp, np_ = hull_forces_prime(ship.derivatives, v / u, r * L / u, delta, u_c / u)
    q = force_scale(ship, u)
    return xp * q, yp * q, np_ * q * L


def mass_matrix(ship: "Ship") -> np.ndarray:
    """Return the 3x3 mass matrix (kg, kg m, kg m^2) multiplying [u_dot, v_dot, r_dot]."""
    d, k, L = ship.derivatives, 0.5 * ship.rho_kg_m3, ship.L_m
    m = ship.mass_kg
    iz = ship.Iz_kg_m2
    return np.array([
        [m - k * L**3 * d.Xup, 0.0, 0.0],
        [0.0, m - k * L**3 * d.Yvp, -k * L**4 * d.Yrp],
        [0.0, -k * L**4 * d.Nvp, iz - k * L**5 * d.Nrp],
    ])


@dataclass(frozen=True)
class Model:
    """A ship prepared for simulation: everything that does not depend on the state is computed
    once, here - the inverse mass matrix, the prime-force function and the force scale."""

    ship: "Ship"
    inverse_mass: tuple  # row-major 3x3, as plain floats for a fast right-hand side
    mass_kg: float
    scale_per_u2: float  # force_scale(ship, 1.0): times u^2, a prime force becomes a force in N
    L_m: float
    forces_prime: Callable[[float, float, float, float], tuple[float, float, float]]  # prime_force_function(...)

    def rhs(self, t: float, state: np.ndarray, u_c: float, delta_rate: float) -> np.ndarray:
        """Return d(state)/dt for solve_ivp; delta_rate (rad/s) is the steering gear's current rate."""
        # Python floats: scalar arithmetic on them is several times faster than on numpy scalars.
        u, v, r, _, _, psi, delta = state.tolist()
        if not u > 0:
            raise ModelValidityError(f"surge speed u = {u:.4g} m/s at t = {t:.1f} s is outside "
                                     f"the model's validity (the ABS model needs u > 0)")
        u_dot, v_dot, r_dot = self.accelerations(u, v, r, delta, u_c)
        cos_psi, sin_psi = math.cos(psi), math.sin(psi)
        return np.array([
            u_dot,
            v_dot,
            r_dot,
            u * cos_psi - v * sin_psi,
            u * sin_psi + v * cos_psi,
            r,
            delta_rate,
        ])

    def accelerations(self, u: float, v: float, r: float, delta: float, u_c: float) -> tuple[float, float, float]:
        """Return (u_dot, v_dot, r_dot) for Python floats with u > 0 (unchecked: the callers check)."""
        L, mass = self.L_m, self.mass_kg
        xp, yp, np_ = self.forces_prime(v / u, r * L / u, delta, u_c / u)
        q = self.scale_per_u2 * u * u
        # The rigid-body terms of docs/model.md §4: m v r in surge, -m u r in sway (x_G = 0).
        fx, fy, fn = xp * q + mass * v * r, yp * q - mass * u * r, np_ * q * L
        i = self.inverse_mass
        return i[0] * fx, i[4] * fy + i[5] * fn, i[7] * fy + i[8] * fn


def prepare(ship: "Ship") -> Model:
    """Return a Model for ship, with its mass matrix inverted once.

    Parameters
    ----------
    ship : Ship
        The ship.

    Returns
    -------
    Model
        What a simulation needs: the inverse mass matrix, the force scale and the right-hand side
        ``rhs(t, state, u_c, rate)``.
    """
    inverse = np.linalg.inv(mass_matrix(ship))
    return Model(ship=ship, inverse_mass=tuple(float(x) for x in inverse.ravel()), mass_kg=ship.mass_kg,
                 scale_per_u2=force_scale(ship, 1.0), L_m=ship.L_m,
                 forces_prime=prime_force_function(ship.derivatives))


def accelerations(ship: "Ship", u: float, v: float, r: float, delta: float,
                  u_c: float) -> tuple[float, float, float]:
    """Return (u_dot, v_dot, r_dot) in m/s^2 and rad/s^2 at one state (for checks and tables).

    Parameters
    ----------
    ship : Ship
        The ship.
    u : float
        Surge speed in m/s, 0 < u <= twice the fastest command speed (30 kn).
    v : float
        Sway speed in m/s, within +- twice the fastest command speed.
    r : float
        Yaw rate in rad/s, within +-1.
    delta : float
        Rudder angle in rad, positive to port; any finite value (the gear stops at 35 deg, but an
        integrator's trial stages pass that stop when a student's right-hand side calls this).
    u_c : float
        Command speed in m/s, within +- twice the fastest command speed (negative: propeller
        astern, the model's coefficient sets 3 and 4).

    Returns
    -------
    tuple of float
        (u_dot in m/s^2, v_dot in m/s^2, r_dot in rad/s^2).

    Raises
    ------
    InputError
        For an input outside its range (the message names it).
    """
    fastest = knots_to_m_s(MAX_SPEED_KN)
    u_c = validate.in_range("u_c", u_c, -2 * fastest, 2 * fastest, "m/s")
    u = validate.in_range("u", u, 0.0, 2 * fastest, "m/s")
    if u == 0:
        raise validate.InputError("u must be > 0 (the model is defined for motion ahead only), got 0.0")
    v = validate.in_range("v", v, -2 * fastest, 2 * fastest, "m/s")
    r = validate.in_range("r", r, -1.0, 1.0, "rad/s")
    delta = validate.finite("delta", delta)
    state = np.array([u, v, r, 0.0, 0.0, 0.0, delta])
    return tuple(prepare(ship).rhs(0.0, state, u_c, 0.0)[:3])
