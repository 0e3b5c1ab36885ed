"""The ABS model's physics (MODEL.md sections 3-5)."""
import math

import numpy as np
import pytest

from maneuverlib import abs_model
from maneuverlib.abs_model import ModelValidityError, hull_forces, hull_forces_prime, prepare
from maneuverlib.ship import KNOT_M_S, load_ship, modified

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


def test_dimensional_forces_scale_with_dynamic_pressure():
    u, v, r, delta = 6.0, 0.4, -0.002, 0.3
    x, y, n = hull_forces(SHIP, u, v, r, delta, UC)
    xp, yp, np_ = hull_forces_prime(SHIP.derivatives, v / u, r * SHIP.L_m / u, delta, UC / u)
    q = 0.5 * SHIP.rho_kg_m3 * SHIP.L_m**2 * u**2
    assert (x, y, n) == (pytest.approx(xp * q), pytest.approx(yp * q), pytest.approx(np_ * q * SHIP.L_m))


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
