"""Self-checks of Exercises 6 and 7: the turning circle and the zig-zag, from the student's own runs.

The references are the library's trials (:func:`~maneuverlib.maneuvers.circle_test`,
:func:`~maneuverlib.maneuvers.zigzag_test`) and its geometry; the comparison is
:mod:`maneuverlib.teach.compare`'s.
"""
import functools
import inspect
import math

import numpy as np

from .. import criteria, geometry, maneuvers
from ..maneuvers import circle_test, zigzag_test
from ..ship import modified, ship_or_default
from ..validate import InputError
from .checks_drivers import CIRCLE_MARKS, reference_circle_run, reference_zigzag_run
from .compare import carry_forward, compare, compare_value, same, with_reference_for

# ---------------------------------------------------------------- Exercise 6: the turning circle

def advance_and_transfer(student):
    """Check a student's advance_and_transfer(x_e, y_e, psi_e, x_90, y_90) -> (advance, transfer)."""
    cases = [(0.0, 0.0, 0.0, 1000.0, -430.0), (100.0, 50.0, math.radians(30), 1200.0, 300.0),
             (-500.0, 200.0, math.radians(-100), -400.0, -900.0), (10.0, 0.0, math.radians(180), -990.0, 420.0)]

    def reference(x_e, y_e, psi_e, x_90, y_90):
        advance, across = geometry.along_across(x_e, y_e, psi_e, x_90, y_90)
        return advance, abs(across)

    def unrotated(x_e, y_e, psi_e, x_90, y_90):
        return x_90 - x_e, abs(y_90 - y_e)

    def from_origin(x_e, y_e, psi_e, x_90, y_90):
        return reference(0.0, 0.0, psi_e, x_90, y_90)

    def swapped(x_e, y_e, psi_e, x_90, y_90):
        dx, dy = x_90 - x_e, y_90 - y_e
        return dx * math.sin(psi_e) + dy * math.cos(psi_e), abs(-dx * math.cos(psi_e) + dy * math.sin(psi_e))

    def swapped_outputs(x_e, y_e, psi_e, x_90, y_90):
        return reference(x_e, y_e, psi_e, x_90, y_90)[::-1]

    def straight_line(x_e, y_e, psi_e, x_90, y_90):
        advance, transfer = reference(x_e, y_e, psi_e, x_90, y_90)
        return advance, math.hypot(advance, transfer)

    mistakes = [
        ("the outputs are swapped: return (advance, transfer), the advance first", swapped_outputs),
        ("a straight-line distance: the transfer is the part across the approach heading only", straight_line),
        ("the distances are not rotated into the approach heading: project on (cos psi_e, sin psi_e)", unrotated),
        ("the distances are measured from the origin, not from the position at rudder execute", from_origin),
        ("cos and sin are swapped: the heading is measured from north (x0) towards east (y0)", swapped),
    ]
    return compare("advance_and_transfer", student, reference, cases, mistakes, modules=(geometry,),
                    describe=lambda c: f"execute at ({c[0]}, {c[1]}), heading {math.degrees(c[2]):.0f} deg")


def _at(t, values, time):
    """Return values linearly interpolated at time."""
    return float(np.interp(time, t, values))


def _crossing(t, change, angle, start):
    """Return the time at which |change| first reaches angle after the index start (linear interpolation)."""
    k = start + int(np.argmax(np.abs(change[start:]) >= angle))
    if abs(change[k]) < angle:
        raise InputError(f"the heading does not change by {angle} deg in the record")
    a, b = abs(change[k - 1]), abs(change[k])
    return t[k - 1] + (angle - a) / (b - a) * (t[k] - t[k - 1])


def turning_distances(t_s, x0_m, y0_m, heading_deg, execute_s, angle_deg=180.0):
    """Return (along, across) in m from the execute point to the point where the heading has changed by
    angle_deg, read from a sampled track (the reference of the tactical-diameter exercise)."""
    t, x, y, h = (np.asarray(a, dtype=float) for a in (t_s, x0_m, y0_m, heading_deg))
    x_e, y_e, h_e = _at(t, x, execute_s), _at(t, y, execute_s), _at(t, h, execute_s)
    start = int(np.searchsorted(t, execute_s))
    t_hit = _crossing(t, h - h_e, angle_deg, max(start, 1))
    return geometry.along_across(x_e, y_e, math.radians(h_e), _at(t, x, t_hit), _at(t, y, t_hit))


