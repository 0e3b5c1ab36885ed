"""The hand-picked bad inputs of issue 16: each ends as a one-line error naming the parameter or
file, its value and the allowed range, or as a correct result."""
import json
import math
import os
import re
from pathlib import Path

import pytest
from helpers import ship_variant as _variant

from maneuverlib import circle_test, cli, crash_stop_test, initial_turning_test, straight_run, zigzag_test
from maneuverlib.abs_model import accelerations
from maneuverlib.criteria import imo_criteria
from maneuverlib.ship import default_ship_path, load_ship, modified
from maneuverlib.validate import InputError


def _one_line_error(call, pattern=None):
    with pytest.raises(InputError, match=pattern) as caught:
        call()
    assert "\n" not in str(caught.value)
    return str(caught.value)


# --- ship files ---------------------------------------------------------------------------------

def test_length_in_feet_is_converted_to_metres(tmp_path):
    ship = load_ship(_variant(tmp_path, 'L = { value = 349.87, unit = "m"', 'L = { value = 1147.86, unit = "ft"'))
    assert ship.L_m == pytest.approx(349.87, abs=0.005)
    small = load_ship(_variant(tmp_path, 'L = { value = 349.87, unit = "m"', 'L = { value = 349.87, unit = "ft"'))
    assert small.L_m == pytest.approx(349.87 * 0.3048)


def test_speed_in_metres_per_second_is_converted_to_knots(tmp_path):
    path = _variant(tmp_path, 'approach_speed = { value = 15.0, unit = "kn"',
                    'approach_speed = { value = 7.716666666666667, unit = "m/s"')
    assert load_ship(path).approach_speed_kn == pytest.approx(15.0)


@pytest.mark.parametrize("old, new, pattern", [
    ('L = { value = 349.87, unit = "m"', 'L = { value = 349.87, unit = "metres"',
     r"'L' has unit 'metres', which is not one of 'm', 'ft', .*'deg/s', '1'$"),
    ('L = { value = 349.87, unit = "m"', 'L = { value = 349.87, unit = "kg"',
     r"'L' has unit 'kg' \(mass\); it needs a unit of length: 'm', 'ft'$"),
    ('Yv = { value = -0.011, unit = "1"', 'Yv = { value = -0.011, unit = "deg"',
     r"'Yv' is dimensionless: its unit must be '1', got 'deg'$"),
    ('name = "VLCC', 'colour = "red"\nname = "VLCC', r"\[ship\] has unknown key\(s\) colour; known: name, note$"),
    ('rho = { value = 1025.0, unit = "kg/m^3", source = "course" }',
     'rho = { value = 1025.0, unit = "kg/m^3", source = "course", colour = 1 }',
     r"'rho' has unknown field\(s\) colour; known: value, unit, source, note$"),
    ("L = { value = 349.87", "L = { value = 1e200", r"'L' = 1e\+200 m is outside the plausible range 1 to 600 m$"),
    ("Yv = { value = -0.011", "Yv = { value = -11.0", r"'Yv' = -11 is outside the plausible range -1 to 1"),
    ("Xup = { value = -0.00086", "Xup = { value = 0.0162",
     r"Xup = 0\.0162 makes the surge mass m' - Xup = 0 \(m' = 0\.0162\); it must be > 0"),
    ("Nrp = { value = -0.000964", "Nrp = { value = 0.0011",
     r"Nrp = 0\.0011 makes the yaw inertia Iz' - Nrp = -8\.7e-05 \(Iz' = 0\.001013\); it must be > 0"),
    ("Nvp = { value = -0.00005", "Nvp = { value = -0.5", r"Yrp = -0\.00025 and Nvp = -0\.5 make the sway-yaw mass"),
])
def test_bad_ship_file_is_one_line_naming_the_file(tmp_path, old, new, pattern):
    message = _one_line_error(lambda: load_ship(_variant(tmp_path, old, new)), pattern)
    assert message.startswith(str(tmp_path / "variant.toml"))


@pytest.mark.parametrize("make, pattern", [
    (lambda d: d / "missing.toml", r"^ship file .*missing\.toml: not found$"),
    (lambda d: d, r"^ship file .*: is a folder, not a file$"),
    (lambda d: _write(d / "bin.toml", b"\xff\xfe\x00\x01"),
     r"^ship file .*bin\.toml: is not UTF-8 text \(byte 0 is 0xff\)"),
    (lambda d: _write(d / "bad.toml", b"x = [\n"), r"^ship file .*bad\.toml: is not valid TOML \("),
])
def test_unreadable_ship_file_is_one_line_naming_the_file(tmp_path, make, pattern):
    _one_line_error(lambda: load_ship(make(tmp_path)), pattern)


