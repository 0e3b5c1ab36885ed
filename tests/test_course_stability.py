"""Course stability: three routes to one steady-turn curve, the linear limit, symmetry, a stable ship."""
import json
import math

import independent_abs
import numpy as np
import pytest

from maneuverlib import (
    InputError,
    cli,
    modified,
    pullout_test,
    reverse_spiral_test,
    spiral_test,
    steady_turn,
    steady_turn_curve,
    straight_run,
)
from maneuverlib.linear import linear_model, nomoto, stability_index
from maneuverlib.ship import default_ship_path, load_ship
from maneuverlib.stability_trials import DEFAULT_SPIRAL_STEPS_DEG
from maneuverlib.units import knots_to_m_s

SHIP = load_ship()
SYMMETRIC = modified(SHIP, scale={"single_screw": 0})
STABLE = modified(SHIP, scale={"Nr": 4.0})  # four times the yaw damping: C > 0
STEP_NEAR_LOOP = 0.5  # the default spiral's rudder step around zero


@pytest.fixture(scope="module")
def curve():
    return steady_turn_curve(SHIP)


@pytest.fixture(scope="module")
def spiral():
    return spiral_test(SHIP)


@pytest.fixture(scope="module")
def pullout():
    return pullout_test(SHIP)


@pytest.fixture(scope="module")
def reverse():
    return reverse_spiral_test(SHIP)


def test_curve_points_solve_the_equations_of_motion_of_an_independent_implementation(curve):
    d = independent_abs.derivatives_of(SHIP)
    u_c = knots_to_m_s(15)
    for row in curve.points.itertuples():
        acc = independent_abs.eom(d, SHIP.L_m, SHIP.rho_kg_m3, SHIP.m_prime, SHIP.Iz_prime, row.u_m_s, row.v_m_s,
                                  math.radians(row.r_deg_s), math.radians(row.rudder_deg), u_c)
        assert np.max(np.abs(acc * [1, 1, SHIP.L_m])) < 1e-9


def test_curve_is_s_shaped_with_an_unstable_middle_branch(curve):
    p = curve.points
    assert len(curve.folds) == 2 and len(curve.zero_rudder_deg_s) == 3
    low, high = curve.folds
    middle = p[(p.r_deg_s > low.yaw_rate_deg_s + 0.01) & (p.r_deg_s < high.yaw_rate_deg_s - 0.01)]
    outer = p[(p.r_deg_s < low.yaw_rate_deg_s - 0.01) | (p.r_deg_s > high.yaw_rate_deg_s + 0.01)]
    assert not middle.stable.any() and outer.stable.all()
    # the fold is where d delta / d r = 0: the rudder there is an extreme of the curve
    assert low.rudder_deg <= p.rudder_deg[p.r_deg_s.between(-0.2, 0.0)].min() + 1e-9
    assert high.rudder_deg >= p.rudder_deg[p.r_deg_s.between(0.0, 0.2)].max() - 1e-9


def test_curve_solved_by_fsolve_alone_is_the_same_curve(curve, monkeypatch):
    # Newton's chord steps from the secant start are the fast path; fsolve is the fallback. Both must
    # find the same steady turns, folds and zero-rudder turns.
    monkeypatch.setattr(steady_turn, "_newton", lambda residual, guess: None)
    slow = steady_turn_curve(SHIP)
    assert len(slow.points) == len(curve.points)
    assert np.allclose(slow.points[["rudder_deg", "u_m_s", "v_m_s"]], curve.points[["rudder_deg", "u_m_s", "v_m_s"]],
                       rtol=0, atol=1e-9)
    assert (slow.points.stable == curve.points.stable).all()
    assert np.allclose([(f.yaw_rate_deg_s, f.rudder_deg) for f in slow.folds],
                       [(f.yaw_rate_deg_s, f.rudder_deg) for f in curve.folds], rtol=0, atol=1e-8)
    assert np.allclose(slow.zero_rudder_deg_s, curve.zero_rudder_deg_s, rtol=0, atol=1e-10)