@functools.cache
def _circle_tracks():
    """Return the test tracks of the tactical-diameter check: (t, x0, y0, heading, execute_s) tuples."""
    ship = ship_or_default(None)
    tracks = []
    for rudder, execute in ((35.0, 60.0), (-35.0, 60.0), (20.0, 30.0)):
        s = circle_test(ship, rudder_deg=rudder, execute_s=execute).series
        tracks.append((s.index.to_numpy(), s["x0_m"].to_numpy(), s["y0_m"].to_numpy(), s["heading_deg"].to_numpy(),
                       execute))
    # The first circle again, approached on a heading of 40 deg from a point 500 m north, 300 m east.
    t, x, y, h, execute = tracks[0]
    c, s_ = math.cos(math.radians(40)), math.sin(math.radians(40))
    tracks.append((t, 500.0 + x * c - y * s_, 300.0 + x * s_ + y * c, h + 40.0, execute))
    return tuple(tracks)


def tactical_diameter(student):
    """Check a student's tactical_diameter(t_s, x0_m, y0_m, heading_deg, execute_s) -> m, from a sampled track."""
    def reference(t, x, y, h, execute):
        return abs(turning_distances(t, x, y, h, execute)[1])

    def at_90(t, x, y, h, execute):
        return abs(turning_distances(t, x, y, h, execute, 90.0)[1])

    def along(t, x, y, h, execute):
        return abs(turning_distances(t, x, y, h, execute)[0])

    def signed(t, x, y, h, execute):
        return turning_distances(t, x, y, h, execute)[1]

    def unrotated(t, x, y, h, execute):
        t_hit = _crossing(t, h - _at(t, h, execute), 180.0, 1)
        return abs(_at(t, y, t_hit) - _at(t, y, execute))

    def from_origin(t, x, y, h, execute):
        t_hit = _crossing(t, h - _at(t, h, execute), 180.0, 1)
        return abs(geometry.along_across(0.0, 0.0, math.radians(_at(t, h, execute)), _at(t, x, t_hit),
                                         _at(t, y, t_hit))[1])

    def straight_line(t, x, y, h, execute):
        return math.hypot(*turning_distances(t, x, y, h, execute))

    mistakes = [
        ("a straight-line distance from the execute point: the tactical diameter is the part across the approach "
         "heading", straight_line),
        ("the transfer: the tactical diameter is read where the heading has changed by 180 deg, not 90 deg", at_90),
        ("the distance along the approach heading; the tactical diameter is measured across it", along),
        ("a signed distance: the tactical diameter is a length, positive for either side", signed),
        ("the distance is not rotated into the approach heading: project on (-sin psi_e, cos psi_e)", unrotated),
        ("the distance is measured from the origin, not from the position at rudder execute", from_origin),
    ]
    return compare("tactical_diameter", student, reference, list(_circle_tracks()), mistakes, rtol=1e-3, atol=0.5,
                   modules=(geometry, maneuvers),
                    describe=lambda c: f"the circle executed at {c[4]:g} s on an approach heading of {c[3][0]:.0f} deg")


def reference_advance_and_transfer(x_e, y_e, psi_e, x_90, y_90):
    """Return (advance, transfer) in m: the reference of the advance_and_transfer exercise."""
    advance, across = geometry.along_across(x_e, y_e, psi_e, x_90, y_90)
    return advance, abs(across)


# The same reference as code for the hidden test (which imports nothing of the library): geometry's formula.
_INLINE_ADVANCE_AND_TRANSFER = inspect.getsource(geometry.along_across) + (
    "\n\ndef advance_and_transfer(x_e, y_e, psi_e, x_90, y_90):\n"
    "    advance, across = along_across(x_e, y_e, psi_e, x_90, y_90)\n"
    "    return advance, abs(across)\n")
