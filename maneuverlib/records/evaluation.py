"""Evaluating a record with the simulator's metrics (docs/model.md §12).

The evaluation smooths the record with a window taken from its own sampling and time scale, finds
the execute as the start of the rudder movement to the maneuver's commanded angle, searches every
crossing after the execute only, and checks the numbers before returning them.
"""
import math
import os
from dataclasses import dataclass, field
from importlib.resources.abc import Traversable
from typing import Any

import numpy as np

from .. import validate
from ..geometry import overshoot_angles, turning_geometry
from ..results import Mark
from ..units import knots_to_m_s
from ..validate import InputError
from .cleaning import Record, RecordError, read_record
from .execute import Execute, crossing_time, detect_execute, rudder_levels, value_at

MAX_ADVANCE_L = 10.0         # plausible upper limits in ship lengths (the IMO limits are 4.5 L and 5 L)
MAX_TACTICAL_DIAMETER_L = 15.0
MAX_EXECUTE_UNCERTAINTY_S = 1.0  # a record that cannot place its execute closer than this says so
LENGTH_RANGE_M = (0.1, 1000.0)   # a ship or a model (the command line's --length-m)
MAX_RUDDER_ANGLE_DEG = 35.0
MAX_CHECK_HEADING_DEG = 90.0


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
    return Mark(float(t), value_at(record, t, "north_m"), value_at(record, t, "east_m"),
                value_at(record, t, "heading_deg"))


def approach_heading_deg(record: Record, t_exec: float) -> float:
    """Return the heading (deg) at the execute: a quadratic through the raw heading from two
    smoothing windows before the execute to a quarter window after it, read at the execute (more
    samples than the smoother uses, and the ship has hardly begun to turn by then)."""
    d = record.data
    t = d.index.to_numpy()
    w = record.smooth_s
    near = (t >= t_exec - 2 * w) & (t <= t_exec + 0.25 * w)
    if near.sum() < 5:
        return value_at(record, t_exec, "heading_deg")
    c = np.polyfit(t[near] - t_exec, d["raw_heading_deg"].to_numpy()[near], 2)
    return float(c[-1])


def approach_speed_m_s(record: Record, t_exec: float) -> float:
    """Return the speed (m/s) at the execute: speed_kn where recorded, otherwise from the track."""
    d = record.data
    if "speed_kn" in d:
        return knots_to_m_s(value_at(record, t_exec, "speed_kn"))
    near = d.loc[t_exec - record.smooth_s: t_exec + record.smooth_s]
    t = near.index.to_numpy()
    v = np.hypot(np.gradient(near["north_m"].to_numpy(), t), np.gradient(near["east_m"].to_numpy(), t))
    return float(np.interp(t_exec, t, v))


def given_execute_tolerance_s(detected: Execute) -> float:
    """Return how far (s) a given execute may lie from the detected one: the placement's own
    uncertainty, at least a quarter of the rudder's ramp (the record cannot tell closer)."""
    ramp = detected.ramp_s if math.isfinite(detected.ramp_s) else 0.0
    return max(2 * detected.uncertainty_s, 0.25 * ramp)


def _execute(record, trial, angle_deg, execute_s):
    """Return the Execute: detected, or given by execute_s and checked against the rudder trace.

    A given execute is used for the time only; the rudder's levels (the side and the angle) always
    come from the trace. It must lie inside the record and, with a rudder column, within
    given_execute_tolerance_s of the detected execute: otherwise it contradicts the trace (the
    rudder was still held, or already half way to its angle) and is refused with the reason.
    """
    t = record.data.index
    if execute_s is None:
        return detect_execute(record, trial, angle_deg)
    execute_s = validate.finite("execute_s", execute_s)
    if not t[0] <= execute_s < t[-1]:
        raise RecordError(f"{record.source}: execute_s = {execute_s:g} s is outside the record "
                          f"({t[0]:g} to {t[-1]:g} s)")
    if "rudder_deg" not in record.data:
        return Execute(execute_s, float("nan"), float("nan"), "given")
    detected = detect_execute(record, trial, angle_deg)
    tolerance = given_execute_tolerance_s(detected)
    gap = execute_s - detected.t_s
    if abs(gap) > tolerance:
        rudder = value_at(record, execute_s, "raw_rudder_deg")
        moved = (rudder - detected.rudder_from_deg) / (detected.rudder_to_deg - detected.rudder_from_deg)
        state = (f"the rudder is still held at {detected.rudder_from_deg:+.1f} deg then" if gap < 0 else
                 f"by then the rudder has moved {100 * min(max(moved, 0.0), 1.0):.0f} % of the way to "
                 f"{detected.rudder_to_deg:+.1f} deg")
        raise RecordError(f"{record.source}: execute_s = {execute_s:g} s contradicts the rudder trace: {state}; "
                          f"it starts to move at {detected.t_s:.2f} s ({detected.how}, placed within "
                          f"+-{tolerance:.2g} s); give that execute, or none")
    return Execute(execute_s, detected.rudder_from_deg, detected.rudder_to_deg, "given", detected.uncertainty_s,
                   detected.ramp_s)


