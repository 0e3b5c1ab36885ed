"""The standard trials (docs/model.md §9): straight run, turning circle, zig-zag, initial turning.

Each trial returns a :class:`TrialResult`: the time series as a DataFrame (index ``t_s``; SI units
and degrees) and ``metrics``, a dict of named numbers in metres, seconds and degrees.
Rudder sign convention: positive ``rudder_deg`` turns the ship to port (docs/model.md §2).
"""
import functools
import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.optimize import fsolve

from . import validate
from .abs_model import accelerations, prepare
from .geometry import overshoot_angles, turning_geometry
from .rudder import SteeringGear
from .ship import ship_or_default
from .simulate import ATOL, RTOL, Crossing, Phase, Trajectory, run_phase
from .units import DEFAULT_RUDDER_RATE_DEG_S, MAX_SPEED_KN, MIN_SPEED_KN, knots_to_m_s, rudder_range_text


@dataclass(frozen=True)
class Mark:
    """A named instant of a trial, for plots: time (s), position (m) and heading (deg)."""

    t_s: float
    x0_m: float
    y0_m: float
    heading_deg: float


class _BuiltOnFirstRead:
    """A dataclass field that also accepts a zero-argument function: the first read calls it and
    keeps what it returns. ``TrialResult.series`` is one: a trial's metrics need no DataFrame, and
    building the frame took about a quarter of a turning circle's time."""

    def __set_name__(self, owner, name):
        self._slot = f"_{name}_value"

    def __get__(self, obj, owner=None):
        if obj is None:
            raise AttributeError("no default")  # tells dataclasses that the field is required
        value = obj.__dict__[self._slot]
        if callable(value) and not isinstance(value, pd.DataFrame):
            value = value()
            obj.__dict__[self._slot] = value
        return value

    def __set__(self, obj, value):
        obj.__dict__[self._slot] = value


@dataclass(frozen=True)
class TrialResult:
    """A simulated trial: its kind, settings, time series, metrics (numbers only) and marks.

    ``series`` is a DataFrame; a trial passes a function that builds it, and the frame is built
    the first time it is read (then kept). ``turn_side`` is "port" or "starboard": the side of the
    turn (circle, initial turning) or of the first rudder (zig-zag); empty where it does not apply.
    """

    kind: str
    settings: dict
    series: pd.DataFrame = _BuiltOnFirstRead()
    metrics: dict
    marks: dict = field(default_factory=dict)  # name -> Mark
    L_m: float = float("nan")
    turn_side: str = ""


def _setup(ship, speed_kn, rate_deg_s):
    """Return (ship, model, u_c in m/s, gear) after validating the common trial inputs."""
    ship = ship_or_default(ship)
    speed = validate.speed_kn("speed_kn", speed_kn)
    gear = SteeringGear(rate_deg_s=rate_deg_s)
    return ship, prepare(ship), knots_to_m_s(speed), gear


def _turning_command(gear, rudder_deg, trial):
    """Return (command in rad, turn): turn = -1 for a port turn (heading decreasing), +1 starboard."""
    command = gear.command_rad(rudder_deg)
    if command == 0:
        raise ValueError(f"rudder_deg must not be 0 for {trial} (the limits are "
                         f"{rudder_range_text(gear.max_rudder_deg)}, without 0)")
    return command, (-1.0 if command > 0 else 1.0)  # positive rudder turns to port


def _side(turn):
    """Return "port" for turn = -1 (heading decreasing) and "starboard" for +1."""
    return "port" if turn < 0 else "starboard"


def _initial_state(u_c):
    """Return the state of a ship running straight ahead at u = u_c, rudder amidships."""
    return np.array([u_c, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])


def _mark(t, state):
    """Return the Mark of a state at time t."""
    return Mark(float(t), float(state[3]), float(state[4]), math.degrees(state[5]))


