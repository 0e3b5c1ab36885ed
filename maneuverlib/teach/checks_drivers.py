"""Self-checks of the student's own simulator in Exercises 6 and 7: the steering gear and the trial drivers.

A driver returns its marks, ``{name: (t_s, state)}`` with ``state = [u, v, r, x0, y0, psi, delta]``
(SI, rad): ``execute``, ``turned_90``, ``turned_180`` for the circle; ``reversal_1`` ... and
``extreme_1`` ... for the zig-zag. The check runs it and compares its marks (time, position,
heading) with those of the library's trial; a known wrong run (the gear ignored, the other side,
the rate in deg/s taken as rad/s) is named.
"""
import math

import numpy as np

from .. import geometry, maneuvers, rudder, simulate
from ..maneuvers import circle_test, zigzag_test
from ..ship import ship_or_default
from .compare import RECORD, blank_message, compare, delegation, delegation_message, failed, passed, prefixes

MODULES = (maneuvers, simulate, rudder, geometry)  # an answer calling these hands the driver to the library


def _rate_cases():
    """Return argument tuples (delta, command, rate) of rudder_rate, in rad and rad/s."""
    return [(0.0, 0.61, 0.04), (0.3, 0.61, 0.04), (0.61, 0.61, 0.04), (0.2, -0.35, 0.1), (-0.35, -0.35, 0.1),
            (-0.1, 0.0, 0.02), (0.5, 0.2, 0.087)]


def rudder_rate(student):
    """Check a student's rudder_rate(delta, command, rate) -> d(delta)/dt in rad/s."""
    def reference(delta, command, rate):
        gap = command - delta
        return 0.0 if abs(gap) < 1e-12 else math.copysign(rate, gap)

    mistakes = [
        ("the rudder moves away from the command: the rate has the sign of (command - delta)",
         lambda d, c, r: -reference(d, c, r)),
        ("the rudder does not stop at the command: the rate is 0 once delta equals the command",
         lambda d, c, r: math.copysign(r, c - d) if c != d else math.copysign(r, c)),
        ("the rate has the sign of the command, not of (command - delta)",
         lambda d, c, r: math.copysign(r, c) if abs(c - d) > 1e-12 else 0.0),
    ]
    return compare("rudder_rate", student, reference, _rate_cases(), mistakes, rtol=1e-9, atol=1e-12,
                   modules=MODULES, describe=lambda c: f"delta = {c[0]} rad, command = {c[1]} rad, rate = {c[2]} rad/s")


def _mark_vector(marks, names):
    """Return [t, x0, y0, heading in deg] of the marks names, flat (from a driver's {name: (t, state)})."""
    out = []
    for name in names:
        t, state = marks[name]
        state = np.asarray(state, dtype=float).ravel()
        out += [float(t), float(state[3]), float(state[4]), math.degrees(float(state[5]))]
    return np.array(out)


def _trial_vector(trial, names):
    """Return the same vector from a library trial's marks."""
    return np.array([x for n in names for x in (trial.marks[n].t_s, trial.marks[n].x0_m, trial.marks[n].y0_m,
                                                 trial.marks[n].heading_deg)])


def _run_driver(name, student, calls, names, references, variants, atol):
    """Run a driver at each call (kwargs) and compare its marks; return a CheckResult."""
    target = delegation(student, MODULES)
    if target:
        return failed(name, delegation_message(name, target), mistake="delegation")
    expected = [references(kwargs) for kwargs in calls]
    RECORD[name] = ("driver", ship_or_default(None), calls, expected, names, atol, prefixes(MODULES))
    got = []
    for kwargs in calls:
        try:
            marks = student(ship_or_default(None), **kwargs)
            got.append(_mark_vector(marks, names))
        except NotImplementedError as error:
            return failed(name, blank_message(name, student, error), mistake="blank")
        except KeyError as error:
            return failed(name, f"{name}: the marks returned have no {error} (it returns "
                                f"{{name: (t, state)}} with the names {', '.join(names)})")
        except Exception as error:
            return failed(name, f"{name}({', '.join(f'{k}={v}' for k, v in kwargs.items())}) raised "
                                f"{type(error).__name__}: {error}")
    if all(np.allclose(g, e, rtol=1e-4, atol=atol) for g, e in zip(got, expected)):
        return passed(name, f"{name}: your marks agree with the library's trial in all {len(calls)} runs. Well done!",
                      student)
    for description, variant in variants:
        try:
            if all(np.allclose(g, variant(kwargs), rtol=1e-4, atol=atol) for g, kwargs in zip(got, calls)):
                return failed(name, f"{name}: looks like {description}.", mistake=description)
        except Exception:
            continue
    k = next(k for k, (g, e) in enumerate(zip(got, expected)) if not np.allclose(g, e, rtol=1e-4, atol=atol))
    g, e = got[k].reshape(-1, 4), expected[k].reshape(-1, 4)
    row = next(r for r in range(len(names)) if not np.allclose(g[r], e[r], rtol=1e-4, atol=atol))
    args = ", ".join(f"{key}={value}" for key, value in calls[k].items())
    return failed(name, f"{name}({args}): the mark {names[row]} is at t, x0, y0, heading = "
                        f"{np.round(g[row], 2).tolist()}, the library's at {np.round(e[row], 2).tolist()}.")