def _execute_notes(execute):
    """Return the notes on the execute: where it is, how it was found and how well it is placed."""
    notes = [f"execute at {execute.t_s:.2f} s ({execute.how}); rudder {execute.rudder_from_deg:.1f} -> "
             f"{execute.rudder_to_deg:.1f} deg"]
    if execute.uncertainty_s > MAX_EXECUTE_UNCERTAINTY_S:
        notes.append(f"at this sample rate the execute is placed only within +-{execute.uncertainty_s:.2g} s "
                     f"(more than {MAX_EXECUTE_UNCERTAINTY_S:g} s): the times from it carry that uncertainty")
    return notes


def _angle(name, value, high):
    """Return the size of a commanded angle (deg), or raise InputError unless 0 < value <= high."""
    number = validate.optional(validate.finite, name, value)
    if number is not None and not 0 < number <= high:
        raise validate.InputError(f"{name} must be more than 0 and at most {high:g} deg (the size of the "
                                  f"angle; the side is read from the record), got {validate.shown(value)}")
    return number


def _check_time(record, name, value, execute):
    """Raise RecordError unless a time from the execute is positive and inside the record."""
    t = record.data.index
    if not (value > 0 and execute + value <= t[-1]):
        raise RecordError(f"{record.source}: {name} = {value:.4g} s is not positive and inside the record")


def evaluate_circle(record: Record, angle_deg: float | None = None, execute_s: float | None = None,
                    length_m: float | None = None) -> RecordEvaluation:
    """Return the RecordEvaluation of a turning-circle record (metrics as maneuverlib.circle_test).

    angle_deg: the commanded rudder angle (checked against the record); execute_s: the execute
    instant if known (otherwise detected); length_m: the ship length, for the plausibility checks.
    """
    angle_deg = _angle("angle_deg", angle_deg, MAX_RUDDER_ANGLE_DEG)
    length_m = validate.optional(validate.in_range, "length_m", length_m, *LENGTH_RANGE_M, "m")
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
        hit = crossing_time(t, turn * change, angle, start)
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
    metrics["execute_uncertainty_s"] = execute.uncertainty_s
    notes = (*_execute_notes(execute), f"smoothing window {record.smooth_s:.3g} s")
    return RecordEvaluation("circle", metrics, marks, "port" if turn < 0 else "starboard", execute, record,
                            settings={"angle_deg": angle_deg}, L_m=L,
                            speed_m_s=approach_speed_m_s(record, t_e), notes=notes)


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


