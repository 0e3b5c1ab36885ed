"""Property-based fuzzing of every public entry point: random values of every type and range.

Each call must end in one of two ways: a clean result whose numbers are all finite, or a
ValueError (the library raises validate.InputError) with a one-line message naming a parameter
(or the file). Reproducible (derandomize) and bounded: the whole file runs in well under a minute.
"""
import dataclasses
import inspect
import json
import math
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from maneuverlib import balls, cli, criteria, linear, maneuvers, sideslip, validate
from maneuverlib.ship import DERIVATIVE_GROUPS, DERIVATIVE_NAMES, default_ship, default_ship_path, load_ship, modified

pytestmark = pytest.mark.filterwarnings("error")


def _settings(examples):
    return settings(max_examples=examples, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                           HealthCheck.function_scoped_fixture])  # capsys is read each time


CHEAP, MEDIUM, TRIAL, HEAVY = _settings(200), _settings(100), _settings(60), _settings(8)
SLOW = _settings(20)  # crash stops with a strong astern command take short steps; feather-like balls too

# Values of every type: none, bools, numbers as text, nan/inf, huge and tiny, containers, objects.
JUNK = st.one_of(
    st.none(), st.booleans(), st.text(max_size=4), st.sampled_from(["15", "nan", "", "0", "-1"]),
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**9, 10**9),
    st.sampled_from([1e300, -1e300, 1e-300, -0.0, float("nan"), float("inf"), np.float64(3.0), np.int32(2)]),
    st.just([1.0]), st.just((1.0, 2.0)), st.just({}), st.just(object()), st.complex_numbers(max_magnitude=10),
)


def maybe(valid):
    """Return a strategy: a valid value or junk, about half and half."""
    return st.one_of(valid, JUNK)


def nums(low, high):
    """Return a strategy of finite floats in [low, high], ends included."""
    return st.one_of(st.floats(low, high), st.sampled_from([low, high]))


SHIPS = st.one_of(st.none(), st.just(default_ship()), JUNK)


def assert_finite(value, path="result"):
    """Fail unless every number inside value (dataclass, dict, sequence, array, frame) is finite."""
    if value is None or isinstance(value, (str, bool)):
        return
    if isinstance(value, maneuvers.TrialResult):
        metrics = dict(value.metrics)
        if value.settings.get("reversals", 3) < 3:
            metrics.pop("period_s")  # the first-to-third reversal period needs three reversals
        assert_finite(metrics, f"{path}.metrics")
        assert_finite(value.series, f"{path}.series")
        return
    if dataclasses.is_dataclass(value):
        for f in dataclasses.fields(value):
            if not (f.name == "ship" or f.name == "derivatives"):
                assert_finite(getattr(value, f.name), f"{path}.{f.name}")
        return
    if isinstance(value, dict):
        for key, item in value.items():
            assert_finite(item, f"{path}[{key!r}]")
        return
    if isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            assert_finite(item, f"{path}[{i}]")
        return
    if isinstance(value, pd.DataFrame):
        assert np.isfinite(value.select_dtypes("number").to_numpy()).all(), path
        if value.index.dtype.kind in "iuf":
            assert np.isfinite(value.index.to_numpy(dtype=float)).all(), path
        return
    array = np.asarray(value)
    assert array.dtype.kind in "iufc", f"{path}: {value!r}"
    assert np.isfinite(array).all(), f"{path} = {value!r}"


def outcome(call, names):
    """Run call; return its result after checking it is clean, or None after checking the error."""
    try:
        result = call()
    except ValueError as error:
        message = str(error)
        assert message and "\n" not in message, message
        assert any(name in message for name in names), f"{message!r} names none of {names}"
        event("refused")
        return None
    assert_finite(result)
    event("clean result")
    return result


def names_of(func, *extra):
    """Return the parameter names of func, plus extra words a message may name instead."""
    return list(inspect.signature(func).parameters) + list(extra)


# --- validate -----------------------------------------------------------------------------------

@CHEAP
@given(value=JUNK | st.floats(-100, 100), low=st.floats(-10, 0), high=st.floats(0, 10))
def test_validators_return_a_float_in_range_or_refuse_naming_it(value, low, high):
    for check in (lambda: validate.in_range("x_m", value, low, high, "m"), lambda: validate.finite("x_m", value),
                  lambda: validate.positive("x_m", value), lambda: validate.integer("x_m", value, 1, 20),
                  lambda: validate.vector("x_m", value, 2)):
        result = outcome(check, ["x_m"])
        if result is not None and check is not None:
            assert_finite(result)


