"""Self-checks of Exercises 1, 2, 3 and 5: the balls, the stability index, the sideslip penalty.

Each check compares a student's answer with the library's reference through
:mod:`maneuverlib.teach.compare`, and names the typical mistakes made in it.
"""
import math

import numpy as np

from .. import balls, linear, sideslip
from ..abs_model import hull_forces
from ..ship import modified, ship_or_default
from ..units import KNOT_M_S
from .compare import compare, compare_value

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
        ("z used instead of zdot in the drag: the drag grows with the velocity, abs(zdot) * zdot",
         lambda t, s, m, rho, A, Cd, g: [s[1], -g - k(m, rho, A, Cd) * abs(s[0]) * s[0]]),
        ("linear drag: the drag grows with the square of the velocity, abs(zdot) * zdot, not with zdot",
         lambda t, s, m, rho, A, Cd, g: [s[1], -g - k(m, rho, A, Cd) * s[1]]),
        ("the first component must be the velocity zdot (the derivative of z)",
         lambda t, s, m, rho, A, Cd, g: [s[0], -g - k(m, rho, A, Cd) * abs(s[1]) * s[1]]),
    ]
    return compare("free_fall_rhs", student, balls.free_fall_rhs, _drop_cases(), mistakes, modules=(balls,),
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
    return compare("ball_path_rhs", student, balls.ball_path_rhs, _throw_cases(), mistakes, modules=(balls,),
                    describe=lambda c: f"state [x, z, xdot, zdot] = {c[1].tolist()}")


def drop_from_30_m(fraction):
    """Check the impact speed of a drop from 30 m as a fraction of the terminal speed (Exercise 1)."""
    high, low = balls.drop(height_m=30.0), balls.drop()
    expected = high.impact_speed_m_s / high.terminal_speed_m_s
    mistakes = [("a percentage: give the fraction (e.g. 0.5 for half the terminal speed)", 100 * expected),
                ("the gap to the terminal speed, 1 - fraction: give the fraction itself", 1 - expected),
                ("the 10 m drop: rerun with height_m=30.0", low.impact_speed_m_s / low.terminal_speed_m_s)]
    return compare_value("drop_from_30_m", fraction, expected, mistakes)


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
    return compare_value("half_drag_recovery", fraction, expected, mistakes)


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
    return compare("stability_index", student, reference, cases, mistakes, rtol=1e-12, atol=0.0, modules=(linear,),
                    describe=lambda c: f"m' = {c[1]}, Yv = {c[0].Yv}, Nv = {c[0].Nv}")


def stability_with_weaker_nv(value):
    """Check the stability index C of the VLCC with Nv scaled by 0.7 (Exercise 3, things to try)."""
    ship = ship_or_default(None)
    expected = linear.stability_index(modified(ship, scale={"Nv": 0.7}))
    mistakes = [("the default ship's C: scale Nv with modified(ship, scale={'Nv': 0.7})", linear.stability_index(ship)),
                ("C with Nv scaled by 1.3 instead of 0.7", linear.stability_index(modified(ship, scale={"Nv": 1.3}))),
                ("C with the wrong sign", -expected)]
    return compare_value("stability_with_weaker_nv", value, expected, mistakes, rtol=1e-6)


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
    return compare("path_drag", student, reference, cases, mistakes, modules=(sideslip,),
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
    return compare("path_drag_ratio", student, reference, cases, mistakes, rtol=1e-9, modules=(sideslip,),
                    describe=lambda c: f"beta = {c[1]} deg, u = {c[2]:.3f} m/s")


def penalty_at_10_kn(ratio):
    """Check the path drag at 15 deg of drift and 10 kn as a fraction of R (Exercise 5, things to try)."""
    expected = sideslip.drift_penalty(15.0, speed_kn=10.0).path_drag_ratio
    mistakes = [("a percentage: give the ratio D / R (1.0 = 100 %)", 100 * expected),
                ("the change of the surge force (a); the prompt asks for the drag along the path (b)",
                 sideslip.drift_penalty(15.0, speed_kn=10.0).delta_x_ratio)]
    return compare_value("penalty_at_10_kn", ratio, expected, mistakes)