def evaluate_zigzag(record: Record, heading_deg: float | None = None, rudder_deg: float | None = None,
                    execute_s: float | None = None, length_m: float | None = None) -> RecordEvaluation:
    """Return the RecordEvaluation of a zig-zag record (metrics as maneuverlib.zigzag_test).

    heading_deg: the check heading change (default: rudder_deg, else the rudder amplitude of the
    record rounded to a degree - a 10/10 or 20/20 trial); rudder_deg: the commanded rudder angle;
    the first rudder may go to either side. Only overshoots whose extreme the record shows are given.
    """
    heading_deg = _angle("heading_deg", heading_deg, MAX_CHECK_HEADING_DEG)
    rudder_deg = _angle("rudder_deg", rudder_deg, MAX_RUDDER_ANGLE_DEG)
    length_m = validate.optional(validate.in_range, "length_m", length_m, *LENGTH_RANGE_M, "m")
    angle = rudder_deg if rudder_deg is not None else heading_deg
    execute = _execute(record, "zigzag", angle, execute_s)
    d = record.data
    t = d.index.to_numpy()
    t_e = execute.t_s
    # the rudder's held level about its centre (offset removed), from the trace: it is the check
    # heading of an a/a zig-zag unless one is given
    held = abs(execute.rudder_to_deg - rudder_levels(record, "zigzag", rudder_deg)[1])
    how = ("given" if heading_deg is not None else "the given rudder angle" if rudder_deg is not None
           else "the rudder's held level, rounded")
    if heading_deg is None:
        heading_deg = float(round(held)) if rudder_deg is None else float(rudder_deg)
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
        tr = crossing_time(t, side * change, check, k)
        if tr is None:
            break
        reversals.append(tr)
        marks[f"reversal_{len(reversals)}"] = _mark(record, tr)
        k = int(np.searchsorted(t, tr))
        nxt = crossing_time(t, -side * change, check, k)
        end = len(t) if nxt is None else int(np.searchsorted(t, nxt))
        found = _extreme(t, side * raw_change, side * change, k, end, fit)
        if found is not None and (nxt is not None or side * change[end - 1] < found[1] - 0.5):
            te, value = found
            extremes.append((te, side * value))
            marks[f"extreme_{len(extremes)}"] = Mark(te, value_at(record, te, "north_m"),
                                                     value_at(record, te, "east_m"), psi0 + side * value)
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
        "check_heading_deg": check,
        "rudder_held_deg": held,
        "execute_uncertainty_s": execute.uncertainty_s,
    }
    _check_time(record, "initial_turning_time_s", metrics["initial_turning_time_s"], t_e)
    notes = (*_execute_notes(execute), f"check heading {check:g} deg ({how}; the rudder is held at {held:.2f} deg "
             f"about its centre); smoothing window {record.smooth_s:.3g} s",
             f"{len(reversals)} reversals, {len(extremes)} complete overshoots")
    return RecordEvaluation("zigzag", metrics, marks, "port" if first_side < 0 else "starboard", execute,
                            record, settings={"heading_deg": check, "rudder_deg": rudder_deg},
                            L_m=float("nan") if length_m is None else float(length_m),
                            speed_m_s=approach_speed_m_s(record, t_e), notes=notes)


def evaluate(path_or_record: str | os.PathLike[str] | Traversable | Record, trial: str,
             angle_deg: float | None = None, execute_s: float | None = None,
             length_m: float | None = None) -> RecordEvaluation:
    """Return the RecordEvaluation of a record (a path or a Record) for trial "circle" or "zigzag";
    angle_deg is the circle's rudder angle or the zig-zag's angle (rudder = check heading).

    Parameters
    ----------
    path_or_record : Record, str or path-like
        A cleaned Record, or the path of a CSV trial file (read with ``read_record``).
    trial : {"circle", "zigzag"}
        The maneuver in the record.
    angle_deg : float or None, optional
        The commanded rudder angle in deg (for a zig-zag also the check heading); None, the
        default, reads it from the record.
    execute_s : float or None, optional
        The execute instant in s, inside the record; None, the default, detects it on the rudder.
    length_m : float or None, optional
        The ship length in m (> 0), for the plausibility checks of a circle; None skips them.

    Returns
    -------
    RecordEvaluation
        ``metrics`` with the simulator's keys (as ``circle_test`` / ``zigzag_test``) plus
        ``execute_s``, ``marks``, ``turn_side``, the detected ``execute`` and ``notes``.

    Raises
    ------
    RecordError
        When the record cannot support a metric (the message says why and where).
    InputError
        For a trial other than "circle" or "zigzag", or an angle out of range.

    Examples
    --------
    >>> from maneuverlib import data_path, evaluate
    >>> found = evaluate(data_path("trials", "synthetic_circle_35_port.csv"), "circle")
    >>> found.turn_side
    'port'
    """
    if trial not in ("circle", "zigzag"):
        raise validate.InputError(f"trial must be 'circle' or 'zigzag', got {validate.shown(trial)}")
    angle_deg = _angle("angle_deg", angle_deg, MAX_RUDDER_ANGLE_DEG)
    record = path_or_record if isinstance(path_or_record, Record) else read_record(path_or_record)
    if trial == "circle":
        return evaluate_circle(record, angle_deg=angle_deg, execute_s=execute_s, length_m=length_m)
    if trial == "zigzag":
        return evaluate_zigzag(record, heading_deg=angle_deg, rudder_deg=angle_deg, execute_s=execute_s,
                               length_m=length_m)
    raise InputError(f"trial must be 'circle' or 'zigzag', got {trial!r}")


def circle_metrics(record: Record, execute_s: float | None = None) -> dict[str, Any]:
    """Return the turning-circle metrics dict of a record (see evaluate_circle)."""
    return evaluate_circle(record, execute_s=execute_s).metrics


def zigzag_metrics(record: Record, heading_deg: float = 10.0, execute_s: float | None = None) -> dict[str, Any]:
    """Return the zig-zag metrics dict of a record (see evaluate_zigzag)."""
    return evaluate_zigzag(record, heading_deg=heading_deg, execute_s=execute_s).metrics