@pytest.mark.parametrize("speed_kn", [15.0, 25.0])
def test_every_asked_yaw_rate_on_the_walks_grid_is_solved_as_the_walk_solves_it(curve, speed_kn):
    # An asked rate converts to radians within an ulp of a grid point of the walk: the two must not be
    # kept side by side (the secant start divided rounding by their gap, and a false fold was found).
    walk = curve if speed_kn == 15.0 else steady_turn_curve(SHIP, speed_kn=speed_kn)
    by_rate = dict(zip(walk.points.r_deg_s.round(6), walk.points.rudder_deg))
    for rate in np.round(np.arange(-0.2, 0.2001, 0.005), 3).tolist():
        asked = steady_turn_curve(SHIP, speed_kn=speed_kn, yaw_rates_deg_s=[rate])
        assert asked.points.r_deg_s.tolist() == [rate]
        if round(rate, 6) in by_rate:
            assert abs(asked.points.rudder_deg[0] - by_rate[round(rate, 6)]) < 1e-8, rate
    pair = steady_turn_curve(SHIP, speed_kn=speed_kn, yaw_rates_deg_s=[0.015, 0.2])
    assert np.allclose(pair.points.rudder_deg, [by_rate[0.015], by_rate[0.2]], rtol=0, atol=1e-8)


def test_folds_are_extremes_of_the_rudder_to_high_precision(curve):
    for fold in curve.folds:
        near = steady_turn_curve(SHIP, yaw_rates_deg_s=[fold.yaw_rate_deg_s - 1e-3, fold.yaw_rate_deg_s + 1e-3])
        sign = 1 if fold.yaw_rate_deg_s > 0 else -1  # a maximum of delta at the starboard fold
        assert (sign * (fold.rudder_deg - near.points.rudder_deg) > 0).all()


def test_curve_slope_at_the_origin_is_the_linear_models(curve):
    u_c = knots_to_m_s(15)
    h = 1e-5  # deg/s: the cross-flow terms (|v| r, v |r|) bend the curve within 0.01 deg/s of r = 0
    p = steady_turn_curve(SHIP, yaw_rates_deg_s=[-h, h]).points
    slope_s = (p.rudder_deg.iloc[1] - p.rudder_deg.iloc[0]) / (2 * h)  # deg per deg/s = s
    linear_s = SHIP.L_m / (u_c * nomoto(SHIP).K_prime)  # steady linear turn: r L / u = K' delta
    assert slope_s == pytest.approx(linear_s, rel=0.005)
    assert np.sign(slope_s) == -np.sign(stability_index(SHIP)) == 1
    q = steady_turn_curve(STABLE, yaw_rates_deg_s=[-h, h]).points
    stable_slope = (q.rudder_deg.iloc[1] - q.rudder_deg.iloc[0]) / (2 * h)
    assert np.sign(stable_slope) == -np.sign(stability_index(STABLE)) == -1
    lin = linear_model(STABLE)
    k_prime = (lin.D[1, 0] * lin.b[0] - lin.D[0, 0] * lin.b[1]) / np.linalg.det(lin.D)
    assert stable_slope == pytest.approx(STABLE.L_m / (u_c * k_prime), rel=0.005)


def test_direct_spiral_points_lie_on_the_curve(curve, spiral):
    assert spiral.points.steady.all()
    for row in spiral.points.itertuples():
        branches = np.array(curve.yaw_rates_at(row.rudder_deg))
        assert np.min(np.abs(branches - row.r_deg_s)) < 0.05


def test_direct_spiral_jumps_one_step_past_the_folds(curve, spiral):
    m = spiral.metrics
    low, high = sorted(f.rudder_deg for f in curve.folds)
    assert low - STEP_NEAR_LOOP < m["jump_rudder_down_deg"] <= low
    assert high <= m["jump_rudder_up_deg"] < high + STEP_NEAR_LOOP
    assert abs(m["loop_width_deg"] - curve.loop_width_deg) < 2 * STEP_NEAR_LOOP
    port, _, starboard = curve.zero_rudder_deg_s
    assert m["loop_height_deg_s"] == pytest.approx(starboard - port, abs=0.005)
    assert set(spiral.marks) == {"jump_down", "jump_up"}


