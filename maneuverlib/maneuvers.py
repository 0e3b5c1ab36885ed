"""The standard trials (docs/model.md §9): straight run, turning circle, zig-zag, initial turning.

Each trial returns a :class:`TrialResult`: the time series as a DataFrame (index ``t_s``; SI units
and degrees) and ``metrics``, a dict of named numbers in metres, seconds and degrees.
Rudder sign convention: positive ``rudder_deg`` turns the ship to port (docs/model.md §2).
The crash stop lives in :mod:`maneuverlib.crash_stop`, the neutral rudder in
:mod:`maneuverlib.steady_turn` and the shared setup in :mod:`maneuverlib.trial_base` (all
importable from here too). Every trial takes ``environment``: None (calm, the default) or an
``environment.Environment`` with a uniform current and a steady wind (docs/model.md §15); it is
then kept in ``settings``.
"""
import functools
import math
from collections.abc import Sequence

from . import validate
from .crash_stop import crash_stop_test
from .docstrings import shared_doc
from .environment import Environment, through_water
from .geometry import overshoot_angles, turning_geometry
from .results import TrialResult, mark_at
from .ship import Ship
from .simulate import ATOL, RTOL, Crossing, Phase, Trajectory, run_phase
from .steady_turn import NeutralRudder, neutral_rudder
from .trial_base import (
    environment_setting,
    heading_change,
    initial_state,
    l_over_v_s,
    side_name,
    steadiness,
    trial_setup,
    turn_failure,
    turning_command,
)
from .units import DEFAULT_RUDDER_RATE_DEG_S

# What the module offers: its trials, and (from the modules they are built on) the crash stop, the
# neutral rudder and the setup every trial starts from.
__all__ = ["straight_run", "circle_test", "zigzag_test", "initial_turning_test", "crash_stop_test", "neutral_rudder",
           "NeutralRudder", "trial_setup", "initial_state", "environment_setting"]

# Time limits follow the ship: they are counted in L/V, the time to sail one ship length, so that
# every speed of the course's range (0.5-30 kn) has the same room; the ABS model's motion at a
# steady speed is the same in t' = t V / L (docs/model.md §8).
TURN_LIMIT_LV = 300.0          # circle: execute to the end of the run, at most
ZIGZAG_PHASE_LIMIT_LV = 200.0  # zig-zag: one reversal to the next, at most
INITIAL_TURNING_LIMIT_LV = 100.0
# Steady turn (docs/model.md §9): over the last STEADY_WINDOW_LV, the yaw rate and the speed each
# vary by less than STEADY_TOLERANCE of their final value.
STEADY_WINDOW_LV = 5.0
STEADY_TOLERANCE = 1e-3


