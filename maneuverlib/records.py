"""Assignment M1: evaluate a full-scale trial record with the same metrics as the simulator.

A record is a CSV file (``#`` lines are comments) with columns:

- ``time_s`` (required, strictly increasing);
- a position: ``lat_deg`` and ``lon_deg`` (GNSS), or ``north_m`` and ``east_m`` (local metres);
- ``heading_deg`` (required; wrapping at 360 deg is handled);
- optional ``rudder_deg`` (positive to port, as in the course) and ``speed_kn``.

GNSS positions are converted to a local east-north plane tangent to the WGS-84 ellipsoid at the
first fix. The horizontal error of that plane grows like d^3 / (6 R^2): under a millimetre within
5 km of the first fix, far below GNSS noise.
"""
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.signal import savgol_filter

from .geometry import overshoot_angles, turning_geometry

WGS84_A = 6378137.0                 # semi-major axis, m
WGS84_F = 1 / 298.257223563         # flattening
WGS84_E2 = WGS84_F * (2 - WGS84_F)  # first eccentricity squared


class RecordError(ValueError):
    """A trial record that cannot be evaluated; the message says what is wrong and where."""


def _ecef(lat_deg, lon_deg):
    """Return Earth-centred coordinates (m) of points on the WGS-84 ellipsoid (height 0)."""
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    n = WGS84_A / np.sqrt(1 - WGS84_E2 * np.sin(lat) ** 2)
    return np.stack([n * np.cos(lat) * np.cos(lon), n * np.cos(lat) * np.sin(lon),
                     n * (1 - WGS84_E2) * np.sin(lat)])


def to_local_metres(lat_deg, lon_deg, lat0_deg=None, lon0_deg=None):
    """Return (north_m, east_m) of GNSS fixes in the plane tangent to WGS-84 at (lat0, lon0)
    (default: the first fix)."""
    lat_deg, lon_deg = np.asarray(lat_deg, float), np.asarray(lon_deg, float)
    lat0 = lat_deg[0] if lat0_deg is None else lat0_deg
    lon0 = lon_deg[0] if lon0_deg is None else lon0_deg
    d = _ecef(lat_deg, lon_deg) - _ecef(np.array([lat0]), np.array([lon0]))
    phi, lam = math.radians(lat0), math.radians(lon0)
    east = -math.sin(lam) * d[0] + math.cos(lam) * d[1]
    north = (-math.sin(phi) * math.cos(lam) * d[0] - math.sin(phi) * math.sin(lam) * d[1]
             + math.cos(phi) * d[2])
    return north, east


def to_lat_lon(north_m, east_m, lat0_deg, lon0_deg):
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


@dataclass(frozen=True)
class Record:
    """A cleaned trial record: a DataFrame indexed by time (s) with north_m, east_m, heading_deg
    (unwrapped, smoothed), and rudder_deg / speed_kn where the file had them."""

    data: pd.DataFrame
    source: str


def read_record(path, max_gap_s=5.0, smooth_s=15.0):
    """Return a Record read from a CSV trial file: validated, in local metres, resampled at the
    median sample interval (across short dropouts) and smoothed with a Savitzky-Golay filter.

    Raises RecordError for missing columns, non-numeric values, non-monotonic time, or gaps
    longer than max_gap_s.
    """
    try:
        raw = pd.read_csv(path, comment="#")
    except FileNotFoundError:
        raise RecordError(f"trial record not found: {path}") from None
    return clean_record(raw, str(path), max_gap_s=max_gap_s, smooth_s=smooth_s)


def clean_record(raw, source="record", max_gap_s=5.0, smooth_s=15.0):
    """Return a Record from a raw DataFrame of a trial (see read_record)."""
    columns = set(raw.columns)
    missing = [c for c in ("time_s", "heading_deg") if c not in columns]
    has_gnss = {"lat_deg", "lon_deg"} <= columns
    has_local = {"north_m", "east_m"} <= columns
    if not (has_gnss or has_local):
        missing.append("lat_deg + lon_deg (or north_m + east_m)")
    if missing:
        raise RecordError(f"{source}: missing column(s): {', '.join(missing)}; found {sorted(columns)}")
    used = ["time_s", "heading_deg"] + (["lat_deg", "lon_deg"] if has_gnss else ["north_m", "east_m"])
    used += [c for c in ("rudder_deg", "speed_kn") if c in columns]
    frame = raw[used].apply(pd.to_numeric, errors="coerce")
    bad = frame.isna().any(axis=1)
    if bad.any():
        row = int(np.flatnonzero(bad.values)[0])
        column = frame.columns[frame.iloc[row].isna()][0]
        raise RecordError(f"{source}: row {row + 1} has a missing or non-numeric '{column}' value")
    t = frame["time_s"].to_numpy()
    steps = np.diff(t)
    if np.any(steps <= 0):
        k = int(np.flatnonzero(steps <= 0)[0])
        raise RecordError(f"{source}: time_s must increase: {t[k]} s is followed by {t[k + 1]} s "
                          f"(row {k + 2})")
    if np.any(steps > max_gap_s):
        k = int(np.argmax(steps))
        raise RecordError(f"{source}: a gap of {steps[k]:.1f} s after t = {t[k]} s is longer than "
                          f"max_gap_s = {max_gap_s} s")
    if has_gnss:
        north, east = to_local_metres(frame["lat_deg"], frame["lon_deg"])
    else:
        north, east = frame["north_m"].to_numpy(), frame["east_m"].to_numpy()
    heading = np.degrees(np.unwrap(np.radians(frame["heading_deg"].to_numpy())))  # 359 -> 361, not 1
    dt = float(np.median(steps))
    grid = np.arange(t[0], t[-1] + 1e-9, dt)
    window = max(5, int(round(smooth_s / dt)) | 1)  # odd number of samples
    out = {"north_m": np.interp(grid, t, north), "east_m": np.interp(grid, t, east),
           "heading_deg": np.interp(grid, t, heading)}
    for c in ("rudder_deg", "speed_kn"):
        if c in frame:
            out[c] = np.interp(grid, t, frame[c].to_numpy())
    for c in ("north_m", "east_m", "heading_deg"):
        out[c] = savgol_filter(out[c], window, 3)
    return Record(pd.DataFrame(out, index=pd.Index(grid, name="t_s")), source)