def test_direct_spiral_reports_the_time_of_each_step(spiral):
    hold = spiral.points.hold_s
    assert (hold >= 2 * spiral.settings["window_s"]).all()
    assert hold.sum() == pytest.approx(spiral.metrics["total_time_s"])
    assert len(spiral.points) == 2 * len(DEFAULT_SPIRAL_STEPS_DEG) - 1
    assert spiral.metrics["rudder_deg"] == spiral.points.rudder_deg.tolist()


def test_direct_spiral_does_not_move_with_tighter_integration(spiral):
    tight = spiral_test(SHIP, rtol=1e-8, atol=1e-10)
    assert np.max(np.abs(tight.points.r_deg_s - spiral.points.r_deg_s)) < 1e-3


def test_reverse_spiral_points_lie_on_the_curve_including_the_unstable_branch(reverse):
    p = reverse.points
    assert p.steady.all()
    assert np.max(np.abs(p.r_deg_s - p.target_r_deg_s)) < 0.002
    on_curve = steady_turn_curve(SHIP, yaw_rates_deg_s=p.r_deg_s.to_numpy()).points
    assert np.max(np.abs(on_curve.rudder_deg.to_numpy() - p.sort_values("r_deg_s").rudder_deg.to_numpy())) < 0.1
    assert (~on_curve.stable).sum() >= 5  # held where no fixed rudder could


def test_pullout_residuals_are_the_zero_rudder_branches(curve, pullout):
    m = pullout.metrics
    port, _, starboard = curve.zero_rudder_deg_s
    assert m["residual_yaw_rate_port_deg_s"] == pytest.approx(port, abs=0.005)
    assert m["residual_yaw_rate_starboard_deg_s"] == pytest.approx(starboard, abs=0.005)
    exercise_4 = straight_run(SHIP, rudder_deg=0, duration_s=3000).metrics["r_deg_s"]
    assert m["residual_yaw_rate_port_deg_s"] == pytest.approx(exercise_4, abs=0.002)
    assert exercise_4 == pytest.approx(-0.25, rel=0.05)  # docs/model.md §7
    assert m["residual_difference_deg_s"] == pytest.approx(starboard - port, abs=0.01)


def test_without_the_single_screw_the_loop_is_symmetric():
    curve = steady_turn_curve(SYMMETRIC)
    low, high = curve.folds
    assert low.rudder_deg == pytest.approx(-high.rudder_deg, abs=1e-6)
    assert low.yaw_rate_deg_s == pytest.approx(-high.yaw_rate_deg_s, abs=1e-6)
    m = spiral_test(SYMMETRIC).metrics
    assert m["jump_rudder_down_deg"] == -m["jump_rudder_up_deg"] != 0
    p = pullout_test(SYMMETRIC).metrics
    assert p["residual_yaw_rate_port_deg_s"] == pytest.approx(-p["residual_yaw_rate_starboard_deg_s"], abs=1e-6)
    assert p["residual_yaw_rate_port_deg_s"] == pytest.approx(curve.zero_rudder_deg_s[0], abs=0.005)


def test_a_course_stable_ship_has_no_loop_and_one_residual():
    assert stability_index(STABLE) > 0
    curve = steady_turn_curve(STABLE)
    assert curve.folds == () and curve.loop_width_deg == 0 and curve.points.stable.all()
    m = spiral_test(STABLE).metrics
    assert m["loop_width_deg"] == 0 and math.isnan(m["jump_rudder_down_deg"])
    assert m["loop_height_deg_s"] < 0.001
    p = pullout_test(STABLE).metrics
    # one steady turn at zero rudder: the single screw's small port turn, reached from both sides
    (only,) = curve.zero_rudder_deg_s
    assert p["residual_yaw_rate_port_deg_s"] == pytest.approx(only, abs=0.002)
    assert p["residual_yaw_rate_starboard_deg_s"] == pytest.approx(only, abs=0.002)


