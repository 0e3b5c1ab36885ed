"""Each usual mistake, injected into the course's own exercise code, fails its check with a verdict naming it.

The exercise cell of the notebook (the solution key) is executed with one textual change - the
mistake a student makes - after the cells it needs; the check must fail and its one-line message must
name the mistake (and, for a whole abs_eom, only the equation that is wrong).
"""
import math
from pathlib import Path

import nbformat
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from maneuverlib import load_ship
from maneuverlib.teach import compare, selfcheck

ROOT = Path(__file__).resolve().parent.parent / "notebooks"


def _cell(notebook, defines):
    """Return the source of the code cell of notebook that defines the function defines."""
    nb = nbformat.read(ROOT / notebook, as_version=4)
    return next(c.source for c in nb.cells if c.cell_type == "code" and f"def {defines}(" in c.source)


def _namespace():
    """Return the names the exercise cells use (the notebooks' set-up cells)."""
    return {"math": math, "np": np, "solve_ivp": solve_ivp}


def _with(notebook, defines, old, new, count=1, needs=()):
    """Return the function defines of notebook with old replaced by new in its cell (the injected mistake)."""
    ns = _namespace()
    for notebook_, name in needs:
        exec(_cell(notebook_, name), ns)
    source = _cell(notebook, defines)
    assert source.count(old) >= count, f"{old!r} is not in the cell of {defines}"
    exec(source.replace(old, new), ns)
    return ns[defines]


NB04, NB01, NB06 = "04_nonlinear_abs_model.ipynb", "01_free_fall.ipynb", "06_circle_test.ipynb"
NB07 = "07_zigzag_test.ipynb"
M1 = "m1_full_scale_trial.ipynb"
M1_RETURN = "return advance, turn * across_90, turn * along_across(crossing(180.0))[1]"
M1_CROSSING = "return t[k - 1] + (t[k] - t[k - 1]) * a / (a - b)"
M1_ROTATION = "return dx * math.cos(psi) + dy * math.sin(psi), -dx * math.sin(psi) + dy * math.cos(psi)"
M1_EXECUTE = "x_e, y_e = np.interp(execute_s, t, x), np.interp(execute_s, t, y)"
PRIMES = ((NB04, "primes"),)
RHS = PRIMES + ((NB04, "surge_rhs"), (NB04, "sway_rhs"), (NB04, "yaw_rhs"))
D = "    vp, rp, eta, e = primes(u, v, r, ship, u_c)\n"

EOM = RHS + ((NB04, "abs_eom"),)
SWAPPED = ("return dx * math.cos(psi_e) + dy * math.sin(psi_e), abs(-dx * math.sin(psi_e) + dy * math.cos(psi_e))",
           "return abs(-dx * math.sin(psi_e) + dy * math.cos(psi_e)), dx * math.cos(psi_e) + dy * math.sin(psi_e)")
ACROSS = "return abs(-(x_180 - x_e) * math.sin(psi_e) + (y_180 - y_e) * math.cos(psi_e))"
ALL_SETS = "i = 0 if eta >= 2 else 1 if eta >= 0 else 2 if eta >= -1 else 3"
OVERSHOOT = "result.append(float(np.max(side * change[k:end])) - check_deg)"
FIRST_RUDDER = "command, side = math.radians(rudder_deg), -1.0"

