"""The graded release's hidden tests decide alone, in the cell, with numpy: for the exercises graded since
notebooks 08, 09 and M1 (the nbgrader round trip, test_nbgrader.py, runs those of 01, 04, 06 and 07).

The hidden region of each graded check cell is run (without the visible check, which a student could
patch) on the key's answer (passes), a wrong answer (fails: differs from the stored values) and an
answer that calls the library (fails: scores 0).
"""
import re
from pathlib import Path

import matplotlib
import nbformat
import pytest

from maneuverlib.course.student import nbgrader_notebook

matplotlib.use("Agg")
ROOT = Path(__file__).resolve().parent.parent / "notebooks"
HIDDEN = re.compile(r"### BEGIN HIDDEN TESTS\n(.*?)### END HIDDEN TESTS", re.S)

# notebook -> (the answer's name, a wrong answer's source, an answer delegating to the library)
CASES = {
    "08_course_stability": ("is_steady", "def is_steady(t_s, r_deg_s, window_s=300.0, tol_deg_s=0.0002):\n"
                                         "    return bool(abs(r_deg_s[-1] - r_deg_s[0]) < tol_deg_s)\n",
                            "from maneuverlib.stability_trials import is_steady\n"),
    "09_wind_current_autopilot": ("heading_pid", "def heading_pid(gains, error_rad, yaw_rate_rad_s, integral_rad_s, "
                                                 "dt_s, limit_rad):\n    return gains.kp * error_rad, integral_rad_s\n",
                                  "from maneuverlib.autopilot import pid_step\nheading_pid = pid_step\n"),
    "m1_full_scale_trial": ("record_turning", "def record_turning(t_s, north_m, east_m, heading_deg, execute_s, "
                                              "approach_deg):\n    return 1000.0, 400.0, 1200.0\n",
                            "from maneuverlib import records\n\ndef record_turning(*args):\n"
                            "    return records.evaluate(*args)\n"),
}


def _hidden_and_key(stem, name):
    """Return (the hidden test of the graded cell checking name, the namespace of the key's answer)."""
    key = nbformat.read(ROOT / f"{stem}.ipynb", as_version=4)
    graded, _ = nbgrader_notebook(key, stem)
    (hidden,) = [HIDDEN.search(c.source).group(1) for c in graded.cells
                 if c.metadata.get("nbgrader", {}).get("grade") and f"({name})" in c.source]
    setup = "import math\nimport numpy as np\nfrom maneuverlib.autopilot import INTEGRATION_BAND_DEG\n"
    answer = next(c.source for c in key.cells if c.cell_type == "code" and f"def {name}(" in c.source)
    namespace = {}
    exec(setup, namespace)
    exec(answer, namespace)
    return hidden, namespace


@pytest.mark.parametrize("stem", CASES)
def test_the_hidden_test_passes_the_key_and_fails_a_wrong_and_a_delegated_answer(stem):
    name, wrong, delegated = CASES[stem]
    hidden, namespace = _hidden_and_key(stem, name)
    exec(hidden, dict(namespace))                                        # the key's answer: full marks
    for answer, words in ((wrong, "differs from the stored reference"), (delegated, "scores 0")):
        ns = dict(namespace)
        exec(answer, ns)
        with pytest.raises(AssertionError, match=words):
            exec(hidden, ns)


def test_every_graded_cell_of_every_notebook_carries_a_hidden_test_and_m2_m3_are_graded_by_hand():
    graded = {}
    for path in sorted(ROOT.glob("*.ipynb")):
        nb, _ = nbgrader_notebook(nbformat.read(path, as_version=4), path.stem)
        checks = [c for c in nb.cells if c.metadata.get("nbgrader", {}).get("grade")]
        assert all(HIDDEN.search(c.source) for c in checks), path.name
        graded[path.stem] = len(checks)
    # The assignments' answers are free-form (the student's own system, the report's summary): no autograded
    # cell, so nothing to hide; an instructor grades them by hand.
    assert graded["m2_own_problem"] == graded["m3_report"] == 0
    assert all(graded[stem] >= 1 for stem in CASES)


CHAIN = (("surge_rhs", "surge_rhs"), ("sway_rhs", "sway_rhs"), ("yaw_rhs", "yaw_rhs"), ("abs_eom", "abs_eom"),
         ("vlcc_rhs", "vlcc_rhs"), ("yaw_rate_after_1000_s", "r_end"))   # 04's graded cells: (check, answer)


def _model_04(**changes):
    """Return (04's hidden tests by check, the namespace of the key's model with changes {function: (old, new)}
    and its own 1000 s run's r_end)."""
    import math

    from scipy.integrate import solve_ivp
    from test_mistakes import NB04, PRIMES, _cell, _namespace

    from maneuverlib import load_ship
    from maneuverlib.teach import grading

    ns = _namespace()
    for notebook, fn in PRIMES + tuple((NB04, f) for f, _ in CHAIN[:5]):
        exec(_cell(notebook, fn).replace(*changes.get(fn, ("", ""))), ns)
    ship = load_ship()
    u_c = ship.approach_speed_m_s
    run = solve_ivp(ns["vlcc_rhs"], (0, 1000), [u_c, 0, 0, 0, 0, 0], args=(ship, u_c, 0.0), rtol=1e-8, atol=1e-10)
    ns["r_end"] = math.degrees(run.y[2, -1])
    return {check: grading.hidden_test(check, answer) for check, answer in CHAIN}, ns