def straight_run(ship=None, speed_kn=15.0, rudder_deg=0.0, duration_s=1000.0, rate_deg_s=None,
                 start=None, sample_s=1.0, rtol=RTOL, atol=ATOL):
    """Return a TrialResult for a run from straight ahead at speed_kn with a fixed rudder.

    ``rate_deg_s=None`` puts the rudder at ``rudder_deg`` from t = 0 (Exercise 4). ``start`` is an
    optional initial (u, v, r) in m/s and rad/s; by default u = u_c, v = r = 0.
    """
    ship, model, u_c, gear = _setup(ship, speed_kn, rate_deg_s)
    command = gear.command_rad(rudder_deg)
    duration = validate.in_range("duration_s", duration_s, 1.0, 36000.0, "s")
    state0 = _initial_state(u_c)
    if start is not None:
        state0[:3] = [validate.positive("start u", start[0]), validate.finite("start v", start[1]),
                      validate.finite("start r", start[2])]
    trajectory = Trajectory()
    t, state, _ = run_phase(model, trajectory, 0.0, state0, Phase(duration, u_c, command, gear),
                            rtol=rtol, atol=atol)
    final = {
        "u_m_s": float(state[0]), "v_m_s": float(state[1]), "r_deg_s": math.degrees(state[2]),
        "heading_deg": math.degrees(state[5]), "x0_m": float(state[3]), "y0_m": float(state[4]),
    }
    settings = dict(speed_kn=speed_kn, rudder_deg=rudder_deg, duration_s=duration,
                    rate_deg_s=rate_deg_s)
    return TrialResult("straight", settings, functools.partial(trajectory.frame, sample_s), final, L_m=ship.L_m)


def circle_test(ship=None, speed_kn=15.0, rudder_deg=35.0, execute_s=60.0,
                rate_deg_s=DEFAULT_RUDDER_RATE_DEG_S, duration_s=1200.0, sample_s=1.0, rtol=RTOL,
                atol=ATOL):
    """Return a TrialResult of a turning circle: straight until execute_s, then rudder_deg.

    Metrics (from the position and heading at execute): ``advance_m``, ``transfer_m`` (at 90 deg
    of heading change), ``tactical_diameter_m`` (across, at 180 deg), ``time_to_90_s``,
    ``time_to_180_s`` (from execute), and the steady turn at the end of the run:
    ``steady_speed_ratio``, ``steady_drift_deg`` (atan2(-v, u), signed), ``steady_yaw_rate_deg_s``
    (signed) and ``steady_turning_diameter_m`` (2 U/|r|). Transfer and tactical diameter are
    positive towards the side of the turn; the result's ``turn_side`` says which side.
    """
    ship, model, u_c, gear = _setup(ship, speed_kn, rate_deg_s)
    command, turn = _turning_command(gear, rudder_deg, "a turning circle")
    execute = validate.in_range("execute_s", execute_s, 0.0, 3600.0, "s")
    duration = validate.in_range("duration_s", duration_s, execute + 60.0, 36000.0, "s")

    trajectory = Trajectory()
    state = _initial_state(u_c)
    t = 0.0
    if execute > 0:
        t, state, _ = run_phase(model, trajectory, 0.0, state, Phase(execute, u_c, 0.0, gear),
                                rtol=rtol, atol=atol)
    x_e, y_e, psi_e = state[3], state[4], state[5]
    watch = [Crossing(f"turned_{angle}", _heading_change(psi_e, turn, angle), 0)
             for angle in (90, 180)]
    t, state, _ = run_phase(model, trajectory, t, state,
                            Phase(duration, u_c, command, gear, watch=tuple(watch)), rtol=rtol, atol=atol)
    marks = {"execute": _mark(execute, trajectory.state_at(execute))}
    hits = {}
    for angle in (90, 180):
        hit = trajectory.first(f"turned_{angle}")
        if hit is None:
            raise ValueError(f"the heading did not change by {angle} deg within duration_s = "
                             f"{duration:g} s; increase duration_s")
        hits[angle] = hit
        marks[f"turned_{angle}"] = _mark(*hit)
    (t90, s90), (t180, s180) = hits[90], hits[180]
    metrics = turning_geometry(x_e, y_e, psi_e, s90[3], s90[4], s180[3], s180[4], turn)
    metrics.update(time_to_90_s=t90 - execute, time_to_180_s=t180 - execute)
    u, v, r = state[0], state[1], state[2]
    speed = math.hypot(u, v)
    metrics.update(
        steady_speed_ratio=speed / u_c,
        steady_drift_deg=math.degrees(math.atan2(-v, u)),
        steady_yaw_rate_deg_s=math.degrees(r),
        steady_turning_diameter_m=2 * speed / abs(r),
    )
    settings = dict(speed_kn=speed_kn, rudder_deg=rudder_deg, execute_s=execute,
                    rate_deg_s=rate_deg_s, duration_s=duration)
    return TrialResult("circle", settings, functools.partial(trajectory.frame, sample_s),
                       {k: float(v) for k, v in metrics.items()}, marks, L_m=ship.L_m,
                       turn_side=_side(turn))