# name -> (check, (notebook, function, old, new, count, cells it needs), words the verdict must hold)
MISTAKES = {
    "delta in degrees": (selfcheck.sway_rhs, (NB04, "sway_rhs", D, D + "    delta = math.degrees(delta)\n", 1, PRIMES),
                         "delta used in degrees"),
    "delta converted twice": (selfcheck.yaw_rhs, (NB04, "yaw_rhs", D, D + "    delta = math.radians(delta)\n", 1,
                                                  PRIMES), "a second time"),
    "psi in degrees": (selfcheck.vlcc_rhs, (NB04, "vlcc_rhs", "(psi)", "(math.degrees(psi))", 4, EOM),
                       "psi used in degrees"),
    "psi converted twice": (selfcheck.vlcc_rhs, (NB04, "vlcc_rhs", "(psi)", "(math.radians(psi))", 4, EOM),
                            "psi converted to radians a second time"),
    "v'^2 instead of v'|v'|": (selfcheck.sway_rhs, (NB04, "sway_rhs", "d.Yvv * vp * abs(vp)", "d.Yvv * vp**2", 1,
                                                    PRIMES), "v'^2"),
    "loading terms times eta": (selfcheck.yaw_rhs, (NB04, "yaw_rhs", ") * e)", ") * eta)", 1, PRIMES),
                                "multiplied by eta instead of (eta - 1)"),
    "Ys forgotten": (selfcheck.sway_rhs, (NB04, "sway_rhs", "d.Ys + ", "", 1, PRIMES), "Ys forgotten"),
    "m v r in sway": (selfcheck.sway_rhs, (NB04, "sway_rhs", "- ship.mass_kg * u * r", "+ ship.mass_kg * v * r", 1,
                                           PRIMES), "m v r put in sway"),
    "-m u r in yaw": (selfcheck.yaw_rhs, (NB04, "yaw_rhs", "ship.L_m**3 * u**2\n",
                                          "ship.L_m**3 * u**2 - ship.mass_kg * u * r\n", 1, PRIMES),
                      "-m u r put in yaw"),
    "Ydr delta r' without |delta|": (selfcheck.sway_rhs, (NB04, "sway_rhs", "d.Ydr * abs(delta) * rp",
                                                          "d.Ydr * delta * rp", 1, PRIMES), "without |delta|"),
    "surge with sets 1-2 only": (selfcheck.surge_rhs, (NB04, "surge_rhs", ALL_SETS, "i = 0 if eta >= 2 else 1", 1,
                                                       PRIMES), "only the coefficient sets 1 and 2"),
    "z instead of zdot": (selfcheck.free_fall_rhs, (NB01, "free_fall_rhs", "abs(zdot) * zdot", "abs(z) * z", 1, ()),
                          "z used instead of zdot"),
    "linear drag": (selfcheck.free_fall_rhs, (NB01, "free_fall_rhs", "abs(zdot) * zdot", "zdot", 1, ()), "linear drag"),
    "swapped outputs": (selfcheck.advance_and_transfer, (NB06, "advance_and_transfer", *SWAPPED, 1, ()),
                        "outputs are swapped"),
    "straight-line distance": (selfcheck.tactical_diameter, (NB06, "tactical_diameter", ACROSS,
                                                             "return math.hypot(x_180 - x_e, y_180 - y_e)", 1, ()),
                               "straight-line distance"),
    "overshoot from zero": (selfcheck.overshoots, (NB07, "overshoots", OVERSHOOT,
                                                   "result.append(float(np.max(side * change[k:end])))", 1, ()),
                            "the extremes of the heading change"),
    "first rudder to starboard": (selfcheck.zigzag_run, (NB07, "my_zigzag_test", FIRST_RUDDER,
                                                         "command, side = -math.radians(rudder_deg), 1.0", 1, ()),
                                  "the first rudder goes to starboard"),
    "metrics: tactical diameter at 90 deg": (selfcheck.circle_metrics, (
        NB06, "my_circle_metrics", '"tactical_diameter_m": advance_and_transfer(e[3], e[4], e[5], s180[3], s180[4])[1]',
        '"tactical_diameter_m": transfer', 1, ((NB06, "advance_and_transfer"),)), "read at the 90 deg mark"),
    "overshoots in radians": (selfcheck.zigzag_overshoots, (
        NB07, "my_overshoots", 'abs(math.degrees(marks[f"extreme_{k}"][1][5]))', 'abs(marks[f"extreme_{k}"][1][5])',
        1, ()), "the heading in radians"),
    # M1: the turning distances from a cleaned record
    "M1 signed distances": (selfcheck.record_turning, (M1, "record_turning", M1_RETURN,
                                                        "return advance, across_90, along_across(crossing(180.0))[1]",
                                                        1, ()), "signed distances"),
    "M1 not interpolated": (selfcheck.record_turning, (M1, "record_turning", M1_CROSSING, "return t[k]", 1, ()),
                            "first sample past 90 and 180"),
    "M1 from the first sample": (selfcheck.record_turning, (M1, "record_turning", M1_EXECUTE, "x_e, y_e = x[0], y[0]",
                                                             1, ()), "first sample of the record"),
    "M1 not rotated": (selfcheck.record_turning, (M1, "record_turning", M1_ROTATION, "return dx, dy", 1, ()),
                       "not rotated"),
    "M1 heading in degrees": (selfcheck.record_turning, (M1, "record_turning", "psi = math.radians(approach_deg)",
                                                          "psi = approach_deg", 1, ()), "used in degrees"),
    "M1 tactical diameter at 90 deg": (selfcheck.record_turning, (M1, "record_turning", "along_across(crossing(180.0))",
                                                                   "along_across(crossing(90.0))", 1, ()),
                                       "read at 90 deg"),
}


@pytest.mark.parametrize("name", MISTAKES)
def test_an_injected_mistake_fails_its_check_with_a_verdict_naming_it(name):
    check, (notebook, function, old, new, count, needs), words = MISTAKES[name]
    verdict = check(_with(notebook, function, old, new, count, needs))
    assert not verdict, f"{name} passed its check"
    assert words in verdict.message, verdict.message
    assert "\n" not in verdict.message


def test_the_exercise_cells_as_written_pass_their_checks():
    assert selfcheck.record_turning(_with(M1, "record_turning", "", ""))
    assert selfcheck.sway_rhs(_with(NB04, "sway_rhs", "", "", needs=PRIMES))
    assert selfcheck.surge_rhs(_with(NB04, "surge_rhs", "", "", needs=PRIMES))
    assert selfcheck.circle_metrics(_with(NB06, "my_circle_metrics", "", "", needs=((NB06, "advance_and_transfer"),)))
    assert selfcheck.zigzag_overshoots(_with(NB07, "my_overshoots", "", ""))