# --- ship files and ship variants ---------------------------------------------------------------

ENTRY_LINES = [line for line in default_ship_path().read_text().splitlines() if "{ value =" in line]
UNITS = st.sampled_from(["m", "ft", "kg", "t", "kn", "m/s", "deg", "rad", "1", "metres", "", "1 (m')"])
VALUES = st.one_of(st.floats(allow_nan=False, allow_infinity=False), st.integers(-10**6, 10**6),
                   st.sampled_from(['"big"', "true", "[1, 2]", "1e200", "nan", "inf", "0"]))


@CHEAP
@given(line=st.sampled_from(ENTRY_LINES), value=VALUES, unit=UNITS, extra=st.sampled_from(["", ", colour = 1"]))
def test_ship_file_with_a_random_entry_loads_or_names_the_file(line, value, unit, extra):
    key = line.split("=")[0].strip()
    text = default_ship_path().read_text().replace(
        line, f'{key} = {{ value = {value}, unit = "{unit}", source = "guide"{extra} }}', 1)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "fuzz.toml"
        path.write_text(text)
        ship = outcome(lambda: load_ship(path), [str(path)])
    if ship is not None:
        assert 1 <= ship.L_m <= 600 and ship.m_prime > ship.derivatives.Xup


@MEDIUM
@given(data=st.binary(max_size=64) | st.text(max_size=64).map(str.encode))
def test_ship_file_of_random_bytes_is_one_line_naming_the_file(data):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "random.toml"
        path.write_bytes(data)
        outcome(lambda: load_ship(path), [str(path)])


@CHEAP
@given(path=maybe(st.text(max_size=12)))
def test_ship_path_of_any_type_is_refused_in_one_line(path):
    outcome(lambda: load_ship(path), ["ship file", str(path)])


SCALE_KEYS = st.sampled_from(DERIVATIVE_NAMES + ("a", "b", "c", "L_m", "m_prime", "Iz_prime", "rho_kg_m3",
                                                 "B_m", "approach_speed_kn", "Yqq", "") + tuple(DERIVATIVE_GROUPS))


@CHEAP
@given(scale=maybe(st.dictionaries(SCALE_KEYS, maybe(nums(-3, 3)), max_size=3)),
       values=maybe(st.dictionaries(SCALE_KEYS, maybe(nums(-0.05, 0.05)), max_size=2)),
       name=st.one_of(st.none(), st.text(max_size=5)))
def test_modified_returns_a_physical_ship_or_names_the_input(scale, values, name):
    keys = list(scale) if isinstance(scale, dict) else []
    keys += list(values) if isinstance(values, dict) else []
    ship = outcome(lambda: modified(default_ship(), scale=scale, values=values, name=name),
                   ["scale", "values", "name", "Yrp", "B_m", "beam"] + [k for k in keys if k] + list(DERIVATIVE_NAMES))
    if ship is not None:
        d = ship.derivatives
        assert ship.m_prime - d.Xup > 0 and ship.m_prime - d.Yvp > 0 and ship.Iz_prime - d.Nrp > 0


# --- physics functions --------------------------------------------------------------------------

@CHEAP
@given(beta=maybe(nums(-60, 60)), ship=SHIPS, speed=maybe(nums(0.5, 30)))
def test_sideslip(beta, ship, speed):
    outcome(lambda: sideslip.drift_penalty(beta, ship, speed), names_of(sideslip.drift_penalty))
    outcome(lambda: sideslip.speed_at_drift(beta, ship, speed), names_of(sideslip.speed_at_drift))
    outcome(lambda: sideslip.penalty_table([0.0, beta], ship, speed), names_of(sideslip.penalty_table))
    outcome(lambda: sideslip.reference_resistance(ship, speed), names_of(sideslip.reference_resistance))
    outcome(lambda: sideslip.path_drag(beta, speed, speed, beta), names_of(sideslip.path_drag))


@CHEAP
@given(betas=maybe(st.lists(maybe(nums(-60, 60)), max_size=4)))
def test_penalty_table_of_any_sequence(betas):
    outcome(lambda: sideslip.penalty_table(betas), names_of(sideslip.penalty_table))


