"""Exercise 5: the 15 deg drift penalty against an independent hand calculation."""
import math

import pytest

from maneuverlib import sideslip
from maneuverlib import variants as experiments
from maneuverlib.ship import load_ship

# The guide's derivatives, typed independently of the data file.
A2, XVV, YS, YV, YVV = -0.000894, 0.00287, 0.000063, -0.011, -0.0398


def hand_penalty(beta_deg):
    """(a) and (b) of docs/model.md §10 in the prime system, at eta = 1 (all 'n' terms vanish)."""
    t = math.tan(math.radians(beta_deg))      # v' = -tan(beta)
    vp = -t
    x_change = XVV * vp**2                     # X' at drift minus X' straight ahead (which is 0)
    y = YS + YV * vp + YVV * vp * abs(vp)
    drag = -(x_change * 1.0 + y * vp) / math.sqrt(1 + vp**2)
    return x_change / -A2, drag / -A2


@pytest.mark.parametrize("beta", [15.0, -15.0, 5.0])
def test_drift_penalty_matches_hand_calculation(beta):
    penalty = sideslip.drift_penalty(beta)
    a, b = hand_penalty(beta)
    assert penalty.delta_x_ratio == pytest.approx(a, rel=1e-12)
    assert penalty.path_drag_ratio == pytest.approx(b, rel=1e-12)


def test_fifteen_degree_numbers():
    p = sideslip.drift_penalty(15.0)
    assert 100 * p.delta_x_ratio == pytest.approx(23.05, abs=0.01)     # Xvv > 0: the hull pushes forward
    assert 100 * p.path_drag_ratio == pytest.approx(147.6, abs=0.1)
    # R = -a2 (rho/2) L^2 u^2 at 15 kn, in kN
    u = 15 * 1852 / 3600
    assert p.resistance_n / 1e3 == pytest.approx(0.000894 * 0.5 * 1025 * 349.87**2 * u**2 / 1e3, rel=1e-12)


def test_port_and_starboard_drift_differ_only_by_the_single_screw_force():
    port, starboard = sideslip.drift_penalty(15.0), sideslip.drift_penalty(-15.0)
    assert port.delta_x_n == pytest.approx(starboard.delta_x_n)
    assert abs(port.path_drag_ratio / starboard.path_drag_ratio - 1) < 0.05
    u = 15 * 1852 / 3600
    q = 0.5 * 1025 * 349.87**2 * u**2
    # the difference of the drags is exactly the Ys force's along-path work: 2 Ys q sin(beta)
    assert port.path_drag_n - starboard.path_drag_n == pytest.approx(2 * YS * q * math.sin(math.radians(15)), rel=1e-9)


def test_held_drift_costs_speed():
    ratio = sideslip.speed_at_drift(15.0) / (15 * 1852 / 3600)
    assert 0.6 < ratio < 0.8


def test_variant_table_has_six_variants_and_percent_changes():
    table = experiments.compare_variants(experiments.default_variants(load_ship()))
    assert len(table) >= 7
    assert (table.loc["default", [c for c in table.columns if c.endswith("change %")]] == 0).all()
    assert table.loc["no single-screw constants", "overshoot_1_deg change %"] < 0


def test_sensitivity_ranks_nv_nr_nd_first():
    table = experiments.sensitivity(load_ship(), names=("Nv", "Nr", "Nd", "Yv", "Xvv"))
    assert list(table.index[:3]) == ["Nv", "Nr", "Nd"]