def test_circle_metrics_over_a_swapped_advance_and_transfer_keep_their_point():
    metrics = _with(NB06, "my_circle_metrics", "", "", needs=((NB06, "advance_and_transfer"),))
    metrics.__globals__["advance_and_transfer"] = _with(NB06, "advance_and_transfer", *SWAPPED)
    verdict = selfcheck.circle_metrics(metrics)
    assert verdict.mistake == "carried" and "mistake of your advance_and_transfer" in verdict.message, verdict.message


def _abs_eom_with_surge_without_mvr():
    """Return the notebook's abs_eom over the key's right-hand sides, the surge's m v r left out."""
    ns = _namespace()
    for notebook, fn in PRIMES + ((NB04, "sway_rhs"), (NB04, "yaw_rhs")):
        exec(_cell(notebook, fn), ns)
    exec(_cell(NB04, "surge_rhs").replace(" + ship.mass_kg * v * r", ""), ns)
    exec(_cell(NB04, "abs_eom"), ns)
    return ns["abs_eom"]


def test_a_whole_abs_eom_with_only_the_surge_wrong_names_only_the_surge():
    own = _abs_eom_with_surge_without_mvr()

    def whole(t, state, ship, u_c, delta):  # its own forces: no surge_rhs of a notebook to carry from
        return own(t, state, ship, u_c, delta)

    verdict = selfcheck.abs_eom(whole)
    assert not verdict
    assert verdict.message == "abs_eom: looks like m v r (surge) is missing.", verdict.message


def test_abs_eom_over_a_wrong_surge_rhs_keeps_its_point_and_names_the_surge_rhs():
    verdict = selfcheck.abs_eom(_abs_eom_with_surge_without_mvr())
    assert verdict and verdict.mistake == "carried"
    assert verdict.message == ("abs_eom: point kept: your mass-matrix solve is right; the result carries the mistake "
                               "of your surge_rhs (its check above names it) - fix surge_rhs and run the cells from "
                               "there again."), verdict.message
    assert "abs_eom" not in compare.PASSED and "abs_eom" in compare.CARRIED  # the runs below keep the reference


def test_vlcc_rhs_and_the_run_over_a_wrong_sway_rhs_keep_their_points():
    ns = _namespace()
    for notebook, fn in PRIMES + ((NB04, "surge_rhs"), (NB04, "yaw_rhs")):
        exec(_cell(notebook, fn), ns)
    exec(_cell(NB04, "sway_rhs").replace("- ship.mass_kg * u * r", "+ ship.mass_kg * v * r"), ns)
    for fn in ("abs_eom", "vlcc_rhs"):
        exec(_cell(NB04, fn), ns)
    assert not selfcheck.sway_rhs(ns["sway_rhs"])
    assert selfcheck.abs_eom(ns["abs_eom"]).mistake == "carried"
    verdict = selfcheck.vlcc_rhs(ns["vlcc_rhs"])
    assert verdict.mistake == "carried" and "carries the mistake of your sway_rhs (" in verdict.message, verdict.message
    ship = load_ship()
    u_c = ship.approach_speed_m_s
    run = solve_ivp(ns["vlcc_rhs"], (0, 1000), [u_c, 0, 0, 0, 0, 0], args=(ship, u_c, 0.0), rtol=1e-8, atol=1e-10)
    r_end = math.degrees(run.y[2, -1])
    assert abs(r_end - (-0.25)) > 0.1  # the wrong model's run: far from the VLCC's
    verdict = selfcheck.yaw_rate_after_1000_s(r_end)
    assert verdict.mistake == "carried" and "sway_rhs" in verdict.message, verdict.message
    assert not selfcheck.yaw_rate_after_1000_s(r_end * 1.01)  # its own model integrated wrong: no point
    assert not selfcheck.yaw_rate_after_1000_s(-0.25 * 1.01)


def test_a_circle_metrics_mistake_is_named_under_a_wrong_advance_and_transfer_too():
    _, (notebook, function, old, new, _, needs), words = MISTAKES["metrics: tactical diameter at 90 deg"]
    metrics = _with(notebook, function, old, new, needs=needs)
    metrics.__globals__["advance_and_transfer"] = _with(NB06, "advance_and_transfer", *SWAPPED)
    verdict = selfcheck.circle_metrics(metrics)
    assert not verdict and words in verdict.message and "advance_and_transfer is wrong as well" in verdict.message


def test_an_abs_eom_mistake_is_named_alone_under_a_wrong_sway_rhs():
    ns = _namespace()
    for notebook, fn in PRIMES + ((NB04, "surge_rhs"), (NB04, "yaw_rhs")):
        exec(_cell(notebook, fn), ns)
    exec(_cell(NB04, "sway_rhs").replace("- ship.mass_kg * u * r", "+ ship.mass_kg * v * r"), ns)
    exec(_cell(NB04, "abs_eom").replace("ship.mass_kg - k * L**3 * d.Xup", "ship.mass_kg"), ns)
    verdict = selfcheck.abs_eom(ns["abs_eom"])
    assert not verdict and "m v r" not in verdict.message, verdict.message
    assert "the mass matrix or the solve" in verdict.message, verdict.message
    assert "sway_rhs is wrong as well" in verdict.message, verdict.message
