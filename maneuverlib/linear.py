"""The linear sway-yaw model (docs/model.md §8), linearised about u = u_c, v = r = delta = 0.

In nondimensional time t' = t u / L:  M [v', r']' = D [v', r'] + b delta, with
M = [[m' - Yvp, -Yrp], [-Nvp, Iz' - Nrp]], D = [[Yv, Yr - m'], [Nv, Nr]], b = [Yd, Nd].
"""
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp

from . import validate
from .docstrings import shared_doc
from .ship import Derivatives, Ship, ship_or_default
from .units import MAX_RUDDER_DEG, knots_to_m_s


@dataclass(frozen=True)
class LinearModel:
    """The linear system of a ship: M, D, b (nondimensional) and the state matrix A = M^-1 D."""

    M: np.ndarray
    D: np.ndarray
    b: np.ndarray
    L_m: float

    @property
    def A(self) -> np.ndarray:
        """State matrix M^-1 D of [v', r'] in nondimensional time."""
        return np.linalg.solve(self.M, self.D)

    @property
    def B(self) -> np.ndarray:
        """Input vector M^-1 b (per rad of rudder) in nondimensional time."""
        return np.linalg.solve(self.M, self.b)


def linear_model(ship: Ship | None) -> LinearModel:
    """Return the LinearModel of ship about its straight course (eta = 1)."""
    ship = ship_or_default(ship)
    d, m = ship.derivatives, ship.m_prime
    M = np.array([[m - d.Yvp, -d.Yrp], [-d.Nvp, ship.Iz_prime - d.Nrp]])
    D = np.array([[d.Yv, d.Yr - m], [d.Nv, d.Nr]])
    return LinearModel(M=M, D=D, b=np.array([d.Yd, d.Nd]), L_m=ship.L_m)


def stability_index_prime(derivatives: Derivatives, m_prime: float) -> float:
    """Return C = Yv Nr - Nv (Yr - m') from the derivatives and the prime mass."""
    if not isinstance(derivatives, Derivatives):
        raise validate.InputError(f"derivatives must be a Derivatives (ship.derivatives), got "
                                  f"{validate.shown(derivatives)}")
    m_prime = validate.positive("m_prime", m_prime)
    d = derivatives
    return d.Yv * d.Nr - d.Nv * (d.Yr - m_prime)


@shared_doc
def stability_index(ship: Ship | None) -> float:
    """Return the ship's C = Yv Nr - Nv (Yr - m'): C > 0 course-stable, C < 0 course-unstable.

    Parameters
    ----------
    {{ship_or_none}}

    Returns
    -------
    float
        The stability index C (nondimensional).
    """
    ship = ship_or_default(ship)
    return stability_index_prime(ship.derivatives, ship.m_prime)


@dataclass(frozen=True)
class Eigenvalues:
    """Eigenvalues of the linear sway-yaw system, sorted by real part: nondimensional and in 1/s."""

    prime: np.ndarray
    per_second: np.ndarray


def _speed_m_s(ship, speed_kn):
    """Return speed_kn in m/s, or the ship's approach speed when speed_kn is None."""
    return knots_to_m_s(ship.approach_speed_kn if speed_kn is None else validate.speed_kn("speed_kn", speed_kn))


@shared_doc
def eigenvalues(ship: Ship | None, speed_kn: float | None = None) -> Eigenvalues:
    """Return the Eigenvalues of the linear sway-yaw system at speed_kn.

    Parameters
    ----------
    {{ship_or_none}}
    speed_kn : float or None, optional
        Speed in knots, 0.5 to 30; None, the default, is the ship's approach speed.

    Returns
    -------
    Eigenvalues
        The two eigenvalues, nondimensional (``prime``) and in 1/s (``per_second``), by real part.
    """
    ship = ship_or_default(ship)
    speed = _speed_m_s(ship, speed_kn)
    prime = np.linalg.eigvals(linear_model(ship).A)
    prime = prime[np.argsort(prime.real)]
    return Eigenvalues(prime=prime, per_second=prime * speed / ship.L_m)


