"""Property-based tests that check physics, not only "finite or refused".

Three kinds of test, each reproducible (derandomize) and small:

- validity: the strategies draw only input the library accepts; the trial must complete with
  physically right numbers, or refuse with a reason. Refusals are counted (``@kept``): a test whose
  strategy is refused more than 20 % of the time fails, so no test can pass by refusing everything.
  ``python -m pytest tests/test_fuzz.py -s`` prints the table of kept examples per test.
- one bad input: every parameter valid but one, drawn from junk; the call must refuse naming
  exactly that parameter (not "some word"), or, if the junk is a usable number, complete.
- metamorphic: port/starboard mirror symmetry without the single-screw terms; with an
  instantaneous rudder the same metrics in ship lengths at every speed; Froude scaling of records;
  record metrics that do not depend on the smoothing window or the sampling rate; the steady-turn
  curve against the simulated steady turn.

Failing examples found while writing the suite are kept as ``@example`` regressions (see each).
"""
import contextlib
import io
import json
import math
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from helpers import froude_copy, resampled_record
from hypothesis import HealthCheck, Phase, example, given, settings
from hypothesis import strategies as st

from maneuverlib import (
    balls,
    circle_test,
    cli,
    initial_turning_test,
    linear,
    modified,
    pullout_test,
    records,
    sideslip,
    spiral_test,
    steady_turn_curve,
    straight_run,
    validate,
    variants,
    zigzag_test,
)
from maneuverlib.datafiles import data_dir
from maneuverlib.ship import DERIVATIVE_GROUPS, DERIVATIVE_NAMES, default_ship, load_ship
from maneuverlib.units import knots_to_m_s

pytestmark = pytest.mark.filterwarnings("error")

SHIP = default_ship()
SYMMETRIC = modified(SHIP, scale={"single_screw": 0.0})
TRIALS = data_dir() / "trials"
KEEP_AT_LEAST = 0.8


