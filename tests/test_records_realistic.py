"""Assignment M1 on realistic records: execute detection, Froude scaling, an independent generator,
the Nomoto fit, and one-line errors for bad files."""
import math

import matplotlib
import numpy as np
import pandas as pd
import pytest
from helpers import froude_copy
from scipy.integrate import solve_ivp

from maneuverlib import default_ship, plots, records
from maneuverlib.datafiles import data_dir
from maneuverlib.linear import nomoto
from maneuverlib.records import synthetic

matplotlib.use("Agg")
TRIALS = data_dir() / "trials"
SCALE = synthetic.model_scale()
REALISTIC = ["synthetic_circle_35_starboard_helm.csv", "synthetic_circle_35_port_step.csv",
             "synthetic_zigzag_10_10_starboard_drift.csv", "synthetic_model_circle_35_port.csv",
             "synthetic_model_zigzag_10_10.csv"]


def _evaluate(name):
    kind = "circle" if "circle" in name else "zigzag"
    return records.evaluate(TRIALS / name, kind), synthetic.SHIPPED[name]()[2]


@pytest.mark.parametrize("name", REALISTIC)
def test_realistic_record_recovers_the_true_metrics(name):
    evaluation, truth = _evaluate(name)
    m = evaluation.metrics
    time_scale = math.sqrt(SCALE) if "model" in name else 1.0
    assert m["execute_s"] == pytest.approx(truth["execute_s"], abs=0.5 / time_scale)  # +-0.5 s at full scale
    if "circle" in name:
        for key in ("advance_m", "tactical_diameter_m", "transfer_m"):
            assert m[key] == pytest.approx(truth[key], rel=0.01), key
        for key in ("time_to_90_s", "time_to_180_s"):
            assert m[key] == pytest.approx(truth[key], abs=2.0 / time_scale), key
    else:
        n = len(m["overshoots_deg"])
        assert n == 3  # four reversals, the last extreme beyond the record's end
        np.testing.assert_allclose(m["overshoots_deg"], truth["overshoots_deg"][:n], atol=0.3)
        assert m["initial_turning_time_s"] == pytest.approx(truth["initial_turning_time_s"], abs=2.0 / time_scale)
        assert m["period_s"] == pytest.approx(truth["period_s"], abs=2.0 / time_scale)


def test_turn_side_and_first_rudder_side_are_read_from_the_record():
    assert _evaluate("synthetic_circle_35_starboard_helm.csv")[0].turn_side == "starboard"
    assert _evaluate("synthetic_circle_35_port_step.csv")[0].turn_side == "port"
    assert _evaluate("synthetic_zigzag_10_10_starboard_drift.csv")[0].turn_side == "starboard"


def test_step_rudder_is_recognised_and_put_at_its_mid_level():
    evaluation, _ = _evaluate("synthetic_circle_35_port_step.csv")
    assert evaluation.execute.how == "mid-level of a rudder step"
    assert evaluation.execute.t_s == pytest.approx(60.5, abs=0.05)  # the step lies between 60 and 61 s


def test_helm_corrections_are_not_taken_for_the_execute():
    raw = pd.read_csv(TRIALS / "synthetic_circle_35_starboard_helm.csv", comment="#")
    first_departure = raw["time_s"][(raw["rudder_deg"] - raw["rudder_deg"][:20].mean()).abs() > 2].iloc[0]
    assert first_departure < 250  # the old rule's execute: a helm correction
    assert records.evaluate(TRIALS / "synthetic_circle_35_starboard_helm.csv", "circle").metrics["execute_s"] \
        == pytest.approx(300.0, abs=0.5)


def test_given_execute_and_angle_are_used_and_checked():
    record = records.read_record(TRIALS / "synthetic_circle_35_port.csv")
    given = records.evaluate_circle(record, execute_s=60.0, angle_deg=35)
    assert given.execute.how == "given" and given.metrics["execute_s"] == 60.0
    with pytest.raises(records.RecordError, match="held at 35.5 deg in the turn, not at the commanded 20 deg"):
        records.evaluate_circle(record, angle_deg=20)


def test_rudder_back_to_midships_at_the_end_does_not_move_the_execute():
    frame = pd.read_csv(TRIALS / "synthetic_circle_35_port.csv", comment="#")
    frame.loc[frame["time_s"] > 780, "rudder_deg"] = 0.5
    evaluation = records.evaluate(records.clean_record(frame), "circle")
    assert evaluation.metrics["execute_s"] == pytest.approx(60.0, abs=0.5)
    assert evaluation.metrics["advance_m"] == pytest.approx(995.6, rel=0.01)


def test_given_execute_of_a_zigzag_takes_the_first_rudder_side_from_just_after_it():
    record = records.read_record(TRIALS / "synthetic_zigzag_10_10_starboard_drift.csv")
    given = records.evaluate_zigzag(record, execute_s=240.0)
    assert given.turn_side == "starboard"
    assert given.execute.rudder_to_deg == pytest.approx(-9.5, abs=0.3)
    assert given.metrics["overshoots_deg"][0] == pytest.approx(16.65, abs=0.3)