CIRCLE_METRICS = ("advance_m", "transfer_m", "tactical_diameter_m")


@functools.cache
def _circle_marks():
    """Return the test marks of the circle-metrics check: port and starboard circles, and the port circle
    approached on a heading of 40 deg from a point 500 m north, 300 m east (one-tuples of marks)."""
    port, starboard = reference_circle_run(rudder_deg=35.0), reference_circle_run(rudder_deg=-35.0)
    c, s_ = math.cos(math.radians(40)), math.sin(math.radians(40))
    turned = {}
    for name, (t, state) in port.items():
        state = np.array(state, dtype=float)
        x, y = state[3], state[4]
        state[3], state[4], state[5] = 500.0 + x * c - y * s_, 300.0 + x * s_ + y * c, state[5] + math.radians(40)
        turned[name] = (t, state)
    return tuple((m,) for m in (port, starboard, turned))


def _metrics_from(marks, at, kind=""):
    """Return the circle metrics of marks from the advance_and_transfer at, or as a usual mistake kind makes them."""
    (_, e), (_, s90), (_, s180) = (marks[n] for n in CIRCLE_MARKS)
    x_e, y_e, psi_e = (0.0, 0.0, e[5]) if kind == "origin" else (e[3], e[4], e[5])
    advance, transfer = at(x_e, y_e, psi_e, s90[3], s90[4])
    along_180, tactical = at(x_e, y_e, psi_e, s180[3], s180[4])
    if kind == "swapped":
        advance, transfer = transfer, advance
    elif kind == "at_90":
        tactical = transfer
    elif kind == "along":
        tactical = abs(along_180)
    elif kind == "straight":
        tactical = math.hypot(along_180, tactical)
    return {"advance_m": advance, "transfer_m": transfer, "tactical_diameter_m": tactical}


def circle_metrics(student):
    """Check a student's my_circle_metrics(marks) -> {advance_m, transfer_m, tactical_diameter_m} in m."""
    cases = list(_circle_marks())

    mistakes = [(text, functools.partial(_metrics_from, at=reference_advance_and_transfer, kind=kind))
                for kind, text in (
        ("at_90", "the tactical diameter read at the 90 deg mark: it is the distance across the approach heading "
                  "at the 180 deg mark"),
        ("swapped", "advance and transfer swapped: the advance is along the approach heading, the transfer across"),
        ("along", "the tactical diameter along the approach heading: it is measured across it"),
        ("straight", "a straight-line distance to the 180 deg mark: the tactical diameter is its part across the "
                     "approach heading"),
        ("origin", "the distances measured from the origin, not from the position at rudder execute"))]

    def reference(marks):
        return _metrics_from(marks, reference_advance_and_transfer)

    at = {"advance_and_transfer": reference_advance_and_transfer}   # what it calls, right
    carry = carry_forward(student, list(at), list(at.values()), cases, 1e-6, 1e-6, "your metrics are read right",
                          lambda: list(at), keys=CIRCLE_METRICS)

    def diagnose(got):
        # Its own mistake under a wrong advance_and_transfer: named as if that were right.
        with_reference = with_reference_for(student, at, cases, CIRCLE_METRICS)
        for description, wrong in mistakes:
            wrong_out = [np.asarray(list(wrong(*c).values()), dtype=float) for c in cases]
            if same(with_reference, wrong_out, 1e-6, 1e-6):
                return f"{description} (your advance_and_transfer is wrong as well: its check names how)"
        return ""

    carry.spec = ("inline", ("advance_and_transfer",), _INLINE_ADVANCE_AND_TRANSFER)
    return compare("my_circle_metrics", student, reference, cases, mistakes, rtol=1e-6, atol=1e-6,
                   modules=(geometry, maneuvers), carry=carry, keys=CIRCLE_METRICS, diagnose=diagnose,
                   describe=lambda c: f"the circle executed at {c[0]['execute'][0]:g} s with the 180 deg mark at "
                                      f"{c[0]['turned_180'][0]:.0f} s")