CIRCLE_MARKS = ("execute", "turned_90", "turned_180")
_CIRCLE_CALLS = ({"rudder_deg": 35.0, "execute_s": 60.0, "rate_deg_s": 2.32},
                 {"rudder_deg": -20.0, "execute_s": 30.0, "rate_deg_s": 5.0})


def circle_run(student):
    """Check a student's circle driver(ship, rudder_deg, execute_s, rate_deg_s) -> its marks."""
    def trial(kwargs, **changes):
        return _trial_vector(circle_test(**{**kwargs, **changes}), CIRCLE_MARKS)

    variants = [
        ("the rudder is put over at once: the steering gear must move it at rate_deg_s",
         lambda kw: trial(kw, rate_deg_s=None)),
        ("the rate in deg/s used as rad/s: convert rate_deg_s with math.radians",
         lambda kw: trial(kw, rate_deg_s=min(math.degrees(kw["rate_deg_s"]), 999.0))),
        ("the turn goes to the wrong side: positive rudder turns to port (the heading decreases)",
         lambda kw: trial(kw, rudder_deg=-kw["rudder_deg"])),
    ]
    return _run_driver("my_circle_test", student, _CIRCLE_CALLS, CIRCLE_MARKS, trial, variants, atol=0.5)


def reference_circle_run(ship=None, rudder_deg=35.0, execute_s=60.0, rate_deg_s=2.32, speed_kn=15.0, rtol=1e-6):
    """Return the library's circle marks in the drivers' form, {name: (t_s, state)} (used after a failed check)."""
    trial = circle_test(ship, speed_kn=speed_kn, rudder_deg=rudder_deg, execute_s=execute_s, rate_deg_s=rate_deg_s,
                        rtol=rtol, atol=rtol * 1e-2)
    return {n: (m.t_s, np.array([np.nan, np.nan, np.nan, m.x0_m, m.y0_m, math.radians(m.heading_deg), np.nan]))
            for n, m in trial.marks.items() if n in CIRCLE_MARKS}


def _zigzag_marks(reversals):
    """Return the mark names of a zig-zag driver with reversals reversals."""
    return tuple(f"reversal_{k}" for k in range(1, reversals + 1)) + tuple(f"extreme_{k}"
                                                                         for k in range(1, reversals + 1))


_ZIGZAG_CALLS = ({"rudder_deg": 10.0, "heading_deg": 10.0, "rate_deg_s": 2.32, "reversals": 2},
                 {"rudder_deg": 20.0, "heading_deg": 20.0, "rate_deg_s": 4.0, "reversals": 2})


def zigzag_run(student):
    """Check a student's zig-zag driver(ship, rudder_deg, heading_deg, rate_deg_s, reversals) -> its marks."""
    names = _zigzag_marks(2)

    def trial(kwargs, **changes):
        return _trial_vector(zigzag_test(**{**kwargs, **changes}), names)

    variants = [
        ("the rudder is put over at once: the steering gear must move it at rate_deg_s",
         lambda kw: trial(kw, rate_deg_s=None)),
        ("the first rudder goes to starboard: the zig-zag starts with positive rudder (to port)",
         lambda kw: trial(kw, first_rudder="starboard")),
        ("the rate in deg/s used as rad/s: convert rate_deg_s with math.radians",
         lambda kw: trial(kw, rate_deg_s=math.degrees(kw["rate_deg_s"]))),
    ]
    return _run_driver("my_zigzag_test", student, _ZIGZAG_CALLS, names, trial, variants, atol=0.05)


def reference_zigzag_run(ship=None, rudder_deg=10.0, heading_deg=10.0, rate_deg_s=2.32, reversals=2, speed_kn=15.0):
    """Return the library's zig-zag marks in the drivers' form, {name: (t_s, state)}."""
    trial = zigzag_test(ship, speed_kn=speed_kn, rudder_deg=rudder_deg, heading_deg=heading_deg,
                        rate_deg_s=rate_deg_s, reversals=reversals)
    return {n: (m.t_s, np.array([np.nan, np.nan, np.nan, m.x0_m, m.y0_m, math.radians(m.heading_deg), np.nan]))
            for n, m in trial.marks.items() if n.startswith(("reversal", "extreme"))}
