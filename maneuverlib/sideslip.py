"""Exercise 5: what a drift angle costs (docs/model.md §10).

At r = 0, delta = 0 and the same u and u_c (eta = 1), a drift angle beta = atan2(-v, u) means
v = -u tan(beta). Two measures of the penalty, both relative to the reference resistance
R = -a_2 (rho/2) L^2 u^2 (docs/model.md §5):

(a) the change of the body-axis surge force X_H, and
(b) the drag along the path, -(X_H u + Y_H v) / sqrt(u^2 + v^2): the hull force against the velocity.
"""
import math
from collections.abc import Iterable
from dataclasses import dataclass

import pandas as pd
from scipy.optimize import brentq

from . import validate
from .abs_model import force_scale, hull_forces
from .ship import Ship, ship_or_default
from .units import knots_to_m_s


def reference_resistance(ship: Ship, u: float) -> float:
    """Return the resistance R = -a_2 (rho/2) L^2 u^2 in N (propeller at zero command)."""
    ship = ship_or_default(ship)
    u = validate.in_range("u", u, 1e-3, 100.0, "m/s")
    return -ship.derivatives.a[1] * force_scale(ship, u)


@dataclass(frozen=True)
class DriftPenalty:
    """Penalty of a drift angle: forces in N and their ratios to the reference resistance R."""

    beta_deg: float
    delta_x_n: float
    path_drag_n: float
    side_force_n: float
    resistance_n: float

    @property
    def delta_x_ratio(self) -> float:
        """(a): change of X_H relative to R (positive: the hull pushes forward)."""
        return self.delta_x_n / self.resistance_n

    @property
    def path_drag_ratio(self) -> float:
        """(b): drag along the path relative to R."""
        return self.path_drag_n / self.resistance_n


def path_drag(x_n: float, y_n: float, u: float, v: float) -> float:
    """Return the hull force against the velocity, -(X u + Y v) / sqrt(u^2 + v^2), in N."""
    x_n, y_n = (validate.in_range(name, value, -1e12, 1e12, "N") for name, value in (("x_n", x_n), ("y_n", y_n)))
    u, v = (validate.in_range(name, value, -100.0, 100.0, "m/s") for name, value in (("u", u), ("v", v)))
    if u == 0 and v == 0:
        raise validate.InputError("u and v must not both be 0: the path has no direction at rest")
    return -(x_n * u + y_n * v) / math.hypot(u, v)


def drift_penalty(beta_deg: float, ship: Ship | None = None, speed_kn: float = 15.0) -> DriftPenalty:
    """Return the DriftPenalty at drift angle beta_deg (positive: v < 0, drifting to port)."""
    ship = ship_or_default(ship)
    beta = math.radians(validate.in_range("beta_deg", beta_deg, -60.0, 60.0, "deg"))
    u = knots_to_m_s(validate.speed_kn("speed_kn", speed_kn))
    v = -u * math.tan(beta)
    x0, _, _ = hull_forces(ship, u, 0.0, 0.0, 0.0, u)
    x, y, _ = hull_forces(ship, u, v, 0.0, 0.0, u)
    drag = path_drag(x, y, u, v)
    return DriftPenalty(beta_deg=float(beta_deg), delta_x_n=x - x0, path_drag_n=drag, side_force_n=y,
                        resistance_n=reference_resistance(ship, u))


def penalty_table(betas_deg: Iterable[float], ship: Ship | None = None, speed_kn: float = 15.0) -> pd.DataFrame:
    """Return a DataFrame over drift angles: (a) and (b) in percent of R and in kN, and Y_H in kN."""
    betas_deg = [validate.in_range(f"betas_deg[{i}]", beta, -60.0, 60.0, "deg")
                 for i, beta in enumerate(validate.vector("betas_deg", betas_deg, None))]
    rows = []
    for beta in betas_deg:
        p = drift_penalty(beta, ship, speed_kn)
        rows.append({"beta_deg": beta, "delta_X_pct_R": 100 * p.delta_x_ratio,
                     "path_drag_pct_R": 100 * p.path_drag_ratio, "delta_X_kN": p.delta_x_n / 1e3,
                     "path_drag_kN": p.path_drag_n / 1e3, "side_force_kN": p.side_force_n / 1e3,
                     "R_kN": p.resistance_n / 1e3})
    return pd.DataFrame(rows).set_index("beta_deg")


def speed_at_drift(beta_deg: float, ship: Ship | None = None, speed_kn: float = 15.0) -> float:
    """Return the speed (m/s) along the path at which the hull's along-path force is zero.

    The propeller setting stays that of speed_kn; the drift is held by a force square to the path (not
    a beam wind, which is square to the hull), so only the force along the path has to balance.
    """
    ship = ship_or_default(ship)
    beta = math.radians(validate.in_range("beta_deg", beta_deg, -60.0, 60.0, "deg"))
    u_c = knots_to_m_s(validate.speed_kn("speed_kn", speed_kn))

    def along_path_force(speed):
        u, v = speed * math.cos(beta), -speed * math.sin(beta)
        x, y, _ = hull_forces(ship, u, v, 0.0, 0.0, u_c)
        return -path_drag(x, y, u, v)

    low, high = 0.05 * u_c, 1.5 * u_c
    if along_path_force(low) * along_path_force(high) > 0:
        raise validate.InputError(f"no speed between {low:.3g} and {high:.3g} m/s balances the drag at "
                                  f"beta_deg = {beta_deg!r} and speed_kn = {speed_kn!r} for this ship")
    return brentq(along_path_force, low, high, xtol=1e-10)
