"""Wind loads on a merchant ship (docs/model.md §15): Isherwood's (1972) regression.

R. M. Isherwood, "Wind resistance of merchant ships", Trans. RINA 115 (1972) 327-338, fitted the
wind-tunnel results of merchant-ship models with, at each relative wind angle gamma (0 = wind from
ahead, 180 = from astern, every 10 deg), linear regressions in the ship's above-water geometry:

    C_X = A0 + A1 2A_L/L^2 + A2 2A_T/B^2 + A3 L/B + A4 S/L + A5 C/L + A6 M
    C_Y = B0 + B1 2A_L/L^2 + B2 2A_T/B^2 + B3 L/B + B4 S/L + B5 C/L + B6 A_SS/A_L
    C_N = C0 + C1 2A_L/L^2 + C2 2A_T/B^2 + C3 L/B + C4 S/L + C5 C/L

and loads X = C_X q A_T (a resistance: positive against the bow), Y = C_Y q A_L and N = C_N q A_L L
(positive to leeward: away from the wind), q = rho_air V_R^2 / 2 on the relative wind V_R.
Between the tabulated angles the coefficients are interpolated linearly; a wind from port mirrors
one from starboard (the regression knows one side only).
"""
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from . import validate
from .datafiles import check_keys, entry_value

# Isherwood's (1972) tabulated coefficients (also in T. I. Fossen, Handbook of Marine Craft Hydrodynamics and
# Motion Control, 2nd ed., Wiley 2021, ch. 10.1). Rows: gamma = 0, 10, ..., 180 deg.
ISHERWOOD_ANGLES_DEG = tuple(range(0, 181, 10))
ISHERWOOD_A = (  # A0 A1 A2 A3 A4 A5 A6
    (2.152, -5.00, 0.243, -0.164, 0.0, 0.0, 0.0),
    (1.714, -3.33, 0.145, -0.121, 0.0, 0.0, 0.0),
    (1.818, -3.97, 0.211, -0.143, 0.0, 0.0, 0.033),
    (1.965, -4.81, 0.243, -0.154, 0.0, 0.0, 0.041),
    (2.333, -5.99, 0.247, -0.190, 0.0, 0.0, 0.042),
    (1.726, -6.54, 0.189, -0.173, 0.348, 0.0, 0.048),
    (0.913, -4.68, 0.0, -0.104, 0.482, 0.0, 0.052),
    (0.457, -2.88, 0.0, -0.068, 0.346, 0.0, 0.043),
    (0.341, -0.91, 0.0, -0.031, 0.0, 0.0, 0.032),
    (0.355, 0.0, 0.0, 0.0, -0.247, 0.0, 0.018),
    (0.601, 0.0, 0.0, 0.0, -0.372, 0.0, -0.020),
    (0.651, 1.29, 0.0, 0.0, -0.582, 0.0, -0.031),
    (0.564, 2.54, 0.0, 0.0, -0.748, 0.0, -0.024),
    (-0.142, 3.58, 0.0, 0.047, -0.700, 0.0, -0.028),
    (-0.677, 3.64, 0.0, 0.069, -0.529, 0.0, -0.032),
    (-0.723, 3.14, 0.0, 0.064, -0.475, 0.0, -0.032),
    (-2.148, 2.56, 0.0, 0.081, 0.0, 1.27, -0.027),
    (-2.707, 3.97, -0.175, 0.126, 0.0, 1.81, 0.0),
    (-2.529, 3.76, -0.174, 0.128, 0.0, 1.55, 0.0),
)
ISHERWOOD_B = (  # B0 B1 B2 B3 B4 B5 B6
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.096, 0.22, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.176, 0.71, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.225, 1.38, 0.0, 0.023, 0.0, -0.29, 0.0),
    (0.329, 1.82, 0.0, 0.043, 0.0, -0.59, 0.0),
    (1.164, 1.26, 0.121, 0.0, -0.242, -0.95, 0.0),
    (1.163, 0.96, 0.101, 0.0, -0.177, -0.88, 0.0),
    (0.916, 0.53, 0.069, 0.0, 0.0, -0.65, 0.0),
    (0.844, 0.55, 0.082, 0.0, 0.0, -0.54, 0.0),
    (0.889, 0.0, 0.138, 0.0, 0.0, -0.66, 0.0),
    (0.799, 0.0, 0.155, 0.0, 0.0, -0.55, 0.0),
    (0.797, 0.0, 0.151, 0.0, 0.0, -0.55, 0.0),
    (0.996, 0.0, 0.184, 0.0, -0.212, -0.66, 0.34),
    (1.014, 0.0, 0.191, 0.0, -0.280, -0.69, 0.44),
    (0.784, 0.0, 0.166, 0.0, -0.209, -0.53, 0.38),
    (0.536, 0.0, 0.176, -0.029, -0.163, 0.0, 0.27),
    (0.251, 0.0, 0.106, -0.022, 0.0, 0.0, 0.0),
    (0.125, 0.0, 0.046, -0.012, 0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
)
ISHERWOOD_C = (  # C0 C1 C2 C3 C4 C5
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.0596, 0.061, 0.0, 0.0, 0.0, -0.074),
    (0.1106, 0.204, 0.0, 0.0, 0.0, -0.170),
    (0.2258, 0.245, 0.0, 0.0, 0.0, -0.380),
    (0.2017, 0.457, 0.0, 0.0067, 0.0, -0.472),
    (0.1759, 0.573, 0.0, 0.0118, 0.0, -0.523),
    (0.1925, 0.480, 0.0, 0.0115, 0.0, -0.546),
    (0.2133, 0.315, 0.0, 0.0081, 0.0, -0.526),
    (0.1827, 0.254, 0.0, 0.0053, 0.0, -0.443),
    (0.2627, 0.0, 0.0, 0.0, 0.0, -0.508),
    (0.2102, 0.0, -0.0195, 0.0, 0.0335, -0.492),
    (0.1567, 0.0, -0.0258, 0.0, 0.0497, -0.457),
    (0.0801, 0.0, -0.0311, 0.0, 0.0740, -0.396),
    (-0.0189, 0.0, -0.0488, 0.0101, 0.1128, -0.420),
    (0.0256, 0.0, -0.0422, 0.0100, 0.0889, -0.463),
    (0.0552, 0.0, -0.0381, 0.0109, 0.0689, -0.476),
    (0.0881, 0.0, -0.0306, 0.0091, 0.0366, -0.415),
    (0.0851, 0.0, -0.0122, 0.0025, 0.0, -0.220),
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
)

