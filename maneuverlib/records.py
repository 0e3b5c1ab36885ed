"""Assignment M1: evaluate a measured trial record with the same metrics as the simulator.

A record is a CSV file (``#`` lines are comments) with columns:

- ``time_s`` (required, strictly increasing);
- a position: ``lat_deg`` and ``lon_deg`` (GNSS), or ``north_m`` and ``east_m`` (local metres);
- ``heading_deg`` (required; wrapping at 360 deg is handled);
- optional ``rudder_deg`` (positive to port, as in the course) and ``speed_kn``.

GNSS positions are converted to a local east-north plane tangent to the WGS-84 ellipsoid at the
first fix. The horizontal error of that plane grows like d^3 / (6 R^2): under a millimetre within
5 km of the first fix, far below GNSS noise.

The evaluation (docs/model.md §12) smooths the record with a window taken from its own sampling
and time scale, finds the execute as the start of the rudder movement to the maneuver's commanded
angle, searches every crossing after the execute only, and checks the numbers before returning them.
"""
import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.ndimage import median_filter
from scipy.optimize import least_squares
from scipy.signal import lfilter, savgol_filter

from .geometry import overshoot_angles, turning_geometry
from .maneuvers import Mark
from .units import knots_to_m_s

WGS84_A = 6378137.0                 # semi-major axis, m
WGS84_F = 1 / 298.257223563         # flattening
WGS84_E2 = WGS84_F * (2 - WGS84_F)  # first eccentricity squared

MIN_ROWS = 20                # below this no smoothing window and no approach can be told apart
TURN_FOR_WINDOW_DEG = 10.0   # the smoothing window: the time to turn this much at the record's top yaw rate
MIN_WINDOW_SAMPLES = 7
MAX_SMOOTH_SAMPLES = 101     # longer windows are applied on a block-averaged copy (cost O(N), not O(N W))
MAX_ADVANCE_L = 10.0         # plausible upper limits in ship lengths (the IMO limits are 4.5 L and 5 L)
MAX_TACTICAL_DIAMETER_L = 15.0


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
    """A cleaned trial record on a uniform time grid (index ``t_s``).

    Columns: ``north_m``, ``east_m``, ``heading_deg`` (unwrapped), ``rudder_deg`` and ``speed_kn``
    where the file had them - smoothed - and the same signals before smoothing as ``raw_*``.
    ``dt_s`` is the grid step and ``smooth_s`` the smoothing window, both in seconds.
    """

    data: pd.DataFrame
    source: str
    dt_s: float = float("nan")
    smooth_s: float = float("nan")


def read_record(path, max_gap_s=5.0, smooth_s=None):
    """Return a Record read from a CSV trial file (see clean_record).

    Raises RecordError with a one-line message for a missing, empty or malformed file.
    """
    try:
        raw = pd.read_csv(path, comment="#")
    except FileNotFoundError:
        raise RecordError(f"trial record not found: {path}") from None
    except pd.errors.EmptyDataError:
        raise RecordError(f"{path}: the file is empty: no header line and no data rows") from None
    except pd.errors.ParserError as error:
        raise RecordError(f"{path}: not a CSV table: {str(error).splitlines()[0]}") from None
    return clean_record(raw, str(path), max_gap_s=max_gap_s, smooth_s=smooth_s)


def _first_bad(mask, frame):
    """Return (row number from 1, column name) of the first True cell of a boolean DataFrame."""
    row = int(np.flatnonzero(mask.any(axis=1).to_numpy())[0])
    return row + 1, mask.columns[mask.iloc[row].to_numpy()][0]


