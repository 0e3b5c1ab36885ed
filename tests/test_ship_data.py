"""The default ship file against the guide's listing, typed here independently of data/vlcc.toml."""
import dataclasses

import pytest
from helpers import ship_variant as _variant

from maneuverlib.ship import DERIVATIVE_NAMES, load_ship, modified

# The guide, Exercise 4 (from ABS Guide for Vessel Maneuverability, Appendix 1, sec. 3.1).
GUIDE = {
    "a": (-0.001331, -0.000894, -0.000894, -0.001722),
    "b": (-0.001011, -0.000649, 0.001016, -0.000619),
    "c": (0.001827, 0.001543, 0.0000004, -0.000813),
    "Xup": -0.00086, "Xvr": 0.01095, "Xvv": 0.00287, "Xdd": -0.001, "Xrr": 0.0, "Xvvn": 0.000,
    "Xddnn": -0.00135, "Yvp": -0.0146, "Ys": 0.000063, "Yv": -0.011, "Yvv": -0.0398,
    "Yr": 0.00394, "Ydr": 0.0, "Yvr": -0.0152, "Yrp": -0.00025, "Yd": 0.00416, "Ydn": 0.00416,
    "Yrn": 0.00138, "Yvn": -0.00266, "Yvvn": 0.0, "Ysn": 0.000063, "Nrp": -0.000964,
    "Ns": -0.000033, "Nv": -0.00798, "Nvv": 0.00754, "Nr": -0.00294, "Nrr": 0.0, "Nrn": 0,
    "Nvr": -0.00495, "Nvp": -0.00005, "Nd": -0.00216, "Ndn": 0, "Nvn": 0.00138, "Nvvn": 0.0,
    "Ndr": -0.00072, "Nsn": -0.000033,
}
# docs/model.md §7 (MARAD full-load tanker).
PARTICULARS = {"L_m": 349.87, "B_m": 58.31, "m_prime": 0.0162, "Iz_prime": 0.001013,
               "rho_kg_m3": 1025.0, "approach_speed_kn": 15.0}


def test_every_derivative_matches_the_guide():
    d = load_ship().derivatives
    assert set(GUIDE) == {f.name for f in dataclasses.fields(d)}
    for name, value in GUIDE.items():
        assert getattr(d, name) == value, name


def test_particulars_match_model_spec():
    ship = load_ship()
    for name, value in PARTICULARS.items():
        assert getattr(ship, name) == value, name
    assert ship.L_m == pytest.approx(1147.86 * 0.3048, abs=0.005)
    assert ship.B_m == pytest.approx(191.31 * 0.3048, abs=0.005)


def test_missing_key_is_named_with_the_file(tmp_path):
    path = _variant(tmp_path, 'Nvr = { value = -0.00495, unit = "1", source = "guide" }\n', "")
    with pytest.raises(ValueError, match=r"variant\.toml.*Nvr"):
        load_ship(path)


def test_unknown_key_is_named_with_the_file(tmp_path):
    path = _variant(tmp_path, "Nsn =", 'Nxyz = { value = 1.0, unit = "1", source = "guide" }\nNsn =')
    with pytest.raises(ValueError, match=r"variant\.toml.*Nxyz"):
        load_ship(path)


def test_non_number_is_named_with_the_file(tmp_path):
    path = _variant(tmp_path, "Yv = { value = -0.011", 'Yv = { value = "big"')
    with pytest.raises(ValueError, match=r"variant\.toml.*'Yv'"):
        load_ship(path)


@pytest.mark.parametrize("old, new, key", [("L = { value = 349.87", "L = { value = -1.0", "'L'"),
                                           ("m_prime = { value = 0.0162", "m_prime = { value = 0", "'m_prime'")])
def test_non_physical_particular_is_rejected(tmp_path, old, new, key):
    with pytest.raises(ValueError, match=key):
        load_ship(_variant(tmp_path, old, new))


def test_student_variant_file_loads(tmp_path):
    path = _variant(tmp_path, "m_prime = { value = 0.0162", "m_prime = { value = 0.0180")
    assert load_ship(path).m_prime == 0.0180


def test_modified_scales_and_sets_by_name_without_touching_the_original():
    ship = load_ship()
    changed = modified(ship, scale={"Yv": 1.1, "single_screw": 0.0}, values={"Ndn": ship.derivatives.Nd})
    assert changed.derivatives.Yv == pytest.approx(-0.0121)
    assert changed.derivatives.Ys == changed.derivatives.Nsn == 0.0
    assert changed.derivatives.Ndn == -0.00216
    assert ship.derivatives.Yv == -0.011 and ship.derivatives.Ndn == 0


def test_modified_rejects_unknown_names():
    with pytest.raises(ValueError, match="Yqq"):
        modified(load_ship(), scale={"Yqq": 2})


def test_propeller_loading_group_holds_all_n_terms():
    from maneuverlib.ship import DERIVATIVE_GROUPS
    assert set(DERIVATIVE_GROUPS["propeller_loading"]) == {n for n in DERIVATIVE_NAMES if n.endswith("n")}
