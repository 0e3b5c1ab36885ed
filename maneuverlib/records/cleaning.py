"""Reading and cleaning a trial record: validated, in local metres, on a uniform grid, smoothed.

A record is a CSV file (``#`` lines are comments) with columns:

- ``time_s`` (required, strictly increasing);
- a position: ``lat_deg`` and ``lon_deg`` (GNSS), or ``north_m`` and ``east_m`` (local metres);
- ``heading_deg`` (required; wrapping at 360 deg is handled);
- optional ``rudder_deg`` (positive to port, as in the course) and ``speed_kn``.

GNSS positions are converted to a local east-north plane tangent to the WGS-84 ellipsoid at the
first fix (:mod:`maneuverlib.records.geodesy`).
"""
import io
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from scipy.ndimage import median_filter

from .. import validate
from ..datafiles import MAX_RECORD_BYTES, FilePath, read_text
from ..units import knots_to_m_s
from ..validate import InputError
from .geodesy import to_local_metres

MIN_ROWS = 20                # below this no smoothing window and no approach can be told apart
TURN_FOR_WINDOW_DEG = 10.0   # the smoothing window: the time to turn this much at the record's top yaw rate
MIN_WINDOW_SAMPLES = 7
MAX_SMOOTH_SAMPLES = 101     # longer windows are applied on a block-averaged copy (cost O(N), not O(N W))


class RecordError(InputError):
    """A trial record that cannot be evaluated; the message says what is wrong and where."""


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


def read_record(path: FilePath, max_gap_s: float = 5.0, smooth_s: float | None = None) -> Record:
    """Return a Record read from a CSV trial file (see clean_record).

    Raises RecordError with a one-line message for a missing, empty or malformed file, and for a
    path that is a folder, a FIFO or device (never opened), a symlink loop, larger than
    MAX_RECORD_BYTES or not UTF-8 text (a leading BOM is dropped).

    Parameters
    ----------
    path : str or path-like
        The CSV file: ``time_s``, ``lat_deg``/``lon_deg`` or ``north_m``/``east_m``,
        ``heading_deg``, optional ``rudder_deg`` and ``speed_kn`` (docs/model.md §12).
    max_gap_s : float, optional
        Longest dropout in s bridged by interpolation (> 0); default 5.
    smooth_s : float or None, optional
        Smoothing window in s; None, the default, takes it from the record's own time scale.

    Returns
    -------
    Record
        The record on a uniform time grid, in local metres, smoothed (and the raw signals).

    Raises
    ------
    RecordError
        With a one-line message naming what is wrong (row and column where it applies).
    """
    try:
        text = read_text(path, "trial record", "a CSV trial record (time_s, heading_deg, ...)", MAX_RECORD_BYTES)
    except InputError as error:
        raise RecordError(str(error)) from None
    try:
        raw = pd.read_csv(io.StringIO(text), comment="#")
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
    from scipy.signal import savgol_filter  # here, not at the top: scipy.signal costs ~2 s per kernel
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


def smoothing_window_s(t_s: ArrayLike, heading_deg: ArrayLike) -> float:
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


def rudder_median_samples(window: int) -> int:
    """Return the (odd) length of the rudder's running median for a smoothing window of window
    samples: a third of it, at least 3 - in the record's own time scale (a Froude-scaled copy gets
    the same samples), and far shorter than any held rudder level of a trial."""
    return max(3, _odd(window / 3))


def clean_record(raw: pd.DataFrame, source: str = "record", max_gap_s: float = 5.0,
                 smooth_s: float | None = None) -> Record:
    """Return a Record from a raw DataFrame of a trial: validated, in local metres, resampled at the
    median sample interval (across short dropouts) and smoothed with a Savitzky-Golay filter over
    smooth_s seconds (default: smoothing_window_s of the record).

    Raises RecordError (one line, naming the row and column) for: no data rows, too few rows,
    missing columns, non-numeric or infinite values, time not increasing, gaps longer than
    max_gap_s, latitude or longitude out of range or swapped, time that looks like tenths or
    milliseconds of a second, heading or rudder that look like radians.
    """
    validate.positive("max_gap_s", max_gap_s)
    validate.optional(validate.positive, "smooth_s", smooth_s)  # its range needs the sample interval (below)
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
        try:
            swapped_ne = to_local_metres(frame["lon_deg"], frame["lat_deg"])
        except InputError:  # a longitude beyond 90 deg cannot be a latitude: not swapped
            swapped_ne = None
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
    span = grid[-1] - grid[0]
    if smooth_s is None:
        window_s = smoothing_window_s(grid, out["raw_heading_deg"])
    else:  # a given window is used as given, or refused: never silently widened to the minimum
        window_s = validate.in_range("smooth_s", smooth_s, MIN_WINDOW_SAMPLES * dt, span / 4,
                                     f"s ({MIN_WINDOW_SAMPLES} samples to a quarter of the record)")
    window = max(MIN_WINDOW_SAMPLES, _odd(window_s / dt))
    if len(grid) < 4 * window:
        raise RecordError(f"{source}: {len(grid)} samples are fewer than the {4 * window} that a smoothing "
                          f"window of {window} samples ({window * dt:.3g} s) needs")
    smoothed = {c: _smooth(out[f"raw_{c}"], window) for c in ("north_m", "east_m", "heading_deg")}
    if "raw_rudder_deg" in out:
        # The rudder's levels are what the evaluation reads (the execute, the held angle, the check
        # heading): a running median keeps every step and ramp where it is and never blends two
        # levels, at any sample rate; a polynomial smoother would overshoot at each step.
        smoothed["rudder_deg"] = median_filter(out["raw_rudder_deg"], size=rudder_median_samples(window),
                                             mode="nearest")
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
    swapped = _course_agreement_deg(t, *swapped_ne, heading) if swapped_ne is not None else float("nan")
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