@CHEAP
@given(ship=SHIPS, speed=st.one_of(st.none(), maybe(nums(0.5, 30))), scale=nums(0.3, 3))
def test_linear_model(ship, speed, scale):
    outcome(lambda: linear.eigenvalues(ship, speed), names_of(linear.eigenvalues))
    outcome(lambda: linear.stability_index(ship), names_of(linear.stability_index))
    outcome(lambda: linear.nomoto(ship), names_of(linear.nomoto))
    variant = modified(default_ship(), scale={"Nr": scale})
    outcome(lambda: linear.nomoto(variant), ["ship"])
    outcome(lambda: linear.stability_index_prime(ship, speed), names_of(linear.stability_index_prime))
    nomoto = linear.nomoto(default_ship())
    outcome(lambda: nomoto.in_seconds(speed, scale), ["speed_m_s", "L_m"])


@MEDIUM
@given(rudder=maybe(nums(-35, 35)), duration=maybe(nums(1, 3000)), speed=st.one_of(st.none(), maybe(nums(0.5, 30))),
       sample=maybe(nums(0.5, 600)))
def test_linear_response(rudder, duration, speed, sample):
    outcome(lambda: linear.linear_response(default_ship(), rudder, duration, speed, sample),
            names_of(linear.linear_response))


@MEDIUM
@given(mass=st.one_of(st.none(), maybe(nums(1e-4, 100))), diameter=st.one_of(st.none(), maybe(nums(1e-3, 1))),
       cd=st.one_of(st.none(), maybe(nums(0.01, 5))), height=st.one_of(st.none(), maybe(nums(0, 1000))),
       morrison=st.sampled_from([None, balls.sphere_drag_coefficient_morrison, "x", lambda re: -1.0]))
def test_drop(mass, diameter, cd, height, morrison):
    outcome(lambda: balls.drop(mass_kg=mass, diameter_m=diameter, drag_coefficient=cd, height_m=height,
                               cd_of_reynolds=morrison), names_of(balls.drop, "reynolds"))


@MEDIUM
@given(drag=maybe(st.booleans()), mass=st.one_of(st.none(), maybe(nums(1e-4, 100))),
       diameter=st.one_of(st.none(), maybe(nums(1e-3, 1))), height=st.one_of(st.none(), maybe(nums(0, 1000))),
       speed=st.one_of(st.none(), maybe(nums(0.1, 500))), elevation=st.one_of(st.none(), maybe(nums(0, 90))),
       air=st.sampled_from([None, "air", balls.Air(1.2, 1.5e-5, 9.81), balls.Air(-1.0, 1.5e-5, 9.81)]))
def test_throw(drag, mass, diameter, height, speed, elevation, air):
    outcome(lambda: balls.throw(drag=drag, mass_kg=mass, diameter_m=diameter, height_m=height, speed_kmh=speed,
                                elevation_deg=elevation, air=air), names_of(balls.throw))


@CHEAP
@given(length=maybe(nums(1, 600)), speed=maybe(nums(0.1, 20)), l_over_v=maybe(nums(0.1, 100)))
def test_criteria_helpers(length, speed, l_over_v):
    outcome(lambda: criteria.first_overshoot_limit_deg(l_over_v), ["l_over_v_s"])
    outcome(lambda: criteria.second_overshoot_limit_deg(l_over_v), ["l_over_v_s"])
    outcome(lambda: criteria.judge(length, speed), names_of(criteria.judge))


# --- trials -------------------------------------------------------------------------------------

SPEEDS = maybe(nums(0.5, 30))
RUDDERS = maybe(nums(-35, 35))
RATES = st.one_of(st.none(), maybe(nums(0.5, 10)))
TOLERANCES = st.one_of(st.just((maneuvers.RTOL, maneuvers.ATOL)),
                       st.tuples(maybe(nums(1e-10, 1e-2)), maybe(nums(1e-14, 1e-2))))


@TRIAL
@given(ship=SHIPS, speed=SPEEDS, rudder=RUDDERS, duration=maybe(nums(1, 2000)), rate=RATES,
       start=st.one_of(st.none(), JUNK, st.tuples(nums(0.5, 12), nums(-2, 2), nums(-0.01, 0.01))),
       sample=maybe(nums(0.5, 600)), tol=TOLERANCES)