def tactical_diameter_at_20_deg(value_l):
    """Check the tactical diameter of the 20 deg port circle in ship lengths (Exercise 6, things to try)."""
    ship = ship_or_default(None)
    expected = circle_test(ship, rudder_deg=20.0).metrics["tactical_diameter_m"] / ship.L_m
    at_35 = circle_test(ship).metrics["tactical_diameter_m"] / ship.L_m
    mistakes = [("metres: divide by the ship length L to give ship lengths", expected * ship.L_m),
                ("the 35 deg circle: rerun with rudder_deg=20", at_35)]
    return compare_value("tactical_diameter_at_20_deg", value_l, expected, mistakes, unit=" L")


# ---------------------------------------------------------------- Exercise 7: the zig-zag

def first_overshoot_limit(student):
    """Check a student's first_overshoot_limit(l_over_v_s) -> the IMO 10/10 first-overshoot limit (deg)."""
    cases = [(4.0,), (9.99,), (10.0,), (18.0,), (29.9,), (30.0,), (45.3,)]
    mistakes = [
        ("below L/V = 10 s the limit is a constant 10 deg", lambda x: 5 + 0.5 * x if x < 30 else 20.0),
        ("from L/V = 30 s on the limit is a constant 20 deg", lambda x: 10.0 if x < 10 else 5 + 0.5 * x),
        ("that is the second-overshoot formula: the first is 5 + 0.5 L/V",
         lambda x: 25.0 if x < 10 else 40.0 if x >= 30 else 17.5 + 0.75 * x),
        ("the middle range is 5 + 0.5 L/V deg", lambda x: 10.0 if x < 10 else 20.0 if x >= 30 else 0.5 * x),
    ]
    return compare("first_overshoot_limit", student, criteria.first_overshoot_limit_deg, cases, mistakes,
                   modules=(criteria,),
                    describe=lambda c: f"L/V = {c[0]} s")


def zigzag_extremes(heading_deg, check_deg, psi0_deg=None):
    """Return [(side, extreme heading change in deg)] after each reversal of a sampled zig-zag record.

    The heading change is measured from psi0_deg (default: the first sample); a reversal is where it
    reaches check_deg to the current side; the extreme is the largest change to that side before the
    next reversal (or the end of the record).
    """
    heading = np.asarray(heading_deg, dtype=float)
    change = heading - (heading[0] if psi0_deg is None else psi0_deg)
    out, k, side = [], 0, None
    while k < len(change):
        reached = np.abs(change[k:]) >= check_deg if side is None else side * change[k:] >= check_deg
        hits = np.nonzero(reached)[0]
        if hits.size == 0:
            break
        k += int(hits[0])
        side = side or float(np.sign(change[k]))
        back = np.nonzero(-side * change[k:] >= check_deg)[0]
        end = k + int(back[0]) if back.size else len(change)
        out.append((side, float(np.max(side * change[k:end]))))
        if back.size == 0:
            break
        side, k = -side, end
    return out


def overshoots_from_history(heading_deg, check_deg):
    """Return the overshoot angles (deg), one per reversal, of a sampled zig-zag heading record."""
    extremes = zigzag_extremes(heading_deg, check_deg)
    return geometry.overshoot_angles([math.radians(x) for _, x in extremes], 0.0, math.radians(check_deg))


@functools.cache
def _zigzag_records():
    """Return the test records of the overshoot check: (heading_deg array, check_deg) tuples."""
    ship = ship_or_default(None)
    z10 = zigzag_test(ship, rudder_deg=10, heading_deg=10, reversals=4).series["heading_deg"].to_numpy()
    z20 = zigzag_test(ship, rudder_deg=20, heading_deg=20, reversals=3).series["heading_deg"].to_numpy()
    return ((z10, 10.0), (z10 + 350.0, 10.0), (z20, 20.0))