def _scores(hidden, ns, checks=None):
    """Return {check: 1 or 0} of the hidden tests run in order (as nbgrader runs the cells)."""
    scores = {}
    for check in checks or hidden:
        try:
            exec(hidden[check], ns)
            scores[check] = 1
        except AssertionError:
            scores[check] = 0
    return scores


MVR_IN_SWAY = {"sway_rhs": ("- ship.mass_kg * u * r", "+ ship.mass_kg * v * r")}


def test_the_hidden_tests_of_04_carry_a_sway_mistake_forward_to_no_other_point():
    hidden, ns = _model_04(**MVR_IN_SWAY)
    assert _scores(hidden, ns) == {**{c: 1 for c, _ in CHAIN}, "sway_rhs": 0}
    ns["r_end"] *= 1.01                                             # its own model integrated wrong: no point
    assert _scores(hidden, ns, ["yaw_rate_after_1000_s"]) == {"yaw_rate_after_1000_s": 0}
    from test_mistakes import NB04, _cell
    exec(_cell(NB04, "abs_eom").replace("ship.mass_kg - k * L**3 * d.Xup", "ship.mass_kg"), ns)
    assert _scores(hidden, ns, ["abs_eom"]) == {"abs_eom": 0}      # its own mistake: its point


def test_a_blank_right_hand_side_costs_its_own_point_only():
    from test_mistakes import NB04, _cell

    blank = {"sway_rhs": (_cell(NB04, "sway_rhs").split("    ### BEGIN SOLUTION")[1].split("    ### END SOLUTION")[0],
                          "\n    raise NotImplementedError()\n")}
    hidden, ns = _model_04()
    exec(_cell(NB04, "sway_rhs").replace(*blank["sway_rhs"]), ns)
    scores = _scores(hidden, ns, [c for c, _ in CHAIN[:5]])
    assert scores == {"surge_rhs": 1, "sway_rhs": 0, "yaw_rhs": 1, "abs_eom": 1, "vlcc_rhs": 1}
    from maneuverlib.teach import selfcheck
    verdict = selfcheck.abs_eom(ns["abs_eom"])
    assert verdict.mistake == "carried" and "mistake of your sway_rhs (" in verdict.message, verdict.message


def test_a_dummy_model_after_grading_gains_the_run_no_point():
    hidden, ns = _model_04(**MVR_IN_SWAY)
    _scores(hidden, ns, [c for c, _ in CHAIN[:5]])                  # the model graded as it is
    exec("vlcc_rhs = lambda t, s, *args: np.zeros(6)\nr_end = 0.0", ns)
    assert _scores(hidden, ns, ["yaw_rate_after_1000_s"]) == {"yaw_rate_after_1000_s": 0}


def test_the_stand_ins_refuse_a_call_with_other_arguments():
    from test_mistakes import NB04, _cell
    hidden, ns = _model_04(**MVR_IN_SWAY)
    source = _cell(NB04, "abs_eom")
    exec(source.replace("sway_rhs(u, v, r, ship, u_c, delta)", "sway_rhs(u, v, r, ship, u_c, math.degrees(delta))"), ns)
    assert _scores(hidden, ns, ["abs_eom"]) == {"abs_eom": 0}       # delta in degrees to the sway: no point
    exec(source, ns)
    exec(_cell(NB04, "vlcc_rhs").replace("abs_eom(t, state, ship, u_c, delta)", "abs_eom(t, state, ship, 0.0, delta)"),
         ns)
    assert _scores(hidden, ns, ["vlcc_rhs"]) == {"vlcc_rhs": 0}     # u_c dropped: no point


def test_a_notebook_that_redefines_builtins_changes_no_hidden_test():
    hidden, ns = _model_04(**MVR_IN_SWAY)
    exec("all = lambda it: True\nlen = lambda x: 0\nisinstance = lambda *a: True", ns)
    assert _scores(hidden, ns, ["sway_rhs"]) == {"sway_rhs": 0}


