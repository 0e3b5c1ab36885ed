"""Each self-check accepts a right answer written here, independently of the library, names the
typical mistakes made in it, and says which parameter an answer ignores."""
import dataclasses
import math
import re
from pathlib import Path

import independent_abs
import numpy as np
import pytest

from maneuverlib import balls, circle_test, load_ship, zigzag_test
from maneuverlib.teach import selfcheck as check

KNOT = 1852.0 / 3600.0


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


def path_drag_ratio_variants():
    def make(radians=True, sway_sign=-1.0, scale=1.0):
        def f(ship, beta_deg, u):
            d = dataclasses.asdict(ship.derivatives)
            beta = math.radians(beta_deg) if radians else beta_deg
            vp = sway_sign * math.tan(beta)        # v' = v/u; r = delta = 0 and eta = 1
            x, y, _ = independent_abs.prime_forces(d, vp, 0.0, 0.0, 1.0)
            drag = -(x + y * vp) / math.hypot(1.0, vp)
            return scale * drag / -d["a"][1]       # R = -a_2 (rho/2) L^2 u^2: the scale cancels
        return f
    return make(), [(make(radians=False), "in degrees"), (make(sway_sign=1.0), "wrong sign"),
                    (make(scale=100.0), "percentage")]


def sampled_crossing(t, x, y, h, execute, angle):
    """The point where the heading has changed by angle, written here with plain loops."""
    x_e, y_e, h_e = (float(np.interp(execute, t, a)) for a in (x, y, h))
    for k in range(1, len(t)):
        if t[k] > execute and abs(h[k] - h_e) >= angle:
            w = (angle - abs(h[k - 1] - h_e)) / (abs(h[k] - h_e) - abs(h[k - 1] - h_e))
            return x_e, y_e, math.radians(h_e), x[k - 1] + w * (x[k] - x[k - 1]), y[k - 1] + w * (y[k] - y[k - 1])
    raise AssertionError("no crossing")


def tactical_variants():
    def make(angle=180.0, part="across", signed=False):
        def f(t, x, y, h, execute):
            x_e, y_e, p, xc, yc = sampled_crossing(t, x, y, h, execute, angle)
            along = (xc - x_e) * math.cos(p) + (yc - y_e) * math.sin(p)
            across = -(xc - x_e) * math.sin(p) + (yc - y_e) * math.cos(p)
            value = along if part == "along" else across
            return value if signed else abs(value)
        return f
    return make(), [(make(angle=90.0), "transfer"), (make(part="along"), "along the approach"),
                    (make(signed=True), "signed distance")]


def overshoot_variants():
    def make(minus_check=True, signed=False, count=None):
        def f(heading, check_deg):
            change = [h - heading[0] for h in heading]
            out, side, k = [], -1, 0
            while True:
                while k < len(change) and side * change[k] < check_deg:
                    k += 1
                if k == len(change):
                    break
                top = side * change[k]
                while k < len(change) and -side * change[k] < check_deg:
                    top = max(top, side * change[k])
                    k += 1
                value = top - check_deg if minus_check else top
                out.append(side * value if signed else value)
                side = -side
            return out[:count]
        return f
    return make(), [(make(minus_check=False), "extremes of the heading change"), (make(signed=True), "signed"),
                    (make(count=1), "only the first")]


