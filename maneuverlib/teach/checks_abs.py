"""Self-checks of Exercise 4: the three right-hand sides, abs_eom, the kinematics and the 1000 s run.

The checks run on a *test ship* whose every derivative is non-zero (the VLCC's zeros, e.g. Ydr,
would hide a wrong term) and on states in all four coefficient sets of eta = u_c/u (sets 3 and 4
need an astern command, u_c < 0). A wrong answer is compared with the usual mistakes, each made by
:func:`mistaken_forces` from a term table written here, and the verdict names only the equation (and
the term) that is wrong: abs_eom's accelerations are multiplied back by the mass matrix, so each of
the three right-hand sides is judged on its own.

Error carried forward: a mistake costs the check of the cell it is in, and no other. abs_eom passes
when, run with the reference right-hand sides in place of the student's (:func:`compare.with_reference_for`),
it gives the reference accelerations; vlcc_rhs when, run with the reference abs_eom in place of the
student's, it gives the reference; the 1000 s yaw rate when it is the student's own vlcc_rhs
integrated right. Each says which exercise it carries the mistake of, and the runs below keep the
library's reference (:func:`compare.own_or_reference`). Swapping in the reference, rather than
trusting the student's own functions, leaves nothing to gain from redefining them (zeros in, zeros out).
"""
import functools
import itertools
import math

import numpy as np
from scipy.integrate import solve_ivp

from .. import abs_model, maneuvers
from ..abs_model import accelerations, hull_forces, mass_matrix
from ..maneuvers import straight_run
from ..ship import DERIVATIVE_NAMES, modified, ship_or_default
from .compare import (
    CARRIED,
    PASSED,
    carried_message,
    carry_forward,
    compare,
    compare_value,
    evaluate,
    own_functions,
    same,
    with_reference_for,
)

EQUATIONS = ("surge", "sway", "yaw")
MISTAKES = {  # name -> what the verdict says (the equation it is found in is added)
    "delta_deg": "delta used in degrees: the rudder angle arrives in rad, use it as it is",
    "delta_twice": "delta converted to radians a second time: it arrives in rad already",
    "vv_square": "v'^2 (or r'^2) where the model has v'|v'| (r'|r'|): that term must change sign with v' (r')",
    "vvn_square": "v'^2 (eta - 1) where the model has v'|v'| (eta - 1) (Yvvn, Nvvn): it must change sign with v'",
    "loading_eta": "the propeller-loading terms (names ending in n) multiplied by eta instead of (eta - 1)",
    "no_loading_factor": "the propeller-loading terms (names ending in n) without their factor (eta - 1)",
    "no_Ys": "Ys forgotten: the single-screw side force Ys belongs in Y' (a constant term)",
    "no_Ysn": "Ysn forgotten: the single-screw term Ysn (eta - 1) belongs in Y'",
    "no_Ns": "Ns forgotten: the single-screw yaw moment Ns belongs in N' (a constant term)",
    "no_Nsn": "Nsn forgotten: the single-screw term Nsn (eta - 1) belongs in N'",
    "dr_no_abs": "Ydr delta r' (Ndr delta r') without |delta|: the term is Ydr |delta| r'",
    "two_sets": "only the coefficient sets 1 and 2: an astern command (eta < 0) needs set 3 for -1 <= eta < 0 "
                "and set 4 for eta < -1",
    "one_set": "the thrust-resistance set does not follow eta (set 1 for eta >= 2, set 2 for 0 <= eta < 2, "
               "3 for -1 <= eta < 0, 4 below)",
    "cross_flow_swapped": "the cross-flow pairing is swapped: Yvr multiplies v'|r'| and Nvr multiplies |v'| r'",
    "no_mvr": "m v r (surge) is missing",
    "mvr_sign": "-m v r in surge: the surge equation has +m v r",
    "mvr_in_sway": "m v r put in sway: the sway equation has -m u r (m v r belongs to surge)",
    "no_mur": "-m u r (sway) is missing",
    "mur_sign": "+m u r in sway: the sway equation has -m u r",
    "mur_in_yaw": "-m u r put in yaw: with x_G = 0 the yaw equation has no rigid-body term",
    "moment_length": "the yaw moment lacks one factor L: N = (rho/2) L^3 u^2 N'",
    "prime": "the force is still nondimensional: multiply X' and Y' by (rho/2) L^2 u^2 and N' by (rho/2) L^3 u^2",
}
WHOLE_MISTAKES = {
    "no_added_mass": "the added masses (Xup, Yvp, Yrp, Nvp, Nrp) are missing from the mass matrix",
    "no_solve": "the right-hand sides f are returned as accelerations: solve M eta_dot = f (np.linalg.solve)",
    "inverse_transposed": "the mass matrix's coupling terms are transposed: row 2 holds -(rho/2) L^4 Yrp, "
                          "row 3 -(rho/2) L^4 Nvp",
}


