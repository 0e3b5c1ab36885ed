"""Self-check of notebook 08's exercise: the steadiness criterion of the spiral test.

Built like the checks of :mod:`maneuverlib.teach.selfcheck` (and reusing its comparison): the
reference is the library's own :func:`maneuverlib.steady_hold.is_steady`.
"""
import numpy as np

from .. import stability_trials, steady_hold
from ..stability_trials import is_steady
from .compare import compare


def _cases():
    """Return argument tuples (t_s, r_deg_s, window_s, tol_deg_s) of is_steady: records a trial could give."""
    t = np.arange(0.0, 1201.0, 10.0)
    uneven = np.sort(np.concatenate([np.arange(0.0, 1000.0, 7.0), [1000.0]]))
    settled_late = np.where(t < 700, -0.3 + 0.0005 * t, 0.05)
    return [
        (t, np.full_like(t, -0.25), 300.0, 0.0002),                  # a steady turn
        (t, -0.25 + 1e-5 * t, 300.0, 0.0002),                        # still creeping up
        (t, 0.2 - 1e-5 * t, 300.0, 0.0002),                          # creeping down: the size counts
        (t, settled_late, 300.0, 0.0002),                            # changed early, steady at the end
        (t[:20], np.full(20, 0.1), 300.0, 0.0002),                   # shorter than one window
        (uneven, 0.2 + 0.1 * np.exp(-uneven / 80.0), 300.0, 0.0002),  # decaying, off-grid window start
        (uneven, 0.2 + 0.1 * np.exp(-uneven / 200.0), 300.0, 0.0002),
        (t, 0.1 + 1e-6 * t, 120.0, 0.001),                           # another window and tolerance
    ]


def is_steady_check(student):
    """Check a student's is_steady(t_s, r_deg_s, window_s, tol_deg_s) against the library's criterion."""
    def signed(t, r, w, tol):
        return bool(t[-1] - t[0] >= w and r[-1] - np.interp(t[-1] - w, t, r) < tol)

    def from_start(t, r, w, tol):
        return bool(t[-1] - t[0] >= w and abs(r[-1] - r[0]) < tol)

    def last_two(t, r, w, tol):
        return bool(t[-1] - t[0] >= w and abs(r[-1] - r[-2]) < tol)

    def no_length(t, r, w, tol):
        return bool(abs(r[-1] - np.interp(t[-1] - w, t, r)) < tol)

    mistakes = [
        ("the change is compared with its sign: a yaw rate that falls passes; use abs()", signed),
        ("the change is taken from the first sample, not from window_s before the last one", from_start),
        ("only the last two samples are compared: the window is window_s seconds long", last_two),
        ("a record shorter than one window counts as steady: it must return False", no_length),
    ]
    return compare("is_steady", student, is_steady, _cases(), mistakes, modules=(stability_trials, steady_hold),
                    describe=lambda c: f"a record of {c[0][-1] - c[0][0]:g} s, window {c[2]:g} s, "
                                       f"tolerance {c[3]:g} deg/s")