@shared_doc
def straight_run(ship: Ship | None = None, speed_kn: float = 15.0, rudder_deg: float = 0.0,
                 duration_s: float = 1000.0, rate_deg_s: float | None = None,
                 start: Sequence[float] | None = None, sample_s: float = 1.0, rtol: float = RTOL, atol: float = ATOL,
                 execute_s: float = 0.0, environment: Environment | None = None) -> TrialResult:
    """Return a TrialResult for a run from straight ahead at speed_kn with a fixed rudder.

    The rudder is amidships until ``execute_s`` (default 0), then goes to ``rudder_deg`` and stays;
    ``rate_deg_s=None`` (the default here) moves it there at once (Exercise 4).

    Parameters
    ----------
    {{ship}}
    {{speed_kn}}
    rudder_deg : float, optional
        Rudder angle in deg, positive to port, within +-35 deg (the gear's limit); default 0.
    duration_s : float, optional
        Length of the run in s, 1 to 36000; default 1000.
    rate_deg_s : float or None, optional
        Rudder rate in deg/s (0.001 to 1000); None, the default, moves the rudder instantaneously.
    start : sequence of 3 floats or None, optional
        Initial (u, v, r) in m/s, m/s and rad/s, within (0.1 to 2) u_c, +-0.5 u_c and +-u_c/L;
        None starts at u = u_c, v = r = 0.
    sample_s : float, optional
        Sampling interval of ``series`` in s, 0.01 to 600 (and at most 10^6 rows); default 1.
    {{tolerances}}
    execute_s : float, optional
        Time of the rudder execute in s, 0 to 3600 and less than ``duration_s``; default 0.
    {{environment}}

    Returns
    -------
    TrialResult
        ``kind`` "straight"; ``metrics``: the final ``u_m_s``, ``v_m_s``, ``r_deg_s``,
        ``heading_deg``, ``x0_m``, ``y0_m``; ``marks``: ``execute``.

    Raises
    ------
    {{trial_raises}}

    Examples
    --------
    >>> from maneuverlib import straight_run
    >>> run = straight_run(rudder_deg=10.0, execute_s=100.0)
    >>> run.marks["execute"].t_s
    100.0
    """
    ship, model, u_c, gear = trial_setup(ship, speed_kn, rate_deg_s, environment)
    command = gear.command_rad(rudder_deg)
    duration = validate.in_range("duration_s", duration_s, *validate.DURATION_RANGE_S, "s")
    execute = validate.in_range("execute_s", execute_s, *validate.EXECUTE_RANGE_S, "s")
    if execute > 0 and not execute < duration:
        raise validate.InputError(f"execute_s must be less than duration_s = {duration:g} s, got {execute_s!r}")
    validate.sample_s("sample_s", sample_s, duration)
    rtol, atol = validate.tolerances(rtol, atol)
    state0 = initial_state(u_c)
    if start is not None:
        # A start far from the command speed leaves the model's range (u > 0): bounded near u_c.
        u, v, r = validate.vector("start", start, 3, ("u", "v", "r"))
        state0[:3] = [validate.in_range("start u", u, 0.1 * u_c, 2.0 * u_c, "m/s"),
                      validate.in_range("start v", v, -0.5 * u_c, 0.5 * u_c, "m/s"),
                      validate.in_range("start r", r, -u_c / ship.L_m, u_c / ship.L_m, "rad/s")]
    trajectory = Trajectory()
    t, state = 0.0, state0
    if execute > 0:
        t, state, _ = run_phase(model, trajectory, t, state, Phase(execute, u_c, 0.0, gear), rtol=rtol, atol=atol)
    marks = {"execute": mark_at(t, state)}
    t, state, _ = run_phase(model, trajectory, t, state, Phase(duration, u_c, command, gear),
                            rtol=rtol, atol=atol)
    final = {
        "u_m_s": float(state[0]), "v_m_s": float(state[1]), "r_deg_s": math.degrees(state[2]),
        "heading_deg": math.degrees(state[5]), "x0_m": float(state[3]), "y0_m": float(state[4]),
    }
    settings = dict(speed_kn=speed_kn, rudder_deg=rudder_deg, duration_s=duration,
                    rate_deg_s=rate_deg_s, execute_s=execute)
    settings.update(environment_setting(environment))
    return TrialResult("straight", settings, functools.partial(trajectory.frame, sample_s), final, marks,
                       L_m=ship.L_m)


