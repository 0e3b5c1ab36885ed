"""The command line: subcommands, JSON keys, and one-line errors with exit code 2.

The tests call `maneuverlib.cli.main` in-process (a subprocess per call costs a second of imports);
one smoke test runs `python -m maneuverlib` for real.
"""
import json
import subprocess
import sys
from types import SimpleNamespace

import pytest

from maneuverlib.cli import main


@pytest.fixture
def run(capsys):
    """Return a function that runs the command line in-process: (returncode, stdout, stderr)."""
    def run(*args):
        try:
            code = main(list(args))
        except SystemExit as stop:  # argparse exits on --help and on bad options
            code = stop.code
        captured = capsys.readouterr()
        return SimpleNamespace(returncode=code, stdout=captured.out, stderr=captured.err)
    return run


def test_python_dash_m_maneuverlib_runs_a_subcommand():
    out = subprocess.run([sys.executable, "-m", "maneuverlib", "drop", "--json"], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["terminal_speed_m_s"] == pytest.approx(8.38, abs=0.005)


def test_help_lists_every_subcommand(run):
    out = run("--help")
    assert out.returncode == 0
    for name in ("drop", "throw", "run", "circle", "zigzag", "criteria", "student", "report"):
        assert name in out.stdout


def test_throw_json_has_range_flight_time_apex(run):
    with_drag = json.loads(run("throw", "--drag", "--json").stdout)
    without = json.loads(run("throw", "--no-drag", "--json").stdout)
    assert set(with_drag) == {"range_m", "flight_time_s", "apex_m"}
    assert with_drag["range_m"] == pytest.approx(15.65, abs=0.005)
    assert without["range_m"] == pytest.approx(29.74, abs=0.005)


def test_drop_json_has_fall_time_and_terminal_speed(run):
    out = json.loads(run("drop", "--json").stdout)
    assert set(out) == {"fall_time_s", "terminal_speed_m_s"}
    assert out["terminal_speed_m_s"] == pytest.approx(8.38, abs=0.005)


@pytest.mark.parametrize("args", [("throw", "--bogus"), ("nosuchcommand",), ("circle", "--speed-kn", "fast"),
                                  ("circle", "--rudder-deg=40"), ("zigzag", "--speed-kn=-3")])
def test_bad_arguments_exit_2_with_one_line(args, run):
    out = run(*args)
    assert out.returncode == 2
    assert out.stdout == ""
    assert len(out.stderr.strip().splitlines()) == 1, out.stderr


CIRCLE_KEYS = {"advance_m", "transfer_m", "tactical_diameter_m", "time_to_90_s", "time_to_180_s",
               "steady_speed_ratio", "steady_drift_deg", "steady_yaw_rate_deg_s", "steady_turning_diameter_m"}
ZIGZAG_KEYS = {"overshoots_deg", "initial_turning_time_s", "time_to_check_yaw_s", "period_s"}


def test_circle_json_matches_the_library_and_negative_rudder_turns_to_starboard(run):
    from maneuverlib import circle_test
    port = json.loads(run("circle", "--json").stdout)
    starboard = json.loads(run("circle", "--rudder-deg=-35", "--json").stdout)
    assert set(port) >= CIRCLE_KEYS
    assert port["advance_m"] == pytest.approx(circle_test().metrics["advance_m"], rel=1e-9)
    assert port["turn_side"] == "port" and starboard["turn_side"] == "starboard"
    assert starboard["steady_yaw_rate_deg_s"] > 0 > port["steady_yaw_rate_deg_s"]


def test_circle_instant_rudder_and_options(run):
    from maneuverlib import circle_test
    out = json.loads(run("circle", "--instant", "--speed-kn", "12", "--execute-s", "30", "--duration-s", "900",
                         "--json").stdout)
    expected = circle_test(speed_kn=12, execute_s=30, duration_s=900, rate_deg_s=None).metrics
    assert out["tactical_diameter_m"] == pytest.approx(expected["tactical_diameter_m"], rel=1e-9)


def test_zigzag_json_has_the_metrics(run):
    out = json.loads(run("zigzag", "--rudder-deg", "20", "--heading-deg", "20", "--json").stdout)
    assert set(out) >= ZIGZAG_KEYS
    assert out["overshoots_deg"][0] == pytest.approx(20.3, rel=0.01)


def test_criteria_json_lists_every_criterion_with_its_result(run):
    rows = json.loads(run("criteria", "--json").stdout)
    assert len(rows) == 7 and all(r["result"] == "pass" for r in rows)
    assert {"criterion", "value", "limit", "result"} <= set(rows[0])


def test_run_json_gives_the_final_state(tmp_path, run):
    out = json.loads(run("run", "--json").stdout)
    assert set(out) == {"u_m_s", "v_m_s", "r_deg_s", "heading_deg", "x0_m", "y0_m"}
    assert out["r_deg_s"] == pytest.approx(-0.25, rel=0.05)


def test_ship_option_loads_a_variant_and_reports_a_bad_file(tmp_path, run):
    from maneuverlib.ship import default_ship_path
    variant = tmp_path / "heavy.toml"
    variant.write_text(default_ship_path().read_text().replace("m_prime = { value = 0.0162",
                                                               "m_prime = { value = 0.0180"))
    heavy = json.loads(run("run", "--ship", str(variant), "--json").stdout)
    assert heavy["r_deg_s"] != json.loads(run("run", "--json").stdout)["r_deg_s"]
    broken = tmp_path / "broken.toml"
    broken.write_text("[ship]\nname = 'x'\n")
    out = run("run", "--ship", str(broken))
    assert out.returncode == 2 and "broken.toml" in out.stderr and len(out.stderr.strip().splitlines()) == 1