@pytest.mark.parametrize("kind, name", [("circle", "synthetic_circle_35_port_step.csv"),
                                        ("zigzag", "synthetic_zigzag_10_10.csv")])
def test_froude_scaled_record_gives_the_full_scale_metrics_scaled_back(kind, name):
    full = pd.read_csv(TRIALS / name, comment="#")
    scale = 64.0
    model = records.clean_record(froude_copy(full, scale), "model", max_gap_s=5.0 / 8)
    big = records.clean_record(full, "full")
    assert model.smooth_s == pytest.approx(big.smooth_s / 8, rel=1e-9)
    a, b = records.evaluate(big, kind).metrics, records.evaluate(model, kind).metrics
    for key, value in a.items():
        factor = scale if key.endswith("_m") else 8.0 if key.endswith("_s") else 1.0
        np.testing.assert_allclose(np.array(b[key]) * factor, value, rtol=1e-6, err_msg=key)


def test_smoothing_window_follows_the_record_not_a_fixed_15_s():
    circle = records.read_record(TRIALS / "synthetic_circle_35_port.csv")
    model = records.read_record(TRIALS / "synthetic_model_circle_35_port.csv")
    assert 10 < circle.smooth_s < 25                       # 10 deg at the VLCC's 0.65 deg/s
    assert model.smooth_s == pytest.approx(circle.smooth_s / math.sqrt(SCALE), rel=0.05)


# ----- an independent record: a first-order Nomoto ship, integrated here, not by the simulator

def _nomoto_trial(K=-0.05, T=20.0, offset_deg=1.0, zigzag=True, amp=10.0, dt=1.0, duration=900.0, U=7.7,
                  approach=30.0):
    """A Nomoto ship (T r' + r = K (delta - offset), rudder rate 2.32 deg/s) sampled every dt s."""
    command = {"value": amp}

    def rhs(t, y):
        psi, r, delta = y
        target = 0.0 if t < approach else command["value"]
        return [r, (K * math.radians(delta - offset_deg) - r) / T, float(np.clip(50 * (target - delta), -2.32, 2.32))]

    t = np.arange(0.0, duration, dt)
    y = np.array([0.0, K * math.radians(-offset_deg), 0.0])
    rows = [y]
    for k in range(len(t) - 1):
        y = solve_ivp(rhs, (t[k], t[k + 1]), y, rtol=1e-10, atol=1e-12, max_step=0.2).y[:, -1]
        rows.append(y)
        turn = math.degrees(y[0]) * (1 if K * command["value"] > 0 else -1)
        if zigzag and t[k + 1] > approach and turn >= 10.0:
            command["value"] = -command["value"]
    psi, _, delta = np.array(rows).T
    north = np.concatenate([[0.0], np.cumsum(U * dt * np.cos(0.5 * (psi[1:] + psi[:-1])))])
    east = np.concatenate([[0.0], np.cumsum(U * dt * np.sin(0.5 * (psi[1:] + psi[:-1])))])
    return pd.DataFrame({"time_s": t, "north_m": north, "east_m": east, "heading_deg": np.degrees(psi) % 360,
                         "rudder_deg": delta})


def test_nomoto_fit_recovers_a_pure_nomoto_record_within_2_percent():
    fit = records.fit_nomoto(records.clean_record(_nomoto_trial()))
    assert fit.K_per_s == pytest.approx(-0.05, rel=0.02)
    assert fit.T_s == pytest.approx(20.0, rel=0.02)
    assert fit.rudder_offset_deg == pytest.approx(1.0, abs=0.05)
    assert fit.rms_deg < 0.1


def test_independent_circle_record_gives_its_own_geometry():
    # A Nomoto circle at constant speed: the track is integrated here at 1 Hz; the truth comes from the
    # same trapezoidal track read at its exact 90 and 180 deg points.
    raw = _nomoto_trial(K=-0.02, T=30.0, offset_deg=0.0, zigzag=False, amp=35.0, duration=600.0)
    evaluation = records.evaluate(records.clean_record(raw), "circle")
    psi = np.unwrap(np.radians(raw["heading_deg"]))
    t = raw["time_s"].to_numpy()
    t90, t180 = (np.interp(-math.radians(a), -psi, t) for a in (-90, -180))
    assert evaluation.turn_side == "port"  # K < 0: positive rudder, heading decreasing
    assert evaluation.metrics["execute_s"] == pytest.approx(30.0, abs=0.1)
    assert evaluation.metrics["time_to_90_s"] == pytest.approx(t90 - 30.0, abs=1.0)
    advance = np.interp(t90, t, raw["north_m"]) - np.interp(30.0, t, raw["north_m"])
    diameter = -np.interp(t180, t, raw["east_m"])  # towards port: west of the approach line
    assert evaluation.metrics["advance_m"] == pytest.approx(advance, rel=0.01)
    assert evaluation.metrics["tactical_diameter_m"] == pytest.approx(diameter, rel=0.01)