@shared_doc
def circle_test(ship: Ship | None = None, speed_kn: float = 15.0, rudder_deg: float = 35.0,
                execute_s: float = 60.0, rate_deg_s: float | None = DEFAULT_RUDDER_RATE_DEG_S,
                duration_s: float | None = None, sample_s: float = 1.0, rtol: float = RTOL,
                atol: float = ATOL, environment: Environment | None = None) -> TrialResult:
    """Return a TrialResult of a turning circle: straight until execute_s, then rudder_deg.

    The turn is steady when, over the last 5 L/V (L/V: time to sail one ship length), the yaw
    rate and the speed each vary by less than 0.1 % of their final value (docs/model.md §9).

    Parameters
    ----------
    {{ship}}
    {{speed_kn}}
    rudder_deg : float, optional
        Rudder angle in deg, positive to port (a port turn), nonzero, within +-35 deg; default 35.
    execute_s : float, optional
        Time of the rudder execute in s, 0 to 3600; default 60.
    {{rate_deg_s}}
    duration_s : float or None, optional
        Length of the run in s (60 to 36000, at least 60 s after the execute); None, the default,
        runs until the heading has turned 360 deg and the turn is steady, at most 300 L/V.
    sample_s : float, optional
        Sampling interval of ``series`` in s, 0.01 to 600 (and at most 10^6 rows); default 1.
    {{tolerances}}
    {{environment}}

    Returns
    -------
    TrialResult
        ``kind`` "circle"; ``metrics`` (from the position and heading at execute): ``advance_m``,
        ``transfer_m`` (at 90 deg of heading change), ``tactical_diameter_m`` (at 180 deg),
        ``time_to_90_s``, ``time_to_180_s``, and the steady turn at the end: ``steady_speed_ratio``,
        ``steady_drift_deg`` (atan2(-v, u)), ``steady_yaw_rate_deg_s`` (signed),
        ``steady_turning_diameter_m`` (2 U/|r|), ``steady_yaw_rate_change_pct``,
        ``steady_speed_change_pct``. Transfer and tactical diameter are positive towards the side
        of the turn, ``turn_side``. ``marks``: ``execute``, ``turned_90``, ``turned_180``.

    Raises
    ------
    {{trial_raises}}

    Examples
    --------
    >>> from maneuverlib import circle_test
    >>> circle = circle_test(rudder_deg=35.0)
    >>> circle.turn_side, round(circle.metrics["tactical_diameter_m"])
    ('port', 1248)
    """
    ship, model, u_c, gear = trial_setup(ship, speed_kn, rate_deg_s, environment)
    command, turn = turning_command(gear, rudder_deg, "a turning circle")
    execute = validate.in_range("execute_s", execute_s, *validate.EXECUTE_RANGE_S, "s")
    l_over_v = l_over_v_s(ship, u_c)
    if duration_s is None:
        duration = None
        t_end = execute + TURN_LIMIT_LV * l_over_v
    else:
        low, high = validate.DURATION_RANGE_S
        duration = validate.in_range("duration_s", duration_s, max(low, 60.0), high, "s")
        if execute > duration - 60.0:
            raise validate.InputError(f"execute_s must be between 0 and {duration - 60.0:g} s "
                                      f"(60 s before duration_s = {duration:g} s), got {execute_s!r}")
        t_end = duration
    validate.sample_s("sample_s", sample_s, 0.0)
    rtol, atol = validate.tolerances(rtol, atol)

    trajectory = Trajectory()
    state = initial_state(u_c)
    t = 0.0
    if execute > 0:
        t, state, _ = run_phase(model, trajectory, 0.0, state, Phase(execute, u_c, 0.0, gear),
                                rtol=rtol, atol=atol)
    # Advance, transfer and tactical diameter are judged relative to the water (docs/model.md §15).
    x_e, y_e = through_water(model, t, state[3], state[4])
    psi_e = state[5]
    watch = [Crossing(f"turned_{angle}", heading_change(psi_e, turn, angle), 0)
             for angle in (90, 180, 360)]
    # Without a duration the turn phase stops at 360 deg and is then extended window by window.
    stop = watch.pop() if duration is None else None
    t, state, _ = run_phase(model, trajectory, t, state,
                            Phase(t_end, u_c, command, gear, watch=tuple(watch), stop=stop),
                            rtol=rtol, atol=atol)
    window = STEADY_WINDOW_LV * l_over_v
    change = steadiness(trajectory, t, window)
    while duration is None and max(change) >= STEADY_TOLERANCE and t < t_end:
        t, state, _ = run_phase(model, trajectory, t, state,
                                Phase(min(t + window, t_end), u_c, command, gear), rtol=rtol, atol=atol)
        change = steadiness(trajectory, t, window)
    marks = {"execute": mark_at(execute, trajectory.state_at(execute))}
    hits = {}
    for angle in (90, 180):
        hit = trajectory.first(f"turned_{angle}")
        if hit is None:
            turned = math.degrees(turn * (state[5] - psi_e))
            if duration is not None and turned > 0:
                raise validate.InputError(
                    f"the heading changed only {turned:.1f} deg of the {angle} deg needed within duration_s = "
                    f"{duration:g} s; increase duration_s (at most {validate.DURATION_RANGE_S[1]:g} s) or "
                    f"leave it None to run until the turn is steady")
            raise validate.InputError(turn_failure(ship, speed_kn, rudder_deg, turn, turned, angle,
                                                    t - execute, l_over_v, "a turning circle"))
        hits[angle] = hit
        marks[f"turned_{angle}"] = mark_at(*hit)
    (t90, s90), (t180, s180) = hits[90], hits[180]
    metrics = turning_geometry(x_e, y_e, psi_e, *through_water(model, t90, s90[3], s90[4]),
                               *through_water(model, t180, s180[3], s180[4]), turn)
    metrics.update(time_to_90_s=t90 - execute, time_to_180_s=t180 - execute)
    u, v, r = state[0], state[1], state[2]
    speed = math.hypot(u, v)
    metrics.update(
        steady_speed_ratio=speed / u_c,
        steady_drift_deg=math.degrees(math.atan2(-v, u)),
        steady_yaw_rate_deg_s=math.degrees(r),
        steady_turning_diameter_m=2 * speed / abs(r),
        steady_yaw_rate_change_pct=100 * change[0],
        steady_speed_change_pct=100 * change[1],
    )
    settings = dict(speed_kn=speed_kn, rudder_deg=rudder_deg, execute_s=execute,
                    rate_deg_s=rate_deg_s, duration_s=t)
    settings.update(environment_setting(environment))
    validate.sample_s("sample_s", sample_s, t)
    return TrialResult("circle", settings, functools.partial(trajectory.frame, sample_s),
                       {k: float(v) for k, v in metrics.items()}, marks, L_m=ship.L_m,
                       turn_side=side_name(turn))