def test_straight_run(ship, speed, rudder, duration, rate, start, sample, tol):
    outcome(lambda: maneuvers.straight_run(ship, speed, rudder, duration, rate, start, sample, *tol),
            names_of(maneuvers.straight_run))


@TRIAL
@given(ship=SHIPS, speed=SPEEDS, rudder=RUDDERS, execute=maybe(nums(0, 300)),
       duration=st.one_of(st.none(), maybe(nums(1, 3000))), rate=RATES, sample=maybe(nums(1, 600)), tol=TOLERANCES)
def test_circle_test(ship, speed, rudder, execute, duration, rate, sample, tol):
    outcome(lambda: maneuvers.circle_test(ship, speed, rudder, execute, rate, duration, sample, *tol),
            names_of(maneuvers.circle_test))


@TRIAL
@given(ship=SHIPS, speed=SPEEDS, rudder=RUDDERS, heading=maybe(nums(1, 90)), rate=RATES,
       reversals=maybe(st.integers(1, 6)), sample=maybe(nums(1, 600)), tol=TOLERANCES)
def test_zigzag_test(ship, speed, rudder, heading, rate, reversals, sample, tol):
    outcome(lambda: maneuvers.zigzag_test(ship, speed, rudder, heading, rate, reversals, sample, *tol),
            names_of(maneuvers.zigzag_test))


@TRIAL
@given(ship=SHIPS, speed=SPEEDS, rudder=RUDDERS, heading=maybe(nums(1, 90)), rate=RATES, tol=TOLERANCES)
def test_initial_turning_test(ship, speed, rudder, heading, rate, tol):
    outcome(lambda: maneuvers.initial_turning_test(ship, speed, rudder, heading, rate, *tol),
            names_of(maneuvers.initial_turning_test))


@TRIAL
@given(ship=SHIPS, speed=SPEEDS, astern=maybe(nums(-30, -0.5)), tol=TOLERANCES)
def test_crash_stop_and_neutral_rudder(ship, speed, astern, tol):
    outcome(lambda: maneuvers.crash_stop_test(ship, speed, astern, *tol), names_of(maneuvers.crash_stop_test))
    outcome(lambda: maneuvers.neutral_rudder(ship, speed), names_of(maneuvers.neutral_rudder))


# Every value inside its allowed range: the trial completes, or says why the ship cannot do it.
TURN_FAILURES = ["rudder_deg", "duration_s"]


@TRIAL
@given(speed=nums(0.5, 30), rudder=nums(-35, 35), execute=nums(0, 300), duration=st.one_of(st.none(), nums(60, 3000)),
       rate=st.one_of(st.none(), nums(0.5, 10)), sample=nums(1, 600))
def test_circle_in_range_completes_or_names_the_rudder(speed, rudder, execute, duration, rate, sample):
    if duration is not None:
        execute = min(execute, duration - 60)
    result = outcome(lambda: maneuvers.circle_test(None, speed, rudder, execute, rate, duration, sample),
                     TURN_FAILURES)
    if result is not None and duration is None:
        assert result.metrics["steady_yaw_rate_change_pct"] < 100 * maneuvers.STEADY_TOLERANCE


@TRIAL
@given(speed=nums(0.5, 30), rudder=nums(0.01, 35), heading=nums(1, 90), rate=st.one_of(st.none(), nums(0.5, 10)),
       reversals=st.integers(1, 6))
def test_zigzag_in_range_completes_or_names_the_rudder(speed, rudder, heading, rate, reversals):
    outcome(lambda: maneuvers.zigzag_test(None, speed, rudder, heading, rate, reversals), TURN_FAILURES)


@SLOW
@given(speed=nums(0.5, 30), rudder=nums(-35, 35), heading=nums(1, 90), astern=nums(-30, -0.5),
       duration=nums(1, 3000), start=st.one_of(st.none(), st.tuples(nums(0.5, 1.5), nums(-0.3, 0.3), nums(-0.5, 0.5))))
