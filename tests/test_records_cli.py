"""The `evaluate` subcommand: the simulator's JSON keys plus execute_s, lengths in L, the IMO verdict,
the figure, and one-line errors (in-process, through maneuverlib.cli.main)."""
import json

import pytest

from maneuverlib.cli import main
from maneuverlib.datafiles import data_dir

TRIALS = data_dir() / "trials"


def _json(capsys, *args):
    assert main(["evaluate", *map(str, args), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_evaluate_circle_json_has_the_simulator_keys_and_execute(capsys):
    out = _json(capsys, TRIALS / "synthetic_circle_35_port.csv", "--trial", "circle")
    assert {"advance_m", "transfer_m", "tactical_diameter_m", "time_to_90_s", "time_to_180_s",
            "execute_s", "turn_side"} <= set(out)
    assert out["execute_s"] == pytest.approx(60.0, abs=0.5)
    assert out["advance_m"] == pytest.approx(995.6, rel=0.01)
    assert "imo" not in out and "advance_L" not in out


def test_evaluate_with_length_gives_lengths_in_L_and_the_imo_verdict(capsys):
    out = _json(capsys, TRIALS / "synthetic_circle_35_port.csv", "--trial", "circle", "--length-m", 349.87)
    assert out["advance_L"] == pytest.approx(out["advance_m"] / 349.87)
    verdict = {c["criterion"]: c for c in out["imo"]}
    assert verdict["turning: tactical diameter"]["limit"] == 5.0
    assert verdict["turning: tactical diameter"]["result"] == "pass"


def test_evaluate_zigzag_model_record_with_given_angle_and_plot(capsys, tmp_path):
    figure = tmp_path / "zz.png"
    out = _json(capsys, TRIALS / "synthetic_model_zigzag_10_10.csv", "--trial", "zigzag", "--angle-deg", 10,
                "--length-m", 3.5, "--plot", figure)
    assert len(out["overshoots_deg"]) == 3
    assert out["overshoots_deg"][0] == pytest.approx(16.65, abs=0.3)
    # IMO's limits depend on L/V, which is not Froude-invariant: the model's L/V = 4.5 s (the ship's 45 s)
    # puts it under the strictest limit, so a model record is judged, and fails, as a short ship
    assert out["imo"][0]["limit"] == 10.0 and out["imo"][0]["result"] == "FAIL"
    assert figure.stat().st_size > 10_000


def test_evaluate_given_execute_is_reported(capsys):
    out = _json(capsys, TRIALS / "synthetic_circle_35_port.csv", "--trial", "circle", "--execute-s", 60)
    assert out["execute_s"] == 60.0 and out["execute_found_by"] == "given"


def test_evaluate_table_output_names_how_the_execute_was_found(capsys):
    assert main(["evaluate", str(TRIALS / "synthetic_circle_35_port_step.csv"), "--trial", "circle"]) == 0
    assert "mid-level of a rudder step" in capsys.readouterr().out


def test_evaluate_bad_record_exits_2_with_one_line(capsys, tmp_path):
    path = tmp_path / "empty.csv"
    path.write_text("")
    assert main(["evaluate", str(path), "--trial", "circle"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "the file is empty" in err