def test_ship(ship=None):
    """Return the ship with each of its zero derivatives set non-zero (so that no term can hide)."""
    ship = ship_or_default(ship)
    zeros = [n for n in DERIVATIVE_NAMES if getattr(ship.derivatives, n) == 0.0]
    return modified(ship, values={n: (-1) ** k * 0.0011 * (1 + k % 3) for k, n in enumerate(zeros)},
                    name="test ship (no zero derivative)")


def _set(eta, kind):
    """Return the index of the (a, b, c) set for eta, as the right answer or a mistake chooses it."""
    if kind == "one_set":
        return 1
    if kind == "two_sets":
        return 0 if eta >= 2 else 1
    return abs_model.coefficient_set(eta)


def _prime(d, vp, rp, delta, eta, kinds):
    """Return (X', Y', N') from the term table of docs/model.md §5, with the mistakes in kinds."""
    if "delta_deg" in kinds:
        delta = math.degrees(delta)
    if "delta_twice" in kinds:
        delta = math.radians(delta)
    e = eta if "loading_eta" in kinds else 1.0 if "no_loading_factor" in kinds else eta - 1.0
    sq_v = vp * vp if "vv_square" in kinds else vp * abs(vp)
    sq_vn = vp * vp if "vvn_square" in kinds else vp * abs(vp)
    sq_r = rp * rp if "vv_square" in kinds else rp * abs(rp)
    dr = delta * rp if "dr_no_abs" in kinds else abs(delta) * rp
    yvr, nvr = (abs(vp) * rp, vp * abs(rp)) if "cross_flow_swapped" in kinds else (vp * abs(rp), abs(vp) * rp)
    ys, ysn = (0.0 if f"no_{k}" in kinds else 1.0 for k in ("Ys", "Ysn"))
    ns, nsn = (0.0 if f"no_{k}" in kinds else 1.0 for k in ("Ns", "Nsn"))
    i = _set(eta, next((k for k in kinds if k in ("one_set", "two_sets")), ""))
    x = (d.a[i] + d.b[i] * eta + d.c[i] * eta**2 + d.Xvr * vp * rp + d.Xvv * vp**2 + d.Xrr * rp**2
         + d.Xdd * delta**2 + d.Xvvn * vp**2 * e + d.Xddnn * delta**2 * e**2)
    y = (ys * d.Ys + d.Yv * vp + d.Yr * rp + d.Yvv * sq_v + d.Yvr * yvr + d.Yd * delta + d.Ydr * dr
         + (ysn * d.Ysn + d.Yvn * vp + d.Yrn * rp + d.Yvvn * sq_vn + d.Ydn * delta) * e)
    n = (ns * d.Ns + d.Nv * vp + d.Nr * rp + d.Nvv * sq_v + d.Nrr * sq_r + d.Nvr * nvr + d.Nd * delta
         + d.Ndr * dr + (nsn * d.Nsn + d.Nvn * vp + d.Nrn * rp + d.Nvvn * sq_vn + d.Ndn * delta) * e)
    return x, y, n


