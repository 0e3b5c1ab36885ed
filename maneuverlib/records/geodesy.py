"""GNSS fixes to a local plane and back: the WGS-84 ellipsoid and its tangent plane at a fix.

The horizontal error of the tangent plane grows like d^3 / (6 R^2): under a millimetre within 5 km
of the first fix, far below GNSS noise.
"""
import math

import numpy as np
from numpy.typing import ArrayLike

from .. import validate
from ..validate import InputError

WGS84_A = 6378137.0                 # semi-major axis, m
WGS84_F = 1 / 298.257223563         # flattening
WGS84_E2 = WGS84_F * (2 - WGS84_F)  # first eccentricity squared


def _ecef(lat_deg, lon_deg):
    """Return Earth-centred coordinates (m) of points on the WGS-84 ellipsoid (height 0)."""
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    n = WGS84_A / np.sqrt(1 - WGS84_E2 * np.sin(lat) ** 2)
    return np.stack([n * np.cos(lat) * np.cos(lon), n * np.cos(lat) * np.sin(lon),
                     n * (1 - WGS84_E2) * np.sin(lat)])


def _degrees(name, values, limit):
    """Return values as a 1-d float array of at least one angle within +-limit deg, or raise InputError."""
    try:
        array = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a sequence of numbers, got {validate.shown(values)}") from None
    if array.ndim != 1 or array.size == 0:
        raise InputError(f"{name} must be a sequence of at least one number, got {validate.shown(values)}")
    bad = np.flatnonzero(~(np.abs(array) <= limit))  # nan is bad too
    if len(bad):
        k = int(bad[0])
        raise InputError(f"{name}[{k}] must be between {-limit:g} and {limit:g} deg, got {float(array[k])!r}")
    return array


def to_local_metres(lat_deg: ArrayLike, lon_deg: ArrayLike, lat0_deg: float | None = None,
                    lon0_deg: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Return (north_m, east_m) of GNSS fixes in the plane tangent to WGS-84 at (lat0, lon0)
    (default: the first fix)."""
    lat, lon = _degrees("lat_deg", lat_deg, 90.0), _degrees("lon_deg", lon_deg, 180.0)
    if lat.shape != lon.shape:
        raise InputError(f"lat_deg and lon_deg must hold as many fixes, got {lat.size} and {lon.size}")
    lat0 = lat[0] if lat0_deg is None else validate.in_range("lat0_deg", lat0_deg, -90.0, 90.0, "deg")
    lon0 = lon[0] if lon0_deg is None else validate.in_range("lon0_deg", lon0_deg, -180.0, 180.0, "deg")
    d = _ecef(lat, lon) - _ecef(np.array([lat0]), np.array([lon0]))
    phi, lam = math.radians(lat0), math.radians(lon0)
    east = -math.sin(lam) * d[0] + math.cos(lam) * d[1]
    north = (-math.sin(phi) * math.cos(lam) * d[0] - math.sin(phi) * math.sin(lam) * d[1]
             + math.cos(phi) * d[2])
    return north, east


def to_lat_lon(north_m: ArrayLike, east_m: ArrayLike, lat0_deg: float, lon0_deg: float) -> tuple[np.ndarray,
               np.ndarray]:
    """Return (lat_deg, lon_deg) of local tangent-plane points (the inverse of to_local_metres)."""
    north, east = np.asarray(north_m, float), np.asarray(east_m, float)
    phi, lam = math.radians(lat0_deg), math.radians(lon0_deg)
    origin = _ecef(np.array([lat0_deg]), np.array([lon0_deg]))[:, 0]
    x = origin[0] - math.sin(lam) * east - math.sin(phi) * math.cos(lam) * north
    y = origin[1] + math.cos(lam) * east - math.sin(phi) * math.sin(lam) * north
    z = origin[2] + math.cos(phi) * north
    # Iterate the geodetic latitude (Bowring-free fixed point; a few steps reach 1e-12 rad).
    lon = np.arctan2(y, x)
    p = np.hypot(x, y)
    lat = np.arctan2(z, p * (1 - WGS84_E2))
    for _ in range(6):
        n = WGS84_A / np.sqrt(1 - WGS84_E2 * np.sin(lat) ** 2)
        lat = np.arctan2(z + WGS84_E2 * n * np.sin(lat), p)
    # Points on the tangent plane lie slightly above the ellipsoid; we keep their latitude/longitude.
    return np.degrees(lat), np.degrees(lon)