# The windage section of a ship file: key -> (Windage field, unit it is converted to, low, high).
WINDAGE_KEYS = {
    "A_L": ("lateral_area_m2", "m^2", 1.0, 1e5),
    "A_T": ("frontal_area_m2", "m^2", 1.0, 1e5),
    "A_SS": ("superstructure_area_m2", "m^2", 0.0, 1e5),
    "S": ("perimeter_m", "m", 1.0, 1e4),
    "C": ("centroid_from_bow_m", "m", 0.0, 1e3),
    "masts": ("masts", "1", 0.0, 10.0),
    "rho_air": ("rho_air_kg_m3", "kg/m^3", 0.5, 1.5),
}


@dataclass(frozen=True)
class Windage:
    """The above-water geometry of Isherwood's regression: areas (m^2), lengths (m), air density."""

    lateral_area_m2: float         # A_L, the side's projected area
    frontal_area_m2: float         # A_T, the transverse (head-on) projected area
    superstructure_area_m2: float  # A_SS, the superstructure's share of A_L
    perimeter_m: float             # S, the lateral outline without waterline, masts, ventilators
    centroid_from_bow_m: float     # C, of the lateral area
    masts: float                   # M, groups of masts or kingposts seen from the side
    rho_air_kg_m3: float


def read_windage(table: dict, sources: dict, path: str | Path) -> Windage:
    """Return the Windage of a ship file's [windage] table (each entry {value, unit, source}).

    Parameters
    ----------
    table : dict
        The file's [windage] table: A_L, A_T, A_SS (m^2), S, C (m), M (1) and rho_air (kg/m^3), each
        ``{value, unit, source}`` within its plausible range (``WINDAGE_KEYS``).
    sources : dict
        The file's [sources] table: every entry's source must be listed there.
    path : str or Path
        The file, named in every refusal.

    Returns
    -------
    Windage
        The above-water geometry and the air density.

    Raises
    ------
    InputError
        For a missing or unknown key, a wrong unit, a value outside its range, an unlisted source,
        or A_SS larger than A_L (the message names the file, the key and the value).
    """
    check_keys(table, tuple(WINDAGE_KEYS), path, "windage")
    fields = {}
    for key, (field, unit, low, high) in WINDAGE_KEYS.items():
        if isinstance(table[key], dict) and table[key].get("source") not in sources:
            raise validate.InputError(f"{path}: '{key}' cites source {table[key].get('source')!r}, "
                                      f"which is not listed in [sources]")
        value = entry_value(table, key, path, unit=unit)
        fields[field] = validate.in_range(f"{path}: '{key}'", value, low, high, "" if unit == "1" else unit)
    if fields["superstructure_area_m2"] > fields["lateral_area_m2"]:
        raise validate.InputError(f"{path}: 'A_SS' = {fields['superstructure_area_m2']:g} m^2 must not "
                                  f"exceed 'A_L' = {fields['lateral_area_m2']:g} m^2 (it is a part of it)")
    return Windage(**fields)