def mistaken_forces(ship, u, v, r, delta, u_c, kinds=()):
    """Return the right-hand sides (f_x, f_y, f_n) of M eta_dot = f, with the mistakes named in kinds."""
    L, m = ship.L_m, ship.mass_kg
    x, y, n = _prime(ship.derivatives, v / u, r * L / u, delta, u_c / u, kinds)
    q = 1.0 if "prime" in kinds else 0.5 * ship.rho_kg_m3 * L**2 * u**2
    n_scale = 1.0 if "prime" in kinds or "moment_length" in kinds else L
    mvr = 0.0 if "no_mvr" in kinds or "mvr_in_sway" in kinds else -1.0 if "mvr_sign" in kinds else 1.0
    mur = 0.0 if "no_mur" in kinds or "mvr_in_sway" in kinds else 1.0 if "mur_sign" in kinds else -1.0
    fy_rigid = mur * m * u * r + (m * v * r if "mvr_in_sway" in kinds else 0.0)
    fn_rigid = -m * u * r if "mur_in_yaw" in kinds else 0.0
    return np.array([x * q + mvr * m * v * r, y * q + fy_rigid, n * q * n_scale + fn_rigid])


def _mass(ship, kinds=()):
    """Return the mass matrix, or the one a mistake builds."""
    if "no_added_mass" in kinds:
        return mass_matrix(modified(ship, scale={"added_mass": 0.0}))
    matrix = mass_matrix(ship)
    return matrix.T if "inverse_transposed" in kinds else matrix


def _cases(ship=None):
    """Return argument tuples (u, v, r, ship, u_c, delta): the test ship in all four eta sets, the VLCC,
    and another ship (so that an answer reading the notebook's ship fails)."""
    vlcc = ship_or_default(ship)
    probe = test_ship(vlcc)
    u_c = vlcc.approach_speed_m_s
    rng = np.random.default_rng(7)
    cases = [(u_c, 0.0, 0.0, vlcc, u_c, 0.0)]  # self-propulsion, rudder amidships
    # eta = u_c/u: >= 2 (set 1), [0, 2) (set 2), [-1, 0) (set 3), < -1 (set 4: astern command)
    for eta in (2.6, 2.0, 1.4, 0.8, 0.0, -0.5, -1.0, -1.8):
        for sign in (1.0, -1.0):
            u = abs(u_c) * rng.uniform(0.45, 1.0)
            v = sign * rng.uniform(0.02, 0.2) * u
            r = -sign * rng.uniform(0.1, 0.5) * u / vlcc.L_m
            delta = sign * rng.uniform(0.05, 0.6)
            cases.append((u, v, r, probe, eta * u, delta))
    for u, v, r, delta in ((0.8 * u_c, -0.3, 0.002, 0.3), (0.5 * u_c, 0.4, -0.004, -0.5)):
        cases.append((u, v, r, vlcc, u_c, delta))
    other = modified(probe, scale={"L_m": 0.8, "rho_kg_m3": 0.98, "m_prime": 1.1, "Iz_prime": 0.9, "Yv": 1.1,
                                   "Nr": 0.9, "Xvv": 1.2, "Nd": 1.1})
    cases.append((0.7 * u_c, 0.2, 0.003, other, u_c, 0.25))
    return cases


def reference_forces(u, v, r, ship, u_c, delta):
    """Return the library's (f_x, f_y, f_n) at a state: hull forces plus the rigid-body terms."""
    x_h, y_h, n_h = hull_forces(ship, u, v, r, delta, u_c)
    return np.array([x_h + ship.mass_kg * v * r, y_h - ship.mass_kg * u * r, n_h])


def _single_and_pairs():
    """Return the mistakes to try: each alone, then each pair."""
    names = list(MISTAKES)
    return [(k,) for k in names] + list(itertools.combinations(names, 2))