@shared_doc
def zigzag_test(ship: Ship | None = None, speed_kn: float = 15.0, rudder_deg: float = 10.0,
                heading_deg: float = 10.0, rate_deg_s: float | None = DEFAULT_RUDDER_RATE_DEG_S,
                reversals: int = 4, sample_s: float = 1.0, rtol: float = RTOL, atol: float = ATOL,
                first_rudder: str = "port", environment: Environment | None = None) -> TrialResult:
    """Return a TrialResult of a zig-zag rudder_deg/heading_deg; the first rudder to first_rudder.

    The rudder is executed at t = 0. Each reversal happens when the heading has changed by
    heading_deg to the side of the turn; the run ends at the heading's extreme after the last
    reversal.

    Parameters
    ----------
    {{ship}}
    {{speed_kn}}
    rudder_deg : float, optional
        Size of the rudder angle in deg, > 0 and at most 35; default 10.
    heading_deg : float, optional
        Check heading change in deg, 1 to 90; default 10.
    {{rate_deg_s}}
    reversals : int, optional
        Number of rudder reversals, 1 to 20; default 4.
    sample_s : float, optional
        Sampling interval of ``series`` in s, 0.01 to 600 (and at most 10^6 rows); default 1.
    {{tolerances}}
    first_rudder : {"port", "starboard"}, optional
        Side of the first rudder, and so of the first turn; default "port".
    {{environment}}

    Returns
    -------
    TrialResult
        ``kind`` "zigzag"; ``metrics``: ``overshoots_deg`` (one per reversal),
        ``initial_turning_time_s`` (execute to first reversal), ``time_to_check_yaw_s`` (reversal to
        the heading's extreme), ``period_s`` (first to third reversal, NaN with fewer than 3),
        ``reversal_times_s``; ``marks``: ``execute``, ``reversal_N``, ``extreme_N``.

    Raises
    ------
    {{trial_raises}}

    Examples
    --------
    >>> from maneuverlib import zigzag_test
    >>> [round(x, 1) for x in zigzag_test(rudder_deg=10, heading_deg=10).metrics["overshoots_deg"]]
    [16.7, 28.9, 39.3, 28.9]
    """
    ship, model, u_c, gear = trial_setup(ship, speed_kn, rate_deg_s, environment)
    command = gear.command_rad(rudder_deg)
    if command <= 0:
        raise validate.InputError(f"rudder_deg must be > 0 for a zig-zag (first_rudder gives the side), "
                                  f"at most {gear.max_rudder_deg:g} deg, got {rudder_deg!r}")
    if first_rudder not in ("port", "starboard"):
        raise validate.InputError(f"first_rudder must be 'port' or 'starboard', got {first_rudder!r}")
    heading_deg = validate.in_range("heading_deg", heading_deg, *validate.HEADING_RANGE_DEG, "deg")
    check = math.radians(heading_deg)
    reversals = validate.integer("reversals", reversals, *validate.REVERSALS_RANGE)
    validate.sample_s("sample_s", sample_s, 0.0)
    rtol, atol = validate.tolerances(rtol, atol)
    l_over_v = l_over_v_s(ship, u_c)
    trajectory = Trajectory()
    state = initial_state(u_c)
    t, psi0 = 0.0, 0.0
    side = -1.0  # positive rudder turns to port: the heading decreases first
    if first_rudder == "starboard":
        command, side = -command, 1.0
    reversal_times, extremes, marks = [], [], {"execute": mark_at(0.0, state)}
    yaw_extreme = Crossing("yaw_extreme", lambda _t, y: y[2], 0)
    for k in range(reversals + 1):
        last = k == reversals
        if last:  # after the last reversal, run just to the heading's extreme
            stop = Crossing("last_extreme", lambda _t, y: y[2], int(side))
        else:     # the next reversal: the heading has changed by heading_deg to this side
            stop = Crossing("reversal", heading_change(psi0, side, heading_deg), int(side))
        trajectory.crossings.pop("yaw_extreme", None)
        t_start, psi_start = t, state[5]
        phase = Phase(t + ZIGZAG_PHASE_LIMIT_LV * l_over_v, u_c, command, gear,
                      watch=(yaw_extreme,) if k > 0 else (), stop=stop)
        t, state, stopped = run_phase(model, trajectory, t, state, phase, rtol=rtol, atol=atol)
        if not stopped:
            turned = math.degrees(side * (state[5] - psi_start))
            what = (f"the zig-zag {rudder_deg:g}/{heading_deg:g} did not reach its check heading "
                    f"{-side * heading_deg:+g} deg (+ = port) for reversal {k + 1}")
            raise validate.InputError(turn_failure(ship, speed_kn, math.degrees(command), side, turned,
                                                    heading_deg, t - t_start, l_over_v, what))
        if k > 0:
            # The yaw rate passes zero once between two reversals: that is the heading's extreme.
            hits = trajectory.crossings.get("yaw_extreme", [])
            hit = hits[0] if hits else ((t, state) if last else None)
            if hit is None:
                raise RuntimeError("no heading extreme found between two reversals")
            extremes.append(hit)
            marks[f"extreme_{k}"] = mark_at(*hit)
        if not last:
            reversal_times.append(t)
            marks[f"reversal_{k + 1}"] = mark_at(t, state)
            command, side = -command, -side
    overshoots = overshoot_angles([sh[5] for _, sh in extremes], psi0, check)
    check_times = [te - tr for (te, _), tr in zip(extremes, reversal_times)]
    metrics = {
        "overshoots_deg": [float(x) for x in overshoots],
        "initial_turning_time_s": float(reversal_times[0]),
        "time_to_check_yaw_s": [float(x) for x in check_times],
        "period_s": float(reversal_times[2] - reversal_times[0]) if reversals >= 3 else float("nan"),
        "reversal_times_s": [float(x) for x in reversal_times],
    }
    settings = dict(speed_kn=speed_kn, rudder_deg=rudder_deg, heading_deg=heading_deg,
                    rate_deg_s=rate_deg_s, reversals=reversals, first_rudder=first_rudder)
    settings.update(environment_setting(environment))
    validate.sample_s("sample_s", sample_s, t)
    return TrialResult("zigzag", settings, functools.partial(trajectory.frame, sample_s), metrics, marks,
                       L_m=ship.L_m, turn_side=first_rudder)


