"""Self-checks a student runs after writing an exercise's function.

Each check evaluates the student's function and the library's reference at a few states, prints
a one-line message, and returns a :class:`CheckResult` (truthy when it passed). On a mismatch it
compares the answer with typical mistakes and names the one it recognises, instead of a bare
traceback. The references are the library's own functions, so a fix to the model reaches the checks.
"""
import math
from dataclasses import dataclass

import numpy as np

from .. import balls, criteria, geometry, linear, sideslip
from ..abs_model import accelerations, force_scale, hull_forces, mass_matrix
from ..ship import DERIVATIVE_GROUPS, DERIVATIVE_NAMES, modified, ship_or_default


@dataclass(frozen=True)
class CheckResult:
    """The outcome of a check: passed, a one-line message, and the recognised mistake (if any)."""

    passed: bool
    message: str
    mistake: str = ""

    def __bool__(self):
        return self.passed

    def __repr__(self):
        return self.message


def _evaluate(func, cases):
    """Return the list of outputs of func at the cases, or raise with a readable message."""
    outputs = []
    for args in cases:
        value = np.asarray(func(*args), dtype=float).ravel()
        outputs.append(value)
    return outputs


def _compare(name, student, reference, cases, mistakes, rtol=1e-6, atol=1e-9, describe=None):
    """Run student and reference at cases; recognise a mistake; print and return a CheckResult."""
    try:
        got = _evaluate(student, cases)
    except NotImplementedError as error:
        # Stop the notebook here, with the placeholder's own instructions.
        raise NotImplementedError(f"{name} is not written yet: {error}") from None
    except Exception as error:  # a student's bug: report it readably
        result = CheckResult(False, f"{name}: calling your function raised "
                                 f"{type(error).__name__}: {error}")
        print("✗ " + result.message)
        return result
    expected = _evaluate(reference, cases)
    bad = [k for k, (a, b) in enumerate(zip(got, expected))
           if a.shape != b.shape or not np.allclose(a, b, rtol=rtol, atol=atol)]
    if not bad:
        result = CheckResult(True, f"{name}: matches the reference at all {len(cases)} test states. Well done!")
        print("✓ " + result.message)
        return result
    for description, wrong in mistakes:
        try:
            wrong_out = _evaluate(wrong, cases)
        except Exception:
            continue
        if all(a.shape == b.shape and np.allclose(a, b, rtol=rtol, atol=atol)
               for a, b in zip(got, wrong_out)):
            result = CheckResult(False, f"{name}: looks like {description}.", mistake=description)
            print("✗ " + result.message)
            return result
    k = bad[0]
    where = describe(cases[k]) if describe else f"test state {k}"
    result = CheckResult(False, f"{name}: differs from the reference at {where}: expected "
                             f"{np.round(expected[k], 6).tolist()}, got {np.round(got[k], 6).tolist()}.")
    print("✗ " + result.message)
    return result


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
    """Return argument tuples of ball_path_rhs at several velocities."""
    air, _, ball = balls.load_ball_cases()
    params = (ball.mass_kg, air.density_kg_m3, ball.area_m2, ball.drag_coefficient, air.g_m_s2)
    return [(0.0, np.array([0.0, 1.5, 11.8, 11.8]), *params),
            (1.0, np.array([10.0, 5.0, 6.0, -3.0]), *params),
            (0.5, np.array([3.0, 2.0, -2.0, 4.0]), *params),
            (0.0, np.array([0.0, 1.0, 0.0, 0.0]), *params)]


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
    return cases


def _solve(ship, forces):
    """Return [u_dot, v_dot, r_dot] for total forces (X, Y, N) through the library's mass matrix."""
    return np.linalg.solve(mass_matrix(ship), forces)


# Every derivative that is not a propeller-loading term (for rebuilding the loading terms alone).
_NOT_LOADING = tuple(n for n in DERIVATIVE_NAMES if n not in DERIVATIVE_GROUPS["propeller_loading"])