def _diagnose_equation(index, values, cases):
    """Return the mistake names (a tuple) that make equation index give values at cases, or ()."""
    for kinds in _single_and_pairs():
        try:
            wrong = [mistaken_forces(s, u, v, r, d, uc, kinds)[index:index + 1] for u, v, r, s, uc, d in cases]
        except (ValueError, ZeroDivisionError, OverflowError):
            continue
        if same(values, wrong, 1e-7, 1e-6):
            return kinds
    return ()


def _verdict(found):
    """Return the verdict for {equation: mistake names or None (unrecognised)}: each mistake once."""
    parts, by_mistake = [], {}
    for equation, kinds in found.items():
        if not kinds:
            parts.append(f"the {equation} equation differs from the reference (no usual mistake recognised)")
        for kind in kinds:
            by_mistake.setdefault(kind, []).append(equation)
    for kind, equations in by_mistake.items():
        where = "" if kind.startswith(("no_mvr", "no_mur", "mvr", "mur")) else f" ({', '.join(equations)})"
        parts.append(MISTAKES[kind] + where)
    return "; ".join(parts)


MODULES = (abs_model, maneuvers)  # an answer that calls into these hands the exercise to the library
OWN_RHS = ("surge_rhs", "sway_rhs", "yaw_rhs")  # the exercises abs_eom calls (its error carried forward)


def _model_culprits(scope, cases, names=(*OWN_RHS, "abs_eom")):
    """Return the student's functions of the model (in scope, a notebook's globals) whose own part is wrong at the
    kinematics check's states [(t, state, ship, u_c, delta)] on the VLCC: a right-hand side that differs from the
    reference, abs_eom (vlcc_rhs) that differs with the reference right-hand sides (abs_eom) in place of the
    student's - the mistakes a result of them carries, each named once where it is made."""
    plain = [(float(c[1][0]), float(c[1][1]), float(c[1][2]), c[2], c[3], c[4]) for c in cases]
    eom_cases = [(c[0], np.asarray(c[1])[:3], *c[2:]) for c in cases]
    below = {"abs_eom": {n: _rhs_reference(k) for k, n in enumerate(OWN_RHS)}, "vlcc_rhs": {"abs_eom": _eom_reference}}
    references = {**{n: (_rhs_reference(k), plain) for k, n in enumerate(OWN_RHS)},
                  "abs_eom": (_eom_reference, eom_cases), "vlcc_rhs": (reference_vlcc_rhs, list(cases))}
    found = []
    for name in names:
        func = scope.get(name)
        if not callable(func):
            continue
        reference, at = references[name]
        if name in below and own_functions(func, below[name]):   # its own part: what it calls swapped for the reference
            func = functools.partial(_with_reference_at, func, below[name])
        if _evaluates_otherwise(func, reference, at):
            found.append(name)
    return found


def _with_reference_at(func, references, *args):
    """Return func's output at args with the notebook's functions in references replaced by them."""
    return with_reference_for(func, references, [args])[0]


def _evaluates_otherwise(func, reference, cases):
    """Return whether func differs from reference at cases (or cannot be evaluated there)."""
    try:
        return not same(evaluate(func, cases), evaluate(reference, cases), 1e-8, 1e-6)
    except Exception:
        return True


def _rhs_reference(index):
    """Return the reference of one right-hand side (index 0 surge, 1 sway, 2 yaw) with the student's signature."""
    def f(u, v, r, ship, u_c, delta):
        return float(reference_forces(u, v, r, ship, u_c, delta)[index])
    return f


def _eom_reference(t, eta_state, ship, u_c, delta):
    """Return the reference accelerations with the signature of the student's abs_eom."""
    return accelerations(ship, float(eta_state[0]), float(eta_state[1]), float(eta_state[2]), delta, u_c)


