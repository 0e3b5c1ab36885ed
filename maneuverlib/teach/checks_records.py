"""Self-check of Assignment M1: the turning distances read from a cleaned trial record.

The student's ``record_turning(t_s, north_m, east_m, heading_deg, execute_s, approach_deg)`` returns
(advance, transfer, tactical diameter) in m from the smoothed track; the reference reads them as
:func:`maneuverlib.records.evaluate` does (linear interpolation at the execute and at the 90 and
180 deg crossings of the heading change, :func:`~maneuverlib.geometry.turning_geometry`). The test
records are shipped synthetic circles (port and starboard, full and model scale), each at its
detected execute and approach heading.
"""
import functools
import math

import numpy as np

from .. import geometry, records
from ..datafiles import data_path
from ..records import evaluation, execute
from .compare import compare

MODULES = (records, geometry)  # an answer calling these hands the exercise to the library
# record -> the sample interval (s) the check reads it at: every second sample of a full-scale record, every
# fifth of the model's (the graded release stores the test records: they stay small)
CIRCLES = {"synthetic_circle_35_port.csv": 2.0, "synthetic_circle_35_starboard_helm.csv": 2.0,
           "synthetic_model_circle_35_port.csv": 0.5}


def _arrays(t_s, north_m, east_m, heading_deg):
    """Return the four columns as float arrays."""
    return (np.asarray(a, dtype=float) for a in (t_s, north_m, east_m, heading_deg))


def _crossings(t, change, execute_s, angles, nearest=False):
    """Return (turn, [time where turn * change first reaches each angle after execute_s])."""
    start = int(np.searchsorted(t, execute_s))
    turn = -1.0 if change[-1] < 0 else 1.0
    times = []
    for angle in angles:
        hit = execute.crossing_time(t, turn * change, angle, start)
        if nearest:
            hit = float(t[np.searchsorted(t, hit)])
        times.append(hit)
    return turn, times


def record_turning_reference(t_s, north_m, east_m, heading_deg, execute_s, approach_deg, nearest=False,
                             origin=False, psi_in_deg=False):
    """Return (advance, transfer, tactical diameter) in m of a cleaned circle record (or with a mistake)."""
    t, x, y, h = _arrays(t_s, north_m, east_m, heading_deg)
    turn, (t90, t180) = _crossings(t, h - approach_deg, execute_s, (90.0, 180.0), nearest)
    at = [(float(np.interp(tt, t, x)), float(np.interp(tt, t, y))) for tt in (execute_s, t90, t180)]
    if origin:
        at[0] = (float(x[0]), float(y[0]))
    psi = approach_deg if psi_in_deg else math.radians(approach_deg)
    metrics = geometry.turning_geometry(*at[0], psi, *at[1], *at[2], turn)
    return metrics["advance_m"], metrics["transfer_m"], metrics["tactical_diameter_m"]


@functools.cache
def _cases():
    """Return the test cases: (t, north, east, heading, execute_s, approach_deg) of shipped circles, port and
    starboard, full and model scale, from shortly before the execute to shortly after the 180 deg point."""
    out = []
    for name, dt in CIRCLES.items():
        record = records.read_record(data_path("trials", name))
        found = records.evaluate(record, "circle").metrics
        t_e = found["execute_s"]
        d = record.data
        t = d.index.to_numpy()
        step = max(1, round(dt / record.dt_s))
        keep = np.flatnonzero((t > t_e - 0.1 * found["time_to_180_s"]) & (t < t_e + 1.1 * found["time_to_180_s"]))
        keep = keep[::step]
        out.append((t[keep], d["north_m"].to_numpy()[keep], d["east_m"].to_numpy()[keep],
                    d["heading_deg"].to_numpy()[keep], float(t_e), float(evaluation.approach_heading_deg(record, t_e))))
    return tuple(out)


def record_turning(student):
    """Check a student's record_turning(t_s, north_m, east_m, heading_deg, execute_s, approach_deg)."""
    ref = record_turning_reference

    def swapped(*c):
        advance, transfer, diameter = ref(*c)
        return transfer, advance, diameter

    def signed(*c):
        t, x, y, h = _arrays(*c[:4])
        turn = -1.0 if h[-1] - c[5] < 0 else 1.0
        advance, transfer, diameter = ref(*c)
        return advance, turn * transfer, turn * diameter

    def unrotated(*c):
        t, x, y, h = _arrays(*c[:4])
        turn, (t90, t180) = _crossings(t, h - c[5], c[4], (90.0, 180.0))
        x_e, y_e = np.interp(c[4], t, x), np.interp(c[4], t, y)
        return (float(np.interp(t90, t, x) - x_e), turn * float(np.interp(t90, t, y) - y_e),
                turn * float(np.interp(t180, t, y) - y_e))

    def at_90(*c):
        advance, transfer, _ = ref(*c)
        return advance, transfer, transfer

    def straight_line(*c):
        t, x, y, h = _arrays(*c[:4])
        _, (_, t180) = _crossings(t, h - c[5], c[4], (90.0, 180.0))
        advance, transfer, _ = ref(*c)
        return advance, transfer, math.hypot(np.interp(t180, t, x) - np.interp(c[4], t, x),
                                             np.interp(t180, t, y) - np.interp(c[4], t, y))

    mistakes = [
        ("advance and transfer swapped: return (advance, transfer, tactical diameter), in that order", swapped),
        ("signed distances: transfer and tactical diameter are lengths towards the side of the turn, "
         "positive for a starboard turn too", signed),
        ("the distances are not rotated into the approach heading: project the displacement on "
         "(cos, sin) of approach_deg and across it", unrotated),
        ("approach_deg used in degrees in cos and sin: convert it with math.radians",
         lambda *c: ref(*c, psi_in_deg=True)),
        ("the distances are measured from the first sample of the record, not from the position at the "
         "execute", lambda *c: ref(*c, origin=True)),
        ("the tactical diameter read at 90 deg: it is the distance across the approach heading where the "
         "heading has changed by 180 deg", at_90),
        ("a straight-line distance for the tactical diameter: it is the part across the approach heading "
         "only", straight_line),
        ("the positions of the first sample past 90 and 180 deg: interpolate the time of the crossing, then "
         "the position at that time", lambda *c: ref(*c, nearest=True)),
    ]
    return compare("record_turning", student, ref, list(_cases()), mistakes, rtol=1e-5, atol=1e-3,
                   modules=MODULES,
                   describe=lambda c: f"the record executed at {c[4]:.1f} s on an approach heading of {c[5]:.1f} deg")
