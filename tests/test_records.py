"""Assignment M1: reading trial records, and the metrics recovered from the synthetic samples."""
import numpy as np
import pandas as pd
import pytest

from maneuverlib import records
from maneuverlib.datafiles import data_dir
from maneuverlib.records import synthetic

TRIALS = data_dir() / "trials"


@pytest.fixture(scope="module")
def circle():
    record = records.read_record(TRIALS / "synthetic_circle_35_port.csv")
    return records.circle_metrics(record), synthetic.circle_record()[2]


@pytest.fixture(scope="module")
def zigzag():
    record = records.read_record(TRIALS / "synthetic_zigzag_10_10.csv")
    return records.zigzag_metrics(record), synthetic.zigzag_record()[2]


def test_shipped_samples_are_labelled_synthetic_and_reproducible(tmp_path):
    assert sorted(p.name for p in TRIALS.glob("*.csv")) == sorted(synthetic.SHIPPED)
    for name, make in synthetic.SHIPPED.items():
        shipped = (TRIALS / name).read_text()
        assert shipped.startswith("# SYNTHETIC")
        record, header, _ = make()
        synthetic.write(tmp_path / name, record, header)
        assert_same_to_the_last_digit((tmp_path / name).read_text(), shipped, name)


def assert_same_to_the_last_digit(made, shipped, name):
    """The regenerated record equals the shipped one, every line and field, except that a printed
    number may differ by one unit in its last digit (another CPU's BLAS sums in another order)."""
    made_lines, shipped_lines = made.splitlines(), shipped.splitlines()
    assert len(made_lines) == len(shipped_lines), name
    for row, (a, b) in enumerate(zip(made_lines, shipped_lines)):
        if a == b:
            continue
        fields_a, fields_b = a.split(","), b.split(",")
        assert len(fields_a) == len(fields_b) and not b.startswith("#"), f"{name} line {row + 1}: {a!r} != {b!r}"
        for x, y in zip(fields_a, fields_b):
            if x != y:
                decimals = len(y.partition(".")[2])
                assert abs(float(x) - float(y)) <= 1.01 * 10.0 ** -decimals, f"{name} line {row + 1}: {x} != {y}"


def test_circle_metrics_recovered_from_the_noisy_record(circle):
    measured, clean = circle
    for key in ("advance_m", "transfer_m", "tactical_diameter_m"):
        assert measured[key] == pytest.approx(clean[key], abs=5.0), key        # within 5 m (0.5 %)
    for key in ("time_to_90_s", "time_to_180_s"):
        assert measured[key] == pytest.approx(clean[key], abs=2.0), key
    assert measured["execute_s"] == pytest.approx(60.0, abs=0.5)               # despite the rudder offset


def test_zigzag_metrics_recovered_from_the_noisy_record(zigzag):
    measured, clean = zigzag
    np.testing.assert_allclose(measured["overshoots_deg"], clean["overshoots_deg"][:3], atol=0.3)
    assert measured["initial_turning_time_s"] == pytest.approx(clean["initial_turning_time_s"], abs=2.0)
    assert measured["period_s"] == pytest.approx(clean["period_s"], abs=2.0)
    # a flat heading extreme is hard to time: within 10 s
    np.testing.assert_allclose(measured["time_to_check_yaw_s"], clean["time_to_check_yaw_s"][:3], atol=10.0)


def test_local_metres_round_trip_and_scale():
    north, east = np.array([0.0, 3000.0, -2000.0]), np.array([0.0, 4000.0, 1500.0])
    lat, lon = records.to_lat_lon(north, east, 57.7, 11.9)
    back_n, back_e = records.to_local_metres(lat, lon, 57.7, 11.9)
    # the round trip drops each point from the plane to the ellipsoid: about a millimetre at 5 km
    np.testing.assert_allclose(back_n, north, rtol=0, atol=5e-3)
    np.testing.assert_allclose(back_e, east, rtol=0, atol=5e-3)
    # one minute of latitude at 57.7 N is about 1855 m on WGS-84
    n, _ = records.to_local_metres(np.array([57.7, 57.7 + 1 / 60]), np.array([11.9, 11.9]))
    assert n[1] == pytest.approx(1855.0, abs=2.0)


def _good():
    t = np.arange(0.0, 60.0)
    return pd.DataFrame({"time_s": t, "north_m": 7.7 * t, "east_m": 0.0, "heading_deg": 359.0 + 0.05 * t})


def test_heading_wrap_is_unwrapped_not_an_error():
    record = records.clean_record(_good())
    assert record.data["heading_deg"].iloc[-1] == pytest.approx(359.0 + 0.05 * 59, abs=0.01)


@pytest.mark.parametrize("change, message", [
    (lambda f: f.drop(columns=["heading_deg"]), "missing column.*heading_deg"),
    (lambda f: f.drop(columns=["north_m"]), r"missing column.*lat_deg \+ lon_deg"),
    (lambda f: f.assign(time_s=f["time_s"].where(f.index != 10, 5.0)), "time_s must increase"),
    (lambda f: f[(f["time_s"] < 20) | (f["time_s"] > 30)], r"gap of 12.0 s after t = 19.0 s \(row 20\)"),
    (lambda f: f.astype({"east_m": object}).assign(east_m=["x"] + [0.0] * 59), "row 1.*'east_m'"),
])
def test_bad_records_get_clear_errors(change, message):
    with pytest.raises(records.RecordError, match=message):
        records.clean_record(change(_good()))


def test_missing_file_is_named():
    with pytest.raises(records.RecordError, match="not found"):
        records.read_record("/nonexistent/trial.csv")
