"""The standard trials (docs/model.md §9): straight run, turning circle, zig-zag, initial turning.

Each trial returns a :class:`TrialResult`: the time series as a DataFrame (index ``t_s``; SI units
and degrees) and ``metrics``, a dict of named numbers in metres, seconds and degrees.
Rudder sign convention: positive ``rudder_deg`` turns the ship to port (docs/model.md §2).
Every trial takes ``environment``: None (calm, the default) or an ``environment.Environment`` with
a uniform current and a steady wind (docs/model.md §15); it is then kept in ``settings``.
"""
import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import fsolve

from . import validate
from .abs_model import prepare
from .environment import environment_or_none, prepare_in, through_water
from .geometry import overshoot_angles, turning_geometry
from .results import TrialResult, mark_at
from .rudder import SteeringGear
from .ship import ship_or_default
from .simulate import ATOL, RTOL, U_MIN_M_S, Crossing, Phase, Trajectory, run_phase
from .units import DEFAULT_RUDDER_RATE_DEG_S, MAX_SPEED_KN, MIN_SPEED_KN, knots_to_m_s, rudder_range_text

# Time limits follow the ship: they are counted in L/V, the time to sail one ship length, so that
# every speed of the course's range (0.5-30 kn) has the same room; the ABS model's motion at a
# steady speed is the same in t' = t V / L (docs/model.md §8).
TURN_LIMIT_LV = 300.0          # circle: execute to the end of the run, at most
ZIGZAG_PHASE_LIMIT_LV = 200.0  # zig-zag: one reversal to the next, at most
INITIAL_TURNING_LIMIT_LV = 100.0
CRASH_STOP_LIMIT_LV = 3000.0   # counted with the slower of approach and astern speed
# Largest step of the crash stop, in units of U_MIN L / V^2 (the time a deceleration of V^2 / L
# takes to remove the last U_MIN of speed, V the astern command): 0.5 s at -15 kn for the VLCC;
# shorter steps for a stronger astern command, longer ones for a weaker one.
CRASH_STOP_STEP = 8.5
# Steady turn (docs/model.md §9): over the last STEADY_WINDOW_LV, the yaw rate and the speed each
# vary by less than STEADY_TOLERANCE of their final value.
STEADY_WINDOW_LV = 5.0
STEADY_TOLERANCE = 1e-3


@functools.lru_cache(maxsize=16)
def _prepared(ship):
    """Return prepare(ship), once per ship: inverting the mass matrix was about 2 % of a turning circle."""
    return prepare(ship)


def trial_setup(ship, speed_kn, rate_deg_s, environment=None):
    """Return (ship, model, u_c in m/s, gear) after validating the common trial inputs; the model
    is in the environment (a current, a wind) when one is given (docs/model.md §15)."""
    ship = ship_or_default(ship)
    speed = validate.speed_kn("speed_kn", speed_kn)
    gear = SteeringGear(rate_deg_s=rate_deg_s)
    model = prepare_in(_prepared(ship), environment_or_none(environment, speed))
    return ship, model, knots_to_m_s(speed), gear


def environment_setting(environment):
    """Return {"environment": environment} for a trial's settings, or {} in calm conditions."""
    return {} if environment is None else {"environment": environment}


def _l_over_v(ship, u_c):
    """Return L/V in s: the time to sail one ship length at u_c (m/s)."""
    return ship.L_m / u_c


def _turn_failure(ship, speed_kn, rudder_deg, wanted, turned_deg, target_deg, elapsed_s, l_over_v, what):
    """Return the message of a turn that did not reach target_deg: the wrong side (with the neutral
    rudder) or too slow. ``wanted`` is -1 for port, +1 starboard; turned_deg is signed to that side."""
    side = _side(wanted)
    try:
        neutral = neutral_rudder(ship, speed_kn).rudder_deg if turned_deg < 0 else None
    except (RuntimeError, ValueError):  # e.g. a variant without rudder forces has no neutral rudder
        neutral = None
    if neutral is not None:
        bound = f"{'>' if wanted < 0 else '<'} {neutral:+.2f} deg"
        if (rudder_deg - neutral) * -wanted > 0:  # positive rudder turns to port (wanted = -1)
            return (f"with {rudder_deg:+g} deg rudder the ship turns to {_side(-wanted)}: it is "
                    f"course-unstable, and this rudder, only {abs(rudder_deg - neutral):.2f} deg to {side} "
                    f"of the neutral rudder {neutral:+.2f} deg, cannot turn it to {side}; use a larger "
                    f"|rudder_deg| ({what})")
        return (f"with {rudder_deg:+g} deg rudder the ship turns to {_side(-wanted)}: the neutral rudder "
                f"is {neutral:+.2f} deg, so a {side} turn needs rudder_deg {bound} ({what})")
    if turned_deg < 0:  # it turned the other way, and no rudder within the limits holds it straight
        return (f"with {rudder_deg:+g} deg rudder the ship turned {-turned_deg:.1f} deg to {_side(-wanted)}, not "
                f"to {side}, in {elapsed_s:.0f} s ({elapsed_s / l_over_v:.0f} L/V): no rudder angle holds this "
                f"ship on a straight course (no neutral rudder; are its rudder derivatives Yd, Nd zero?), "
                f"so no rudder turns it to {side} ({what})")
    return (f"the heading changed only {turned_deg:.1f} deg of {target_deg:g} deg to {side} in "
            f"{elapsed_s:.0f} s ({elapsed_s / l_over_v:.0f} L/V) with {rudder_deg:+g} deg rudder ({what}); "
            f"a larger |rudder_deg| turns faster")