def overshoots(student):
    """Check a student's overshoots(heading_deg, check_deg) -> [deg], one per reversal, from a heading record."""
    def amplitudes(h, check):
        return [x for _, x in zigzag_extremes(h, check)]

    def signed(h, check):
        sides = [side for side, _ in zigzag_extremes(h, check)]
        return [side * x for side, x in zip(sides, overshoots_from_history(h, check))]

    def absolute(h, check):
        extremes = zigzag_extremes(h, check, psi0_deg=0.0)
        return geometry.overshoot_angles([math.radians(x) for _, x in extremes], 0.0, math.radians(check))

    def first_only(h, check):
        return overshoots_from_history(h, check)[:1]

    mistakes = [
        ("the extremes of the heading change: the overshoot is what lies beyond the check angle", amplitudes),
        ("signed overshoots: an overshoot is a positive angle on either side", signed),
        ("the heading itself, not its change from the initial heading: subtract heading_deg[0]", absolute),
        ("only the first overshoot: the function returns one per reversal", first_only),
    ]
    return compare("overshoots", student, overshoots_from_history, list(_zigzag_records()), mistakes,
                   modules=(geometry, maneuvers),
                    rtol=1e-4, atol=0.01,
                    describe=lambda c: f"the {c[1]:g}/{c[1]:g} record starting at heading {c[0][0]:.0f} deg")


@functools.cache
def _zigzag_marks_cases():
    """Return the test cases of the overshoots-from-marks check: (marks, check heading in deg) tuples."""
    return ((reference_zigzag_run(rudder_deg=10.0, heading_deg=10.0, reversals=2), 10.0),
            (reference_zigzag_run(rudder_deg=20.0, heading_deg=20.0, reversals=2), 20.0),
            (reference_zigzag_run(rudder_deg=10.0, heading_deg=10.0, reversals=4), 10.0))


def _overshoots_from_marks(marks, heading_deg, kind=""):
    """Return the overshoots (deg) of a zig-zag's marks (psi0 = 0), or as a usual mistake kind makes them."""
    extremes = [marks[f"extreme_{k}"][1][5] for k in range(1, sum(n.startswith("extreme_") for n in marks) + 1)]
    if kind == "radians":
        return [abs(psi) - heading_deg for psi in extremes]
    degrees = [math.degrees(psi) for psi in extremes]
    if kind == "extremes":
        return [abs(d) for d in degrees]
    if kind == "signed":
        return [d - math.copysign(heading_deg, d) for d in degrees]
    found = geometry.overshoot_angles(extremes, 0.0, math.radians(heading_deg))
    return found[:1] if kind == "first" else found


def zigzag_overshoots(student):
    """Check a student's my_overshoots(marks, heading_deg) -> [deg], one per reversal, from a zig-zag's marks."""
    mistakes = [(text, functools.partial(_overshoots_from_marks, kind=kind)) for kind, text in (
        ("radians", "the heading in radians: the marks' psi is in rad, convert it with math.degrees"),
        ("extremes", "the extreme headings themselves: the overshoot is how far they lie beyond the check heading"),
        ("signed", "signed overshoots: an overshoot is a positive angle on either side"),
        ("first", "only the first overshoot: the function returns one per reversal"))]
    return compare("my_overshoots", student, _overshoots_from_marks, list(_zigzag_marks_cases()), mistakes,
                   rtol=1e-6, atol=1e-6, modules=(geometry, maneuvers),
                   describe=lambda c: f"the {c[1]:g}/{c[1]:g} zig-zag with {len(c[0]) // 2} reversals")


def first_overshoot_stable_ship(value_deg):
    """Check the first 10/10 overshoot (deg) of the VLCC with Nv x 0.3, a course-stable ship (Exercise 7)."""
    ship = ship_or_default(None)
    stable = zigzag_test(modified(ship, scale={"Nv": 0.3}), reversals=2).metrics["overshoots_deg"]
    default = zigzag_test(ship, reversals=2).metrics["overshoots_deg"]
    mistakes = [("the default ship's first overshoot: scale Nv with modified(ship, scale={'Nv': 0.3})", default[0]),
                ("the second overshoot; the prompt asks for the first", stable[1]),
                ("a negative angle: an overshoot is positive", -stable[0])]
    return compare_value("first_overshoot_stable_ship", value_deg, stable[0], mistakes, unit=" deg")