@shared_doc
def initial_turning_test(ship: Ship | None = None, speed_kn: float = 15.0, rudder_deg: float = 10.0,
                         heading_deg: float = 10.0, rate_deg_s: float | None = DEFAULT_RUDDER_RATE_DEG_S,
                         rtol: float = RTOL, atol: float = ATOL, environment: Environment | None = None) -> TrialResult:
    """Return a TrialResult of the IMO initial turning test: the track from execute to heading_deg.

    Parameters
    ----------
    {{ship}}
    {{speed_kn}}
    rudder_deg : float, optional
        Rudder angle in deg, positive to port, nonzero, within +-35 deg; default 10.
    heading_deg : float, optional
        Heading change that ends the run, in deg, 1 to 90; default 10.
    {{rate_deg_s}}
    {{tolerances}}
    {{environment}}

    Returns
    -------
    TrialResult
        ``kind`` "initial_turning"; ``metrics``: ``distance_m`` (track length from the execute at
        t = 0 until the heading has changed heading_deg) and ``time_s``; ``marks``: ``turned``.

    Raises
    ------
    {{trial_raises}}

    Examples
    --------
    >>> from maneuverlib import initial_turning_test
    >>> round(initial_turning_test().metrics["distance_m"])
    530
    """
    ship, model, u_c, gear = trial_setup(ship, speed_kn, rate_deg_s, environment)
    command, turn = turning_command(gear, rudder_deg, "an initial turning test")
    change = validate.in_range("heading_deg", heading_deg, *validate.HEADING_RANGE_DEG, "deg")
    rtol, atol = validate.tolerances(rtol, atol)
    l_over_v = l_over_v_s(ship, u_c)
    trajectory = Trajectory()
    stop = Crossing("turned", heading_change(0.0, turn, change), 0)
    t, state, stopped = run_phase(model, trajectory, 0.0, initial_state(u_c),
                                  Phase(INITIAL_TURNING_LIMIT_LV * l_over_v, u_c, command, gear, stop=stop),
                                  rtol=rtol, atol=atol)
    if not stopped:
        turned = math.degrees(turn * state[5])
        raise validate.InputError(turn_failure(ship, speed_kn, rudder_deg, turn, turned, change, t, l_over_v,
                                                "an initial turning test"))
    metrics = {"distance_m": trajectory.track_length_m(), "time_s": t}
    settings = dict(speed_kn=speed_kn, rudder_deg=rudder_deg, heading_deg=change, rate_deg_s=rate_deg_s)
    settings.update(environment_setting(environment))
    return TrialResult("initial_turning", settings, functools.partial(trajectory.frame, 1.0), metrics,
                       {"turned": mark_at(t, state)}, L_m=ship.L_m, turn_side=side_name(turn))