def _heading_change(psi_ref, turn, angle_deg):
    """Return fn(t, state) that crosses zero when the heading has turned angle_deg to the turn side."""
    target = psi_ref + turn * math.radians(angle_deg)
    return lambda t, y: y[5] - target


def zigzag_test(ship=None, speed_kn=15.0, rudder_deg=10.0, heading_deg=10.0,
                rate_deg_s=DEFAULT_RUDDER_RATE_DEG_S, reversals=4, sample_s=1.0, rtol=RTOL, atol=ATOL,
                first_rudder="port"):
    """Return a TrialResult of a zig-zag rudder_deg/heading_deg; the first rudder to first_rudder.

    ``rudder_deg`` is the size of the rudder angle (> 0); ``first_rudder`` is "port" (the default)
    or "starboard", the side of the first rudder and so of the first turn.

    The rudder is executed at t = 0. Each reversal happens when the heading has changed by
    heading_deg to the side of the turn; the run ends at the heading's extreme after the last of
    ``reversals`` reversals. Metrics: ``overshoots_deg`` (list, one per reversal),
    ``initial_turning_time_s`` (execute to first reversal), ``time_to_check_yaw_s`` (list: reversal
    to the heading's extreme), ``period_s`` (first to third reversal), ``reversal_times_s``.
    """
    ship, model, u_c, gear = _setup(ship, speed_kn, rate_deg_s)
    command = gear.command_rad(rudder_deg)
    if command <= 0:
        raise ValueError(f"rudder_deg must be > 0 for a zig-zag (first_rudder gives the side), "
                         f"at most {gear.max_rudder_deg:g} deg, got {rudder_deg!r}")
    if first_rudder not in ("port", "starboard"):
        raise ValueError(f"first_rudder must be 'port' or 'starboard', got {first_rudder!r}")
    heading_deg = validate.in_range("heading_deg", heading_deg, 1.0, 90.0, "deg")
    check = math.radians(heading_deg)
    reversals = int(validate.in_range("reversals", reversals, 1, 20))
    trajectory = Trajectory()
    state = _initial_state(u_c)
    t, psi0 = 0.0, 0.0
    side = -1.0  # positive rudder turns to port: the heading decreases first
    if first_rudder == "starboard":
        command, side = -command, 1.0
    reversal_times, extremes, marks = [], [], {"execute": _mark(0.0, state)}
    yaw_extreme = Crossing("yaw_extreme", lambda _t, y: y[2], 0)
    t_limit = 20000.0
    for k in range(reversals + 1):
        last = k == reversals
        if last:  # after the last reversal, run just to the heading's extreme
            stop = Crossing("last_extreme", lambda _t, y: y[2], int(side))
        else:     # the next reversal: the heading has changed by heading_deg to this side
            stop = Crossing("reversal", _heading_change(psi0, side, heading_deg), int(side))
        trajectory.crossings.pop("yaw_extreme", None)
        phase = Phase(t_limit, u_c, command, gear, watch=(yaw_extreme,) if k > 0 else (), stop=stop)
        t, state, stopped = run_phase(model, trajectory, t, state, phase, rtol=rtol, atol=atol)
        if not stopped:
            raise ValueError("the zig-zag did not reach its check heading; the rudder is too small "
                             "to turn this ship against its instability")
        if k > 0:
            # The yaw rate passes zero once between two reversals: that is the heading's extreme.
            hits = trajectory.crossings.get("yaw_extreme", [])
            hit = hits[0] if hits else ((t, state) if last else None)
            if hit is None:
                raise RuntimeError("no heading extreme found between two reversals")
            extremes.append(hit)
            marks[f"extreme_{k}"] = _mark(*hit)
        if not last:
            reversal_times.append(t)
            marks[f"reversal_{k + 1}"] = _mark(t, state)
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
    return TrialResult("zigzag", settings, functools.partial(trajectory.frame, sample_s), metrics, marks,
                       L_m=ship.L_m, turn_side=first_rudder)


