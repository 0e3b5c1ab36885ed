"""Self-checks a student runs after writing an exercise's function or number: the catalogue.

Each check evaluates the student's answer and the library's reference at a few states and returns a
:class:`~maneuverlib.teach.compare.CheckResult`: truthy when it passed, with a one-line ``message``.
Every check cell ends so::

    verdict = selfcheck.free_fall_rhs(free_fall_rhs)
    assert verdict, verdict.message

A failed check therefore stops the cell with its one-line verdict (nbgrader counts it as a failed
test). The comparison is :mod:`~maneuverlib.teach.compare`'s; the checks live in one module per
group of exercises; :func:`install_cell_guard` (:mod:`~maneuverlib.teach.guard`) is called by the
student edition's first cell, never on import.
"""
from .autopilot_check import heading_pid_check
from .checks_abs import (
                         abs_eom,
                         reference_vlcc_rhs,
                         surge_rhs,
                         sway_rhs,
                         vlcc_rhs,
                         yaw_rate_after_1000_s,
                         yaw_rate_with_half_nv,
                         yaw_rhs,
)
from .checks_basics import (
                         ball_path_rhs,
                         drop_from_30_m,
                         free_fall_rhs,
                         half_drag_recovery,
                         path_drag,
                         path_drag_ratio,
                         penalty_at_10_kn,
                         stability_index,
                         stability_with_weaker_nv,
)
from .checks_drivers import circle_run, reference_circle_run, reference_zigzag_run, rudder_rate, zigzag_run
from .checks_records import record_turning
from .checks_trials import (
                         advance_and_transfer,
                         circle_metrics,
                         first_overshoot_limit,
                         first_overshoot_stable_ship,
                         overshoots,
                         overshoots_from_history,
                         tactical_diameter,
                         tactical_diameter_at_20_deg,
                         turning_distances,
                         zigzag_extremes,
                         zigzag_overshoots,
)
from .compare import PLACEHOLDER, CheckResult, own_or_reference
from .guard import install_cell_guard
from .stability_check import is_steady_check

CHECKS = {
    "01": [free_fall_rhs, drop_from_30_m],
    "02": [ball_path_rhs, half_drag_recovery],
    "03": [stability_index, stability_with_weaker_nv],
    "04": [surge_rhs, sway_rhs, yaw_rhs, abs_eom, vlcc_rhs, yaw_rate_after_1000_s, yaw_rate_with_half_nv],
    "05": [path_drag, path_drag_ratio, penalty_at_10_kn],
    "06": [advance_and_transfer, tactical_diameter, rudder_rate, circle_run, circle_metrics,
           tactical_diameter_at_20_deg],
    "07": [first_overshoot_limit, overshoots, zigzag_run, zigzag_overshoots, first_overshoot_stable_ship],
    "08": [is_steady_check],
    "09": [heading_pid_check],
    "m1": [record_turning],
}

__all__ = ["CHECKS", "PLACEHOLDER", "CheckResult", "install_cell_guard", "overshoots_from_history",
           "own_or_reference", "reference_circle_run", "reference_vlcc_rhs", "reference_zigzag_run",
           "turning_distances", "zigzag_extremes"] + sorted(
    {f.__name__ for checks in CHECKS.values() for f in checks})
