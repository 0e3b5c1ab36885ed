"""Execute detection: the instant the rudder starts to move to the maneuver's commanded angle."""
from dataclasses import dataclass

import numpy as np

from .cleaning import Record, RecordError


@dataclass(frozen=True)
class Execute:
    """The detected (or given) execute: time (s), the rudder before it and the angle it goes to
    (deg, as recorded, positive to port), and how it was found."""

    t_s: float
    rudder_from_deg: float
    rudder_to_deg: float
    how: str
    # how well the samples place it (s): half a sample for a step, a quarter for a sampled ramp
    uncertainty_s: float = float("nan")
    ramp_s: float = float("nan")  # how long the rudder took to reach its angle (s); 0 for a step


def crossing_time(t: np.ndarray, values: np.ndarray, level: float, start: int = 0) -> float | None:
    """Return the first time at or after index start at which values crosses level (linear
    interpolation), or None."""
    v = values[start:] - level
    sign = v >= 0
    k = np.flatnonzero(sign[1:] != sign[:-1])
    if len(k) == 0:
        return None
    j = int(k[0]) + start
    a, b = values[j] - level, values[j + 1] - level
    return float(t[j] + (t[j + 1] - t[j]) * a / (a - b))


def value_at(record: "Record", t: float, column: str) -> float:
    """Return a record column at time t by linear interpolation."""
    return float(np.interp(t, record.data.index, record.data[column]))


def _held_segments(rudder, level, tol):
    """Return (start, end) index pairs of the runs where |rudder - level| < tol."""
    inside = np.abs(rudder - level) < tol
    edges = np.flatnonzero(np.diff(np.concatenate([[0], inside.astype(np.int8), [0]])))
    return list(zip(edges[::2], edges[1::2]))


def rudder_levels(record: "Record", trial: str, angle_deg: float | None) -> tuple[float, float]:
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
    # the two held levels of a zig-zag: the median of the samples near each extreme of the rudder
    # (a percentile alone would read the noise's tail, and a smoothed peak its overshoot)
    hi, lo = np.percentile(rudder, [97, 3])
    near = max(0.5, 0.1 * (hi - lo))
    held_hi = float(np.median(rudder[rudder >= hi - near]))
    held_lo = float(np.median(rudder[rudder <= lo + near]))
    centre = 0.5 * (held_hi + held_lo)
    amplitude = abs(angle_deg) if angle_deg is not None else 0.5 * (held_hi - held_lo)
    return amplitude, centre


def detect_execute(record: "Record", trial: str = "circle", angle_deg: float | None = None) -> Execute:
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
    level, centre = rudder_levels(record, trial, angle_deg)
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
    t20, t50, t80 = (crossing_time(seg_t, seg, f) for f in (0.2, 0.5, 0.8))
    if t20 is None or t50 is None or t80 is None:
        t_exec, how, ramp, unsure = float(t[k]), "start of the smoothed rudder movement", float("nan"), dt
    elif t80 - t20 <= 0.6 * dt * 1.01:
        t_exec, how, ramp, unsure = t50, "mid-level of a rudder step", 0.0, dt / 2
    else:
        ramp = (t80 - t20) / 0.6
        t_exec = t20 - 0.2 * ramp
        how = "start of the rudder ramp"
        unsure = dt / 4 if ramp >= 3 * dt else dt / 2  # a ramp over a few samples is timed like a step
    return Execute(float(t_exec), before, float(target), how, float(unsure), float(ramp))