def _crossing(t, values, level):
    """Return the first time at which values crosses level, by linear interpolation."""
    above = values >= level
    k = np.flatnonzero(above[1:] != above[:-1])
    if len(k) == 0:
        return None
    k = k[0]
    return float(t[k] + (level - values[k]) * (t[k + 1] - t[k]) / (values[k + 1] - values[k]))


def _interp(record, t, column):
    """Return a record column at time t by linear interpolation."""
    return float(np.interp(t, record.data.index, record.data[column]))


def execute_time(record, threshold_deg=2.0, approach_s=20.0):
    """Return the rudder execute time (s): the rudder first departs from its approach mean by more
    than threshold_deg. A constant offset of the rudder sensor cancels out."""
    if "rudder_deg" not in record.data:
        raise RecordError(f"{record.source}: no rudder_deg column: give execute_s explicitly")
    rudder = record.data["rudder_deg"]
    t0 = rudder.index[0]
    base = rudder.loc[t0:t0 + approach_s].mean()
    moved = np.flatnonzero(np.abs(rudder.to_numpy() - base) > threshold_deg)
    if len(moved) == 0:
        raise RecordError(f"{record.source}: the rudder never moves more than {threshold_deg} deg")
    k = moved[0]
    t, r = rudder.index.to_numpy(), rudder.to_numpy() - base
    # back to where the ramp started: linear extrapolation of the first two moving samples
    slope = (r[k + 1] - r[k]) / (t[k + 1] - t[k])
    return float(t[k] - r[k] / slope) if slope else float(t[k])


def circle_metrics(record, execute_s=None):
    """Return the turning-circle metrics of a record (same names as maneuverlib.circle_test)."""
    execute = execute_time(record) if execute_s is None else float(execute_s)
    d = record.data
    t = d.index.to_numpy()
    psi_e = _interp(record, execute, "heading_deg")
    change = d["heading_deg"].to_numpy() - psi_e
    turn = -1.0 if change[-1] < 0 else 1.0
    times = {}
    for angle in (90, 180):
        times[angle] = _crossing(t, turn * change, angle)
        if times[angle] is None:
            raise RecordError(f"{record.source}: the heading never changes by {angle} deg")
    at = {k: (_interp(record, v, "north_m"), _interp(record, v, "east_m")) for k, v in times.items()}
    metrics = turning_geometry(_interp(record, execute, "north_m"), _interp(record, execute, "east_m"),
                               math.radians(psi_e), *at[90], *at[180], turn)
    metrics.update(time_to_90_s=times[90] - execute, time_to_180_s=times[180] - execute,
                   execute_s=execute)
    return metrics


def zigzag_metrics(record, heading_deg=10.0, execute_s=None, fit_s=20.0):
    """Return the zig-zag metrics of a record (same names as maneuverlib.zigzag_test).

    Each heading extreme is located by a parabola fitted to the samples within fit_s seconds.
    """
    execute = execute_time(record) if execute_s is None else float(execute_s)
    psi0 = _interp(record, execute, "heading_deg")
    d = record.data.loc[execute:]
    t, heading = d.index.to_numpy(), d["heading_deg"].to_numpy()
    change = heading - psi0
    side = -1.0 if change[np.flatnonzero(np.abs(change) > 1.0)[0]] < 0 else 1.0
    reversals, extremes, start = [], [], 0
    while True:
        tr = _crossing(t[start:], side * change[start:], heading_deg)
        if tr is None:
            break
        reversals.append(tr)
        k = int(np.searchsorted(t, tr))
        nxt = _crossing(t[k:], -side * change[k:], heading_deg)  # the next reversal, if any
        end = len(t) if nxt is None else int(np.searchsorted(t, nxt))
        segment = side * change[k:end]
        j = int(np.argmax(segment))
        if 0 < j < len(segment) - 1:
            # The extreme of a flat, noisy peak: fit a parabola to the samples within +-fit_s.
            near = np.abs(t[k:end] - t[k + j]) <= fit_s
            a, b, c = np.polyfit(t[k:end][near] - t[k + j], segment[near], 2)
            if a < 0:
                shift = -b / (2 * a)
                extremes.append((t[k + j] + shift, side * (c - b * b / (4 * a))))
        start, side = k, -side
        if nxt is None:
            break
    # The last reversal is only complete if the record shows its extreme inside the record.
    overshoots = overshoot_angles([math.radians(e) for _, e in extremes], 0.0, math.radians(heading_deg))
    return {"overshoots_deg": overshoots,
            "initial_turning_time_s": reversals[0] - execute if reversals else float("nan"),
            "time_to_check_yaw_s": [te - tr for (te, _), tr in zip(extremes, reversals)],
            "period_s": reversals[2] - reversals[0] if len(reversals) >= 3 else float("nan"),
            "reversal_times_s": [r - execute for r in reversals], "execute_s": execute}

