"""The ABS model's physics (docs/model.md §3-5)."""
import math

import independent_abs
import numpy as np
import pytest

from maneuverlib import KNOT_M_S, abs_model
from maneuverlib.abs_model import ModelValidityError, hull_forces, hull_forces_prime, prepare
from maneuverlib.ship import load_ship, modified

SHIP = load_ship()
UC = 15 * KNOT_M_S


@pytest.mark.parametrize("eta_join, left, right", [(2.0, 1, 0), (0.0, 2, 1), (-1.0, 3, 2)])
def test_thrust_resistance_curves_join(eta_join, left, right):
    d = SHIP.derivatives

    def curve(i, eta):
        return d.a[i] + d.b[i] * eta + d.c[i] * eta**2

    a, b = curve(left, eta_join), curve(right, eta_join)
    assert abs(a - b) / max(abs(a), abs(b)) < 0.01
    assert abs_model.coefficient_set(eta_join) == right
    assert abs_model.coefficient_set(eta_join - 1e-9) == left


def test_only_set_two_is_in_equilibrium_at_self_propulsion():
    d = SHIP.derivatives
    sums = [d.a[i] + d.b[i] + d.c[i] for i in range(4)]
    assert sums[1] == pytest.approx(0.0, abs=1e-12)
    assert all(abs(s) > 1e-5 for k, s in enumerate(sums) if k != 1)


def test_self_propulsion_point_has_no_surge_and_only_single_screw_forces():
    model = prepare(SHIP)
    rates = model.rhs(0.0, np.array([UC, 0, 0, 0, 0, 0, 0.0]), UC, 0.0)
    assert rates[0] == pytest.approx(0.0, abs=1e-15)
    x, y, n = hull_forces_prime(SHIP.derivatives, 0.0, 0.0, 0.0, 1.0)
    assert (x, y, n) == (pytest.approx(0.0, abs=1e-15), SHIP.derivatives.Ys, SHIP.derivatives.Ns)


def test_mirror_symmetry_without_single_screw_constants():
    ship = modified(SHIP, scale={"single_screw": 0.0})
    model = prepare(ship)
    rng = np.random.default_rng(1)
    for _ in range(20):
        u = UC * rng.uniform(0.4, 1.2)
        state = np.array([u, rng.normal(0, 0.5), rng.normal(0, 0.003), 10.0, 20.0,
                          rng.normal(0, 1), rng.uniform(-0.6, 0.6)])
        mirror = state * np.array([1, -1, -1, 1, -1, -1, -1])
        a = model.rhs(0.0, state, UC, 0.01)
        b = model.rhs(0.0, mirror, UC, -0.01)
        np.testing.assert_allclose(b, a * np.array([1, -1, -1, 1, -1, -1, -1]), rtol=1e-12, atol=1e-15)


def test_single_screw_constants_break_the_symmetry():
    model = prepare(SHIP)
    a = model.rhs(0.0, np.array([UC, 0.1, 0, 0, 0, 0, 0.1]), UC, 0.0)
    b = model.rhs(0.0, np.array([UC, -0.1, 0, 0, 0, 0, -0.1]), UC, 0.0)
    assert not np.allclose(a[1:3], -b[1:3])


def test_single_screw_force_at_self_propulsion_matches_a_hand_calculation():
    # At u = u_c = 15 kn, v = r = delta = 0 only Ys and Ns remain:
    # (rho/2) L^2 u^2 = 512.5 * 349.87^2 * (15 * 1852/3600)^2 = 3.73566e9 N,
    # Y = Ys q = 0.000063 * 3.73566e9 = 235.35 kN, N = Ns q L = -0.000033 * 3.73566e9 * 349.87 = -43.13 MN m.
    x, y, n = hull_forces(SHIP, UC, 0.0, 0.0, 0.0, UC)
    assert x == pytest.approx(0.0, abs=1e-6)
    assert y == pytest.approx(235.35e3, rel=1e-4)
    assert n == pytest.approx(-43.13e6, rel=1e-3)


def test_accelerations_agree_with_an_independent_implementation():
    rng = np.random.default_rng(11)
    d = independent_abs.derivatives_of(SHIP)
    for _ in range(40):
        u = UC * rng.uniform(0.3, 1.3)  # eta from 0.8 to 3.3: sets 1 and 2
        v, r, delta = rng.normal(0, 0.15 * u), rng.normal(0, 0.5 * u / SHIP.L_m), rng.uniform(-0.6, 0.6)
        expected = independent_abs.eom(d, SHIP.L_m, SHIP.rho_kg_m3, SHIP.m_prime, SHIP.Iz_prime,
                                       u, v, r, delta, UC)
        np.testing.assert_allclose(abs_model.accelerations(SHIP, u, v, r, delta, UC), expected,
                                   rtol=1e-10, atol=1e-15)


def test_astern_propeller_sets_agree_with_an_independent_implementation():
    d = independent_abs.derivatives_of(SHIP)
    for eta in (-3.0, -1.0, -0.5, 0.0):  # sets 3 and 4 of a crash stop
        got = hull_forces_prime(SHIP.derivatives, 0.05, 0.1, 0.2, eta)
        np.testing.assert_allclose(got, independent_abs.prime_forces(d, 0.05, 0.1, 0.2, eta), rtol=1e-12)


def test_positive_rudder_gives_port_yaw_moment():
    _, y, n = hull_forces_prime(SHIP.derivatives, 0.0, 0.0, math.radians(10), 1.0)
    assert y > SHIP.derivatives.Ys and n < SHIP.derivatives.Ns


def test_abs_terms_follow_the_cross_flow_pairing():
    d = modified(SHIP, scale={k: 0 for k in ("Yv", "Yr", "Yvv", "Yrn", "Yvn", "Ys", "Ysn")}).derivatives
    # Yvr multiplies v'|r'|: odd in v, even in r
    _, y1, _ = hull_forces_prime(d, 0.1, 0.2, 0.0, 1.0)
    _, y2, _ = hull_forces_prime(d, 0.1, -0.2, 0.0, 1.0)
    assert y1 == pytest.approx(y2) and y1 == pytest.approx(d.Yvr * 0.1 * 0.2)


def test_mass_matrix_is_inverted_once_per_ship():
    model = prepare(SHIP)
    np.testing.assert_allclose(np.array(model.inverse_mass).reshape(3, 3) @ abs_model.mass_matrix(SHIP),
                               np.eye(3), atol=1e-12)


def test_astern_motion_raises_validity_error():
    with pytest.raises(ModelValidityError, match="validity"):
        prepare(SHIP).rhs(0.0, np.array([0.0, 0, 0, 0, 0, 0, 0]), UC, 0.0)
    with pytest.raises(ModelValidityError, match="u > 0"):
        hull_forces(SHIP, -1.0, 0, 0, 0, UC)