def _steadiness(trajectory, t_end, window_s):
    """Return (yaw-rate change, speed change) over [t_end - window_s, t_end], each as a fraction of
    its value at t_end: (max - min) / |final| of r and of U = sqrt(u^2 + v^2)."""
    _, states = trajectory.states_at(np.linspace(max(t_end - window_s, trajectory.pieces[0][0]), t_end, 201))
    r, speed = states[:, 2], np.hypot(states[:, 0], states[:, 1])
    r_change = np.ptp(r) / abs(r[-1]) if r[-1] != 0 else math.inf
    return float(r_change), float(np.ptp(speed) / speed[-1])


def _turning_command(gear, rudder_deg, trial):
    """Return (command in rad, turn): turn = -1 for a port turn (heading decreasing), +1 starboard."""
    command = gear.command_rad(rudder_deg)
    if command == 0:
        raise validate.InputError(f"rudder_deg must not be 0 for {trial} (the limits are "
                         f"{rudder_range_text(gear.max_rudder_deg)}, without 0)")
    return command, (-1.0 if command > 0 else 1.0)  # positive rudder turns to port


def _side(turn):
    """Return "port" for turn = -1 (heading decreasing) and "starboard" for +1."""
    return "port" if turn < 0 else "starboard"


def initial_state(u_c):
    """Return the state of a ship running straight ahead at u = u_c, rudder amidships."""
    return np.array([u_c, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])


