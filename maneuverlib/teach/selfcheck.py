"""Self-checks a student runs after writing an exercise's function or number.

Each check evaluates the student's answer and the library's reference at a few states and returns a
:class:`CheckResult`: truthy when it passed, with a one-line ``message``. Every check cell ends so::

    verdict = selfcheck.free_fall_rhs(free_fall_rhs)
    assert verdict, verdict.message

A failed check therefore stops the cell with its one-line verdict (an ``AssertionError`` whose text
is the verdict; nbgrader counts it as a failed test). On a mismatch the check first compares the
answer with typical mistakes and names the one it recognises; then it varies each parameter in turn
and names the ones the answer ignores (a constant or a global written where the parameter belongs).
The references are the library's own functions, so a fix to the model reaches the checks.

Imported inside IPython, the module also installs :func:`install_cell_guard`: a cell that fails on a
name (or key) which an unwritten exercise above would have defined says so, instead of a bare
``NameError``.
"""
import ast
import dataclasses
import functools
import inspect
import math
import re

import numpy as np

from .. import balls, criteria, geometry, linear, sideslip
from ..abs_model import accelerations, force_scale, hull_forces, mass_matrix
from ..maneuvers import circle_test, straight_run, zigzag_test
from ..ship import DERIVATIVE_GROUPS, DERIVATIVE_NAMES, Derivatives, Ship, modified, ship_or_default
from ..units import KNOT_M_S

PLACEHOLDER = "YOUR CODE HERE"  # the student edition's (and nbgrader's) mark of an unwritten answer


@dataclasses.dataclass(frozen=True)
class CheckResult:
    """The outcome of a check: passed, a one-line message, and the recognised mistake (if any)."""

    passed: bool
    message: str
    mistake: str = ""

    def __bool__(self):
        return self.passed

    def __repr__(self):
        return self.message


def _passed(message):
    """Return a passed CheckResult, printing its message (a failed one is shown by the assert)."""
    print("✓ " + message)
    return CheckResult(True, message)


def _evaluate(func, cases):
    """Return the list of outputs of func at the cases, as flat float arrays."""
    return [np.asarray(func(*args), dtype=float).ravel() for args in cases]


def _same(a, b, rtol, atol):
    """Return whether two lists of outputs agree in shape and value."""
    return all(x.shape == y.shape and np.allclose(x, y, rtol=rtol, atol=atol) for x, y in zip(a, b))