def test_a_stable_symmetric_ship_pulls_out_to_zero_on_both_sides():
    ship = modified(STABLE, scale={"single_screw": 0})
    p = pullout_test(ship).metrics
    assert abs(p["residual_yaw_rate_port_deg_s"]) < 0.002
    assert abs(p["residual_yaw_rate_starboard_deg_s"]) < 0.002


@pytest.mark.parametrize("call, name", [
    (lambda: spiral_test(rudder_steps_deg=[5, 0, 3, -5]), "rudder_steps_deg"),
    (lambda: spiral_test(rudder_steps_deg=[40, 0, -5]), "rudder_steps_deg"),
    (lambda: spiral_test(window_s=1.0), "window_s"),
    (lambda: steady_turn_curve(yaw_rates_deg_s=[0.5]), "yaw_rates_deg_s"),
    (lambda: steady_turn_curve(speed_kn=100), "speed_kn"),
    (lambda: pullout_test(rudder_deg=0), "rudder_deg"),
    (lambda: reverse_spiral_test(yaw_rates_deg_s=[]), "yaw_rates_deg_s"),
    (lambda: reverse_spiral_test(gain_s=-1), "gain_s"),
])
def test_bad_input_names_the_parameter(call, name):
    with pytest.raises(InputError, match=name):
        call()


def run_cli(capsys, *args):
    code = cli.main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_spiral_json_has_the_loop_and_the_points(capsys, spiral):
    code, out, _ = run_cli(capsys, "spiral", "--json")
    values = json.loads(out)
    assert code == 0
    assert {"loop_width_deg", "loop_height_deg_s", "jump_rudder_down_deg", "jump_rudder_up_deg",
            "yaw_rate_deg_s", "rudder_deg"} <= set(values)
    assert values["loop_width_deg"] == spiral.metrics["loop_width_deg"]
    assert values["yaw_rate_deg_s"] == pytest.approx(spiral.metrics["yaw_rate_deg_s"], abs=1e-12)


def test_cli_pullout_json_gives_both_residuals(capsys, pullout):
    code, out, _ = run_cli(capsys, "pullout", "--json")
    values = json.loads(out)
    assert code == 0
    for key in ("residual_yaw_rate_port_deg_s", "residual_yaw_rate_starboard_deg_s"):
        assert values[key] == pytest.approx(pullout.metrics[key], abs=1e-12)


def test_cli_reverse_spiral_with_options_and_a_stable_ship_without_loop_gives_null(capsys, tmp_path):
    code, out, _ = run_cli(capsys, "reverse-spiral", "--yaw-rates-deg-s=-0.1,0,0.1", "--instant", "--json")
    values = json.loads(out)
    assert code == 0 and values["target_yaw_rate_deg_s"] == [-0.1, 0.0, 0.1]
    assert len(values["rudder_deg"]) == len(values["yaw_rate_deg_s"]) == 3
    stable = tmp_path / "stable.toml"
    text = default_ship_path().read_text()
    assert "Nr = { value = -0.00294" in text
    stable.write_text(text.replace("Nr = { value = -0.00294", "Nr = { value = -0.01176"))  # Nr x 4
    code, out, _ = run_cli(capsys, "spiral", "--ship", str(stable), "--rudder-steps-deg=4,0,-4", "--json")
    values = json.loads(out)
    assert code == 0 and values["loop_width_deg"] == 0 and values["jump_rudder_down_deg"] is None


@pytest.mark.parametrize("args", [("spiral", "--rudder-steps-deg=5,x"), ("pullout", "--rudder-deg=50"),
                                  ("reverse-spiral", "--yaw-rates-deg-s=0.9")])
def test_cli_bad_options_exit_2_with_one_line(capsys, args):
    with pytest.raises(SystemExit) as stop:
        code = cli.main(list(args))
        raise SystemExit(code)
    out = capsys.readouterr()
    assert stop.value.code == 2 and out.out == ""
    assert len(out.err.strip().splitlines()) == 1, out.err