def _check_equation(name, student, index, ship):
    """Check one equation's right-hand side (index 0 surge, 1 sway, 2 yaw) against the library."""
    cases = _cases(ship)

    def reference(u, v, r, ship_, u_c, delta):
        return reference_forces(u, v, r, ship_, u_c, delta)[index]

    def diagnose(got):
        kinds = _diagnose_equation(index, got, cases)
        return _verdict({EQUATIONS[index]: kinds}) if kinds else ""

    return compare(name, student, reference, cases, [], rtol=1e-8, atol=1e-6, modules=MODULES, diagnose=diagnose,
                   describe=lambda c: f"u, v, r = {c[0]:.4g}, {c[1]:.4g}, {c[2]:.4g}, u_c = {c[4]:.4g}, "
                                      f"delta = {c[5]:.3f} rad on the {c[3].name}")


def surge_rhs(student, ship=None):
    """Check a student's surge_rhs(u, v, r, ship, u_c, delta) -> X_H + m v r in N."""
    return _check_equation("surge_rhs", student, 0, ship)


def sway_rhs(student, ship=None):
    """Check a student's sway_rhs(u, v, r, ship, u_c, delta) -> Y_H - m u r in N."""
    return _check_equation("sway_rhs", student, 1, ship)


def yaw_rhs(student, ship=None):
    """Check a student's yaw_rhs(u, v, r, ship, u_c, delta) -> N_H in N m."""
    return _check_equation("yaw_rhs", student, 2, ship)


def abs_eom(student, ship=None):
    """Check a student's abs_eom(t, [u, v, r], ship, u_c, delta) -> [u_dot, v_dot, r_dot]."""
    cases = [(0.0, np.array([u, v, r]), s, uc, d) for u, v, r, s, uc, d in _cases(ship)]
    plain = [(float(c[1][0]), float(c[1][1]), float(c[1][2]), c[2], c[3], c[4]) for c in cases]

    def reference(t, eta_state, ship_, u_c, delta):
        return accelerations(ship_, eta_state[0], eta_state[1], eta_state[2], delta, u_c)

    def whole(kind):
        def f(t, eta_state, ship_, u_c, delta):
            forces = reference_forces(float(eta_state[0]), float(eta_state[1]), float(eta_state[2]), ship_, u_c,
                                      delta)
            return forces if kind == "no_solve" else np.linalg.solve(_mass(ship_, (kind,)), forces)
        return f

    def part_by_part(got):
        # Multiplied back by the right mass matrix, the answer's accelerations are its right-hand sides.
        forces = [mass_matrix(c[3]) @ g for c, g in zip(plain, got)]
        found = {}
        for index, equation in enumerate(EQUATIONS):
            values = [f[index:index + 1] for f in forces]
            right = [reference_forces(*c)[index:index + 1] for c in plain]
            if not same(values, right, 1e-7, 1e-6):
                found[equation] = _diagnose_equation(index, values, plain)
        return _verdict(found) if found and any(found.values()) else ""

    mistakes = [(text, whole(kind)) for kind, text in WHOLE_MISTAKES.items()]

    def wrong_rhs():
        own = own_functions(student, OWN_RHS) or ()
        return [n for k, (n, f) in enumerate(zip(OWN_RHS, own)) if _evaluates_otherwise(f, _rhs_reference(k), plain)]

    def diagnose(got):
        wrong = wrong_rhs()
        if not wrong:
            return part_by_part(got)
        # Its own mistake under wrong right-hand sides: named as it shows with the reference ones in their place.
        mine = with_reference_for(student, {n: _rhs_reference(k) for k, n in enumerate(OWN_RHS)}, cases)
        found = next((text for text, f in mistakes if same(mine, evaluate(f, cases), 1e-8, 1e-14)), "")
        found = found or part_by_part(mine) or ("the mass matrix or the solve differs from the reference (run "
                                                "with the reference right-hand sides in place of yours)")
        names, checks = " and ".join(wrong), "their checks name" if len(wrong) > 1 else "its check names"
        return f"{found} (your {names} {'are' if len(wrong) > 1 else 'is'} wrong as well: {checks} how)"

    carry = carry_forward(student, OWN_RHS, [_rhs_reference(k) for k in range(3)], cases, 1e-8, 1e-14,
                   "your mass-matrix solve is right", wrong_rhs)
    carry.spec = ("substitute", OWN_RHS, {
        "values": [[f(*c) for f in map(_rhs_reference, range(3))] for c in plain],
        "calls": [([c[0], c[1], c[2], c[4], c[5]], c[3]) for c in plain],   # what the stand-ins must be called with
        "signatures": {n: ("u", "v", "r", "ship", "u_c", "delta") for n in OWN_RHS}})
    return compare("abs_eom", student, reference, cases, mistakes, rtol=1e-8, atol=1e-14, modules=MODULES,
                   diagnose=diagnose, carry=carry,
                   describe=lambda c: f"u, v, r = {np.round(c[1], 5).tolist()}, u_c = {c[3]:.4g}, "
                                      f"delta = {c[4]:.3f} rad on the {c[2].name}")