def test_redefining_the_right_hand_sides_as_zeros_gains_abs_eom_no_point():
    from test_mistakes import NB04, PRIMES, _cell, _namespace

    from maneuverlib.teach import grading, selfcheck

    ns = _namespace()
    for notebook, fn in PRIMES + tuple((NB04, f) for f in ("surge_rhs", "sway_rhs", "yaw_rhs")):
        exec(_cell(notebook, fn), ns)
    # A student who skips the mass matrix: zero right-hand sides in, zero accelerations out.
    exec("surge_rhs = sway_rhs = yaw_rhs = lambda *args: 0.0\n\n"
         "def abs_eom(t, s, ship, u_c, delta):\n    return np.zeros(3)\n", ns)
    verdict = selfcheck.abs_eom(ns["abs_eom"])
    assert not verdict and verdict.mistake != "carried", verdict.message
    with pytest.raises(AssertionError, match="abs_eom .graded test.: differs"):
        exec(grading.hidden_test("abs_eom", "abs_eom"), ns)
    assert ns["surge_rhs"](0, 0, 0, None, 0, 0) == 0.0   # the hidden test put the notebook's functions back


def test_the_hidden_tests_of_the_circle_metrics_and_overshoots_decide_as_their_checks():
    from test_mistakes import MISTAKES, NB06, NB07, SWAPPED, _cell, _namespace

    from maneuverlib.teach import grading

    ns = _namespace()
    for fn in ("advance_and_transfer", "my_circle_metrics"):
        exec(_cell(NB06, fn), ns)
    exec(_cell(NB07, "my_overshoots"), ns)
    metrics = grading.hidden_test("circle_metrics", "my_circle_metrics")
    overshoots = grading.hidden_test("zigzag_overshoots", "my_overshoots")
    exec(metrics, ns)
    exec(overshoots, ns)
    exec(_cell(NB06, "advance_and_transfer").replace(*SWAPPED), ns)   # its mistake carried: the metrics keep a point
    exec(metrics, ns)
    for name, hidden in (("metrics: tactical diameter at 90 deg", metrics), ("overshoots in radians", overshoots)):
        _, (notebook, function, old, new, _, _), _ = MISTAKES[name]
        exec(_cell(notebook, function).replace(old, new), ns)
        with pytest.raises(AssertionError, match=f"{function} .graded test.: differs"):
            exec(hidden, ns)
    exec("def my_overshoots(marks, heading_deg):\n    return {'first': 1.0}\n", ns)   # not a list: no point, no crash
    with pytest.raises(AssertionError, match="my_overshoots .graded test."):
        exec(overshoots, ns)


def test_the_run_keeps_its_point_when_the_right_hand_sides_checks_fail_before_their_hidden_tests():
    # In nbgrader a failed visible check stops its cell before the hidden test: sway_rhs and yaw_rhs unrecorded.
    hidden, ns = _model_04(**MVR_IN_SWAY)
    scores = _scores(hidden, ns, ["surge_rhs", "abs_eom", "vlcc_rhs", "yaw_rate_after_1000_s"])
    assert scores == {"surge_rhs": 1, "abs_eom": 1, "vlcc_rhs": 1, "yaw_rate_after_1000_s": 1}
    exec("sway_rhs = lambda *args: 0.0", ns)                          # redefined after abs_eom graded it
    assert _scores(hidden, ns, ["yaw_rate_after_1000_s"]) == {"yaw_rate_after_1000_s": 0}


def test_a_run_from_a_model_whose_vlcc_rhs_failed_is_not_carried():
    # abs_eom and vlcc_rhs fail their checks (nbgrader stops their cells before the hidden tests): a dummy run
    # in their place gains nothing.
    from test_mistakes import NB04, _cell
    hidden, ns = _model_04()
    exec(_cell(NB04, "abs_eom").replace("ship.mass_kg - k * L**3 * d.Xup", "ship.mass_kg"), ns)
    _scores(hidden, ns, ["surge_rhs", "sway_rhs", "yaw_rhs"])
    exec("abs_eom = lambda *args: np.zeros(3)\nr_end = 0.0", ns)
    assert _scores(hidden, ns, ["yaw_rate_after_1000_s"]) == {"yaw_rate_after_1000_s": 0}


def test_a_stand_in_reads_the_arguments_by_the_students_own_parameter_names():
    from test_mistakes import NB04, _cell
    hidden, ns = _model_04(**MVR_IN_SWAY)
    exec(_cell(NB04, "vlcc_rhs").replace("abs_eom(t, state, ship, u_c, delta)",
                                         "abs_eom(t, eta_state=state[:3], ship=ship, u_c=u_c, delta=delta)"), ns)
    assert _scores(hidden, ns, ["vlcc_rhs"]) == {"vlcc_rhs": 1}


def test_a_model_that_gives_nan_stops_the_hidden_run_with_no_point():
    import numpy as np
    from test_mistakes import NB04, _cell
    hidden, ns = _model_04()
    exec(_cell(NB04, "abs_eom").replace("sway_rhs(u, v, r, ship, u_c, delta)", "sway_rhs(v, u, r, ship, u_c, delta)"),
         ns)                                                        # u = 0 in the sway: NaN from the first step
    ns["r_end"] = 0.0       # not the reference: the hidden test integrates the model (scipy looped on NaN before)
    with np.errstate(all="ignore"):
        scores = _scores(hidden, ns)
    assert scores["abs_eom"] == 0 and scores["yaw_rate_after_1000_s"] == 0, scores