def straight_run(ship=None, speed_kn=15.0, rudder_deg=0.0, duration_s=1000.0, rate_deg_s=None,
                 start=None, sample_s=1.0, rtol=RTOL, atol=ATOL, execute_s=0.0, environment=None):
    """Return a TrialResult for a run from straight ahead at speed_kn with a fixed rudder.

    The rudder is amidships until ``execute_s`` (default 0), then goes to ``rudder_deg`` and stays;
    ``rate_deg_s=None`` moves it there at once (Exercise 4). ``start`` is an optional initial
    (u, v, r) in m/s and rad/s; by default u = u_c, v = r = 0. The mark ``execute`` is the state
    at execute_s.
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


def circle_test(ship=None, speed_kn=15.0, rudder_deg=35.0, execute_s=60.0,
                rate_deg_s=DEFAULT_RUDDER_RATE_DEG_S, duration_s=None, sample_s=1.0, rtol=RTOL,
                atol=ATOL, environment=None):
    """Return a TrialResult of a turning circle: straight until execute_s, then rudder_deg.

    Metrics (from the position and heading at execute): ``advance_m``, ``transfer_m`` (at 90 deg
    of heading change), ``tactical_diameter_m`` (across, at 180 deg), ``time_to_90_s``,
    ``time_to_180_s`` (from execute), and the steady turn at the end of the run:
    ``steady_speed_ratio``, ``steady_drift_deg`` (atan2(-v, u), signed), ``steady_yaw_rate_deg_s``
    (signed) and ``steady_turning_diameter_m`` (2 U/|r|). Transfer and tactical diameter are
    positive towards the side of the turn; the result's ``turn_side`` says which side.

    The turn is steady when, over the last 5 L/V (L/V: time to sail one ship length), the yaw
    rate and the speed each vary by less than 0.1 % of their final value (docs/model.md §9).
    ``duration_s=None`` (default) runs until the heading has turned 360 deg and the turn is steady,
    at most 300 L/V after execute; a given ``duration_s`` runs exactly that long. Either way the
    metrics ``steady_yaw_rate_change_pct`` and ``steady_speed_change_pct`` report the residual
    change over that last window.
    """
    ship, model, u_c, gear = trial_setup(ship, speed_kn, rate_deg_s, environment)
    command, turn = _turning_command(gear, rudder_deg, "a turning circle")
    execute = validate.in_range("execute_s", execute_s, *validate.EXECUTE_RANGE_S, "s")
    l_over_v = _l_over_v(ship, u_c)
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
    watch = [Crossing(f"turned_{angle}", _heading_change(psi_e, turn, angle), 0)
             for angle in (90, 180, 360)]
    # Without a duration the turn phase stops at 360 deg and is then extended window by window.
    stop = watch.pop() if duration is None else None
    t, state, _ = run_phase(model, trajectory, t, state,
                            Phase(t_end, u_c, command, gear, watch=tuple(watch), stop=stop),
                            rtol=rtol, atol=atol)
    window = STEADY_WINDOW_LV * l_over_v
    change = _steadiness(trajectory, t, window)
    while duration is None and max(change) >= STEADY_TOLERANCE and t < t_end:
        t, state, _ = run_phase(model, trajectory, t, state,
                                Phase(min(t + window, t_end), u_c, command, gear), rtol=rtol, atol=atol)
        change = _steadiness(trajectory, t, window)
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
            raise validate.InputError(_turn_failure(ship, speed_kn, rudder_deg, turn, turned, angle,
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
                       turn_side=_side(turn))


def _heading_change(psi_ref, turn, angle_deg):
    """Return fn(t, state) that crosses zero when the heading has turned angle_deg to the turn side."""
    target = psi_ref + turn * math.radians(angle_deg)
    return lambda t, y: y[5] - target


def zigzag_test(ship=None, speed_kn=15.0, rudder_deg=10.0, heading_deg=10.0,
                rate_deg_s=DEFAULT_RUDDER_RATE_DEG_S, reversals=4, sample_s=1.0, rtol=RTOL, atol=ATOL,
                first_rudder="port", environment=None):
    """Return a TrialResult of a zig-zag rudder_deg/heading_deg; the first rudder to first_rudder.

    ``rudder_deg`` is the size of the rudder angle (> 0); ``first_rudder`` is "port" (the default)
    or "starboard", the side of the first rudder and so of the first turn.

    The rudder is executed at t = 0. Each reversal happens when the heading has changed by
    heading_deg to the side of the turn; the run ends at the heading's extreme after the last of
    ``reversals`` reversals. Metrics: ``overshoots_deg`` (list, one per reversal),
    ``initial_turning_time_s`` (execute to first reversal), ``time_to_check_yaw_s`` (list: reversal
    to the heading's extreme), ``period_s`` (first to third reversal), ``reversal_times_s``.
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
    l_over_v = _l_over_v(ship, u_c)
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
            stop = Crossing("reversal", _heading_change(psi0, side, heading_deg), int(side))
        trajectory.crossings.pop("yaw_extreme", None)
        t_start, psi_start = t, state[5]
        phase = Phase(t + ZIGZAG_PHASE_LIMIT_LV * l_over_v, u_c, command, gear,
                      watch=(yaw_extreme,) if k > 0 else (), stop=stop)
        t, state, stopped = run_phase(model, trajectory, t, state, phase, rtol=rtol, atol=atol)
        if not stopped:
            turned = math.degrees(side * (state[5] - psi_start))
            what = (f"the zig-zag {rudder_deg:g}/{heading_deg:g} did not reach its check heading "
                    f"{-side * heading_deg:+g} deg (+ = port) for reversal {k + 1}")
            raise validate.InputError(_turn_failure(ship, speed_kn, math.degrees(command), side, turned,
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


def initial_turning_test(ship=None, speed_kn=15.0, rudder_deg=10.0, heading_deg=10.0,
                         rate_deg_s=DEFAULT_RUDDER_RATE_DEG_S, rtol=RTOL, atol=ATOL, environment=None):
    """Return a TrialResult with ``distance_m``: the track length from execute (t = 0) until the
    heading has changed heading_deg, and ``time_s`` to get there (IMO initial turning ability)."""
    ship, model, u_c, gear = trial_setup(ship, speed_kn, rate_deg_s, environment)
    command, turn = _turning_command(gear, rudder_deg, "an initial turning test")
    change = validate.in_range("heading_deg", heading_deg, *validate.HEADING_RANGE_DEG, "deg")
    rtol, atol = validate.tolerances(rtol, atol)
    l_over_v = _l_over_v(ship, u_c)
    trajectory = Trajectory()
    stop = Crossing("turned", _heading_change(0.0, turn, change), 0)
    t, state, stopped = run_phase(model, trajectory, 0.0, initial_state(u_c),
                                  Phase(INITIAL_TURNING_LIMIT_LV * l_over_v, u_c, command, gear, stop=stop),
                                  rtol=rtol, atol=atol)
    if not stopped:
        turned = math.degrees(turn * state[5])
        raise validate.InputError(_turn_failure(ship, speed_kn, rudder_deg, turn, turned, change, t, l_over_v,
                                                "an initial turning test"))
    metrics = {"distance_m": trajectory.track_length_m(), "time_s": t}
    settings = dict(speed_kn=speed_kn, rudder_deg=rudder_deg, heading_deg=change, rate_deg_s=rate_deg_s)
    settings.update(environment_setting(environment))
    return TrialResult("initial_turning", settings, functools.partial(trajectory.frame, 1.0), metrics,
                       {"turned": mark_at(t, state)}, L_m=ship.L_m, turn_side=_side(turn))


@dataclass(frozen=True)
class NeutralRudder:
    """The steady straight course: the rudder angle (deg) that holds it, and u, v there (m/s)."""

    rudder_deg: float
    u_m_s: float
    v_m_s: float


def neutral_rudder(ship=None, speed_kn=15.0):
    """Return the NeutralRudder of the steady straight course (r = 0) at command speed_kn.

    Solves u_dot = v_dot = r_dot = 0 with r = 0 for u, v and the rudder angle that cancels the
    single-screw asymmetry.
    """
    ship = ship_or_default(ship)
    u_c = knots_to_m_s(validate.speed_kn("speed_kn", speed_kn))

    model = prepare(ship)

    def residual(x):
        u, v, delta = x
        if not u > 0:
            return [1e3, 1e3, 1e3]  # outside the model: push the solver back
        du, dv, dr = model.rhs(0.0, np.array([u, v, 0.0, 0.0, 0.0, 0.0, delta]), u_c, 0.0)[:3]
        return [du / u_c * 100, dv / u_c * 100, dr * ship.L_m / u_c * 100]

    solution, info, ok, message = fsolve(residual, [u_c, 0.0, 0.0], full_output=True, xtol=1e-13)
    if ok != 1:
        raise validate.InputError(f"no steady straight course found at speed_kn = {speed_kn!r} for this "
                                  f"ship: {message}")
    u, v, delta = solution
    return NeutralRudder(math.degrees(delta), float(u), float(v))


def crash_stop_test(ship=None, speed_kn=15.0, astern_command_kn=-15.0, rtol=RTOL, atol=ATOL, environment=None):
    """Return a TrialResult of a crash stop: at t = 0 the command speed jumps to astern_command_kn.

    The run ends when the surge speed falls to the model's validity limit (u -> 0): the ABS model
    knows no astern motion, so the stop is followed up to that instant and no further. Metrics:
    ``track_reach_m`` (path length), ``head_reach_m`` (along the approach heading),
    ``lateral_deviation_m`` and ``time_to_stop_s``.
    """
    ship, model, u_c, gear = trial_setup(ship, speed_kn, None, environment)
    astern = validate.in_range("astern_command_kn", astern_command_kn, -MAX_SPEED_KN, -MIN_SPEED_KN, "kn")
    rtol, atol = validate.tolerances(rtol, atol)
    # The limit follows the slower of the two speeds; near rest (u << |u_c|) the deceleration
    # scales with the astern command's square, and so does the step that cannot overshoot u = 0.
    astern_m_s = knots_to_m_s(-astern)
    trajectory = Trajectory()
    # Short steps: no stage of an integrator step may reach u <= 0 before the rest event fires.
    phase = Phase(CRASH_STOP_LIMIT_LV * _l_over_v(ship, min(u_c, astern_m_s)), -astern_m_s, 0.0, gear,
                  end_at_rest=True, max_step=CRASH_STOP_STEP * U_MIN_M_S * ship.L_m / astern_m_s**2)
    t, state, stopped = run_phase(model, trajectory, 0.0, initial_state(u_c), phase, rtol=rtol, atol=atol)
    if not stopped:
        raise validate.InputError(f"the ship did not stop within {t:.0f} s ({CRASH_STOP_LIMIT_LV:g} L/V); "
                                  f"use a stronger astern_command_kn (got {astern_command_kn!r} kn)")
    head, lateral = through_water(model, t, state[3], state[4])  # relative to the water, as the turn's
    metrics = {"track_reach_m": trajectory.track_length_m(), "head_reach_m": float(head),
               "lateral_deviation_m": float(lateral), "time_to_stop_s": float(t)}
    settings = dict(speed_kn=speed_kn, astern_command_kn=astern)
    settings.update(environment_setting(environment))
    return TrialResult("crash_stop", settings, functools.partial(trajectory.frame, 1.0), metrics,
                       {"stopped": mark_at(t, state)}, L_m=ship.L_m)