def test_other_trials_in_range_complete(speed, rudder, heading, astern, duration, start):
    u_c = speed * 1852 / 3600
    if start is not None:  # as fractions of u_c and of u_c / L
        start = (start[0] * u_c, start[1] * u_c, start[2] * u_c / default_ship().L_m)
    outcome(lambda: maneuvers.straight_run(None, speed, rudder, duration, start=start), [])
    if rudder != 0:
        outcome(lambda: maneuvers.initial_turning_test(None, speed, rudder, heading), TURN_FAILURES)
    assert outcome(lambda: maneuvers.crash_stop_test(None, speed, astern), []) is not None


@SLOW
@given(mass=nums(1e-4, 100), diameter=nums(1e-3, 1), cd=nums(0.01, 5), height=nums(0, 1000), speed=nums(0.1, 500),
       elevation=nums(0, 90), drag=st.booleans())
def test_balls_in_range_land_or_name_the_mass(mass, diameter, cd, height, speed, elevation, drag):
    outcome(lambda: balls.throw(drag, mass, diameter, cd, height, speed, elevation), ["mass_kg"])
    if height > 0:
        outcome(lambda: balls.drop(mass, diameter, cd, height), ["mass_kg"])


@HEAVY
@given(ship=st.one_of(st.none(), JUNK), speed=st.one_of(st.none(), SPEEDS), rate=RATES)
def test_imo_criteria(ship, speed, rate):
    outcome(lambda: criteria.imo_criteria(ship, speed, rate), names_of(criteria.imo_criteria))


# --- the command line ---------------------------------------------------------------------------

OPTION_TEXT = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(str), st.integers(-100, 100).map(str),
                        st.text(max_size=4), st.sampled_from(["15", "0", "-0.5", "nan", "inf", "1e300", "", "--json"]))
OPTIONS = {
    "run": {"--speed-kn": nums(0.5, 30), "--rudder-deg": nums(-35, 35), "--duration-s": nums(1, 2000)},
    "circle": {"--speed-kn": nums(0.5, 30), "--rudder-deg": nums(-35, 35), "--execute-s": nums(0, 300),
               "--duration-s": nums(1, 3000), "--rate-deg-s": nums(0.5, 10)},
    "zigzag": {"--speed-kn": nums(0.5, 30), "--rudder-deg": nums(-35, 35), "--heading-deg": nums(1, 90),
               "--rate-deg-s": nums(0.5, 10)},
}


@st.composite
def command_lines(draw):
    """Return an argv for one subcommand with random options, valid or not."""
    command = draw(st.sampled_from([*OPTIONS, "drop", "throw"]))
    argv = [command, "--json"]
    if command == "throw":
        argv += draw(st.sampled_from([[], ["--drag"], ["--no-drag"], ["--drag", "x"]]))
    for option, valid in OPTIONS.get(command, {}).items():
        if draw(st.booleans()):
            argv += [option, draw(st.one_of(valid.map(str), OPTION_TEXT))]
    if command in OPTIONS and draw(st.integers(0, 4)) == 0:
        argv += ["--ship", draw(st.sampled_from(["", "missing.toml", str(default_ship_path()), "."]))]
    if command in ("circle", "zigzag") and draw(st.integers(0, 4)) == 0:
        argv.append("--instant")
    return argv


@TRIAL
@given(argv=command_lines())
def test_cli(argv, capsys):
    try:
        code = cli.main(argv)
    except SystemExit as stop:  # argparse: a bad option
        code = stop.code
    out = capsys.readouterr()
    event(f"exit {code}")
    if code == 0:
        assert_finite(json.loads(out.out))
        return
    assert code == 2, (argv, code)
    lines = out.err.strip().splitlines()
    assert len(lines) == 1, out.err
    options = [w for w in argv if w.startswith("-")]
    words = options + [w.lstrip("-").replace("-", "_") for w in options]
    words += ["ship file", "argument", "rudder_deg", "duration_s", "execute_s"]
    assert any(w in lines[0] for w in words), lines[0]


def test_fuzz_covers_every_trial():
    covered = {"straight_run", "circle_test", "zigzag_test", "initial_turning_test", "crash_stop_test",
               "neutral_rudder"}
    helpers = {"trial_setup", "initial_state", "environment_setting"}  # shared by the trial modules, not trials
    public = {name for name, f in inspect.getmembers(maneuvers, inspect.isfunction)
              if not name.startswith("_") and f.__module__ == maneuvers.__name__} - helpers
    assert public <= covered | {"circle_test"}, public - covered
    assert math.isfinite(maneuvers.TURN_LIMIT_LV)