def _abs_mistake(kind):
    """Return an abs_eom with one typical mistake, built from the library's own force terms."""
    def f(t, eta_state, ship, u_c, delta):
        u, v, r = (float(x) for x in eta_state[:3])
        x_h, y_h, n_h = hull_forces(ship, u, v, r, delta, u_c)
        # The rigid-body terms are what the mass matrix times the accelerations holds beyond the hull.
        total = mass_matrix(ship) @ np.asarray(accelerations(ship, u, v, r, delta, u_c))
        x_rb, y_rb = total[0] - x_h, total[1] - y_h
        if kind == "no_rigid_body":
            return _solve(ship, [x_h, y_h, n_h])
        if kind == "rigid_body_sign":  # +m u r in sway instead of -m u r
            return _solve(ship, [x_h + x_rb, y_h - y_rb, n_h])
        if kind == "moment_length":
            return _solve(ship, [x_h + x_rb, y_h + y_rb, n_h / ship.L_m])
        if kind == "no_added_mass":
            return accelerations(modified(ship, scale={"added_mass": 0.0}), u, v, r, delta, u_c)
        if kind == "one_set":  # the set of 0 <= eta < 2 used for every eta
            d = ship.derivatives
            one = modified(ship, values={"a": d.a[1], "b": d.b[1], "c": d.c[1]})
            return accelerations(one, u, v, r, delta, u_c)
        if kind == "no_loading_factor":
            # The loading terms without (eta - 1): those terms at eta = 2 (e = 1, where only they
            # remain once everything else is off) added to the ship without them.
            others = modified(ship, scale={"propeller_loading": 0.0})
            only = modified(ship, scale={name: 0.0 for name in _NOT_LOADING},
                            values={"a": 0.0, "b": 0.0, "c": 0.0})
            base = hull_forces(others, u, v, r, delta, u_c)
            loading = hull_forces(only, u, v, r, delta, 2.0 * u)
            return _solve(ship, [base[0] + loading[0] + x_rb, base[1] + loading[1] + y_rb,
                                 base[2] + loading[2]])
        if kind == "cross_flow_swapped":
            # Yvr with |v'| r' and Nvr with v'|r'|: the library's force plus the difference.
            d, q = ship.derivatives, force_scale(ship, u)
            vp, rp = v / u, r * ship.L_m / u
            swap = abs(vp) * rp - vp * abs(rp)
            return _solve(ship, [x_h + x_rb, y_h + y_rb + d.Yvr * swap * q,
                                 n_h - d.Nvr * swap * q * ship.L_m])
        raise ValueError(f"unknown mistake {kind!r}")
    return f


def abs_eom(student, ship=None):
    """Check a student's abs_eom(t, [u, v, r], ship, u_c, delta) -> [u_dot, v_dot, r_dot]."""
    ship = ship_or_default(ship)
    mistakes = [
        ("the rigid-body terms m v r (surge) and -m u r (sway) of the equations of motion are missing",
         _abs_mistake("no_rigid_body")),
        ("the rigid-body sway term has the wrong sign: the sway equation has -m u r on the right",
         _abs_mistake("rigid_body_sign")),
        ("the cross-flow pairing is swapped: Yvr multiplies v'|r'| and Nvr multiplies |v'| r'",
         _abs_mistake("cross_flow_swapped")),
        ("the propeller-loading terms (names ending in n) do not carry the factor (eta - 1)",
         _abs_mistake("no_loading_factor")),
        ("the thrust-resistance set does not follow eta (set 1 for eta >= 2, set 2 for 0 <= eta < 2)",
         _abs_mistake("one_set")),
        ("the added masses (Xup, Yvp, Yrp, Nvp, Nrp) are missing from the mass matrix",
         _abs_mistake("no_added_mass")),
        ("the yaw moment lacks one factor L: N = (rho/2) L^3 u^2 N'", _abs_mistake("moment_length")),
    ]

    def reference(t, eta_state, ship_, u_c, delta):
        return accelerations(ship_, eta_state[0], eta_state[1], eta_state[2], delta, u_c)

    return _compare("abs_eom", student, reference, _abs_cases(ship), mistakes, rtol=1e-8, atol=1e-14,
                    describe=lambda c: f"u, v, r = {np.round(c[1], 5).tolist()}, delta = {c[4]:.3f} rad")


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
