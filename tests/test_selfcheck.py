"""Each self-check accepts a right answer written here, independently of the library, and names
the typical mistakes made in it."""
import math

import independent_abs
import pytest

from maneuverlib.teach import selfcheck as check


def free_fall_variants():
    def right(t, s, m, rho, A, Cd, g):
        return [s[1], -g - rho * A * Cd * abs(s[1]) * s[1] / (2 * m)]

    def drag_sign(t, s, m, rho, A, Cd, g):
        return [s[1], -g + rho * A * Cd * abs(s[1]) * s[1] / (2 * m)]

    def no_abs(t, s, m, rho, A, Cd, g):
        return [s[1], -g - rho * A * Cd * s[1] ** 2 / (2 * m)]

    def gravity_up(t, s, m, rho, A, Cd, g):
        return [s[1], g - rho * A * Cd * abs(s[1]) * s[1] / (2 * m)]

    def no_half(t, s, m, rho, A, Cd, g):
        return [s[1], -g - rho * A * Cd * abs(s[1]) * s[1] / m]

    return right, [(drag_sign, "sign of the drag"), (no_abs, "abs()"), (gravity_up, "-g"), (no_half, "1/2")]


def ball_path_variants():
    def make(drag_sign=-1, power=2, gravity=-1):
        def f(t, s, m, rho, A, Cd, g):
            u, w = s[2], s[3]
            V = math.hypot(u, w)
            fd = 0.5 * rho * A * Cd * V**power
            a = math.atan2(w, u)
            return [u, w, drag_sign * fd * math.cos(a) / m, (drag_sign * fd * math.sin(a) + gravity * m * g) / m]
        return f
    return make(), [(make(drag_sign=1), "along the velocity"), (make(power=1), "not its square"),
                    (make(gravity=1), "gravity has the wrong sign")]


CASES = {
    "free_fall_rhs": (check.free_fall_rhs, *free_fall_variants()),
    "ball_path_rhs": (check.ball_path_rhs, *ball_path_variants()),
    "abs_eom": (check.abs_eom, independent_abs.abs_eom(),
                [(independent_abs.abs_eom("no_rigid_body"), "rigid-body terms m v r"),
                 (independent_abs.abs_eom("rigid_body_sign"), "-m u r"),
                 (independent_abs.abs_eom("cross_flow"), "cross-flow"),
                 (independent_abs.abs_eom("no_loading"), "(eta - 1)"),
                 (independent_abs.abs_eom("one_set"), "set does not follow eta"),
                 (independent_abs.abs_eom("no_added_mass"), "added masses"),
                 (independent_abs.abs_eom("moment_length"), "one factor L")]),
    "stability_index": (check.stability_index, lambda d, m: d.Yv * d.Nr - d.Nv * (d.Yr - m),
                        [(lambda d, m: d.Yv * d.Nr - d.Nv * (d.Yr + m), "wrong sign"),
                         (lambda d, m: d.Yv * d.Nr - d.Nv * d.Yr, "missing"),
                         (lambda d, m: d.Nv * (d.Yr - m) - d.Yv * d.Nr, "overall sign")]),
    "path_drag": (check.path_drag, lambda X, Y, u, v: -(X * u + Y * v) / math.hypot(u, v),
                  [(lambda X, Y, u, v: (X * u + Y * v) / math.hypot(u, v), "sign is flipped"),
                   (lambda X, Y, u, v: -X * u / math.hypot(u, v), "Y v is missing"),
                   (lambda X, Y, u, v: -(X * u + Y * v), "not divided")]),
    "advance_and_transfer": (
        check.advance_and_transfer,
        lambda xe, ye, p, x, y: ((x - xe) * math.cos(p) + (y - ye) * math.sin(p),
                                 abs(-(x - xe) * math.sin(p) + (y - ye) * math.cos(p))),
        [(lambda xe, ye, p, x, y: (x - xe, abs(y - ye)), "not rotated"),
         (lambda xe, ye, p, x, y: (x * math.cos(p) + y * math.sin(p), abs(-x * math.sin(p) + y * math.cos(p))),
          "from the origin"),
         (lambda xe, ye, p, x, y: ((x - xe) * math.sin(p) + (y - ye) * math.cos(p),
                                   abs(-(x - xe) * math.cos(p) + (y - ye) * math.sin(p))), "swapped")]),
    # MSC.137(76): 10 deg below L/V = 10 s, 20 deg from 30 s, 5 + L/(2V) between.
    "first_overshoot_limit": (check.first_overshoot_limit,
                              lambda x: 10.0 if x < 10 else 20.0 if x >= 30 else 5 + x / 2,
                              [(lambda x: 5 + 0.5 * x if x < 30 else 20.0, "below L/V = 10"),
                               (lambda x: 10.0 if x < 10 else 5 + 0.5 * x, "from L/V = 30"),
                               (lambda x: 25.0 if x < 10 else 40.0 if x >= 30 else 17.5 + 0.75 * x,
                                "second-overshoot")]),
}


@pytest.mark.parametrize("name", CASES)
def test_check_accepts_the_right_implementation(name, capsys):
    run, right, _ = CASES[name]
    verdict = run(right)
    assert verdict.passed, verdict.message
    assert "✓" in capsys.readouterr().out


@pytest.mark.parametrize("name, index", [(n, i) for n, c in CASES.items() for i in range(len(c[2]))])
def test_check_names_the_typical_mistake(name, index, capsys):
    run, _, wrongs = CASES[name]
    wrong, expected = wrongs[index]
    verdict = run(wrong)
    assert not verdict.passed
    assert expected in verdict.mistake, verdict.message
    assert "✗" in capsys.readouterr().out


def test_a_crashing_student_function_gets_a_readable_verdict():
    verdict = check.free_fall_rhs(lambda *args: 1 / 0)
    assert not verdict.passed and "ZeroDivisionError" in verdict.message


def test_an_unknown_mistake_reports_where_it_differs():
    verdict = check.free_fall_rhs(lambda t, s, m, rho, A, Cd, g: [s[1], -g * 1.5])
    assert not verdict.passed and "differs from the reference at state" in verdict.message


def test_an_unwritten_exercise_stops_with_not_implemented():
    def placeholder(*args):
        raise NotImplementedError("Exercise: write zddot")
    with pytest.raises(NotImplementedError, match="free_fall_rhs is not written yet: Exercise: write zddot"):
        check.free_fall_rhs(placeholder)