def _course_agreement_deg(t, north, east, heading_deg):
    """Return the median angle (deg) between the track's course over ground and the heading, using
    samples where the ship moves, or nan when the track is too short to tell."""
    if len(t) < 5:
        return float("nan")
    if len(t) > 4000:  # a few thousand samples tell the course as well as a million
        pick = np.linspace(0, len(t) - 1, 4001).astype(int)
        t, north, east, heading_deg = t[pick], north[pick], east[pick], heading_deg[pick]
    step = max(1, len(t) // 200)  # course over ground between samples a few per cent of the record apart
    dn, de = north[step:] - north[:-step], east[step:] - east[:-step]
    moved = np.hypot(dn, de)
    if not np.any(moved > 0):
        return float("nan")
    keep = moved > 0.5 * np.median(moved[moved > 0])
    if keep.sum() < 5:
        return float("nan")
    cog = np.arctan2(de, dn)[keep]
    psi = np.radians(0.5 * (heading_deg[step:] + heading_deg[:-step]))[keep]
    diff = np.angle(np.exp(1j * (cog - psi)))
    return float(np.degrees(np.median(np.abs(diff))))


def _odd(n):
    """Return the odd integer nearest above or at n."""
    n = int(math.ceil(n))
    return n if n % 2 else n + 1


def _smooth(values, window, polyorder=3):
    """Return values smoothed by a Savitzky-Golay filter of window samples (odd); long windows are
    applied to a block-averaged copy and interpolated back, which keeps the cost linear in N."""
    n = len(values)
    window = min(window, n - 1 if n % 2 == 0 else n)
    if window <= polyorder + 1:
        return np.asarray(values, float).copy()
    if window <= MAX_SMOOTH_SAMPLES:
        return savgol_filter(values, window, polyorder)
    block = window // (MAX_SMOOTH_SAMPLES // 2)
    m = n // block
    coarse = values[: m * block].reshape(m, block).mean(axis=1)
    tc = (np.arange(m) + 0.5) * block - 0.5
    coarse = savgol_filter(coarse, _odd(window / block), polyorder)
    return np.interp(np.arange(n), tc, coarse)


def smoothing_window_s(t_s, heading_deg):
    """Return the smoothing window (s) of a record: the time the ship needs to turn
    TURN_FOR_WINDOW_DEG at its top yaw rate, at least MIN_WINDOW_SAMPLES samples.

    The top yaw rate is read from a heading pre-smoothed over 5 % of the record, so the window
    follows the record's own time scale: a Froude-scaled model record gets the same window in
    samples as the full-scale one.
    """
    t = np.asarray(t_s, float)
    dt = float(np.median(np.diff(t)))
    n = len(t)
    pre = max(MIN_WINDOW_SAMPLES, _odd(0.05 * n))
    clean = median_filter(np.asarray(heading_deg, float), size=5, mode="nearest")
    rate = np.gradient(_smooth(clean, pre), dt)
    top = float(np.max(np.abs(rate[pre // 2: n - pre // 2]))) if n > pre else 0.0
    floor = MIN_WINDOW_SAMPLES * dt
    if top <= 0:
        return floor
    return float(min(max(TURN_FOR_WINDOW_DEG / top, floor), (t[-1] - t[0]) / 6))


def clean_record(raw, source="record", max_gap_s=5.0, smooth_s=None):
    """Return a Record from a raw DataFrame of a trial: validated, in local metres, resampled at the
    median sample interval (across short dropouts) and smoothed with a Savitzky-Golay filter over
    smooth_s seconds (default: smoothing_window_s of the record).

    Raises RecordError (one line, naming the row and column) for: no data rows, too few rows,
    missing columns, non-numeric or infinite values, time not increasing, gaps longer than
    max_gap_s, latitude or longitude out of range or swapped, time that looks like tenths or
    milliseconds of a second, heading or rudder that look like radians.
    """
    if len(raw) == 0:
        raise RecordError(f"{source}: only a header line, no data rows")
    columns = set(raw.columns)
    missing = [c for c in ("time_s", "heading_deg") if c not in columns]
    has_gnss = {"lat_deg", "lon_deg"} <= columns
    has_local = {"north_m", "east_m"} <= columns
    if not (has_gnss or has_local):
        missing.append("lat_deg + lon_deg (or north_m + east_m)")
    if missing:
        raise RecordError(f"{source}: missing column(s): {', '.join(missing)}; found {sorted(columns)}")
    position = ["lat_deg", "lon_deg"] if has_gnss else ["north_m", "east_m"]
    used = ["time_s", "heading_deg"] + position + [c for c in ("rudder_deg", "speed_kn") if c in columns]
    frame = raw[used]
    text = [c for c in used if not pd.api.types.is_numeric_dtype(frame[c])]
    if text:  # only columns that are not numbers already need converting (and a copy)
        frame = frame.assign(**{c: pd.to_numeric(frame[c], errors="coerce") for c in text})
    if frame.isna().to_numpy().any():
        row, column = _first_bad(frame.isna(), frame)
        raise RecordError(f"{source}: row {row} has a missing or non-numeric '{column}' value")
    infinite = pd.DataFrame(np.isinf(frame.to_numpy()), columns=frame.columns)
    if infinite.to_numpy().any():
        row, column = _first_bad(infinite, frame)
        raise RecordError(f"{source}: row {row}, column '{column}': {frame[column].iloc[row - 1]} is not "
                          "a finite number")
    if len(frame) < MIN_ROWS:
        raise RecordError(f"{source}: only {len(frame)} data rows; smoothing and execute detection need "
                          f"at least {MIN_ROWS}")
    if has_gnss:
        _check_lat_lon(frame, source)
    t = frame["time_s"].to_numpy()
    steps = np.diff(t)
    if np.any(steps <= 0):
        k = int(np.flatnonzero(steps <= 0)[0])
        raise RecordError(f"{source}: time_s must increase: {t[k]} s is followed by {t[k + 1]} s "
                          f"(row {k + 2})")
    dt = float(np.median(steps))
    if has_gnss:
        north, east = to_local_metres(frame["lat_deg"], frame["lon_deg"])
    else:
        north, east = frame["north_m"].to_numpy(), frame["east_m"].to_numpy()
    _check_time_unit(t, north, east, frame, source)
    if np.any(steps > max_gap_s):
        k = int(np.argmax(steps))
        raise RecordError(f"{source}: a gap of {steps[k]:.1f} s after t = {t[k]} s (row {k + 1}) is longer "
                          f"than max_gap_s = {max_gap_s} s")
    heading_in = frame["heading_deg"].to_numpy()
    heading = np.degrees(np.unwrap(np.radians(heading_in)))  # 359 -> 361, not 1
    if has_gnss:
        swapped_ne = to_local_metres(frame["lon_deg"], frame["lat_deg"])
    else:
        swapped_ne = (east, north)
    _check_angles(t, north, east, heading_in, heading, frame, position, source, swapped_ne)
    grid = t[0] + dt * np.arange(int(math.floor((t[-1] - t[0]) / dt + 1e-9)) + 1)
    uniform = len(grid) == len(t) and np.allclose(grid, t, rtol=0, atol=1e-6 * dt)

    def resample(values):
        return np.asarray(values, float) if uniform else np.interp(grid, t, values)
    out = {"raw_north_m": resample(north), "raw_east_m": resample(east), "raw_heading_deg": resample(heading)}
    for c in ("rudder_deg", "speed_kn"):
        if c in frame:
            out[f"raw_{c}"] = resample(frame[c].to_numpy())
    window_s = smoothing_window_s(grid, out["raw_heading_deg"]) if smooth_s is None else float(smooth_s)
    window = max(MIN_WINDOW_SAMPLES, _odd(window_s / dt))
    if len(grid) < 4 * window:
        raise RecordError(f"{source}: {len(grid)} samples are fewer than the {4 * window} that a smoothing "
                          f"window of {window} samples ({window * dt:.3g} s) needs")
    smoothed = {c: _smooth(out[f"raw_{c}"], window) for c in ("north_m", "east_m", "heading_deg")}
    if "raw_rudder_deg" in out:
        # The rudder moves faster than the ship turns: a shorter window, after a median that drops spikes.
        r_window = max(5, _odd(window / 3))
        smoothed["rudder_deg"] = _smooth(median_filter(out["raw_rudder_deg"], size=3, mode="nearest"),
                                         r_window, 2)
    if "raw_speed_kn" in out:
        smoothed["speed_kn"] = _smooth(out["raw_speed_kn"], window)
    data = pd.DataFrame({**smoothed, **out}, index=pd.Index(grid, name="t_s"))
    return Record(data, source, dt_s=dt, smooth_s=window * dt)


def _check_lat_lon(frame, source):
    """Raise RecordError when latitudes or longitudes are out of range or look swapped."""
    lat, lon = frame["lat_deg"].to_numpy(), frame["lon_deg"].to_numpy()
    bad_lat = np.flatnonzero(np.abs(lat) > 90)
    if np.mean(np.abs(lat) > 90) > 0.5 and np.all(np.abs(lon) <= 90) and np.all(np.abs(lat) <= 180):
        k = bad_lat[0]
        raise RecordError(f"{source}: row {k + 1}, column 'lat_deg': {lat[k]} is outside -90 to 90 deg while "
                          "every lon_deg is inside it: lat_deg and lon_deg look swapped")
    if len(bad_lat):
        k = bad_lat[0]
        raise RecordError(f"{source}: row {k + 1}, column 'lat_deg': {lat[k]} is outside -90 to 90 deg")
    bad_lon = np.flatnonzero(np.abs(lon) > 180)
    if len(bad_lon):
        k = bad_lon[0]
        raise RecordError(f"{source}: row {k + 1}, column 'lon_deg': {lon[k]} is outside -180 to 180 deg")


def _check_time_unit(t, north, east, frame, source):
    """Raise RecordError when time_s looks like tenths of a second or milliseconds."""
    found = None
    if "speed_kn" in frame and (t[-1] - t[0]) > 0:
        logged = knots_to_m_s(float(np.mean(frame["speed_kn"])))
        track = np.sum(np.hypot(np.diff(north), np.diff(east))) / (t[-1] - t[0])
        ratio = logged / track if track > 0 else float("nan")
        for factor, unit in ((10.0, "tenths of a second"), (1000.0, "milliseconds")):
            if 0.6 * factor < ratio < 1.6 * factor:
                found = (factor, unit, f"the track gives {track:.3g} m/s but speed_kn says {logged:.3g} m/s "
                                       f"({ratio:.0f} times more)")
                break
    elif np.median(np.diff(t)) >= 20:
        found = (1000.0, "milliseconds", f"the samples are {np.median(np.diff(t)):g} apart")
    if found:
        factor, unit, hint = found
        raise RecordError(f"{source}: column 'time_s' looks like {unit} ({hint}); divide it by {factor:g} "
                          "to get seconds")


def _check_angles(t, north, east, heading_in, heading, frame, position, source, swapped_ne):
    """Raise RecordError when heading or rudder look like radians, or the positions look swapped."""
    as_given = _course_agreement_deg(t, north, east, heading)
    if np.max(np.abs(heading_in)) <= 2 * math.pi + 0.01:
        as_radians = _course_agreement_deg(t, north, east, np.degrees(np.unwrap(heading_in)))
        if as_radians < 30 and not as_given < 30:
            k = int(np.argmax(np.abs(heading_in)))
            raise RecordError(f"{source}: column 'heading_deg' looks like radians (row {k + 1}: {heading_in[k]:.3g}; "
                              "the track's course matches it read as radians); multiply it by 57.2958")
    swapped = _course_agreement_deg(t, *swapped_ne, heading)
    if as_given > 60 and swapped < 30:
        a, b = position
        raise RecordError(f"{source}: columns '{a}' and '{b}' look swapped: the track's course differs from "
                          f"the heading by {as_given:.0f} deg as given and by {swapped:.0f} deg swapped")
    if "rudder_deg" in frame:
        rudder = frame["rudder_deg"].to_numpy()
        top = float(np.max(np.abs(rudder)))
        turned = float(np.ptp(heading))
        if 0 < top < 1.0 and turned > 20:
            k = int(np.argmax(np.abs(rudder)))
            raise RecordError(f"{source}: column 'rudder_deg' looks like radians (row {k + 1}: {rudder[k]:.3g}, "
                              f"the largest, while the heading changes {turned:.0f} deg); multiply it by 57.2958")


# --------------------------------------------------------------------------------------------
# Execute detection

@dataclass(frozen=True)
class Execute:
    """The detected (or given) execute: time (s), the rudder before it and the angle it goes to
    (deg, as recorded, positive to port), and how it was found."""

    t_s: float
    rudder_from_deg: float
    rudder_to_deg: float
    how: str


def _crossing(t, values, level, start=0):
    """Return the first time at or after index start at which values crosses level (linear
    interpolation), or None."""
    v = values[start:] - level
    sign = v >= 0
    k = np.flatnonzero(sign[1:] != sign[:-1])
    if len(k) == 0:
        return None
    k = int(k[0]) + start
    a, b = values[k] - level, values[k + 1] - level
    return float(t[k] + (t[k + 1] - t[k]) * a / (a - b))


def _interp(record, t, column):
    """Return a record column at time t by linear interpolation."""
    return float(np.interp(t, record.data.index, record.data[column]))


def _held_segments(rudder, level, tol):
    """Return (start, end) index pairs of the runs where |rudder - level| < tol."""
    inside = np.abs(rudder - level) < tol
    edges = np.flatnonzero(np.diff(np.concatenate([[0], inside.astype(np.int8), [0]])))
    return list(zip(edges[::2], edges[1::2]))


def _rudder_levels(record, trial, angle_deg):
    """Return (held level in deg as recorded, centre in deg) of the maneuver's rudder."""
    d = record.data
    rudder = d["rudder_deg"].to_numpy()
    if trial == "circle":
        # the angle the turn is held at: the rudder's large excursions (it may return to midships
        # at the end of the record), on the side where most of them are
        top = float(np.percentile(np.abs(rudder), 99))
        large = rudder[np.abs(rudder) >= 0.8 * top]
        side = 1.0 if np.sum(large > 0) >= np.sum(large < 0) else -1.0
        held = float(np.median(large[np.sign(large) == side])) if top > 0 else 0.0
        centre = 0.0
        if angle_deg is not None and abs(abs(held) - abs(angle_deg)) > max(3.0, 0.15 * abs(angle_deg)):
            raise RecordError(f"{record.source}: the rudder is held at {held:.1f} deg in the turn, "
                              f"not at the commanded {angle_deg:g} deg")
        return held, centre
    hi, lo = np.percentile(rudder, [97, 3])
    centre = 0.5 * (hi + lo)
    amplitude = abs(angle_deg) if angle_deg is not None else 0.5 * (hi - lo)
    return amplitude, centre


def detect_execute(record, trial="circle", angle_deg=None):
    """Return the Execute of a record: the start of the rudder movement to the maneuver's
    commanded angle (the angle then held for a circle, the first zig-zag angle either side).

    Found on the smoothed rudder, then timed on the raw samples: the ramp's 20-80 % part is
    extended back to the level before it; a step (the whole movement within one sample) is put at
    its mid-level crossing.
    """
    d = record.data
    if "rudder_deg" not in d:
        raise RecordError(f"{record.source}: no rudder_deg column: give execute_s explicitly")
    t = d.index.to_numpy()
    rudder, raw = d["rudder_deg"].to_numpy(), d["raw_rudder_deg"].to_numpy()
    dt = record.dt_s
    # a held angle lasts longer than one smoothing window; helm corrections are shorter
    min_hold = max(3, int(round(record.smooth_s / dt)))
    level, centre = _rudder_levels(record, trial, angle_deg)
    spread = float(np.ptp(rudder))
    if spread < 3.0:
        raise RecordError(f"{record.source}: no maneuver in the record: the rudder stays within "
                          f"{np.min(rudder):.1f} to {np.max(rudder):.1f} deg")
    if trial == "circle":
        tol = max(1.0, 0.1 * abs(level - np.median(rudder[: max(3, len(rudder) // 10)])))
        runs = [r for r in _held_segments(rudder, level, tol) if r[1] - r[0] >= min_hold]
        if not runs:
            raise RecordError(f"{record.source}: the rudder is never held at {level:.1f} deg")
        reach = max(runs, key=lambda r: r[1] - r[0])[0]
        target = level
    else:
        tol = max(1.0, 0.2 * level)
        runs = sorted([(a, b, s) for s in (1, -1) for a, b in _held_segments(rudder, centre + s * level, tol)
                       if b - a >= min_hold])
        if not runs:
            raise RecordError(f"{record.source}: the rudder is never held at {centre:+.1f} +- {level:.1f} deg")
        reach, target = runs[0][0], centre + runs[0][2] * level
    direction = 1.0 if target > rudder[reach] or target > np.median(rudder[:max(1, reach)]) else -1.0
    # back along the smoothed rudder while it still moves towards the target
    k = reach
    noise = 0.02 * abs(target - centre) + 0.05
    while k > 0 and direction * (rudder[k] - rudder[k - 1]) > noise * dt / record.smooth_s:
        k -= 1
    pre = max(3, int(round(record.smooth_s / dt)))
    before = float(np.median(raw[max(0, k - pre): k + 1]))
    span = target - before
    if abs(span) < 1.0:
        raise RecordError(f"{record.source}: the rudder moves only {span:.1f} deg to reach {target:.1f} deg")
    lo_i = max(0, k - pre)
    hi_i = min(len(t) - 1, reach + pre)
    seg_t, seg = t[lo_i: hi_i + 1], direction * (raw[lo_i: hi_i + 1] - before) / abs(span)
    t20, t50, t80 = (_crossing(seg_t, seg, f) for f in (0.2, 0.5, 0.8))
    if None in (t20, t50, t80):
        t_exec, how = float(t[k]), "start of the smoothed rudder movement"
    elif t80 - t20 <= 0.6 * dt * 1.01:
        t_exec, how = t50, "mid-level of a rudder step"
    else:
        t_exec = t20 - 0.2 * (t80 - t20) / 0.6
        how = "start of the rudder ramp"
    return Execute(float(t_exec), before, float(target), how)


# --------------------------------------------------------------------------------------------
# Evaluation

@dataclass(frozen=True)
class RecordEvaluation:
    """A trial evaluated from a record, shaped like the simulator's TrialResult.

    ``metrics`` holds numbers only (the simulator's keys plus ``execute_s``); ``marks`` maps names to
    Mark (x0_m north, y0_m east, heading_deg as recorded), so ``plots.circle_marks`` works on it;
    ``execute`` says what was detected; ``notes`` are one-line remarks on how the numbers were read.
    """

    kind: str
    metrics: dict
    marks: dict
    turn_side: str
    execute: Execute
    record: Record
    settings: dict = field(default_factory=dict)
    L_m: float = float("nan")
    speed_m_s: float = float("nan")
    notes: tuple = ()


def _mark(record, t):
    """Return the Mark of the smoothed record at time t."""
    return Mark(float(t), _interp(record, t, "north_m"), _interp(record, t, "east_m"),
                _interp(record, t, "heading_deg"))


def approach_heading_deg(record, t_exec):
    """Return the heading (deg) at the execute: a quadratic through the raw heading from two
    smoothing windows before the execute to a quarter window after it, read at the execute (more
    samples than the smoother uses, and the ship has hardly begun to turn by then)."""
    d = record.data
    t = d.index.to_numpy()
    w = record.smooth_s
    near = (t >= t_exec - 2 * w) & (t <= t_exec + 0.25 * w)
    if near.sum() < 5:
        return _interp(record, t_exec, "heading_deg")
    c = np.polyfit(t[near] - t_exec, d["raw_heading_deg"].to_numpy()[near], 2)
    return float(c[-1])


def _approach_speed(record, t_exec):
    """Return the speed (m/s) at the execute: speed_kn where recorded, otherwise from the track."""
    d = record.data
    if "speed_kn" in d:
        return knots_to_m_s(_interp(record, t_exec, "speed_kn"))
    near = d.loc[t_exec - record.smooth_s: t_exec + record.smooth_s]
    t = near.index.to_numpy()
    v = np.hypot(np.gradient(near["north_m"].to_numpy(), t), np.gradient(near["east_m"].to_numpy(), t))
    return float(np.interp(t_exec, t, v))


def _execute(record, trial, angle_deg, execute_s):
    """Return the Execute: detected, or given by execute_s (checked to lie inside the record)."""
    t = record.data.index
    if execute_s is None:
        return detect_execute(record, trial, angle_deg)
    execute_s = float(execute_s)
    if not t[0] <= execute_s < t[-1]:
        raise RecordError(f"{record.source}: execute_s = {execute_s:g} s is outside the record "
                          f"({t[0]:g} to {t[-1]:g} s)")
    if "rudder_deg" not in record.data:
        return Execute(execute_s, float("nan"), float("nan"), "given")
    before = _interp(record, execute_s, "rudder_deg")
    # the angle the rudder goes to: its largest excursion within three windows after the execute
    soon = record.data["rudder_deg"].loc[execute_s: execute_s + 3 * record.smooth_s].to_numpy()
    after = float(soon[np.argmax(np.abs(soon - before))]) if len(soon) else before
    return Execute(execute_s, before, after, "given")


def _check_time(record, name, value, execute):
    """Raise RecordError unless a time from the execute is positive and inside the record."""
    t = record.data.index
    if not (value > 0 and execute + value <= t[-1]):
        raise RecordError(f"{record.source}: {name} = {value:.4g} s is not positive and inside the record")


def evaluate_circle(record, angle_deg=None, execute_s=None, length_m=None):
    """Return the RecordEvaluation of a turning-circle record (metrics as maneuverlib.circle_test).

    angle_deg: the commanded rudder angle (checked against the record); execute_s: the execute
    instant if known (otherwise detected); length_m: the ship length, for the plausibility checks.
    """
    execute = _execute(record, "circle", angle_deg, execute_s)
    d = record.data
    t = d.index.to_numpy()
    heading = d["heading_deg"].to_numpy()
    t_e = execute.t_s
    psi_e = approach_heading_deg(record, t_e)
    start = int(np.searchsorted(t, t_e))
    change = heading - psi_e
    if math.isfinite(execute.rudder_to_deg):
        turn = -1.0 if execute.rudder_to_deg > execute.rudder_from_deg else 1.0  # positive rudder: port
    else:
        turn = -1.0 if change[-1] < 0 else 1.0
    reached = float(np.max(turn * change[start:]))
    times = {}
    for angle in (90, 180):
        hit = _crossing(t, turn * change, angle, start)
        if hit is None:
            raise RecordError(f"{record.source}: heading changes only {reached:.0f} deg after the execute at "
                              f"{t_e:.1f} s: no {angle} deg point")
        times[angle] = hit
    marks = {"execute": _mark(record, t_e), "turned_90": _mark(record, times[90]),
             "turned_180": _mark(record, times[180])}
    m90, m180, me = marks["turned_90"], marks["turned_180"], marks["execute"]
    metrics = turning_geometry(me.x0_m, me.y0_m, math.radians(psi_e), m90.x0_m, m90.y0_m,
                               m180.x0_m, m180.y0_m, turn)
    metrics = {k: float(v) for k, v in metrics.items()}
    metrics.update(time_to_90_s=times[90] - t_e, time_to_180_s=times[180] - t_e, execute_s=t_e)
    for name in ("time_to_90_s", "time_to_180_s"):
        _check_time(record, name, metrics[name], t_e)
    for name in ("advance_m", "tactical_diameter_m"):
        if metrics[name] <= 0:
            raise RecordError(f"{record.source}: {name} = {metrics[name]:.4g} m is not positive: is the "
                              "rudder sign positive to port?")
    L = float("nan") if length_m is None else float(length_m)
    if math.isfinite(L):
        for name, limit in (("advance_m", MAX_ADVANCE_L), ("tactical_diameter_m", MAX_TACTICAL_DIAMETER_L)):
            if metrics[name] > limit * L:
                raise RecordError(f"{record.source}: {name} = {metrics[name]:.4g} m is {metrics[name] / L:.1f} L, "
                                  f"more than the plausible {limit:g} L (length_m = {L:g})")
    notes = (f"execute at {t_e:.2f} s ({execute.how}); rudder {execute.rudder_from_deg:.1f} -> "
             f"{execute.rudder_to_deg:.1f} deg", f"smoothing window {record.smooth_s:.3g} s")
    return RecordEvaluation("circle", metrics, marks, "port" if turn < 0 else "starboard", execute, record,
                            settings={"angle_deg": angle_deg}, L_m=L,
                            speed_m_s=_approach_speed(record, t_e), notes=notes)


def _extreme(t, raw, smooth, a, b, fit_samples):
    """Return (time, value) of the maximum of smooth in [a, b), refined by a parabola through the raw
    samples around it, or None when the maximum lies on the segment's end."""
    j = a + int(np.argmax(smooth[a:b]))
    if j <= a or j >= b - 1:
        return None
    lo, hi = max(a, j - fit_samples), min(b, j + fit_samples + 1)
    tc = t[lo:hi] - t[j]
    c2, c1, c0 = np.polyfit(tc, raw[lo:hi], 2)
    if c2 >= 0:
        return float(t[j]), float(smooth[j])
    shift = -c1 / (2 * c2)
    if abs(shift) > tc[-1] - tc[0]:
        return float(t[j]), float(smooth[j])
    return float(t[j] + shift), float(c0 - c1 * c1 / (4 * c2))


def evaluate_zigzag(record, heading_deg=None, rudder_deg=None, execute_s=None, length_m=None):
    """Return the RecordEvaluation of a zig-zag record (metrics as maneuverlib.zigzag_test).

    heading_deg: the check heading change (default: rudder_deg, else the rudder amplitude of the
    record rounded to a degree - a 10/10 or 20/20 trial); rudder_deg: the commanded rudder angle;
    the first rudder may go to either side. Only overshoots whose extreme the record shows are given.
    """
    angle = rudder_deg if rudder_deg is not None else heading_deg
    execute = _execute(record, "zigzag", angle, execute_s)
    d = record.data
    t = d.index.to_numpy()
    t_e = execute.t_s
    if heading_deg is None:
        amplitude = abs(execute.rudder_to_deg - _rudder_levels(record, "zigzag", rudder_deg)[1])
        heading_deg = float(round(amplitude)) if rudder_deg is None else abs(float(rudder_deg))
    check = float(heading_deg)
    psi0 = approach_heading_deg(record, t_e)
    change = d["heading_deg"].to_numpy() - psi0
    raw_change = d["raw_heading_deg"].to_numpy() - psi0
    start = int(np.searchsorted(t, t_e))
    if math.isfinite(execute.rudder_to_deg):
        side = -1.0 if execute.rudder_to_deg > execute.rudder_from_deg else 1.0
    else:
        moved = np.flatnonzero(np.abs(change[start:]) > 1.0)
        side = -1.0 if len(moved) and change[start + moved[0]] < 0 else 1.0
    first_side = side
    fit = max(3, int(round(record.smooth_s / record.dt_s)))
    reversals, extremes, marks = [], [], {"execute": _mark(record, t_e)}
    k = start
    while True:
        tr = _crossing(t, side * change, check, k)
        if tr is None:
            break
        reversals.append(tr)
        marks[f"reversal_{len(reversals)}"] = _mark(record, tr)
        k = int(np.searchsorted(t, tr))
        nxt = _crossing(t, -side * change, check, k)
        end = len(t) if nxt is None else int(np.searchsorted(t, nxt))
        found = _extreme(t, side * raw_change, side * change, k, end, fit)
        if found is not None and (nxt is not None or side * change[end - 1] < found[1] - 0.5):
            te, value = found
            extremes.append((te, side * value))
            marks[f"extreme_{len(extremes)}"] = Mark(te, _interp(record, te, "north_m"),
                                                     _interp(record, te, "east_m"), psi0 + side * value)
        if nxt is None or len(extremes) < len(reversals):
            break
        side = -side
    if not reversals:
        reached = float(np.max(first_side * change[start:]))
        raise RecordError(f"{record.source}: heading changes only {reached:.1f} deg after the execute at "
                          f"{t_e:.1f} s: no {check:g} deg reversal")
    overshoots = overshoot_angles([math.radians(v) for _, v in extremes], 0.0, math.radians(check))
    if not all(math.isfinite(o) for o in overshoots):
        raise RecordError(f"{record.source}: an overshoot is not finite: {overshoots}")
    metrics = {
        "overshoots_deg": [float(o) for o in overshoots],
        "initial_turning_time_s": reversals[0] - t_e,
        "time_to_check_yaw_s": [te - tr for (te, _), tr in zip(extremes, reversals)],
        "period_s": reversals[2] - reversals[0] if len(reversals) >= 3 else float("nan"),
        "reversal_times_s": [r - t_e for r in reversals],
        "execute_s": t_e,
    }
    _check_time(record, "initial_turning_time_s", metrics["initial_turning_time_s"], t_e)
    notes = (f"execute at {t_e:.2f} s ({execute.how}); rudder {execute.rudder_from_deg:.1f} -> "
             f"{execute.rudder_to_deg:.1f} deg", f"check heading {check:g} deg; smoothing window "
             f"{record.smooth_s:.3g} s", f"{len(reversals)} reversals, {len(extremes)} complete overshoots")
    return RecordEvaluation("zigzag", metrics, marks, "port" if first_side < 0 else "starboard", execute,
                            record, settings={"heading_deg": check, "rudder_deg": rudder_deg},
                            L_m=float("nan") if length_m is None else float(length_m),
                            speed_m_s=_approach_speed(record, t_e), notes=notes)


def evaluate(path_or_record, trial, angle_deg=None, execute_s=None, length_m=None):
    """Return the RecordEvaluation of a record (a path or a Record) for trial "circle" or "zigzag";
    angle_deg is the circle's rudder angle or the zig-zag's angle (rudder = check heading)."""
    record = path_or_record if isinstance(path_or_record, Record) else read_record(path_or_record)
    if trial == "circle":
        return evaluate_circle(record, angle_deg=angle_deg, execute_s=execute_s, length_m=length_m)
    if trial == "zigzag":
        return evaluate_zigzag(record, heading_deg=angle_deg, rudder_deg=angle_deg, execute_s=execute_s,
                               length_m=length_m)
    raise ValueError(f"trial must be 'circle' or 'zigzag', got {trial!r}")


def circle_metrics(record, execute_s=None):
    """Return the turning-circle metrics dict of a record (see evaluate_circle)."""
    return evaluate_circle(record, execute_s=execute_s).metrics


def zigzag_metrics(record, heading_deg=10.0, execute_s=None):
    """Return the zig-zag metrics dict of a record (see evaluate_zigzag)."""
    return evaluate_zigzag(record, heading_deg=heading_deg, execute_s=execute_s).metrics


# --------------------------------------------------------------------------------------------
# Nomoto identification

@dataclass(frozen=True)
class NomotoFit:
    """First-order Nomoto model T r' + r = K (delta - offset) fitted to a record (delta positive to
    port, as in maneuverlib.linear.nomoto): K (1/s), T (s), the offset (deg), the same K', T' in
    ship lengths (nan without L), the RMS heading residual (deg), and the fitted heading series."""

    K_per_s: float
    T_s: float
    rudder_offset_deg: float
    K_prime: float
    T_prime: float
    rms_deg: float
    heading_fit: pd.Series = field(repr=False)


def nomoto_heading(t_s, rudder_deg, K_per_s, T_s, offset_deg=0.0, heading0_deg=0.0, r0_deg_s=0.0):
    """Return the heading (deg) of the first-order Nomoto model driven by a sampled rudder (deg),
    integrated exactly for a rudder held between samples (uniform t_s)."""
    inv_t = 1.0 / T_s
    return _nomoto_response(np.asarray(t_s, float), np.radians(np.asarray(rudder_deg, float) - offset_deg),
                            K_per_s * inv_t, inv_t, math.radians(r0_deg_s), heading0_deg)


def _nomoto_response(t, delta_rad, gain, inv_t, r0, psi0_deg):
    """Return the heading (deg) of r' = -inv_t r + gain delta from r(0) = r0 (rad/s), integrated
    exactly with the rudder held at the mean of each pair of samples (a ramp keeps no lag)."""
    dt = float(t[1] - t[0])
    x = inv_t * dt
    u = 0.5 * (delta_rad[1:] + delta_rad[:-1])
    a = math.exp(-x)
    if abs(x) > 1e-6:
        phi = -math.expm1(-x) / x       # (1 - a) / x
        c = (1.0 - phi) / x
    else:
        phi, c = 1.0 - x / 2, 0.5 - x / 6
    r = lfilter([0.0, gain * dt * phi], [1.0, -a], np.append(u, 0.0), zi=[r0])[0]
    step = dt * (phi * r[:-1] + gain * dt * c * u)  # exact heading change over each interval
    return psi0_deg + np.degrees(np.concatenate([[0.0], np.cumsum(step)]))


def fit_nomoto(record, execute_s=None, until_s=None, L_m=None, speed_m_s=None):
    """Return the NomotoFit of a zig-zag record from the execute to until_s (default: the third
    reversal, one period, or the record's end): K, T and the rudder offset by least squares on the
    heading of the simulated response (scipy.optimize.least_squares), started from the best of a
    scan in 1/T on which K and the offset are solved linearly."""
    d = record.data
    if "rudder_deg" not in d:
        raise RecordError(f"{record.source}: no rudder_deg column: a Nomoto fit needs the rudder")
    t_e = detect_execute(record, "zigzag").t_s if execute_s is None else float(execute_s)
    if until_s is None:
        try:
            reversals = evaluate_zigzag(record, execute_s=t_e).metrics["reversal_times_s"]
        except RecordError:
            reversals = []
        until_s = t_e + reversals[2] if len(reversals) >= 3 else float(d.index[-1])
    # An unstable ship's open-loop response drifts away from the record over many periods: one
    # period holds what a first-order model can say.
    part = d.loc[t_e:until_s]
    t = part.index.to_numpy()
    delta = np.radians(part["raw_rudder_deg"].to_numpy())
    psi = part["raw_heading_deg"].to_numpy()
    smooth = np.radians(part["heading_deg"].to_numpy())
    dt = record.dt_s
    r = np.gradient(smooth, dt)
    r0, psi0 = float(r[0]), float(part["heading_deg"].iloc[0])
    # For a fixed T the heading is linear in K/T and in (K/T) * offset: scan 1/T on both sides of
    # zero (an unstable ship has T < 0), solve those two linearly, and polish the best by least squares.
    ones = np.ones_like(delta)

    def linear_start(inv_t):
        free = _nomoto_response(t, 0 * delta, 0.0, inv_t, r0, psi0)
        basis = np.column_stack([_nomoto_response(t, delta, 1.0, inv_t, 0.0, 0.0),
                                 _nomoto_response(t, ones, 1.0, inv_t, 0.0, 0.0)])
        (g, h), *_ = np.linalg.lstsq(basis, psi - free, rcond=None)
        cost = float(np.sum((basis @ [g, h] + free - psi) ** 2))
        return cost, [g, inv_t, -h / g if g else 0.0]

    span = max(t[-1] - t[0], 10 * dt)
    grid = [sign / (span * f) for sign in (1, -1) for f in (3.0, 1.0, 0.3, 0.1, 0.03, 0.01)]
    start = min((linear_start(x) for x in grid), key=lambda c: c[0])[1]

    def residual(p):
        return _nomoto_response(t, delta - p[2], p[0], p[1], r0, psi0) - psi

    scale = np.array([abs(start[0]) or 1e-4, abs(start[1]), 0.01])
    sol = least_squares(residual, start, x_scale=scale, method="lm")
    gain, inv_t, off = sol.x
    K, T = gain / inv_t, 1.0 / inv_t
    if speed_m_s is None:
        speed_m_s = _approach_speed(record, t_e)
    time = (L_m / speed_m_s) if L_m else float("nan")
    fit = pd.Series(_nomoto_response(t, delta - off, gain, inv_t, r0, psi0), index=part.index,
                    name="heading_deg")
    return NomotoFit(K_per_s=float(K), T_s=float(T), rudder_offset_deg=math.degrees(off),
                     K_prime=float(K * time), T_prime=float(T / time),
                     rms_deg=float(np.sqrt(np.mean(sol.fun ** 2))), heading_fit=fit)