def initial_turning_test(ship=None, speed_kn=15.0, rudder_deg=10.0, heading_deg=10.0,
                         rate_deg_s=DEFAULT_RUDDER_RATE_DEG_S, rtol=RTOL, atol=ATOL):
    """Return a TrialResult with ``distance_m``: the track length from execute (t = 0) until the
    heading has changed heading_deg, and ``time_s`` to get there (IMO initial turning ability)."""
    ship, model, u_c, gear = _setup(ship, speed_kn, rate_deg_s)
    command, turn = _turning_command(gear, rudder_deg, "an initial turning test")
    change = validate.in_range("heading_deg", heading_deg, 1.0, 90.0, "deg")
    trajectory = Trajectory()
    stop = Crossing("turned", _heading_change(0.0, turn, change), 0)
    t, state, stopped = run_phase(model, trajectory, 0.0, _initial_state(u_c),
                                  Phase(3600.0, u_c, command, gear, stop=stop), rtol=rtol, atol=atol)
    if not stopped:
        raise ValueError(f"the heading did not change by {change:g} deg within an hour")
    metrics = {"distance_m": trajectory.track_length_m(), "time_s": t}
    settings = dict(speed_kn=speed_kn, rudder_deg=rudder_deg, heading_deg=change, rate_deg_s=rate_deg_s)
    return TrialResult("initial_turning", settings, functools.partial(trajectory.frame, 1.0), metrics,
                       {"turned": _mark(t, state)}, L_m=ship.L_m, turn_side=_side(turn))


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

    def residual(x):
        u, v, delta = x
        du, dv, dr = accelerations(ship, u, v, 0.0, delta, u_c)
        return [du / u_c * 100, dv / u_c * 100, dr * ship.L_m / u_c * 100]

    solution, info, ok, message = fsolve(residual, [u_c, 0.0, 0.0], full_output=True, xtol=1e-13)
    if ok != 1:
        raise RuntimeError(f"no steady straight course found: {message}")
    u, v, delta = solution
    return NeutralRudder(math.degrees(delta), float(u), float(v))


def crash_stop_test(ship=None, speed_kn=15.0, astern_command_kn=-15.0, rtol=RTOL, atol=ATOL):
    """Return a TrialResult of a crash stop: at t = 0 the command speed jumps to astern_command_kn.

    The run ends when the surge speed falls to the model's validity limit (u -> 0): the ABS model
    knows no astern motion, so the stop is followed up to that instant and no further. Metrics:
    ``track_reach_m`` (path length), ``head_reach_m`` (along the approach heading),
    ``lateral_deviation_m`` and ``time_to_stop_s``.
    """
    ship, model, u_c, gear = _setup(ship, speed_kn, None)
    astern = validate.in_range("astern_command_kn", astern_command_kn, -MAX_SPEED_KN, -MIN_SPEED_KN, "kn")
    trajectory = Trajectory()
    # Short steps: no stage of an integrator step may reach u <= 0 before the rest event fires.
    phase = Phase(7200.0, knots_to_m_s(astern), 0.0, gear, end_at_rest=True, max_step=0.5)
    t, state, stopped = run_phase(model, trajectory, 0.0, _initial_state(u_c), phase, rtol=rtol, atol=atol)
    if not stopped:
        raise ValueError("the ship did not stop within two hours; use a stronger astern_command_kn")
    metrics = {"track_reach_m": trajectory.track_length_m(), "head_reach_m": float(state[3]),
               "lateral_deviation_m": float(state[4]), "time_to_stop_s": float(t)}
    settings = dict(speed_kn=speed_kn, astern_command_kn=astern)
    return TrialResult("crash_stop", settings, functools.partial(trajectory.frame, 1.0), metrics,
                       {"stopped": _mark(t, state)}, L_m=ship.L_m)