def regression_parameters(windage: Windage, L_m: float, B_m: float) -> tuple[float, ...]:
    """Return Isherwood's parameters (2A_L/L^2, 2A_T/B^2, L/B, S/L, C/L, M, A_SS/A_L) as a tuple.

    Parameters
    ----------
    windage : Windage
        The ship's above-water geometry.
    L_m, B_m : float
        Length and beam in m (> 0).

    Returns
    -------
    tuple of float
        The seven nondimensional parameters, in that order.
    """
    w = windage
    return (2 * w.lateral_area_m2 / L_m**2, 2 * w.frontal_area_m2 / B_m**2, L_m / B_m, w.perimeter_m / L_m,
            w.centroid_from_bow_m / L_m, w.masts, w.superstructure_area_m2 / w.lateral_area_m2)


def coefficient_table(windage: Windage, L_m: float, B_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return (C_X, C_Y, C_N): arrays over ISHERWOOD_ANGLES_DEG of Isherwood's coefficients.

    Parameters
    ----------
    windage, L_m, B_m : Windage, float, float
        As for :func:`regression_parameters`.

    Returns
    -------
    tuple of numpy.ndarray
        C_X, C_Y and C_N at the relative wind angles 0, 10, ..., 180 deg (19 values each).
    """
    al, at, lb, sl, cl, m, ss = regression_parameters(windage, L_m, B_m)
    cx = np.array(ISHERWOOD_A) @ np.array([1.0, al, at, lb, sl, cl, m])
    cy = np.array(ISHERWOOD_B) @ np.array([1.0, al, at, lb, sl, cl, ss])
    cn = np.array(ISHERWOOD_C) @ np.array([1.0, al, at, lb, sl, cl])
    return cx, cy, cn


@dataclass(frozen=True)
class WindLoads:
    """A ship's wind loads, ready for the right-hand side: the coefficient curves and the areas."""

    cx: tuple
    cy: tuple
    cn: tuple
    q_factor_x: float   # rho_air / 2 * A_T (N per (m/s)^2)
    q_factor_yn: float  # rho_air / 2 * A_L
    L_m: float

    def body_loads(self, ua: float, va: float) -> tuple[float, float, float]:
        """Return (X, Y, N) in N, N, N m from the relative wind (ua, va) in m/s, body axes.

        (ua, va) is the air's velocity relative to the ship (x forward, y to starboard); the wind
        comes from gamma = atan2(-va, -ua): 0 ahead, +90 deg the starboard beam.

        Parameters
        ----------
        ua, va : float
            The relative wind's components in m/s, body axes.

        Returns
        -------
        tuple of float
            X (N, positive forward), Y (N, positive to starboard), N (N m, positive bow to starboard).
        """
        v2 = ua * ua + va * va
        if v2 == 0.0:
            return 0.0, 0.0, 0.0
        gamma = math.degrees(math.atan2(-va, -ua))
        side = 1.0 if gamma >= 0 else -1.0
        g = abs(gamma)
        k = min(int(g // 10), 17)
        f = (g - 10 * k) / 10
        cx = self.cx[k] + f * (self.cx[k + 1] - self.cx[k])
        cy = self.cy[k] + f * (self.cy[k + 1] - self.cy[k])
        cn = self.cn[k] + f * (self.cn[k + 1] - self.cn[k])
        # Isherwood's X is a resistance and his Y, N push to leeward: from starboard, that is port.
        return (-cx * self.q_factor_x * v2, -side * cy * self.q_factor_yn * v2,
                -side * cn * self.q_factor_yn * v2 * self.L_m)


class ShipWithWindage(Protocol):
    """What :func:`wind_loads` reads of a ``ship.Ship`` (ship.py reads its windage with this module,
    so this one does not import it)."""

    @property
    def name(self) -> str: ...
    @property
    def L_m(self) -> float: ...
    @property
    def B_m(self) -> float: ...


def wind_loads(ship: ShipWithWindage) -> WindLoads:
    """Return the WindLoads of ship, or raise InputError if its data file has no [windage].

    Parameters
    ----------
    ship : Ship
        The ship, with the windage of its data file.

    Returns
    -------
    WindLoads
        The coefficient curves and the dynamic-pressure factors of its areas.

    Raises
    ------
    InputError
        If the ship has no windage.
    """
    windage = getattr(ship, "windage", None)
    if windage is None:
        raise validate.InputError(f"the ship {ship.name!r} has no windage: add a [windage] table to its "
                                  f"data file (see data/vlcc.toml) to run it in a wind")
    cx, cy, cn = coefficient_table(windage, ship.L_m, ship.B_m)
    half_rho = 0.5 * windage.rho_air_kg_m3
    return WindLoads(cx=tuple(cx.tolist()), cy=tuple(cy.tolist()), cn=tuple(cn.tolist()),
                     q_factor_x=half_rho * windage.frontal_area_m2,
                     q_factor_yn=half_rho * windage.lateral_area_m2, L_m=ship.L_m)
