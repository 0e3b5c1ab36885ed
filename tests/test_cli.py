"""The command line: subcommands, JSON keys, and one-line errors with exit code 2."""
import json
import subprocess
import sys

import pytest


def run(*args):
    return subprocess.run([sys.executable, "-m", "maneuverlib", *args], capture_output=True,
                          text=True, timeout=120)


def test_help_lists_every_subcommand():
    out = run("--help")
    assert out.returncode == 0
    for name in ("drop", "throw", "run", "circle", "zigzag", "criteria", "bench", "student"):
        assert name in out.stdout


def test_throw_json_has_range_flight_time_apex():
    with_drag = json.loads(run("throw", "--drag", "--json").stdout)
    without = json.loads(run("throw", "--no-drag", "--json").stdout)
    assert set(with_drag) == {"range_m", "flight_time_s", "apex_m"}
    assert with_drag["range_m"] == pytest.approx(15.65, abs=0.005)
    assert without["range_m"] == pytest.approx(29.74, abs=0.005)


def test_drop_json_has_fall_time_and_terminal_speed():
    out = json.loads(run("drop", "--json").stdout)
    assert set(out) == {"fall_time_s", "terminal_speed_m_s"}
    assert out["terminal_speed_m_s"] == pytest.approx(8.38, abs=0.005)


@pytest.mark.parametrize("args", [("throw", "--bogus"), ("nosuchcommand",), ("circle", "--speed-kn", "fast"),
                                  ("circle", "--rudder-deg=40"), ("zigzag", "--speed-kn=-3")])
def test_bad_arguments_exit_2_with_one_line(args):
    out = run(*args)
    assert out.returncode == 2
    assert out.stdout == ""
    assert len(out.stderr.strip().splitlines()) == 1, out.stderr