def test_nomoto_fit_of_the_course_zigzag_is_unstable_like_the_linear_model():
    ship = default_ship()
    record = records.read_record(TRIALS / "synthetic_zigzag_10_10.csv")
    fit = records.fit_nomoto(record, L_m=ship.L_m)
    linear = nomoto(ship)
    assert linear.K_prime == pytest.approx(0.870, abs=0.001)
    assert linear.T_prime == pytest.approx(-2.85, abs=0.01)
    assert fit.T_prime < 0 and linear.T_prime < 0  # both say: course-unstable
    assert fit.K_prime > 0
    assert fit.rms_deg < 5.0


# ----- the evaluation's result, for plots

def test_circle_evaluation_draws_with_circle_marks():
    evaluation, _ = _evaluate("synthetic_circle_35_starboard_helm.csv")
    assert {"advance_m", "transfer_m", "tactical_diameter_m", "time_to_90_s", "time_to_180_s",
            "execute_s", "execute_uncertainty_s"} == set(evaluation.metrics)
    assert all(isinstance(v, float) for v in evaluation.metrics.values())
    ax = plots.record_circle(evaluation)
    assert len(ax.get_legend().get_texts()) >= 5
    fig = plots.record_zigzag(_evaluate("synthetic_zigzag_10_10_starboard_drift.csv")[0])
    assert len(fig.axes) == 2
    matplotlib.pyplot.close("all")


# ----- bad records: one-line errors that name the row and column

def _good_frame():
    return pd.read_csv(TRIALS / "synthetic_circle_35_port.csv", comment="#")


def _write(tmp_path, frame_or_text):
    path = tmp_path / "trial.csv"
    if isinstance(frame_or_text, str):
        path.write_text(frame_or_text)
    else:
        frame_or_text.to_csv(path, index=False)
    return path


def _garbage():
    lines = ["time_s,north_m,east_m,heading_deg,rudder_deg"] + [f"{k},{k * 7.7},0.0,12.0,0.0" for k in range(12)]
    return "\n".join(lines) + "\n"


def _swap(f):
    return f.rename(columns={"lat_deg": "lon_deg", "lon_deg": "lat_deg"})


def _radians(f, column):
    return f.assign(**{column: np.radians(f[column])})


BAD = {
    "empty": ("", "the file is empty: no header line and no data rows"),
    "header only": ("time_s,north_m,east_m,heading_deg\n", "only a header line, no data rows"),
    "a dozen rows": (_garbage(), "only 12 data rows; smoothing and execute detection need at least 20"),
    "inf": (lambda f: f.assign(heading_deg=f["heading_deg"].where(f.index != 12, np.inf)),
            "row 13, column 'heading_deg': inf is not a finite number"),
    "latitude": (lambda f: f.assign(lat_deg=f["lat_deg"].where(f.index != 4, 97.7)),
                 "row 5, column 'lat_deg': 97.7 is outside -90 to 90 deg$"),
    "longitude": (lambda f: f.assign(lon_deg=f["lon_deg"] + 170),
                  r"row 1, column 'lon_deg': 181.9.* is outside -180 to 180 deg"),
    "swapped by range": (lambda f: _swap(f).assign(lon_deg=f["lat_deg"], lat_deg=f["lon_deg"] + 100),
                         "lat_deg and lon_deg look swapped"),
    "swapped by course": (_swap, "columns 'lat_deg' and 'lon_deg' look swapped"),
    "tenths": (lambda f: f.assign(time_s=f["time_s"] * 10),
               "column 'time_s' looks like tenths of a second .*divide it by 10 to get seconds"),
    "milliseconds": (lambda f: f.assign(time_s=f["time_s"] * 1000),
                     "column 'time_s' looks like milliseconds .*divide it by 1000"),
    "heading in radians": (lambda f: _radians(f, "heading_deg"), "column 'heading_deg' looks like radians"),
    "rudder in radians": (lambda f: _radians(f, "rudder_deg"), "column 'rudder_deg' looks like radians"),
    "straight": (lambda f: f.assign(rudder_deg=0.4, heading_deg=20.0 + 0 * f["heading_deg"]),
                 "no maneuver in the record: the rudder stays within 0.4 to 0.4 deg"),
    "stops turning": (lambda f: f[f["time_s"] <= 215], r"heading changes only \d+ deg after the execute at "
                                                       r"60.0 s: no 90 deg point"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_file_gets_a_one_line_error(tmp_path, case):
    change, message = BAD[case]
    content = change if isinstance(change, str) else change(_good_frame())
    with pytest.raises(records.RecordError, match=message) as error:
        records.evaluate(_write(tmp_path, content), "circle")
    assert "\n" not in str(error.value)


def test_no_90_deg_point_message_gives_the_angle_reached(tmp_path):
    frame = _good_frame()
    with pytest.raises(records.RecordError) as error:
        records.evaluate(_write(tmp_path, frame[frame["time_s"] <= 215]), "circle")
    reached = int(str(error.value).split("only ")[1].split(" deg")[0])
    assert 70 <= reached <= 85


def test_implausible_advance_for_the_given_length_is_refused():
    record = records.read_record(TRIALS / "synthetic_circle_35_port.csv")
    with pytest.raises(records.RecordError, match=r"advance_m = 99\d.\d m is 1\d.\d L, more than the plausible 10 L"):
        records.evaluate_circle(record, length_m=80.0)