def _write(path, data):
    path.write_bytes(data)
    return path


def test_empty_ship_path_is_refused_not_replaced_by_the_default(capsys):
    _one_line_error(lambda: load_ship(""), r"^ship file must be the path of a TOML file, got ''$")
    with pytest.raises(SystemExit) as caught:
        cli.main(["circle", "--ship", ""])
    assert caught.value.code == 2
    err = capsys.readouterr().err
    assert err.strip() == ("python -m maneuverlib circle: error: argument --ship: must name a ship file "
                           "(a TOML file like data/vlcc.toml), got ''")


def test_modified_applies_the_file_checks():
    ship = load_ship()
    _one_line_error(lambda: modified(ship, values={"Xup": 0.0162}),
                    r"^Xup = 0\.0162 makes the surge mass m' - Xup = 0 ")
    _one_line_error(lambda: modified(ship, scale={"L_m": 1e198}),
                    r"^L_m = 3\.4987e\+200 m is outside the plausible range")
    _one_line_error(lambda: modified(ship, scale={"Yv": "2"}), r"^scale\['Yv'\] must be a finite number, got '2'$")


# --- trial options -----------------------------------------------------------------------------

@pytest.mark.parametrize("value", ["0", "15"])
def test_rudder_as_text_is_refused(value):
    _one_line_error(lambda: circle_test(rudder_deg=value),
                    rf"^rudder_deg must be a finite number between -35 and 35 deg, got '{value}'$")


@pytest.mark.parametrize("duration_s", [None, 20000.0])
def test_rudder_on_the_wrong_side_of_the_neutral_rudder_is_named(duration_s):
    _one_line_error(lambda: circle_test(rudder_deg=-0.5, duration_s=duration_s),
                    r"^with -0\.5 deg rudder the ship turns to port: the neutral rudder is -0\.87 deg, so a "
                    r"starboard turn needs rudder_deg < -0\.87 deg \(a turning circle\)$")
    _one_line_error(lambda: initial_turning_test(rudder_deg=-0.5), r"the neutral rudder is -0\.87 deg")


def test_zigzag_rudder_too_small_for_the_unstable_ship_says_why():
    _one_line_error(lambda: zigzag_test(rudder_deg=0.5), r"^with -0\.5 deg rudder the ship turns to port: the neutral "
                                                         r"rudder is -0\.87 deg")
    _one_line_error(lambda: zigzag_test(rudder_deg=1.5), r"^with -1\.5 deg rudder the ship turns to port: it is "
                                                         r"course-unstable")


@pytest.mark.parametrize("speed_kn", [0.5, 1.0])
def test_every_trial_completes_at_the_lowest_speeds(speed_kn):
    assert len(zigzag_test(speed_kn=speed_kn).metrics["overshoots_deg"]) == 4
    # With an instantaneous rudder the motion in t' = t V / L is the same at every speed.
    fast = zigzag_test(speed_kn=15, rate_deg_s=None).metrics
    slow = zigzag_test(speed_kn=speed_kn, rate_deg_s=None).metrics
    assert slow["overshoots_deg"] == pytest.approx(fast["overshoots_deg"], rel=1e-4)
    assert slow["period_s"] * speed_kn == pytest.approx(fast["period_s"] * 15, rel=1e-4)
    circle = circle_test(speed_kn=speed_kn).metrics
    assert circle["steady_speed_ratio"] == pytest.approx(circle_test().metrics["steady_speed_ratio"], rel=1e-3)
    assert initial_turning_test(speed_kn=speed_kn).metrics["distance_m"] > 0
    assert crash_stop_test(speed_kn=speed_kn, astern_command_kn=-speed_kn).metrics["time_to_stop_s"] > 0


@pytest.mark.parametrize("sample_s, pattern", [
    (0, r"^sample_s must be between 0\.01 and 600 s, got 0$"),
    (float("nan"), r"^sample_s must be a finite number between 0\.01 and 600 s, got nan$"),
    (-1, r"^sample_s must be between 0\.01 and 600 s, got -1$"),
    (1e-4, r"^sample_s must be between 0\.01 and 600 s, got 0\.0001$"),
])
def test_sample_interval_is_bounded(sample_s, pattern):
    _one_line_error(lambda: circle_test(sample_s=sample_s), pattern)


def test_sample_interval_giving_more_than_a_million_rows_is_refused():
    _one_line_error(lambda: straight_run(duration_s=36000, sample_s=0.02),
                    r"^sample_s must be between 0\.036 and 600 s \(for this run of 36000 s\), got 0\.02$")