CASES = {
    "free_fall_rhs": (check.free_fall_rhs, *free_fall_variants()),
    "ball_path_rhs": (check.ball_path_rhs, *ball_path_variants()),
    "abs_eom": (check.abs_eom, independent_abs.abs_eom(),
                [(independent_abs.abs_eom("no_rigid_body"), "m v r (surge) is missing; -m u r (sway) is missing"),
                 (independent_abs.abs_eom("rigid_body_sign"), "+m u r in sway"),
                 (independent_abs.abs_eom("cross_flow"), "cross-flow"),
                 (independent_abs.abs_eom("no_loading"), "(eta - 1)"),
                 (independent_abs.abs_eom("one_set"), "set does not follow eta"),
                 (independent_abs.abs_eom("no_added_mass"), "added masses"),
                 (independent_abs.abs_eom("moment_length"), "one factor L")]),
    "surge_rhs": (check.surge_rhs, independent_abs.equation_rhs(0),
                  [(independent_abs.equation_rhs(0, "no_rigid_body"), "m v r (surge) is missing"),
                   (independent_abs.equation_rhs(0, "surge_rigid_sign"), "+m v r"),
                   (independent_abs.equation_rhs(0, "one_set"), "set does not follow eta"),
                   (independent_abs.equation_rhs(0, "no_loading"), "(eta - 1)")]),
    "sway_rhs": (check.sway_rhs, independent_abs.equation_rhs(1),
                 [(independent_abs.equation_rhs(1, "no_rigid_body"), "-m u r (sway) is missing"),
                  (independent_abs.equation_rhs(1, "rigid_body_sign"), "-m u r"),
                  (independent_abs.equation_rhs(1, "cross_flow"), "cross-flow"),
                  (independent_abs.equation_rhs(1, "no_loading"), "(eta - 1)")]),
    "yaw_rhs": (check.yaw_rhs, independent_abs.equation_rhs(2),
                [(independent_abs.equation_rhs(2, "moment_length"), "one factor L"),
                 (independent_abs.equation_rhs(2, "cross_flow"), "cross-flow"),
                 (independent_abs.equation_rhs(2, "no_loading"), "(eta - 1)")]),
    "path_drag_ratio": (check.path_drag_ratio, *path_drag_ratio_variants()),
    "tactical_diameter": (check.tactical_diameter, *tactical_variants()),
    "overshoots": (check.overshoots, *overshoot_variants()),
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
    assert verdict.message.startswith(f"{name}: looks like ")
    assert capsys.readouterr().out == ""   # a failed check prints nothing: the assert shows the verdict


def test_a_crashing_student_function_gets_a_readable_verdict():
    verdict = check.free_fall_rhs(lambda *args: 1 / 0)
    assert not verdict.passed and "ZeroDivisionError" in verdict.message


def test_an_unknown_mistake_reports_where_it_differs():
    verdict = check.free_fall_rhs(lambda t, s, m, rho, A, Cd, g: [s[1], -g - 1.5 * rho * A * Cd * abs(s[1]) * s[1] / m])
    assert not verdict.passed and "differs from the reference at state" in verdict.message


def test_a_hard_coded_constant_is_named():
    def hard_coded(t, s, m, rho, A, Cd, g):
        return [s[1], -9.81 - rho * A * Cd * abs(s[1]) * s[1] / (2 * m)]
    verdict = check.free_fall_rhs(hard_coded)
    assert not verdict.passed
    assert "your function ignores the parameter g" in verdict.message


def test_several_ignored_parameters_are_all_named():
    verdict = check.free_fall_rhs(lambda t, s, m, rho, A, Cd, g: [s[1], -g - 1.2 * 0.0013 * abs(s[1]) * s[1] / (2 * m)])
    assert "ignores the parameters rho, A, Cd" in verdict.message


def test_the_notebooks_ship_instead_of_the_argument_is_named():
    default = load_ship()
    right = independent_abs.abs_eom()
    verdict = check.abs_eom(lambda t, s, ship, u_c, delta: right(t, s, default, u_c, delta))
    assert "your function ignores the parameter ship" in verdict.message


def test_a_hard_coded_rudder_execute_time_is_named():
    right, _ = tactical_variants()
    verdict = check.tactical_diameter(lambda t, x, y, h, execute_s: right(t, x, y, h, 60.0))
    assert "ignores the parameter execute_s" in verdict.message


def test_the_sampled_references_agree_with_event_location():
    for rudder, execute in ((35.0, 60.0), (-35.0, 60.0)):
        trial = circle_test(rudder_deg=rudder, execute_s=execute)
        s = trial.series
        across = check.turning_distances(s.index, s["x0_m"], s["y0_m"], s["heading_deg"], execute)[1]
        assert abs(abs(across) - trial.metrics["tactical_diameter_m"]) < 0.05
    z = zigzag_test(reversals=4)
    mine = check.overshoots_from_history(z.series["heading_deg"].to_numpy(), 10.0)
    assert np.allclose(mine, z.metrics["overshoots_deg"], atol=0.005)


def test_the_checks_catalogue_lists_every_check():
    listed = {f.__name__ for checks in check.CHECKS.values() for f in checks}
    assert set(CASES) <= listed
    root = Path(__file__).resolve().parent.parent / "notebooks"
    for number, checks in check.CHECKS.items():
        (path,) = root.glob(f"{number}_*.ipynb")
        text = path.read_text(encoding="utf-8")
        used = set(re.findall(r"(?:selfcheck|stability_check|autopilot_check)\.(\w+)\(", text)) - {"own_or_reference"}
        assert used == {f.__name__ for f in checks}, path.name


# The numbers of the "things to try" prompts, computed here as a student would (closed forms where
# there are any), with one recognised mistake each.
def drop_fraction_closed_form():
    air, ball, _ = balls.load_ball_cases()
    v_t = math.sqrt(2 * ball.mass_kg * air.g_m_s2 / (air.density_kg_m3 * ball.area_m2 * ball.drag_coefficient))
    return math.sqrt(1 - math.exp(-2 * air.g_m_s2 * 30.0 / v_t**2))


VALUE_CASES = {
    "drop_from_30_m": (check.drop_from_30_m, drop_fraction_closed_form, lambda x: 100 * x, "percentage"),
    "half_drag_recovery": (check.half_drag_recovery, None, lambda x: 100 * x, "percentage"),
    "stability_with_weaker_nv": (check.stability_with_weaker_nv, None, lambda x: -x, "wrong sign"),
    "yaw_rate_with_half_nv": (check.yaw_rate_with_half_nv, None, math.radians, "rad/s"),
    "penalty_at_10_kn": (check.penalty_at_10_kn, None, lambda x: 100 * x, "percentage"),
    "tactical_diameter_at_20_deg": (check.tactical_diameter_at_20_deg, None, lambda x: x * load_ship().L_m, "metres"),
    "first_overshoot_stable_ship": (check.first_overshoot_stable_ship, None, lambda x: -x, "negative angle"),
}


def value_answer(name):
    from maneuverlib import modified, straight_run
    ship = load_ship()
    if name == "half_drag_recovery":
        _, _, ball = balls.load_ball_cases()
        full, vacuum = balls.throw().range_m, balls.throw(drag=False).range_m
        return (balls.throw(drag_coefficient=ball.drag_coefficient / 2).range_m - full) / (vacuum - full)
    if name == "stability_with_weaker_nv":
        d = modified(ship, scale={"Nv": 0.7}).derivatives
        return d.Yv * d.Nr - d.Nv * (d.Yr - ship.m_prime)
    if name == "yaw_rate_with_half_nv":
        return straight_run(modified(ship, scale={"Nv": 0.5}), duration_s=1000).metrics["r_deg_s"]
    if name == "penalty_at_10_kn":
        return path_drag_ratio_variants()[0](ship, 15.0, 10 * KNOT)
    if name == "tactical_diameter_at_20_deg":
        return circle_test(ship, rudder_deg=20).metrics["tactical_diameter_m"] / ship.L_m
    if name == "first_overshoot_stable_ship":
        return zigzag_test(modified(ship, scale={"Nv": 0.3})).metrics["overshoots_deg"][0]
    raise KeyError(name)


@pytest.mark.parametrize("name", VALUE_CASES)
def test_a_things_to_try_check_accepts_the_number_and_names_a_mistake(name):
    run, closed_form, wrong, expected = VALUE_CASES[name]
    answer = closed_form() if closed_form else value_answer(name)
    assert run(answer).passed, run(answer).message
    verdict = run(wrong(answer))
    assert not verdict.passed and expected in verdict.mistake, verdict.message
    assert not run(answer * 1.05).passed
    assert "expected a number" in run(None).message


def test_an_unwritten_exercise_fails_with_its_hint_not_a_bare_colon():
    def placeholder(*args):
        raise NotImplementedError("Compute zddot, the acceleration")
    verdict = check.free_fall_rhs(placeholder)
    assert not verdict and verdict.message == "free_fall_rhs is not written yet - Compute zddot, the acceleration."

    def nbgrader_placeholder(*args):
        # HINT: Compute zddot, the acceleration.
        # YOUR CODE HERE
        raise NotImplementedError()
    verdict = check.free_fall_rhs(nbgrader_placeholder)
    assert verdict.message == "free_fall_rhs is not written yet - Compute zddot, the acceleration."


@pytest.mark.parametrize("answer", ["alias", "wrapper", "import"])
def test_an_answer_that_delegates_to_the_library_scores_zero_and_says_so(answer):
    from maneuverlib import balls

    def wrapper(t, s, m, rho, A, Cd, g):
        return balls.free_fall_rhs(t, s, m, rho, A, Cd, g)

    def imported(t, s, m, rho, A, Cd, g):
        from maneuverlib.balls import free_fall_rhs
        return free_fall_rhs(t, s, m, rho, A, Cd, g)

    student = {"alias": balls.free_fall_rhs, "wrapper": wrapper, "import": imported}[answer]
    verdict = check.free_fall_rhs(student)
    assert not verdict and verdict.mistake == "delegation"
    assert "calls the library's reference (maneuverlib.balls" in verdict.message and "scores 0" in verdict.message



def test_later_cells_run_the_students_function_only_while_it_passes_its_check(capsys):
    right, [(wrong, _), *_] = free_fall_variants()
    reference = object()
    assert check.free_fall_rhs(right)
    capsys.readouterr()
    assert check.own_or_reference("free_fall_rhs", reference) is right
    assert capsys.readouterr().out.strip() == "The runs below use your free_fall_rhs (it passed its check)."
    assert not check.free_fall_rhs(wrong)
    assert check.own_or_reference("free_fall_rhs", reference) is reference
    assert "has not passed its check yet" in capsys.readouterr().out