@dataclass(frozen=True)
class Nomoto:
    """Nomoto's models: second-order T1, T2, T3 and gain K (nondimensional), first-order T = T1+T2-T3."""

    K_prime: float
    T1_prime: float
    T2_prime: float
    T3_prime: float

    @property
    def T_prime(self) -> float:
        """First-order time constant T' = T1' + T2' - T3'."""
        return self.T1_prime + self.T2_prime - self.T3_prime

    def in_seconds(self, speed_m_s: float, L_m: float) -> "NomotoSeconds":
        """Return the NomotoSeconds at a speed (m/s) and ship length (m)."""
        # One ship length's travel time converts t' to seconds.
        time = validate.positive("L_m", L_m) / validate.positive("speed_m_s", speed_m_s)
        return NomotoSeconds(K_per_s=self.K_prime / time, T_s=self.T_prime * time,
                             T1_s=self.T1_prime * time, T2_s=self.T2_prime * time,
                             T3_s=self.T3_prime * time)


@dataclass(frozen=True)
class NomotoSeconds:
    """Nomoto's constants in real time: gain K (1/s) and time constants T, T1, T2, T3 (s)."""

    K_per_s: float
    T_s: float
    T1_s: float
    T2_s: float
    T3_s: float


@shared_doc
def nomoto(ship: Ship | None) -> Nomoto:
    """Return the Nomoto constants of the linear model: r/delta = K (1 + T3 s)/((1 + T1 s)(1 + T2 s)).

    Parameters
    ----------
    {{ship_or_none}}

    Returns
    -------
    Nomoto
        K', T1', T2', T3' (nondimensional) and the first-order T' = T1' + T2' - T3'.
    """
    lin = linear_model(ship)
    M, D, b = lin.M, lin.D, lin.b
    det_d = np.linalg.det(D)  # equals the stability index C (tests/test_linear.py checks it)
    if abs(det_d) < 1e-12 * np.abs(D).max() ** 2:
        raise validate.InputError(f"the stability index C = {det_d:.3g} is zero: Nomoto's gain and time "
                                  f"constants are infinite for this ship (docs/model.md §8)")
    gain = (D[1, 0] * b[0] - D[0, 0] * b[1]) / det_d
    t_sum = -(M[0, 0] * D[1, 1] + M[1, 1] * D[0, 0] - M[0, 1] * D[1, 0] - M[1, 0] * D[0, 1]) / det_d
    t_product = np.linalg.det(M) / det_d
    roots = np.roots([1.0, -t_sum, t_product])  # T1 and T2 solve T^2 - (T1+T2) T + T1 T2 = 0
    t1, t2 = sorted(roots.real, reverse=True)
    t3 = (M[0, 0] * b[1] - M[1, 0] * b[0]) / (D[1, 0] * b[0] - D[0, 0] * b[1])
    return Nomoto(K_prime=float(gain), T1_prime=float(t1), T2_prime=float(t2), T3_prime=float(t3))


def linear_response(ship: Ship | None, rudder_deg: float, duration_s: float = 1000.0, speed_kn: float | None = None,
                    sample_s: float = 1.0) -> pd.DataFrame:
    """Return a DataFrame (index t_s) of v (m/s), r (deg/s) and heading (deg) of the linear model
    for a rudder step of rudder_deg at t = 0 (speed fixed at speed_kn)."""
    ship = ship_or_default(ship)
    speed = _speed_m_s(ship, speed_kn)
    delta = np.radians(validate.in_range("rudder_deg", rudder_deg, -MAX_RUDDER_DEG, MAX_RUDDER_DEG, "deg"))
    duration_s = validate.in_range("duration_s", duration_s, *validate.DURATION_RANGE_S, "s")
    sample_s = validate.sample_s("sample_s", sample_s, duration_s)
    lin = linear_model(ship)
    A, B, L = lin.A, lin.B, ship.L_m
    scale = speed / L  # d/dt = (u/L) d/dt'

    def rhs(t, y):
        vr = A @ y[:2] + B * delta
        return [scale * vr[0], scale * vr[1], scale * y[1]]

    t = np.arange(0.0, duration_s + 1e-9, sample_s)
    sol = solve_ivp(rhs, (0.0, duration_s), [0.0, 0.0, 0.0], t_eval=t, rtol=1e-9, atol=1e-12)
    v_prime, r_prime, psi = sol.y
    return pd.DataFrame({"v_m_s": v_prime * speed, "r_deg_s": np.degrees(r_prime * scale),
                         "heading_deg": np.degrees(psi)}, index=pd.Index(sol.t, name="t_s"))