@pytest.mark.parametrize("kwargs, pattern", [
    ({"rtol": 1}, r"^rtol must be between 1e-10 and 0\.01, got 1$"),
    ({"rtol": float("nan")}, r"^rtol must be a finite number between 1e-10 and 0\.01, got nan$"),
    ({"atol": 0}, r"^atol must be between 1e-14 and 0\.01, got 0$"),
])
def test_tolerances_are_bounded(kwargs, pattern):
    _one_line_error(lambda: zigzag_test(**kwargs), pattern)


def test_start_of_the_wrong_length_is_named():
    _one_line_error(lambda: straight_run(start=(5,)), r"^start must hold 3 numbers \(u, v, r\), got 1: \(5,\)$")
    _one_line_error(lambda: straight_run(start=(-1, 0, 0)),
                    r"^start u must be between 0\.771667 and 15\.4333 m/s, got -1\.0$")


def test_reversals_must_be_whole():
    _one_line_error(lambda: zigzag_test(reversals=2.7), r"^reversals must be a whole number from 1 to 20, got 2\.7$")
    assert zigzag_test(reversals=3.0).settings["reversals"] == 3


def test_execute_after_the_duration_names_execute_s():
    _one_line_error(lambda: circle_test(execute_s=1500, duration_s=1200),
                    r"^execute_s must be between 0 and 1140 s \(60 s before duration_s = 1200 s\), got 1500$")


# --- steady metrics ----------------------------------------------------------------------------

def test_steady_metrics_are_measured_when_the_turn_is_steady():
    # The issue's case: an 8 kn starboard 15 deg turn; 1200 s is not yet steady.
    steady = circle_test(speed_kn=8, rudder_deg=-15).metrics
    assert steady["steady_drift_deg"] == pytest.approx(12.69, abs=0.005)
    assert steady["steady_yaw_rate_change_pct"] < 0.1 and steady["steady_speed_change_pct"] < 0.1
    longer = circle_test(speed_kn=8, rudder_deg=-15, duration_s=6000).metrics
    assert steady["steady_drift_deg"] == pytest.approx(longer["steady_drift_deg"], rel=1e-4)
    short = circle_test(speed_kn=8, rudder_deg=-15, duration_s=1200).metrics
    assert short["steady_drift_deg"] == pytest.approx(12.83, abs=0.01)
    assert short["steady_yaw_rate_change_pct"] > 0.1  # the residual says it was not steady


# --- command line ------------------------------------------------------------------------------

@pytest.mark.parametrize("argv, expected", [
    (["circle", "--speed-kn", "31"], "argument --speed-kn: must be between 0.5 and 30 kn, got 31.0"),
    (["circle", "--speed-kn", "nan"], "argument --speed-kn: not a finite number: 'nan'"),
    (["zigzag", "--rate-deg-s", "0"], "argument --rate-deg-s: must be between 0.001 and 1000 deg/s, got 0.0"),
    (["run", "--duration-s", "0"], "argument --duration-s: must be between 1 and 36000 s, got 0.0"),
])
def test_cli_option_out_of_range_is_one_line(capsys, argv, expected):
    with pytest.raises(SystemExit) as caught:
        cli.main(argv)
    assert caught.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err == f"python -m maneuverlib {argv[0]}: error: {expected}"