def _parameter_names(func, count):
    """Return the names of the first count positional parameters of func (or 'argument k')."""
    try:
        names = [p.name for p in inspect.signature(func).parameters.values()
                 if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    except (TypeError, ValueError):
        names = []
    return [names[k] if k < len(names) else f"argument {k + 1}" for k in range(count)]


def _variations(value):
    """Return [(suffix, changed value)]: the parts of an argument that an answer could hard-code."""
    if isinstance(value, bool) or value is None:
        return []
    if isinstance(value, int | float | np.floating):
        return [("", float(value) * 1.3 + 0.1)]
    if isinstance(value, Ship):
        every = {name: 1.1 for name in DERIVATIVE_NAMES}  # not a, b, c: the ratios to R must move too
        return [(".L_m", modified(value, scale={"L_m": 1.1})),
                (".rho_kg_m3", modified(value, scale={"rho_kg_m3": 1.05})),
                (".m_prime", modified(value, scale={"m_prime": 1.1})),
                (".Iz_prime", modified(value, scale={"Iz_prime": 1.1})),
                (".derivatives", modified(value, scale=every))]
    if isinstance(value, Derivatives):
        return [(f".{f.name}", dataclasses.replace(value, **{f.name: getattr(value, f.name) * 1.1}))
                for f in dataclasses.fields(value) if isinstance(getattr(value, f.name), float)
                and getattr(value, f.name) != 0.0]
    if isinstance(value, np.ndarray) and value.ndim == 1 and value.size <= 8:
        out = []
        for k in range(value.size):
            changed = value.astype(float).copy()
            changed[k] = changed[k] * 1.1 + 0.05
            out.append((f"[{k}]", changed))
        return out
    return []


def _ignored(student, reference, cases, expected, got, rtol, atol):
    """Return the labels of the parameters whose change moves the reference but not the answer."""
    names = _parameter_names(student, len(cases[0]))
    labels = []
    for k, name in enumerate(names):
        grouped = {}
        for c, case in enumerate(cases):
            for suffix, changed in _variations(case[k]):
                grouped.setdefault(suffix, []).append((c, case[:k] + (changed,) + case[k + 1:]))
        found, relevant = [], 0
        for suffix, varied in grouped.items():
            try:
                ref = _evaluate(reference, [v for _, v in varied])
                mine = _evaluate(student, [v for _, v in varied])
            except Exception:
                continue
            moved = [not _same([r], [expected[c]], rtol, atol) for (c, _), r in zip(varied, ref)]
            relevant += any(moved)
            if any(moved) and _same(mine, [got[c] for c, _ in varied], 1e-12, 0.0):
                found.append(name + suffix)
        # Every part of an argument ignored (e.g. the notebook's ship used instead of the argument): name it.
        labels.extend([name] if len(found) > 1 and len(found) == relevant else found)
    return labels


def _ignores_message(name, labels):
    """Return the verdict for an answer that ignores the parameters labels."""
    what = f"the parameter {labels[0]}" if len(labels) == 1 else "the parameters " + ", ".join(labels)
    return (f"{name}: your function ignores {what} - its result does not change when the check changes "
            f"it; use the argument, not a constant or a variable of the notebook.")


def _compare(name, student, reference, cases, mistakes, rtol=1e-6, atol=1e-9, describe=None):
    """Run student and reference at cases; recognise a mistake or an ignored parameter; return a CheckResult."""
    try:
        got = _evaluate(student, cases)
    except NotImplementedError as error:
        # Stop the notebook here, with the placeholder's own instructions.
        raise NotImplementedError(f"{name} is not written yet: {error}") from None
    except Exception as error:  # a student's bug: report it readably
        return CheckResult(False, f"{name}: calling your function raised {type(error).__name__}: {error}")
    expected = _evaluate(reference, cases)
    bad = [k for k, (a, b) in enumerate(zip(got, expected)) if not _same([a], [b], rtol, atol)]
    if not bad:
        return _passed(f"{name}: matches the reference at all {len(cases)} test states. Well done!")
    for description, wrong in mistakes:
        try:
            wrong_out = _evaluate(wrong, cases)
        except Exception:
            continue
        if _same(got, wrong_out, rtol, atol):
            return CheckResult(False, f"{name}: looks like {description}.", mistake=description)
    labels = _ignored(student, reference, cases, expected, got, rtol, atol)
    if labels:
        return CheckResult(False, _ignores_message(name, labels), mistake="ignores " + ", ".join(labels))
    k = bad[0]
    where = describe(cases[k]) if describe else f"test state {k}"
    return CheckResult(False, f"{name}: differs from the reference at {where}: expected "
                              f"{np.round(expected[k], 6).tolist()}, got {np.round(got[k], 6).tolist()}.")


def _compare_value(name, value, expected, mistakes=(), rtol=2e-3, unit=""):
    """Check one number against the reference; name a recognised mistake; return a CheckResult."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        return CheckResult(False, f"{name}: expected a number, got {value!r}.")
    if not math.isfinite(number):
        return CheckResult(False, f"{name}: expected a finite number, got {number!r}.")
    if math.isclose(number, expected, rel_tol=rtol, abs_tol=1e-12):
        return _passed(f"{name}: {number:.4g}{unit} agrees with the reference. Well done!")
    for description, wrong in mistakes:
        if math.isclose(number, wrong, rel_tol=rtol, abs_tol=1e-12):
            return CheckResult(False, f"{name}: {number:.4g}{unit} looks like {description}.", mistake=description)
    off = 100 * (number / expected - 1) if expected else float("inf")
    return CheckResult(False, f"{name}: {number:.4g}{unit} is {off:+.1f} % off the reference value.")


# ---------------------------------------------------------------- Exercises 1 and 2: the balls

def _drop_cases():
    """Return argument tuples of free_fall_rhs: at rest, falling, rising, and another ball."""
    air, ball, _ = balls.load_ball_cases()
    params = (ball.mass_kg, air.density_kg_m3, ball.area_m2, ball.drag_coefficient, air.g_m_s2)
    other = (0.01, 1.0, 0.002, 0.8, 9.0)
    return [(0.0, np.array([10.0, 0.0]), *params), (0.3, np.array([7.0, -4.0]), *params),
            (0.1, np.array([2.0, 3.0]), *params), (0.0, np.array([1.0, -6.0]), *other)]


def free_fall_rhs(student):
    """Check a student's free_fall_rhs(t, state, m, rho, A, Cd, g) against the reference."""
    def k(m, rho, A, Cd):
        return rho * A * Cd / (2 * m)
    mistakes = [
        ("the acceleration at rest is not -g: check the sign or size of the gravity term",
         lambda t, s, m, rho, A, Cd, g: [s[1], g - k(m, rho, A, Cd) * abs(s[1]) * s[1]]),
        ("the sign of the drag force is wrong: drag must oppose the velocity",
         lambda t, s, m, rho, A, Cd, g: [s[1], -g + k(m, rho, A, Cd) * abs(s[1]) * s[1]]),
        ("the drag uses zdot**2 without abs(): then it pushes the ball down while it falls",
         lambda t, s, m, rho, A, Cd, g: [s[1], -g - k(m, rho, A, Cd) * s[1] ** 2]),
        ("the factor 1/2 of the drag formula is missing",
         lambda t, s, m, rho, A, Cd, g: [s[1], -g - 2 * k(m, rho, A, Cd) * abs(s[1]) * s[1]]),
        ("the drag force is not divided by the mass",
         lambda t, s, m, rho, A, Cd, g: [s[1], -g - m * k(m, rho, A, Cd) * abs(s[1]) * s[1]]),
        ("the first component must be the velocity zdot (the derivative of z)",
         lambda t, s, m, rho, A, Cd, g: [s[0], -g - k(m, rho, A, Cd) * abs(s[1]) * s[1]]),
    ]
    return _compare("free_fall_rhs", student, balls.free_fall_rhs, _drop_cases(), mistakes,
                    describe=lambda c: f"state [z, zdot] = {c[1].tolist()}")


def _throw_cases():
    """Return argument tuples of ball_path_rhs at several velocities, the last with another ball and g."""
    air, _, ball = balls.load_ball_cases()
    params = (ball.mass_kg, air.density_kg_m3, ball.area_m2, ball.drag_coefficient, air.g_m_s2)
    return [(0.0, np.array([0.0, 1.5, 11.8, 11.8]), *params),
            (1.0, np.array([10.0, 5.0, 6.0, -3.0]), *params),
            (0.5, np.array([3.0, 2.0, -2.0, 4.0]), *params),
            (0.0, np.array([0.0, 1.0, 0.0, 0.0]), *params),
            (0.2, np.array([1.0, 2.0, 5.0, 1.0]), 0.05, 1.1, 0.003, 0.6, 9.7)]


def ball_path_rhs(student):
    """Check a student's ball_path_rhs(t, state, m, rho, A, Cd, g) against the reference."""
    def wrong(drag_sign=-1.0, power=2, swap=False, gravity=-1.0, per_mass=True):
        def f(t, s, m, rho, A, Cd, g):
            u, w = s[2], s[3]
            speed = math.hypot(u, w)
            fd = 0.5 * rho * A * Cd * speed**power
            c, sn = (u / speed, w / speed) if speed else (0.0, 0.0)
            if swap:
                c, sn = sn, c
            ax = drag_sign * fd * c
            az = drag_sign * fd * sn + gravity * m * g
            scale = 1 / m if per_mass else 1.0
            return [u, w, ax * scale, az * scale]
        return f
    mistakes = [
        ("the drag pushes along the velocity instead of against it", wrong(drag_sign=1.0)),
        ("the drag grows with the speed, not its square (F_d should use V^2)", wrong(power=1)),
        ("cos and sin of the flight-path angle are swapped", wrong(swap=True)),
        ("gravity has the wrong sign (z is up, so gravity is -m g)", wrong(gravity=1.0)),
        ("the forces are not divided by the mass", wrong(per_mass=False)),
    ]
    return _compare("ball_path_rhs", student, balls.ball_path_rhs, _throw_cases(), mistakes,
                    describe=lambda c: f"state [x, z, xdot, zdot] = {c[1].tolist()}")


def drop_from_30_m(fraction):
    """Check the impact speed of a drop from 30 m as a fraction of the terminal speed (Exercise 1)."""
    high, low = balls.drop(height_m=30.0), balls.drop()
    expected = high.impact_speed_m_s / high.terminal_speed_m_s
    mistakes = [("a percentage: give the fraction (e.g. 0.5 for half the terminal speed)", 100 * expected),
                ("the gap to the terminal speed, 1 - fraction: give the fraction itself", 1 - expected),
                ("the 10 m drop: rerun with height_m=30.0", low.impact_speed_m_s / low.terminal_speed_m_s)]
    return _compare_value("drop_from_30_m", fraction, expected, mistakes)


def half_drag_recovery(fraction):
    """Check the fraction of the range lost to drag that comes back when Cd is halved (Exercise 2)."""
    _, _, ball = balls.load_ball_cases()
    vacuum, full = balls.throw(drag=False).range_m, balls.throw().range_m
    half = balls.throw(drag_coefficient=ball.drag_coefficient / 2).range_m
    expected = (half - full) / (vacuum - full)
    mistakes = [("a percentage: give the fraction of the lost range", 100 * expected),
                ("the ratio of the two ranges with drag; the question asks for the share of the lost range",
                 half / full),
                ("the share that stays lost, 1 - fraction", 1 - expected)]
    return _compare_value("half_drag_recovery", fraction, expected, mistakes)


# ---------------------------------------------------------------- Exercise 3: course stability

def stability_index(student):
    """Check a student's stability_index(d, m_prime) -> C = Yv Nr - Nv (Yr - m')."""
    ship = ship_or_default(None)
    ships = [ship, modified(ship, scale={"Nv": 0.5}), modified(ship, scale={"Yr": 2.0, "Nr": 1.5}),
             modified(ship, scale={"m_prime": 1.3, "Yv": 0.8})]
    cases = [(s.derivatives, s.m_prime) for s in ships]
    reference = linear.stability_index_prime
    mistakes = [
        ("the mass enters with the wrong sign: the sway-yaw coupling term is (Yr - m'), not (Yr + m')",
         lambda d, m: d.Yv * d.Nr - d.Nv * (d.Yr + m)),
        ("the mass m' is missing from the coupling term (Yr - m')", lambda d, m: d.Yv * d.Nr - d.Nv * d.Yr),
        ("the overall sign is flipped: C = Yv Nr - Nv (Yr - m')", lambda d, m: -(d.Yv * d.Nr - d.Nv * (d.Yr - m))),
        ("the derivatives are paired wrongly: C = Yv Nr - Nv (Yr - m'), not Yv Nv - Nr (Yr - m')",
         lambda d, m: d.Yv * d.Nv - d.Nr * (d.Yr - m)),
    ]
    return _compare("stability_index", student, reference, cases, mistakes, rtol=1e-12, atol=0.0,
                    describe=lambda c: f"m' = {c[1]}, Yv = {c[0].Yv}, Nv = {c[0].Nv}")


def stability_with_weaker_nv(value):
    """Check the stability index C of the VLCC with Nv scaled by 0.7 (Exercise 3, things to try)."""
    ship = ship_or_default(None)
    expected = linear.stability_index(modified(ship, scale={"Nv": 0.7}))
    mistakes = [("the default ship's C: scale Nv with modified(ship, scale={'Nv': 0.7})", linear.stability_index(ship)),
                ("C with Nv scaled by 1.3 instead of 0.7", linear.stability_index(modified(ship, scale={"Nv": 1.3}))),
                ("C with the wrong sign", -expected)]
    return _compare_value("stability_with_weaker_nv", value, expected, mistakes, rtol=1e-6)


# ---------------------------------------------------------------- Exercise 4: the ABS model

def _abs_cases(ship, count=12, seed=7):
    """Return argument tuples (t, [u, v, r], ship, u_c, delta) spread over the model's range."""
    rng = np.random.default_rng(seed)
    u_c = ship.approach_speed_m_s
    cases = [(0.0, np.array([u_c, 0.0, 0.0]), ship, u_c, 0.0)]  # self-propulsion, rudder amidships
    for k in range(count):
        u = u_c * rng.uniform(0.35, 1.15)  # eta from about 0.9 to 2.9: sets 1 and 2
        v = rng.normal(0.0, 0.1 * u)
        r = rng.normal(0.0, 0.4 * u / ship.L_m)
        delta = rng.uniform(-0.6, 0.6)
        cases.append((float(k), np.array([u, v, r]), ship, u_c, delta))
    # Two states of another ship, so that an answer reading the notebook's ship (or a constant) fails.
    other = modified(ship, scale={"L_m": 0.8, "rho_kg_m3": 0.98, "m_prime": 1.1, "Iz_prime": 0.9, "Yv": 1.1,
                                  "Nr": 0.9, "Xvv": 1.2, "Nd": 1.1})
    for u, v, r, delta in ((0.8 * u_c, -0.3, -0.002, 0.3), (0.5 * u_c, 0.4, 0.004, -0.5)):
        cases.append((0.0, np.array([u, v, r]), other, u_c, delta))
    return cases


def _solve(ship, forces):
    """Return [u_dot, v_dot, r_dot] for total forces (X, Y, N) through the library's mass matrix."""
    return np.linalg.solve(mass_matrix(ship), forces)


# Every derivative that is not a propeller-loading term (for rebuilding the loading terms alone).
_NOT_LOADING = tuple(n for n in DERIVATIVE_NAMES if n not in DERIVATIVE_GROUPS["propeller_loading"])


def _right_hand_sides(ship, u, v, r, delta, u_c, kind=None):
    """Return (f_x, f_y, f_n), the right-hand sides M eta_dot = f of the library or with one mistake.

    ``kind`` names a typical mistake; every variant is built from the library's own force terms.
    """
    x_h, y_h, n_h = hull_forces(ship, u, v, r, delta, u_c)
    # The rigid-body terms are what the mass matrix times the accelerations holds beyond the hull.
    total = mass_matrix(ship) @ np.asarray(accelerations(ship, u, v, r, delta, u_c))
    x_rb, y_rb = total[0] - x_h, total[1] - y_h
    q = force_scale(ship, u)
    if kind is None:
        return x_h + x_rb, y_h + y_rb, n_h
    if kind == "no_rigid_body":
        return x_h, y_h, n_h
    if kind == "rigid_body_sign":  # +m u r in sway instead of -m u r
        return x_h + x_rb, y_h - y_rb, n_h
    if kind == "surge_rigid_sign":  # -m v r in surge instead of +m v r
        return x_h - x_rb, y_h + y_rb, n_h
    if kind == "yaw_rigid_body":  # a rigid-body term in yaw, which x_G = 0 does not have
        return x_h + x_rb, y_h + y_rb, n_h + y_rb * ship.L_m
    if kind == "moment_length":
        return x_h + x_rb, y_h + y_rb, n_h / ship.L_m
    if kind == "prime":  # the nondimensional forces, not scaled by (rho/2) L^2 u^2
        return x_h / q + x_rb, y_h / q + y_rb, n_h / (q * ship.L_m)
    if kind == "one_set":  # the set of 0 <= eta < 2 used for every eta
        d = ship.derivatives
        one = modified(ship, values={"a": d.a[1], "b": d.b[1], "c": d.c[1]})
        return hull_forces(one, u, v, r, delta, u_c)[0] + x_rb, y_h + y_rb, n_h
    if kind == "no_loading_factor":
        # The loading terms without (eta - 1): those terms at eta = 2 (e = 1, where only they
        # remain once everything else is off) added to the ship without them.
        others = modified(ship, scale={"propeller_loading": 0.0})
        only = modified(ship, scale={name: 0.0 for name in _NOT_LOADING}, values={"a": 0.0, "b": 0.0, "c": 0.0})
        base = hull_forces(others, u, v, r, delta, u_c)
        loading = hull_forces(only, u, v, r, delta, 2.0 * u)
        return base[0] + loading[0] + x_rb, base[1] + loading[1] + y_rb, base[2] + loading[2]
    if kind == "cross_flow_swapped":
        # Yvr with |v'| r' and Nvr with v'|r'|: the library's force plus the difference.
        d = ship.derivatives
        vp, rp = v / u, r * ship.L_m / u
        swap = abs(vp) * rp - vp * abs(rp)
        return x_h + x_rb, y_h + y_rb + d.Yvr * swap * q, n_h - d.Nvr * swap * q * ship.L_m
    raise ValueError(f"unknown mistake {kind!r}")


def _abs_mistake(kind):
    """Return an abs_eom with one typical mistake, built from the library's own force terms."""
    def f(t, eta_state, ship, u_c, delta):
        u, v, r = (float(x) for x in eta_state[:3])
        if kind == "no_added_mass":
            return accelerations(modified(ship, scale={"added_mass": 0.0}), u, v, r, delta, u_c)
        return _solve(ship, _right_hand_sides(ship, u, v, r, delta, u_c, kind))
    return f


def _component(index, kind=None):
    """Return fn(u, v, r, ship, u_c, delta): component index of the right-hand sides (with a mistake)."""
    def f(u, v, r, ship, u_c, delta):
        return _right_hand_sides(ship, u, v, r, delta, u_c, kind)[index]
    return f


def _component_cases(ship):
    """Return argument tuples (u, v, r, ship, u_c, delta) of the equation-by-equation checks."""
    return [(float(s[0]), float(s[1]), float(s[2]), ship_, u_c, delta) for _, s, ship_, u_c, delta in _abs_cases(ship)]


_MISTAKES = {
    "no_rigid_body": "the rigid-body terms m v r (surge) and -m u r (sway) of the equations of motion are missing",
    "rigid_body_sign": "the rigid-body sway term has the wrong sign: the sway equation has -m u r on the right",
    "surge_rigid_sign": "the rigid-body surge term has the wrong sign: the surge equation has +m v r on the right",
    "yaw_rigid_body": "the yaw equation got a rigid-body term; with x_G = 0 it has none (only N_H)",
    "cross_flow_swapped": "the cross-flow pairing is swapped: Yvr multiplies v'|r'| and Nvr multiplies |v'| r'",
    "no_loading_factor": "the propeller-loading terms (names ending in n) do not carry the factor (eta - 1)",
    "one_set": "the thrust-resistance set does not follow eta (set 1 for eta >= 2, set 2 for 0 <= eta < 2)",
    "no_added_mass": "the added masses (Xup, Yvp, Yrp, Nvp, Nrp) are missing from the mass matrix",
    "moment_length": "the yaw moment lacks one factor L: N = (rho/2) L^3 u^2 N'",
    "prime": "the force is still nondimensional: multiply X' and Y' by (rho/2) L^2 u^2 and N' by (rho/2) L^3 u^2",
}


def _check_component(name, student, index, kinds, ship):
    """Check one equation's right-hand side (index 0 surge, 1 sway, 2 yaw) against the library."""
    ship = ship_or_default(ship)
    mistakes = [(_MISTAKES[k], _component(index, k)) for k in kinds]
    return _compare(name, student, _component(index), _component_cases(ship), mistakes, rtol=1e-8, atol=1e-6,
                    describe=lambda c: f"u, v, r = {round(c[0], 4)}, {round(c[1], 4)}, {round(c[2], 6)}, "
                                       f"delta = {c[5]:.3f} rad")


def surge_rhs(student, ship=None):
    """Check a student's surge_rhs(u, v, r, ship, u_c, delta) -> X_H + m v r in N."""
    return _check_component("surge_rhs", student, 0,
                            ["no_rigid_body", "surge_rigid_sign", "one_set", "no_loading_factor", "prime"], ship)


def sway_rhs(student, ship=None):
    """Check a student's sway_rhs(u, v, r, ship, u_c, delta) -> Y_H - m u r in N."""
    return _check_component("sway_rhs", student, 1,
                            ["no_rigid_body", "rigid_body_sign", "cross_flow_swapped", "no_loading_factor", "prime"],
                            ship)


def yaw_rhs(student, ship=None):
    """Check a student's yaw_rhs(u, v, r, ship, u_c, delta) -> N_H in N m."""
    return _check_component("yaw_rhs", student, 2,
                            ["yaw_rigid_body", "cross_flow_swapped", "no_loading_factor", "moment_length", "prime"],
                            ship)


def abs_eom(student, ship=None):
    """Check a student's abs_eom(t, [u, v, r], ship, u_c, delta) -> [u_dot, v_dot, r_dot]."""
    ship = ship_or_default(ship)
    kinds = ["no_rigid_body", "rigid_body_sign", "surge_rigid_sign", "cross_flow_swapped", "no_loading_factor",
             "one_set", "no_added_mass", "moment_length", "yaw_rigid_body", "prime"]
    mistakes = [(_MISTAKES[k], _abs_mistake(k)) for k in kinds]

    def reference(t, eta_state, ship_, u_c, delta):
        return accelerations(ship_, eta_state[0], eta_state[1], eta_state[2], delta, u_c)

    return _compare("abs_eom", student, reference, _abs_cases(ship), mistakes, rtol=1e-8, atol=1e-14,
                    describe=lambda c: f"u, v, r = {np.round(c[1], 5).tolist()}, delta = {c[4]:.3f} rad")


def yaw_rate_with_half_nv(r_deg_s):
    """Check the yaw rate (deg/s) after 1000 s at 15 kn, rudder amidships, Nv halved (Exercise 4)."""
    ship = ship_or_default(None)
    expected = straight_run(modified(ship, scale={"Nv": 0.5}), duration_s=1000).metrics["r_deg_s"]
    default = straight_run(ship, duration_s=1000).metrics["r_deg_s"]
    mistakes = [("rad/s: give the yaw rate in deg/s", math.radians(expected)),
                ("the default ship's yaw rate: halve Nv with modified(ship, scale={'Nv': 0.5})", default),
                ("the yaw rate with the wrong sign (negative = turning to port)", -expected)]
    return _compare_value("yaw_rate_with_half_nv", r_deg_s, expected, mistakes, unit=" deg/s")


# ---------------------------------------------------------------- Exercise 5: sideslip

def path_drag(student):
    """Check a student's path_drag(X, Y, u, v) -> the hull force component against the velocity."""
    cases = [(-1.0e5, 2.0e6, 7.0, -1.8), (3.0e5, -4.0e6, 6.0, 1.5), (0.0, 1.0e6, 5.0, -0.5), (-2.0e5, 0.0, 8.0, 0.0)]
    reference = sideslip.path_drag
    mistakes = [
        ("the sign is flipped: the drag is the force *against* the velocity, -(X u + Y v)/V",
         lambda X, Y, u, v: (X * u + Y * v) / math.hypot(u, v)),
        ("the side force's part Y v is missing: at a drift angle Y has a component along the path",
         lambda X, Y, u, v: -(X * u) / math.hypot(u, v)),
        ("the projection is not divided by the speed V = sqrt(u^2 + v^2)", lambda X, Y, u, v: -(X * u + Y * v)),
        ("the projection is divided by u instead of the speed V = sqrt(u^2 + v^2)",
         lambda X, Y, u, v: -(X * u + Y * v) / u),
    ]
    return _compare("path_drag", student, reference, cases, mistakes,
                    describe=lambda c: f"X, Y, u, v = {c}")


def _ratio_with_sway(ship, u, v):
    """Return the library's path drag over the reference resistance for a sway speed v at r = delta = 0."""
    x_n, y_n, _ = hull_forces(ship, u, v, 0.0, 0.0, u)
    return sideslip.path_drag(x_n, y_n, u, v) / sideslip.reference_resistance(ship, u)


def path_drag_ratio(student):
    """Check a student's path_drag_ratio(ship, beta_deg, u) -> D / R at drift beta_deg and speed u (m/s)."""
    ship = ship_or_default(None)
    u15, u10 = 15 * KNOT_M_S, 10 * KNOT_M_S
    cases = [(ship, 15.0, u15), (ship, -10.0, u15), (modified(ship, scale={"Yv": 1.2, "Xvv": 0.8}), 5.0, u10),
             (ship, 20.0, u10)]

    def reference(ship_, beta_deg, u):
        return sideslip.drift_penalty(beta_deg, ship_, speed_kn=u / KNOT_M_S).path_drag_ratio

    mistakes = [
        ("the angle went into tan() in degrees: convert it with math.radians first",
         lambda s, b, u: _ratio_with_sway(s, u, -u * math.tan(b))),
        ("the sway speed has the wrong sign: a positive drift angle means v = -u tan(beta) < 0",
         lambda s, b, u: _ratio_with_sway(s, u, u * math.tan(math.radians(b)))),
        ("a percentage: return the ratio D / R itself", lambda s, b, u: 100 * reference(s, b, u)),
        ("v = -u sin(beta) makes the drift angle atan2(-v, u) smaller than beta: use v = -u tan(beta)",
         lambda s, b, u: _ratio_with_sway(s, u, -u * math.sin(math.radians(b)))),
    ]
    return _compare("path_drag_ratio", student, reference, cases, mistakes, rtol=1e-9,
                    describe=lambda c: f"beta = {c[1]} deg, u = {c[2]:.3f} m/s")


def penalty_at_10_kn(ratio):
    """Check the path drag at 15 deg of drift and 10 kn as a fraction of R (Exercise 5, things to try)."""
    expected = sideslip.drift_penalty(15.0, speed_kn=10.0).path_drag_ratio
    mistakes = [("a percentage: give the ratio D / R (1.0 = 100 %)", 100 * expected),
                ("the change of the surge force (a); the prompt asks for the drag along the path (b)",
                 sideslip.drift_penalty(15.0, speed_kn=10.0).delta_x_ratio)]
    return _compare_value("penalty_at_10_kn", ratio, expected, mistakes)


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

    mistakes = [
        ("the distances are not rotated into the approach heading: project on (cos psi_e, sin psi_e)", unrotated),
        ("the distances are measured from the origin, not from the position at rudder execute", from_origin),
        ("cos and sin are swapped: the heading is measured from north (x0) towards east (y0)", swapped),
    ]
    return _compare("advance_and_transfer", student, reference, cases, mistakes,
                    describe=lambda c: f"execute at ({c[0]}, {c[1]}), heading {math.degrees(c[2]):.0f} deg")


def _at(t, values, time):
    """Return values linearly interpolated at time."""
    return float(np.interp(time, t, values))


def _crossing(t, change, angle, start):
    """Return the time at which |change| first reaches angle after the index start (linear interpolation)."""
    k = start + int(np.argmax(np.abs(change[start:]) >= angle))
    if abs(change[k]) < angle:
        raise ValueError(f"the heading does not change by {angle} deg in the record")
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

    mistakes = [
        ("the transfer: the tactical diameter is read where the heading has changed by 180 deg, not 90 deg", at_90),
        ("the distance along the approach heading; the tactical diameter is measured across it", along),
        ("a signed distance: the tactical diameter is a length, positive for either side", signed),
        ("the distance is not rotated into the approach heading: project on (-sin psi_e, cos psi_e)", unrotated),
        ("the distance is measured from the origin, not from the position at rudder execute", from_origin),
    ]
    return _compare("tactical_diameter", student, reference, list(_circle_tracks()), mistakes, rtol=1e-3, atol=0.5,
                    describe=lambda c: f"the circle executed at {c[4]:g} s on an approach heading of {c[3][0]:.0f} deg")


def tactical_diameter_at_20_deg(value_l):
    """Check the tactical diameter of the 20 deg port circle in ship lengths (Exercise 6, things to try)."""
    ship = ship_or_default(None)
    expected = circle_test(ship, rudder_deg=20.0).metrics["tactical_diameter_m"] / ship.L_m
    at_35 = circle_test(ship).metrics["tactical_diameter_m"] / ship.L_m
    mistakes = [("metres: divide by the ship length L to give ship lengths", expected * ship.L_m),
                ("the 35 deg circle: rerun with rudder_deg=20", at_35)]
    return _compare_value("tactical_diameter_at_20_deg", value_l, expected, mistakes, unit=" L")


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
    return _compare("first_overshoot_limit", student, criteria.first_overshoot_limit_deg, cases, mistakes,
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
    return _compare("overshoots", student, overshoots_from_history, list(_zigzag_records()), mistakes,
                    rtol=1e-4, atol=0.01,
                    describe=lambda c: f"the {c[1]:g}/{c[1]:g} record starting at heading {c[0][0]:.0f} deg")


def first_overshoot_stable_ship(value_deg):
    """Check the first 10/10 overshoot (deg) of the VLCC with Nv x 0.3, a course-stable ship (Exercise 7)."""
    ship = ship_or_default(None)
    stable = zigzag_test(modified(ship, scale={"Nv": 0.3}), reversals=2).metrics["overshoots_deg"]
    default = zigzag_test(ship, reversals=2).metrics["overshoots_deg"]
    mistakes = [("the default ship's first overshoot: scale Nv with modified(ship, scale={'Nv': 0.3})", default[0]),
                ("the second overshoot; the prompt asks for the first", stable[1]),
                ("a negative angle: an overshoot is positive", -stable[0])]
    return _compare_value("first_overshoot_stable_ship", value_deg, stable[0], mistakes, unit=" deg")


# ---------------------------------------------------------------- the catalogue

CHECKS = {
    "01": [free_fall_rhs, drop_from_30_m],
    "02": [ball_path_rhs, half_drag_recovery],
    "03": [stability_index, stability_with_weaker_nv],
    "04": [surge_rhs, sway_rhs, yaw_rhs, abs_eom, yaw_rate_with_half_nv],
    "05": [path_drag, path_drag_ratio, penalty_at_10_kn],
    "06": [advance_and_transfer, tactical_diameter, tactical_diameter_at_20_deg],
    "07": [first_overshoot_limit, overshoots, first_overshoot_stable_ship],
}


# ---------------------------------------------------------------- cell by cell past a blank

_PENDING = {}  # cell id -> the message of an exercise cell whose placeholder stopped it


def _placeholder_message(source):
    """Return the message of the first `raise NotImplementedError(...)` in source ('' if none)."""
    match = re.search(r"raise NotImplementedError\((.*)\)", source)
    if not match:
        return ""
    try:
        return str(ast.literal_eval(match.group(1))) if match.group(1).strip() else ""
    except (ValueError, SyntaxError):
        return ""


def unwritten_exercises(namespace):
    """Return {name: message} of the exercise functions in a notebook namespace still holding a placeholder."""
    found = {}
    for name, value in list(namespace.items()):
        if not (inspect.isfunction(value) and value.__module__ == "__main__"
                and "NotImplementedError" in value.__code__.co_names):
            continue
        try:
            source = inspect.getsource(value)
        except (OSError, TypeError):
            continue
        if PLACEHOLDER in source:
            found[name] = _placeholder_message(source)
    return found


def _blocking(namespace):
    """Return a sentence naming the unwritten exercises that block the notebook ('' if none)."""
    if _PENDING:  # the latest exercise cell stopped by its placeholder is the likeliest culprit
        message = next(reversed(_PENDING.values()))
        return "an exercise cell above is not written yet" + (f": {message}" if message else "")
    functions = unwritten_exercises(namespace)
    if functions:
        name, message = next(iter(functions.items()))
        return f"{name} is not written yet" + (f": {message}" if message else "")
    return ""


def _guard(expression, namespace):
    """Return expression(); a missing name or key while an exercise is unwritten becomes its message."""
    try:
        return expression()
    except (NameError, KeyError) as error:
        _raise_dependent(error, namespace)


def _raise_dependent(error, namespace):
    """Re-raise a NameError (or KeyError) as the NotImplementedError of the exercise that would have
    defined the name (or filled the key)."""
    blocking = _blocking(namespace)
    if not blocking:
        raise error
    what = error if isinstance(error, NameError) else f"{type(error).__name__} {error}"
    raise NotImplementedError(f"{what}: the cell that computes it stopped because {blocking}") from None


_WRAPPER = """
try:
    pass
except (NameError, KeyError) as __exercise_error:
    __import__("maneuverlib.teach.selfcheck", fromlist=["_raise_dependent"])._raise_dependent(
        __exercise_error, globals())
"""
_LAST = '__import__("maneuverlib.teach.selfcheck", fromlist=["_guard"])._guard(lambda: None, globals())'


class _DependentCells:
    """An IPython AST transformer: while an exercise is unwritten, a cell's NameError (or KeyError: a
    table left empty by the stopped cell) names that exercise."""

    def __init__(self, shell):
        self.shell = shell

    def visit(self, node):
        """Return the cell's module, wrapped so that a NameError or KeyError names the blocking exercise."""
        try:
            if not isinstance(node, ast.Module) or not node.body or not _blocking(self.shell.user_ns):
                return node
            body, last = node.body, None
            if isinstance(body[-1], ast.Expr):  # keep the last expression last, so that it is displayed
                body, last = body[:-1], body[-1]
            new = []
            if body:
                wrapper = ast.parse(_WRAPPER).body[0]
                wrapper.body = body
                new.append(wrapper)
            if last is not None:
                call = ast.parse(_LAST).body[0]
                call.value.args[0].body = last.value
                new.append(call)
            node.body = new
            return ast.fix_missing_locations(node)
        except Exception:  # never break a notebook: without the guard the cell runs as written
            return node


def _record_placeholder(result):
    """post_run_cell hook: remember exercise cells stopped by their placeholder, forget them once they run."""
    info = getattr(result, "info", None)
    raw = getattr(info, "raw_cell", "") or ""
    key = getattr(info, "cell_id", None) or raw
    if isinstance(result.error_in_exec, NotImplementedError) and PLACEHOLDER in raw:
        _PENDING[key] = _placeholder_message(raw)
    elif result.error_in_exec is None:
        _PENDING.pop(key, None)


def install_cell_guard(shell=None):
    """Install the NameError guard of :class:`_DependentCells` in the running IPython (once); return it."""
    if shell is None:
        try:
            from IPython import get_ipython
        except ImportError:
            return None
        shell = get_ipython()
    if shell is None or not hasattr(shell, "ast_transformers"):
        return None
    for transformer in shell.ast_transformers:
        if isinstance(transformer, _DependentCells):
            return transformer
    transformer = _DependentCells(shell)
    shell.ast_transformers.append(transformer)
    shell.events.register("post_run_cell", _record_placeholder)
    return transformer


install_cell_guard()