def _settings(examples):
    # no shrinking: a failure is reported as drawn (shrinking a trial's example costs minutes)
    return settings(max_examples=examples, deadline=None, derandomize=True, database=None,
                    phases=[Phase.explicit, Phase.generate],
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


MANY, SOME, FEW, RARE = _settings(100), _settings(30), _settings(10), _settings(4)

# --- bookkeeping: kept and refused examples per test ------------------------------------------------

STATS = {}  # test name -> [kept, refused]
_current = []


def kept(test):
    """Decorate a hypothesis test: count its kept and refused examples, and fail below KEEP_AT_LEAST."""
    def run():
        STATS[test.__name__] = [0, 0]
        _current.append(test.__name__)
        try:
            test()
        finally:
            _current.pop()
        good, bad = STATS[test.__name__]
        assert good + bad > 0 and good >= KEEP_AT_LEAST * (good + bad), \
            f"{test.__name__}: kept {good} of {good + bad} examples"
    run.__name__ = test.__name__
    run.__doc__ = test.__doc__
    return run


def tally(good):
    """Count one example of the running test as kept (True) or refused (False)."""
    STATS[_current[-1]][0 if good else 1] += 1


def completes(call, allowed):
    """Return call()'s result (counted kept), or None after a refusal (counted) whose one-line
    message starts with one of the allowed reasons (a parameter name or a known physical limit)."""
    try:
        result = call()
    except ValueError as error:
        message = str(error)
        assert "\n" not in message and any(message.startswith(a) or f" {a}" in message for a in allowed), message
        tally(False)
        return None
    tally(True)
    return result


def finite(values):
    """Return True if every number in a dict / list / float is finite (lists may be empty)."""
    if isinstance(values, dict):
        return all(finite(v) for v in values.values())
    if isinstance(values, (list, tuple)):
        return all(finite(v) for v in values)
    return isinstance(values, (int, float, np.floating)) and math.isfinite(values)


# Junk of every type: none, bools, text, nan/inf, huge and tiny, containers, objects.
JUNK = st.one_of(
    st.none(), st.booleans(), st.text(max_size=4), st.sampled_from(["15", "nan", "", "0", "-1"]),
    st.sampled_from([1e300, -1e300, float("nan"), float("inf"), -float("inf"), 1e-300]),
    st.just([1.0]), st.just((1.0, 2.0)), st.just({}), st.just(object()), st.complex_numbers(max_magnitude=10),
)


def refused_naming(call, *names):
    """Call with one junk argument: it must complete, or refuse in one line starting with a name."""
    try:
        call()
    except ValueError as error:
        message = str(error)
        assert "\n" not in message, message
        assert message.startswith(names), f"{message!r} does not start with any of {names}"


# --- validate ---------------------------------------------------------------------------------------

@kept
@MANY
@given(value=st.floats(-100, 100), low=st.floats(-10, 0), high=st.floats(0.001, 10))
def test_in_range_returns_the_value_inside_and_names_it_outside(value, low, high):
    inside = low <= value <= high
    result = completes(lambda: validate.in_range("x_m", value, low, high, "m"), ["x_m must be between"])
    assert (result == value) if inside else result is None
    if not inside:
        STATS[_current[-1]] = [STATS[_current[-1]][0] + 1, STATS[_current[-1]][1] - 1]  # a refusal asked for


@MANY
@given(value=JUNK)
def test_validators_refuse_junk_naming_the_parameter(value):
    for check in (lambda: validate.in_range("x_m", value, -1, 1, "m"), lambda: validate.finite("x_m", value),
                  lambda: validate.positive("x_m", value), lambda: validate.integer("x_m", value, 1, 20),
                  lambda: validate.vector("x_m", value, 2)):
        refused_naming(check, "x_m")


# --- ship files and variants ---------------------------------------------------------------------------

@SOME
@given(data=st.binary(max_size=64) | st.text(max_size=64).map(str.encode))
def test_ship_file_of_random_bytes_is_one_line_naming_the_file(data):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "random.toml"
        path.write_bytes(data)
        refused_naming(lambda: load_ship(path), f"ship file {path}: ", f"{path}: ")


GROUPS = st.sampled_from(sorted(DERIVATIVE_GROUPS))


@kept
@FEW
@given(group=GROUPS, factor=st.floats(0.7, 1.3), derivative=st.sampled_from(DERIVATIVE_NAMES),
       factor2=st.floats(0.8, 1.2))
def test_variants_stay_physical_and_the_trials_complete(group, factor, derivative, factor2):
    ship = modified(SHIP, scale={group: factor, derivative: factor2})
    d = ship.derivatives
    assert ship.m_prime - d.Xup > 0 and ship.m_prime - d.Yvp > 0 and ship.Iz_prime - d.Nrp > 0
    metrics = completes(lambda: variants.trial_metrics(ship), ["with ", "the heading changed"])
    if metrics is not None:
        assert finite(metrics)
        assert 1.0 < metrics["advance_L"] < 10 and 1.0 < metrics["tactical_diameter_L"] < 15
        assert 0 < metrics["steady_speed_ratio"] < 1 and metrics["overshoot_1_deg"] > 0


@kept
@MANY
@given(beta=st.floats(-60, 60), speed=st.floats(0.5, 30))
def test_sideslip_penalty_is_even_in_the_drift_angle(beta, speed):
    # docs/model.md §10: drifting to port and to starboard agree when the single-screw terms are off
    port = completes(lambda: sideslip.drift_penalty(beta, SYMMETRIC, speed), ["beta_deg"])
    starboard = sideslip.drift_penalty(-beta, SYMMETRIC, speed)
    if port is not None:
        for f in ("delta_x_n", "path_drag_n", "resistance_n"):
            assert getattr(port, f) == pytest.approx(getattr(starboard, f), rel=1e-9, abs=1e-9), f


@kept
@MANY
@given(speed=st.floats(0.5, 30), scale=st.floats(0.3, 3))
def test_linear_model_in_ship_time_is_the_same_at_every_speed(speed, scale):
    ship = modified(SHIP, scale={"Nr": scale})
    prime = completes(lambda: linear.eigenvalues(ship, speed), ["speed"])
    if prime is not None:
        fast = linear.eigenvalues(ship, 15.0)
        # real-time eigenvalues scale with V / L; nondimensional ones do not move
        np.testing.assert_allclose(prime.prime, fast.prime, rtol=1e-12)
        np.testing.assert_allclose(prime.per_second * 15.0 / speed, fast.per_second, rtol=1e-9)


@kept
@SOME
@given(mass=st.floats(1e-3, 10), diameter=st.floats(0.01, 0.5), cd=st.floats(0.1, 2), height=st.floats(1, 200))
@example(mass=1.0, diameter=0.5, cd=1.0, height=165.0)  # found: at terminal speed, the integrator's last 3e-12
def test_drop_falls_slower_than_without_drag_and_below_terminal_speed(mass, diameter, cd, height):
    result = completes(lambda: balls.drop(mass_kg=mass, diameter_m=diameter, drag_coefficient=cd, height_m=height),
                       ["mass_kg"])
    if result is not None:
        assert result.fall_time_s > math.sqrt(2 * height / 9.81)
        assert result.impact_speed_m_s <= result.terminal_speed_m_s * (1 + 1e-9)


# --- trials in range: they complete with the right physics ------------------------------------------

SPEEDS = st.floats(0.5, 30)
TURN_RUDDERS = st.tuples(st.floats(3, 35), st.sampled_from([1, -1])).map(lambda x: x[0] * x[1])
RATES = st.one_of(st.none(), st.floats(0.5, 10))


@kept
@FEW
@given(speed=SPEEDS, rudder=TURN_RUDDERS, execute=st.floats(0, 300), rate=RATES)
def test_circle_turns_to_the_rudder_side_on_a_consistent_circle(speed, rudder, execute, rate):
    result = completes(lambda: circle_test(None, speed, rudder, execute, rate), ["rudder_deg"])
    if result is None:
        return
    m = result.metrics
    assert result.turn_side == ("port" if rudder > 0 else "starboard")
    assert m["tactical_diameter_m"] > m["transfer_m"] > 0 and m["advance_m"] > 0
    assert 0 < m["steady_speed_ratio"] < 1
    # the steady turning diameter is 2 U / |r| of the steady speed and yaw rate
    speed_m_s = m["steady_speed_ratio"] * knots_to_m_s(speed)
    diameter = 2 * speed_m_s / abs(math.radians(m["steady_yaw_rate_deg_s"]))
    assert m["steady_turning_diameter_m"] == pytest.approx(diameter, rel=1e-9)


@kept
@FEW
@given(speed=SPEEDS, rudder=st.floats(5, 35), heading=st.floats(5, 30), rate=RATES, reversals=st.integers(2, 4),
       side=st.sampled_from(["port", "starboard"]))
def test_zigzag_overshoots_every_reversal(speed, rudder, heading, rate, reversals, side):
    result = completes(lambda: zigzag_test(None, speed, rudder, heading, rate, reversals, first_rudder=side),
                       ["rudder_deg", "with "])
    if result is None:
        return
    m = result.metrics
    assert len(m["overshoots_deg"]) == reversals and min(m["overshoots_deg"]) > 0
    assert m["initial_turning_time_s"] > 0 and np.all(np.diff(m["reversal_times_s"]) > 0)
    assert result.turn_side == side


@kept
@FEW
@given(speed=SPEEDS, rudder=TURN_RUDDERS, heading=st.floats(5, 45), rate=RATES)
def test_initial_turning_distance_is_the_track_to_the_heading_change(speed, rudder, heading, rate):
    result = completes(lambda: initial_turning_test(None, speed, rudder, heading, rate), ["rudder_deg", "with "])
    if result is not None:
        m = result.metrics
        # the track is no longer than the full speed for that time, and not much shorter early in the turn
        assert 0.5 * knots_to_m_s(speed) * m["time_s"] < m["distance_m"] <= knots_to_m_s(speed) * m["time_s"] * 1.0001


# --- metamorphic: mirror symmetry, speed invariance, the steady-turn curve ------------------------------

@kept
@FEW
@given(speed=SPEEDS, rudder=st.floats(3, 35), rate=RATES)
def test_circle_mirrors_port_and_starboard_without_the_single_screw(speed, rudder, rate):
    port = completes(lambda: circle_test(SYMMETRIC, speed, rudder, 30.0, rate), ["rudder_deg"])
    if port is None:
        return
    starboard = circle_test(SYMMETRIC, speed, -rudder, 30.0, rate)
    assert (port.turn_side, starboard.turn_side) == ("port", "starboard")
    for key in ("advance_m", "transfer_m", "tactical_diameter_m", "steady_speed_ratio", "time_to_90_s"):
        assert port.metrics[key] == pytest.approx(starboard.metrics[key], rel=1e-5), key
    assert port.metrics["steady_yaw_rate_deg_s"] == pytest.approx(-starboard.metrics["steady_yaw_rate_deg_s"], rel=1e-5)


@kept
@FEW
@given(speed=SPEEDS, rudder=st.floats(3, 35), heading=st.floats(3, 30), rate=RATES)
def test_zigzag_mirrors_port_and_starboard_without_the_single_screw(speed, rudder, heading, rate):
    port = completes(lambda: zigzag_test(SYMMETRIC, speed, rudder, heading, rate, 3), ["rudder_deg", "with "])
    if port is None:
        return
    starboard = zigzag_test(SYMMETRIC, speed, rudder, heading, rate, 3, first_rudder="starboard")
    np.testing.assert_allclose(port.metrics["overshoots_deg"], starboard.metrics["overshoots_deg"], atol=1e-5)
    assert port.metrics["period_s"] == pytest.approx(starboard.metrics["period_s"], rel=1e-6)


@kept
@FEW
@given(speed=SPEEDS, rudder=TURN_RUDDERS)
def test_with_an_instant_rudder_the_circle_in_ship_lengths_is_the_same_at_every_speed(speed, rudder):
    # docs/model.md §3: the forces scale with u^2, so in t' = t V / L the motion does not depend on V;
    # only the rudder rate (deg/s, in real time) breaks this, so the rudder here is instantaneous
    here = completes(lambda: circle_test(None, speed, rudder, 60.0 * 15 / speed, None), ["rudder_deg"])
    if here is None:
        return
    there = circle_test(None, 15.0, rudder, 60.0, None)
    for key in ("advance_m", "transfer_m", "tactical_diameter_m", "steady_drift_deg", "steady_speed_ratio"):
        assert here.metrics[key] == pytest.approx(there.metrics[key], rel=1e-4), key
    assert here.metrics["time_to_90_s"] * speed == pytest.approx(there.metrics["time_to_90_s"] * 15, rel=1e-4)


@pytest.mark.slow
@kept
@FEW
@given(speed=st.floats(2.5, 30), rudder=st.floats(-12, 12).filter(lambda x: not -5.5 < x < 3.5))
@example(speed=20.93182401818196, rudder=12.0)  # found at 20 deg: the automatic curve walks only to about 14 deg
def test_a_held_rudder_settles_on_the_steady_turn_curve(speed, rudder):
    # outside the loop there is one steady turn for a rudder angle; the simulation must end on it
    l_over_v = SHIP.L_m / knots_to_m_s(speed)
    run = completes(lambda: straight_run(None, speed, rudder, 120 * l_over_v, sample_s=l_over_v), ["rudder_deg"])
    if run is None:
        return
    (expected,) = steady_turn_curve(SHIP, speed).yaw_rates_at(rudder)
    assert run.metrics["r_deg_s"] == pytest.approx(expected, rel=1e-3)


# --- records: Froude scaling, smoothing and resampling invariance, junk arguments -------------------------

ZIGZAG_FRAME = pd.read_csv(TRIALS / "synthetic_zigzag_10_10.csv", comment="#")
CIRCLE_FRAME = pd.read_csv(TRIALS / "synthetic_circle_35_port_step.csv", comment="#")
ZIGZAG_RECORD = records.clean_record(ZIGZAG_FRAME, "zigzag")
ZIGZAG_METRICS = records.evaluate(ZIGZAG_RECORD, "zigzag").metrics
CIRCLE_METRICS = records.evaluate(records.clean_record(CIRCLE_FRAME, "circle"), "circle").metrics


@kept
@FEW
@given(scale=st.floats(1.0, 400.0), kind=st.sampled_from(["zigzag", "circle"]))
def test_a_froude_scaled_record_gives_the_metrics_scaled(scale, kind):
    frame, full = (ZIGZAG_FRAME, ZIGZAG_METRICS) if kind == "zigzag" else (CIRCLE_FRAME, CIRCLE_METRICS)
    model = completes(lambda: records.evaluate(records.clean_record(froude_copy(frame, scale), "model",
                                                                    max_gap_s=5.0 / math.sqrt(scale)), kind),
                      ["model: "])
    if model is None:
        return
    for key, value in full.items():
        factor = scale if key.endswith("_m") else math.sqrt(scale) if key.endswith("_s") else 1.0
        np.testing.assert_allclose(np.array(model.metrics[key]) * factor, value, rtol=1e-6, atol=1e-9, err_msg=key)


@kept
@FEW
@given(factor=st.floats(0.6, 1.6))
def test_zigzag_metrics_do_not_depend_on_the_smoothing_window(factor):
    smooth = float(int(ZIGZAG_RECORD.smooth_s * factor) | 1)  # an odd number of 1 s samples
    record = completes(lambda: records.clean_record(ZIGZAG_FRAME, "zigzag", smooth_s=smooth), ["smooth_s"])
    if record is None:
        return
    m = records.evaluate(record, "zigzag").metrics
    np.testing.assert_allclose(m["overshoots_deg"], ZIGZAG_METRICS["overshoots_deg"], atol=0.3)  # heading noise
    assert m["execute_s"] == pytest.approx(ZIGZAG_METRICS["execute_s"], abs=0.5)
    assert m["check_heading_deg"] == 10.0


@kept
@FEW
@given(step=st.integers(1, 3), offset=st.integers(0, 2), rate=st.sampled_from([0.5, 1.0]))
def test_zigzag_metrics_do_not_depend_on_the_sampling(step, offset, rate):
    # keep every step-th sample (from offset), or resample the 1 Hz record to 2 Hz by interpolation
    if rate == 0.5:
        t = np.arange(ZIGZAG_FRAME.time_s.iloc[0], ZIGZAG_FRAME.time_s.iloc[-1], 0.5)
        frame = resampled_record(ZIGZAG_FRAME, t)
    else:
        frame = ZIGZAG_FRAME.iloc[offset::step].reset_index(drop=True)
    evaluation = completes(lambda: records.evaluate(records.clean_record(frame, "resampled", max_gap_s=12.0),
                                                    "zigzag"), ["resampled: "])
    if evaluation is None:
        return
    m = evaluation.metrics
    np.testing.assert_allclose(m["overshoots_deg"], ZIGZAG_METRICS["overshoots_deg"], atol=0.4)
    assert m["execute_s"] == pytest.approx(30.0, abs=max(0.5, m["execute_uncertainty_s"]))
    assert m["check_heading_deg"] == 10.0 and evaluation.turn_side == "port"


@kept
@SOME
@given(given=st.floats(25.0, 35.0))
def test_a_given_execute_is_used_within_its_tolerance_and_refused_beyond(given):
    evaluation = completes(lambda: records.evaluate(ZIGZAG_RECORD, "zigzag", execute_s=given),
                           ["zigzag: execute_s = "])
    detected = ZIGZAG_METRICS["execute_s"]
    inside = abs(given - detected) <= 1.08
    assert (evaluation is not None) == inside or abs(abs(given - detected) - 1.08) < 0.01
    if evaluation is not None:
        assert evaluation.turn_side == "port" and evaluation.metrics["check_heading_deg"] == 10.0
        np.testing.assert_allclose(evaluation.metrics["overshoots_deg"], ZIGZAG_METRICS["overshoots_deg"], atol=0.3)
    else:  # refusals were asked for here: count them as kept
        STATS[_current[-1]] = [STATS[_current[-1]][0] + 1, STATS[_current[-1]][1] - 1]


RECORD_ARGS = {"angle_deg": st.floats(1, 35), "execute_s": st.just(None), "length_m": st.floats(0.1, 1000)}


@SOME
@given(name=st.sampled_from(sorted(RECORD_ARGS)), junk=JUNK)
def test_evaluate_refuses_one_junk_argument_naming_it(name, junk):
    refused_naming(lambda: records.evaluate(ZIGZAG_RECORD, "zigzag", **{name: junk}), name, "zigzag: ")


@SOME
@given(junk=JUNK, name=st.sampled_from(["smooth_s", "max_gap_s"]))
@example(junk=1e-300, name="max_gap_s")  # found: the gap's message names max_gap_s after the record's name
def test_clean_record_refuses_one_junk_argument_naming_it(junk, name):
    refused_naming(lambda: records.clean_record(ZIGZAG_FRAME, "zigzag", **{name: junk}), name, "zigzag: ")


# --- the stability trials --------------------------------------------------------------------------------

@pytest.mark.slow
@kept
@RARE
@given(speed=SPEEDS, rudder=st.floats(8, 35))
def test_pullout_residuals_are_the_curves_zero_rudder_turns(speed, rudder):
    result = completes(lambda: pullout_test(None, speed, rudder), ["rudder_deg"])
    if result is None:
        return
    port, _, starboard = steady_turn_curve(SHIP, speed).zero_rudder_deg_s
    assert result.metrics["unsteady_points"] == 0
    assert result.metrics["residual_yaw_rate_port_deg_s"] == pytest.approx(port, rel=0.01)
    assert result.metrics["residual_yaw_rate_starboard_deg_s"] == pytest.approx(starboard, rel=0.01)


@pytest.mark.slow
@kept
@RARE
@given(speed=SPEEDS, rudder=st.floats(6, 12))
def test_spiral_points_outside_the_loop_lie_on_the_curve(speed, rudder):
    result = completes(lambda: spiral_test(None, speed, rudder_steps_deg=[rudder, 0.0, -rudder]), ["rudder"])
    if result is None:
        return
    curve = steady_turn_curve(SHIP, speed)
    for row in result.points.itertuples():
        if abs(row.rudder_deg) > 5:  # outside the loop: one steady turn
            (expected,) = curve.yaw_rates_at(row.rudder_deg)
            assert row.r_deg_s == pytest.approx(expected, rel=1e-3)
    assert result.metrics["unsteady_points"] == 0


@SOME
@given(name=st.sampled_from(["window_s", "tol_deg_s", "max_hold_s", "speed_kn", "rudder_deg"]), junk=JUNK)
def test_pullout_refuses_one_junk_argument_naming_it(name, junk):
    refused_naming(lambda: pullout_test(None, **{name: junk}), name)


@SOME
@given(name=st.sampled_from(["gain_s", "integral_time_s", "controller_step_s", "yaw_rates_deg_s", "window_s"]),
       junk=JUNK)
def test_reverse_spiral_refuses_one_junk_argument_naming_it(name, junk):
    if name == "yaw_rates_deg_s" and junk is None:
        return  # None is the default (the scaled rates): valid, and a long run
    from maneuverlib import reverse_spiral_test
    refused_naming(lambda: reverse_spiral_test(None, **{name: junk}, max_hold_s=1.0), name, "max_hold_s")


# --- every subcommand of the command line ------------------------------------------------------------------

def run_cli(argv):
    """Return (exit code, stdout, stderr) of the command line, argparse's exits included."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main(argv)
        except SystemExit as stop:
            code = stop.code
    return code, out.getvalue(), err.getvalue()


VALID = {
    "drop": {},
    "throw": {"--no-drag": None},
    "run": {"--speed-kn": SPEEDS, "--rudder-deg": st.floats(-35, 35), "--duration-s": st.floats(10, 2000)},
    "circle": {"--speed-kn": SPEEDS, "--rudder-deg": TURN_RUDDERS, "--execute-s": st.floats(0, 300),
               "--rate-deg-s": st.floats(0.5, 10)},
    "zigzag": {"--speed-kn": SPEEDS, "--rudder-deg": st.floats(5, 35), "--heading-deg": st.floats(5, 30),
               "--first-rudder": st.sampled_from(["port", "starboard"])},
    "pullout": {"--speed-kn": SPEEDS, "--rudder-deg": st.floats(8, 35)},
    "spiral": {"--speed-kn": SPEEDS, "--rudder-steps-deg": st.floats(6, 20).map(lambda a: f"{a},0,{-a}")},
    "reverse-spiral": {"--speed-kn": SPEEDS, "--yaw-rates-deg-s": st.just("0")},
    "evaluate": {"--angle-deg": st.just(10.0), "--length-m": st.floats(100, 400)},
}


@st.composite
def valid_command_lines(draw, commands):
    """Return an argv of one subcommand with valid options (a random subset of them)."""
    command = draw(st.sampled_from(commands))
    argv = [command, "--json"]
    if command == "evaluate":
        argv += [str(TRIALS / "synthetic_zigzag_10_10.csv"), "--trial", "zigzag"]
    for option, values in VALID[command].items():
        if draw(st.booleans()):
            argv += [option] if values is None else [option, str(draw(values))]
    return argv


def _check_valid_run(argv):
    code, out, err = run_cli(argv)
    if code == 2 and len(err.strip().splitlines()) == 1 and ("rudder" in err or "with " in err):
        tally(False)  # the ship cannot do this one (the unstable ship's loop): said in one line
        return
    assert code == 0, (argv, err)
    json.loads(out, parse_constant=_not_a_number)  # NaN and Infinity are not JSON: null says "does not apply"
    tally(True)


def _not_a_number(text):
    raise AssertionError(f"the JSON holds {text}")


@kept
@SOME
@given(argv=valid_command_lines(["drop", "throw", "run", "circle", "zigzag", "evaluate"]))
def test_every_quick_subcommand_with_valid_options_prints_json(argv):
    _check_valid_run(argv)


@pytest.mark.slow
@kept
@RARE
@given(argv=valid_command_lines(["pullout", "spiral", "reverse-spiral"]))
def test_every_stability_subcommand_with_valid_options_prints_json(argv):
    _check_valid_run(argv)


def test_the_criteria_subcommand_gives_the_imo_table():
    code, out, _ = run_cli(["criteria", "--json"])
    rows = json.loads(out)
    assert code == 0 and {row["criterion"] for row in rows} >= {"turning: advance", "turning: tactical diameter"}
    assert all(finite(row["value"]) for row in rows)


BAD_TEXT = st.one_of(st.sampled_from(["nan", "inf", "-inf", "", "x", "1e300", "-1e300", "0x10"]), st.text(max_size=3))


@SOME
@given(command=st.sampled_from(sorted(set(VALID) - {"drop", "throw"})), data=st.data())
def test_every_subcommand_refuses_one_bad_option_naming_it(command, data):
    options = [o for o, v in VALID[command].items() if v is not None and o != "--first-rudder"]
    if not options:
        return
    option = data.draw(st.sampled_from(options))
    argv = [command, "--json", f"{option}={data.draw(BAD_TEXT)}"]
    if command == "evaluate":
        argv[1:1] = [str(TRIALS / "synthetic_zigzag_10_10.csv"), "--trial", "zigzag"]
    code, out, err = run_cli(argv)
    if code == 0:
        return  # text that is a usable number ("0x10" is not: float() refuses it)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1, err
    assert f"argument {option}:" in err or option.lstrip("-").replace("-", "_") in err, err


def test_fuzz_statistics_table():
    """Print the kept examples per test (run with -s); every counted test kept enough."""
    lines = [f"{'test':<80} kept / drawn"]
    for name, (good, bad) in sorted(STATS.items()):
        lines.append(f"{name:<80} {good:>4} / {good + bad:<4} ({100 * good / max(good + bad, 1):.0f} %)")
        assert good >= KEEP_AT_LEAST * (good + bad), name
    print("\n" + "\n".join(lines))