def test_cli_ship_folder_and_wrong_rudder_are_one_line(capsys, tmp_path):
    assert cli.main(["circle", "--ship", str(tmp_path)]) == 2
    assert capsys.readouterr().err.strip() == (f"python -m maneuverlib circle: error: ship file {tmp_path}: "
                                               f"is a folder, not a file")
    assert cli.main(["circle", "--rudder-deg", "-0.5"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "the neutral rudder is -0.87 deg" in err


def test_cli_zigzag_at_half_a_knot_completes(capsys):
    assert cli.main(["zigzag", "--speed-kn", "0.5", "--json"]) == 0
    assert "overshoots_deg" in capsys.readouterr().out
    assert math.isfinite(zigzag_test(speed_kn=0.5).metrics["period_s"])


# --- odd paths (issue 24): one line each, never a hang, never a traceback ------------------------

def _fifo(folder):
    path = folder / "pipe.toml"
    os.mkfifo(path)
    return path


def _loop(folder):
    (folder / "a.toml").symlink_to(folder / "b.toml")
    (folder / "b.toml").symlink_to(folder / "a.toml")
    return folder / "a.toml"


@pytest.mark.parametrize("make, problem", [
    (lambda d: d, "is a folder, not a file"),
    (_loop, "is a symlink loop (too many levels of symbolic links)"),
    (_fifo, "is a FIFO (named pipe), not a regular file"),
    (lambda d: Path("/dev/zero"), "is a character device, not a regular file"),
    (lambda d: _write(d / "big.toml", b"# x\n" * 300_000), "is 1,200,000 bytes, more than the 1,000,000 that a "
                                                           "TOML file may have"),
    (lambda d: _write(d / "bin.toml", b"\x00\x9f\x92\x96"), "is not UTF-8 text (byte 1 is 0x9f); expected a TOML file"),
])
def test_odd_ship_path_is_one_line_naming_the_file(tmp_path, make, problem):
    path = make(tmp_path)
    message = _one_line_error(lambda: load_ship(path))
    assert message == f"ship file {path}: {problem}"


def test_ship_file_with_a_byte_order_mark_loads(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + default_ship_path().read_bytes())
    assert load_ship(path).L_m == load_ship().L_m


def test_cli_ship_fifo_does_not_hang(capsys, tmp_path):
    path = _fifo(tmp_path)
    assert cli.main(["zigzag", "--ship", str(path)]) == 2
    assert capsys.readouterr().err.strip() == (f"python -m maneuverlib zigzag: error: ship file {path}: is a FIFO "
                                               "(named pipe), not a regular file")


# --- library calls validate as the command line does -----------------------------------------------

@pytest.mark.parametrize("kwargs, message", [
    ({"u": 1e200}, "u must be between 0 and 30.8667 m/s, got 1e+200"),
    ({"u": 0.0}, "u must be > 0 (the model is defined for motion ahead only), got 0.0"),
    ({"v": float("nan")}, "v must be a finite number between -30.8667 and 30.8667 m/s, got nan"),
    ({"r": 2.0}, "r must be between -1 and 1 rad/s, got 2.0"),
    ({"delta": float("inf")}, "delta must be a finite number, got inf"),
    ({"u_c": 1e200}, "u_c must be between -30.8667 and 30.8667 m/s, got 1e+200"),
])
def test_accelerations_refuse_states_outside_the_model(kwargs, message):
    state = {"u": 7.0, "v": 0.1, "r": 0.001, "delta": 0.1, "u_c": 7.7, **kwargs}
    assert _one_line_error(lambda: accelerations(load_ship(), **state)) == message


def test_a_ship_whose_rudder_has_no_effect_gets_a_sensible_message():
    deaf = modified(load_ship(), scale={"rudder": 0.0})
    message = _one_line_error(lambda: imo_criteria(deaf))
    assert message.startswith("with -35 deg rudder the ship turned ")
    assert ("deg to port, not to starboard, in 13602 s (300 L/V): no rudder angle holds this ship on a straight "
            "course (no neutral rudder; are its rudder derivatives Yd, Nd zero?), so no rudder turns it to "
            "starboard (a turning circle)") in message
    assert "only -" not in message


# --- the zig-zag's side on the command line ---------------------------------------------------------

def test_cli_zigzag_first_rudder_to_starboard_mirrors_the_symmetric_ship(capsys, tmp_path):
    text = default_ship_path().read_text()
    for key in ("Ys", "Ysn", "Ns", "Nsn"):  # the single-screw terms off: port and starboard mirror
        text = re.sub(rf"^{key} = {{ value = [^,]+", f"{key} = {{ value = 0.0", text, flags=re.M)
    ship = tmp_path / "symmetric.toml"
    ship.write_text(text)
    out = {}
    for side in ("port", "starboard"):
        assert cli.main(["zigzag", "--ship", str(ship), "--first-rudder", side, "--json"]) == 0
        out[side] = json.loads(capsys.readouterr().out)
    assert out["starboard"]["first_rudder"] == "starboard"
    assert out["starboard"]["overshoots_deg"] == pytest.approx(out["port"]["overshoots_deg"], abs=1e-6)


def test_cli_zigzag_negative_rudder_points_to_the_option_it_offers(capsys):
    with pytest.raises(SystemExit) as caught:
        cli.main(["zigzag", "--rudder-deg", "-10"])
    assert caught.value.code == 2
    assert capsys.readouterr().err.strip() == (
        "python -m maneuverlib zigzag: error: argument --rudder-deg: must be more than 0 and at most 35 deg "
        "(the side is --first-rudder), got -10.0")


def test_cli_zigzag_help_tells_the_true_range(capsys):
    with pytest.raises(SystemExit):
        cli.main(["zigzag", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert "-35 to 35" not in help_text
    assert "size of the rudder angle in deg, more than 0 up to 35 (the side is --first-rudder" in help_text
    assert "--first-rudder {port,starboard}" in help_text