# ---------------------------------------------------------------- the kinematics and the run

def _kinematics_cases():
    """Return argument tuples (t, state, ship, u_c, delta) of vlcc_rhs, with headings all round."""
    ship = ship_or_default(None)
    u_c = ship.approach_speed_m_s
    return [(0.0, np.array([u_c, 0.0, 0.0, 0.0, 0.0, 0.0]), ship, u_c, 0.0)] + [
        (float(k), np.array([u_c * (0.6 + 0.05 * k), 0.3 - 0.1 * k, 0.001 * (k - 2), 100.0 * k, -50.0 * k, psi]),
         ship, u_c, 0.1 * (k - 2)) for k, psi in enumerate((0.4, 1.9, -2.5, 3.6, 5.0))]


def _vlcc_rhs(psi_kind="", swap=False):
    """Return a vlcc_rhs(t, state, ship, u_c, delta) (the reference, or with one mistake)."""
    def f(t, state, ship, u_c, delta):
        u, v, r, _, _, psi = (float(x) for x in state[:6])
        psi = math.degrees(psi) if psi_kind == "deg" else math.radians(psi) if psi_kind == "twice" else psi
        dots = accelerations(ship, u, v, r, delta, u_c)
        c, s = (math.sin(psi), math.cos(psi)) if swap else (math.cos(psi), math.sin(psi))
        return [*dots, u * c - v * s, u * s + v * c, r]
    return f


def reference_vlcc_rhs(t, state, ship, u_c, delta):
    """Return the library's time derivative of state = [u, v, r, x0, y0, psi] (in place of a failed vlcc_rhs)."""
    return _vlcc_rhs()(t, state, ship, u_c, delta)


def vlcc_rhs(student):
    """Check a student's vlcc_rhs(t, [u, v, r, x0, y0, psi], ship, u_c, delta) -> its time derivative."""
    mistakes = [
        ("psi used in degrees: the heading in the state is in rad, use math.cos(psi) as it is", _vlcc_rhs("deg")),
        ("psi converted to radians a second time: the state's heading is in rad already", _vlcc_rhs("twice")),
        ("cos and sin swapped: x0 (north) grows with u cos(psi), y0 (east) with u sin(psi)", _vlcc_rhs(swap=True)),
    ]
    cases = _kinematics_cases()
    carry = carry_forward(student, ("abs_eom",), [_eom_reference], cases, 1e-7, 1e-12, "your kinematics are right",
                   lambda: _model_culprits(student.__globals__, cases))
    carry.spec = ("substitute", ("abs_eom",), {
        "values": [[_eom_reference(*c)] for c in cases],
        "calls": [([*(float(x) for x in c[1][:3]), c[3], c[4]], c[2]) for c in cases],
        "signatures": {"abs_eom": ("t", "state", "ship", "u_c", "delta")}})
    return compare("vlcc_rhs", student, _vlcc_rhs(), cases, mistakes, rtol=1e-7, atol=1e-12,
                   modules=(maneuvers,), carry=carry,
                   describe=lambda c: f"state {np.round(c[1], 4).tolist()}, delta = {c[4]:.2f} rad")


