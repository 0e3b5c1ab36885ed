"""The linear model (docs/model.md §8) against the data and against the nonlinear model."""

import numpy as np
import pytest

from maneuverlib import KNOT_M_S, linear
from maneuverlib.abs_model import prepare
from maneuverlib.ship import load_ship

SHIP = load_ship()


def test_stability_index_is_negative_for_the_vlcc():
    # C = Yv Nr - Nv (Yr - m') with the guide's numbers, worked by hand: -6.5495e-5
    assert linear.stability_index(SHIP) == pytest.approx(-0.011 * -0.00294 - -0.00798 * (0.00394 - 0.0162))
    assert linear.stability_index(SHIP) == pytest.approx(-6.5495e-5, rel=1e-4)


def test_one_eigenvalue_is_unstable_and_they_scale_with_speed():
    eig = linear.eigenvalues(SHIP)
    prime, real = eig.prime, eig.per_second
    assert prime[0] < 0 < prime[1]
    np.testing.assert_allclose(real, prime * 15 * KNOT_M_S / SHIP.L_m)


def test_linear_matrix_is_the_jacobian_of_the_nonlinear_model():
    model, u, L, h = prepare(SHIP), 15 * KNOT_M_S, SHIP.L_m, 1e-7

    def rates(vp, rp):
        out = model.rhs(0.0, np.array([u, vp * u, rp * u / L, 0, 0, 0, 0.0]), u, 0.0)
        return np.array([out[1] / u, out[2] * L / u]) * L / u

    jac = np.column_stack([(rates(h, 0) - rates(-h, 0)) / (2 * h), (rates(0, h) - rates(0, -h)) / (2 * h)])
    np.testing.assert_allclose(jac, linear.linear_model(SHIP).A, rtol=1e-5)


def test_nomoto_constants_are_consistent_with_the_matrices():
    nm = linear.nomoto(SHIP)
    lin = linear.linear_model(SHIP)
    assert nm.T1_prime * nm.T2_prime == pytest.approx(np.linalg.det(lin.M) / linear.stability_index(SHIP))
    # 1/T1 and 1/T2 are minus the eigenvalues
    prime = linear.eigenvalues(SHIP).prime
    np.testing.assert_allclose(sorted([-1 / nm.T1_prime, -1 / nm.T2_prime]), sorted(prime.real), rtol=1e-9)
    steady = -np.linalg.solve(lin.D, lin.b)
    assert nm.K_prime == pytest.approx(steady[1])
    assert nm.T_prime == pytest.approx(nm.T1_prime + nm.T2_prime - nm.T3_prime)


def test_linear_response_starts_like_the_nonlinear_model():
    from maneuverlib import straight_run
    lin = linear.linear_response(SHIP, 5.0, duration_s=40)
    non = straight_run(SHIP, rudder_deg=5.0, duration_s=40, start=None).series
    # both turn to port; the first seconds differ by the single-screw constants only
    assert lin["r_deg_s"].iloc[-1] < 0 and non["r_deg_s"].iloc[-1] < 0
    assert lin["r_deg_s"].iloc[-1] == pytest.approx(non["r_deg_s"].iloc[-1], rel=0.3)