RUN_TOLERANCES = {"rtol": 1e-8, "atol": 1e-10}  # the notebook's 1000 s run (its hint gives them)


MAX_RUN_CALLS = 200_000  # a 1000 s run of the model takes a few thousand evaluations; more is a model that runs away


def own_yaw_rate_deg_s(rhs, ship, u_c, duration_s, max_calls=MAX_RUN_CALLS):
    """Return the yaw rate (deg/s) at duration_s of rhs integrated from the straight course, rudder amidships
    (NaN for a model that gives a non-finite value or needs more than max_calls evaluations)."""
    calls = [0]

    def finite(t, y, *args):
        calls[0] += 1
        dy = np.asarray(rhs(t, y, *args), dtype=float)
        if not np.all(np.isfinite(dy)) or calls[0] > max_calls:
            raise FloatingPointError("the model does not give a finite run")
        return dy

    try:
        run = solve_ivp(finite, (0.0, duration_s), [u_c, 0.0, 0.0, 0.0, 0.0, 0.0], args=(ship, u_c, 0.0),
                        **RUN_TOLERANCES)
    except FloatingPointError:
        return math.nan
    return math.degrees(run.y[2, -1]) if run.success else math.nan


def yaw_rate_after_1000_s(r_deg_s):
    """Check the yaw rate (deg/s) of the student's own 1000 s run at 15 kn, rudder amidships."""
    ship = ship_or_default(None)
    expected = straight_run(ship, duration_s=1000).metrics["r_deg_s"]
    mistakes = [("rad/s: give the yaw rate in deg/s (math.degrees)", math.radians(expected)),
                ("the yaw rate with the wrong sign (negative = turning to port)", -expected)]

    def carry(number):
        # Error carried forward: the student's own vlcc_rhs (passed or carried: its own part right) integrated.
        own = PASSED.get("vlcc_rhs") or CARRIED.get("vlcc_rhs")
        if own is None:
            return ""
        mine = own_yaw_rate_deg_s(own, ship, ship.approach_speed_m_s, 1000.0)
        if not math.isclose(number, mine, rel_tol=1e-4) or math.isclose(mine, expected, rel_tol=1e-4):
            return ""
        scope = getattr(own, "__globals__", {})
        culprits = _model_culprits(scope, _kinematics_cases(), (*OWN_RHS, "abs_eom", "vlcc_rhs")) or ["vlcc_rhs"]
        return carried_message("it is your own vlcc_rhs integrated right", culprits)

    # The hidden test integrates the notebook's vlcc_rhs only while the model's functions are the ones graded.
    carry.spec = ("integrate", "vlcc_rhs", ship, ship.approach_speed_m_s, 1000.0, RUN_TOLERANCES,
                  (*OWN_RHS, "abs_eom", "vlcc_rhs"))
    return compare_value("yaw_rate_after_1000_s", r_deg_s, expected, mistakes, rtol=1e-4, unit=" deg/s",
                         carry=carry)


def yaw_rate_with_half_nv(r_deg_s):
    """Check the yaw rate (deg/s) after 1000 s at 15 kn, rudder amidships, Nv halved (Exercise 4)."""
    ship = ship_or_default(None)
    expected = straight_run(modified(ship, scale={"Nv": 0.5}), duration_s=1000).metrics["r_deg_s"]
    default = straight_run(ship, duration_s=1000).metrics["r_deg_s"]
    mistakes = [("rad/s: give the yaw rate in deg/s", math.radians(expected)),
                ("the default ship's yaw rate: halve Nv with modified(ship, scale={'Nv': 0.5})", default),
                ("the yaw rate with the wrong sign (negative = turning to port)", -expected)]
    return compare_value("yaw_rate_with_half_nv", r_deg_s, expected, mistakes, unit=" deg/s")
