"""A heading autopilot (docs/model.md §16): the trial that flies the heading PID through the
rate-limited steering gear, in a wind and a current.

A sampled controller, as a ship's autopilot is: every ``step_s`` it sets a new command, and the
steering gear (docs/model.md §6) moves the rudder towards it at its rate. The controller and its
tuning on Nomoto's model live in :mod:`maneuverlib.heading_pid`, the steady straight course in a
wind (solved, not simulated) in :mod:`maneuverlib.steady_course`; both are importable from here.
"""
import functools
import math
from collections.abc import Callable

import numpy as np
from scipy.integrate import RK45, OdeSolution
from scipy.optimize import brentq

from . import validate
from .abs_model import ModelValidityError
from .docstrings import shared_doc
from .environment import Environment, EnvironmentModel
from .heading_pid import (
    DEFAULT_DAMPING,
    DEFAULT_NATURAL_FREQUENCY_RAD_S,
    INTEGRATION_BAND_DEG,
    INTEGRATION_BAND_RAD,
    TARGET_HEADING_RANGE_DEG,
    PIDGains,
    check_gains,
    closed_loop_poles,
    nomoto_gains,
    pid_step,
    wrap_rad,
)
from .results import TrialResult
from .ship import Ship
from .sideslip import reference_resistance
from .simulate import ATOL, RTOL, U_MIN_M_S, StepOutput, Trajectory
from .steady_course import SteadyCourse, extra_thrust_n, steady_course, wind_for_drift
from .trial_base import environment_setting, initial_state, trial_setup
from .units import DEFAULT_RUDDER_RATE_DEG_S, KNOT_M_S

# What the module offers: the trial, its verdict, and (from the modules it is built on) the
# controller, its tuning and the steady course in a wind.
__all__ = ["autopilot_test", "holds_heading", "PIDGains", "nomoto_gains", "closed_loop_poles", "pid_step",
           "wrap_rad", "SteadyCourse", "steady_course", "wind_for_drift", "extra_thrust_n",
           "DEFAULT_NATURAL_FREQUENCY_RAD_S", "DEFAULT_DAMPING", "DEFAULT_STEP_S", "INTEGRATION_BAND_DEG",
           "INTEGRATION_BAND_RAD", "TARGET_HEADING_RANGE_DEG", "HOLD_TOLERANCE_DEG"]

DEFAULT_STEP_S = 2.0  # the controller's sampling period: w_n * step = 0.06, fast against the loop
SETTLING_BAND = 0.02  # settled within 2 % of the heading change, as python-control's step_info
STEP_RANGE_S = (0.1, 30.0)
HOLD_TOLERANCE_DEG = 0.5  # the course-keeping test: the heading held within this


@shared_doc
def autopilot_test(ship: Ship | None = None, speed_kn: float = 15.0, heading_deg: float = 0.0,
                   duration_s: float = 1000.0, environment: Environment | None = None,
                   gains: PIDGains | None = None,
                   natural_frequency_rad_s: float = DEFAULT_NATURAL_FREQUENCY_RAD_S,
                   damping: float = DEFAULT_DAMPING, rate_deg_s: float | None = DEFAULT_RUDDER_RATE_DEG_S,
                   step_s: float = DEFAULT_STEP_S, controller: Callable[..., tuple[float, float]] = pid_step,
                   sample_s: float = 1.0, rtol: float = RTOL, atol: float = ATOL) -> TrialResult:
    """Return a TrialResult of the autopilot holding heading_deg from a straight run due north.

    ``heading_deg = 0`` is course keeping (in the environment's wind and current); any other value
    is a course change of that many degrees (positive to starboard) at t = 0. ``gains=None`` tunes
    on Nomoto's model (:func:`nomoto_gains`). ``controller`` is a function with the signature of
    :func:`pid_step` (the notebook passes the student's). Metrics over the last tenth of the run:
    ``heading_error_deg`` (largest |psi - psi_d|), ``steady_rudder_deg``, ``steady_drift_deg``
    (through the water, atan2(-v, u)), ``steady_ground_drift_deg`` (heading against the track over ground),
    ``steady_speed_kn``, ``speed_loss_pct``, ``extra_thrust_n`` and ``extra_thrust_pct`` (of the
    resistance R = -a_2 (rho/2) L^2 u^2, as notebook 05), ``rudder_at_limit_pct`` (share of that
    time with the rudder at its limit); of a course change ``overshoot_deg`` and
    ``settling_time_s`` (within 2 % of the change for good), NaN for course keeping.

    Parameters
    ----------
    {{ship}}
    {{speed_kn}}
    heading_deg : float, optional
        The heading to hold in deg from the start's (north), -180 to 180, positive to starboard;
        default 0 (course keeping).
    duration_s : float, optional
        Length of the run in s, 60 to 36000; default 1000.
    {{environment}}
    gains : PIDGains or None, optional
        The PID's gains; None, the default, tunes them on Nomoto's model (:func:`nomoto_gains`).
    natural_frequency_rad_s, damping : float, optional
        The tuning's w_n (rad/s, 0.001 to 0.5; default 0.03) and zeta (0.1 to 3; default 1), used
        when gains is None.
    {{rate_deg_s}}
    step_s : float, optional
        The controller's sampling period in s, 0.1 to 30; default 2.
    controller : callable, optional
        ``controller(gains, error_rad, yaw_rate_rad_s, integral_rad_s, dt_s, limit_rad)`` returning
        (command in rad within the limit, next integral); default :func:`pid_step`.
    sample_s : float, optional
        Sampling interval of ``series`` in s, 0.01 to 600; default 1.
    {{tolerances}}

    Returns
    -------
    TrialResult
        ``kind`` "autopilot"; ``metrics`` as above; ``settings`` with the gains; ``turn_side`` ""
        for course keeping, else the side of the course change.

    Raises
    ------
    {{trial_raises}}

    Examples
    --------
    >>> from maneuverlib.autopilot import autopilot_test
    >>> change = autopilot_test(heading_deg=20.0)
    >>> round(change.metrics["overshoot_deg"], 2) < 0.5
    True
    """
    ship, model, u_c, gear = trial_setup(ship, speed_kn, rate_deg_s, environment)
    target_deg = validate.in_range("heading_deg", heading_deg, *TARGET_HEADING_RANGE_DEG, "deg")
    duration = validate.in_range("duration_s", duration_s, 60.0, validate.DURATION_RANGE_S[1], "s")
    dt = validate.in_range("step_s", step_s, *STEP_RANGE_S, "s")
    validate.sample_s("sample_s", sample_s, duration)
    rtol, atol = validate.tolerances(rtol, atol)
    gains = check_gains(nomoto_gains(ship, speed_kn, natural_frequency_rad_s, damping) if gains is None else gains)
    if not callable(controller):
        raise validate.InputError(f"controller must be a function like autopilot.pid_step, "
                                  f"got {validate.shown(controller)}")
    target, limit = math.radians(target_deg), math.radians(gear.max_rudder_deg)

    def command_at(t, state):
        """Return the controller's command (rad) at a sample, updating the integral; refuse a bad one."""
        nonlocal integral
        command, integral = controller(gains, wrap_rad(state[5] - target), float(state[2]), integral, dt, limit)
        if not (isinstance(command, float | int) and abs(command) <= limit * (1 + 1e-12)):
            raise validate.InputError(
                f"the controller's rudder command must be a number of radians between {-limit:.4f} and {limit:.4f} "
                f"(the gear's {gear.max_rudder_deg:g} deg), got {validate.shown(command)} at t = {t:.0f} s")
        return float(command)

    integral = 0.0
    trajectory = _sampled_run(model, initial_state(u_c), u_c, gear, dt, duration, command_at, rtol, atol)
    metrics = _autopilot_metrics(ship, model, trajectory, u_c, target, limit, duration)
    settings = dict(speed_kn=speed_kn, heading_deg=target_deg, duration_s=duration, rate_deg_s=rate_deg_s,
                    step_s=dt, gains=gains)
    settings.update(environment_setting(environment))
    return TrialResult("autopilot", settings, functools.partial(trajectory.frame, sample_s), metrics, L_m=ship.L_m,
                       turn_side="" if target_deg == 0 else ("starboard" if target_deg > 0 else "port"))


def _sampled_run(model, state0, u_c, gear, dt, duration, command_at, rtol, atol):
    """Return the Trajectory of a sampled controller: command_at(t, state) every dt seconds, the gear
    ramping the rudder towards it at its rate, integrated from t = 0 to duration.

    One RK45 stepper runs the whole trial (what simulate.run_phase does phase by phase, without a
    restart at every sample - the restarts were nine tenths of the cost): it stops at each sample and
    at the end of each ramp, known beforehand (gap / rate), so the right-hand side is smooth within
    every step; at a stop only the rudder's rate, the last row of the derivative, changes, and the
    step size the error control had reached carries on.
    """
    rate_max = gear.rate_rad_s
    state = np.array(state0, dtype=float)
    command = command_at(0.0, state)
    if math.isinf(rate_max):
        state[6] = command
    rate = 0.0  # the gear's rate now, read by the right-hand side
    rhs = model.rhs
    solver = RK45(lambda t, y: rhs(t, y, u_c, rate), 0.0, state, duration, rtol=rtol, atol=atol)
    ts, interpolants = [0.0], []
    sample = 0
    while True:
        t, state = solver.t, solver.y
        gap = command - state[6]
        if abs(gap) > 1e-12 and not math.isinf(rate_max):
            rate = math.copysign(rate_max, gap)
            bound = min((sample + 1) * dt, t + abs(gap) / rate_max, duration)
        else:
            rate = 0.0
            bound = min((sample + 1) * dt, duration)
        solver.f[6] = rate  # the derivative at t with the gear's new rate (rhs's last row is the rate)
        solver.t_bound, solver.status = bound, "running" if bound > t else "finished"
        h_abs = solver.h_abs
        while solver.status == "running":
            h_abs = solver.h_abs
            message = solver.step()
            if solver.status == "failed":
                raise RuntimeError(f"integration failed at t = {solver.t:.2f} s: {message}")
            interpolants.append(StepOutput(solver.t_old, solver.t, solver.y_old, solver.K.copy()))
            ts.append(solver.t)
            if solver.y[0] <= U_MIN_M_S:
                raise ModelValidityError(
                    f"surge speed fell to {U_MIN_M_S} m/s at t = {solver.t:.1f} s: the ship has stopped, and "
                    f"the ABS model is valid only for u > 0 (no astern motion); the simulation ends here")
        solver.h_abs = max(solver.h_abs, h_abs)  # a step cut short by the stop does not shrink the next
        if bound < (sample + 1) * dt and bound < duration:  # the ramp ended: the gear stops at the command
            solver.y[6] = command
            continue
        if bound >= duration:
            break
        sample += 1
        command = command_at(solver.t, solver.y)
        if math.isinf(rate_max):
            solver.y[6] = command
    trajectory = Trajectory()
    trajectory.pieces.append((0.0, float(solver.t), OdeSolution(ts, interpolants)))
    return trajectory


def _autopilot_metrics(ship, model, trajectory, u_c, target, limit, duration):
    """Return the autopilot's metrics (numbers only) from its trajectory."""
    times, states = trajectory.states_at(np.linspace(0.9 * duration, duration, 201))
    u, v, r, psi, delta = states[:, 0], states[:, 1], states[:, 2], states[:, 5], states[:, 6]
    error = (psi - target + math.pi) % (2 * math.pi) - math.pi
    mean = states.mean(axis=0)
    extra, wind_part = extra_thrust_n(model, mean, u_c)
    resistance = reference_resistance(ship, float(mean[0]))
    speed = float(np.hypot(u, v).mean())
    metrics = {
        "heading_error_deg": math.degrees(float(np.abs(error).max())),
        "steady_rudder_deg": math.degrees(float(delta.mean())),
        "steady_drift_deg": math.degrees(float(np.arctan2(-v, u).mean())),
        "steady_ground_drift_deg": _ground_drift_deg(model, states),
        "steady_yaw_rate_deg_s": math.degrees(float(r.mean())),
        "steady_speed_kn": speed / KNOT_M_S,
        "speed_loss_pct": 100.0 * (1.0 - speed / u_c),
        "extra_thrust_n": extra,
        "extra_thrust_pct": 100.0 * extra / resistance,
        "wind_surge_load_pct": 100.0 * wind_part / resistance,
        "rudder_at_limit_pct": 100.0 * float(np.mean(np.abs(delta) >= limit - 1e-9)),
        "overshoot_deg": math.nan,
        "settling_time_s": math.nan,
    }
    if target != 0.0:
        metrics.update(_course_change_metrics(trajectory, target, duration))
    return metrics


def _ground_drift_deg(model, states):
    """Return the mean angle (deg) from the track over ground to the heading (positive: set to port)."""
    cn, ce = (model.current_n, model.current_e) if isinstance(model, EnvironmentModel) else (0.0, 0.0)
    u, v, psi = states[:, 0], states[:, 1], states[:, 5]
    ug = u + cn * np.cos(psi) + ce * np.sin(psi)
    vg = v - cn * np.sin(psi) + ce * np.cos(psi)
    return math.degrees(float(np.arctan2(-vg, ug).mean()))


def _course_change_metrics(trajectory, target, duration):
    """Return overshoot (deg past the new heading) and settling time (s) of a course change from 0."""
    side = math.copysign(1.0, target)
    t, states = trajectory.states_at(np.arange(0.0, duration, 0.5))
    past = side * (states[:, 5] - target)
    band = SETTLING_BAND * abs(target)
    outside = np.flatnonzero(np.abs(states[:, 5] - target) > band)
    if len(outside) == 0:
        settling = 0.0
    elif outside[-1] == len(t) - 1:
        settling = math.nan  # not settled within the run
    else:
        k = outside[-1]  # the last exit from the band lies between samples k and k+1: locate it
        level = target + band * math.copysign(1.0, states[k, 5] - target)
        settling = brentq(lambda s: trajectory.state_at(s)[5] - level, t[k], t[k + 1], xtol=1e-6)
    return {"overshoot_deg": math.degrees(max(float(past.max()), 0.0)), "settling_time_s": float(settling)}


def holds_heading(result: TrialResult, tolerance_deg: float = HOLD_TOLERANCE_DEG) -> tuple[bool, str]:
    """Return (True, text) if an autopilot run held its heading within tolerance_deg, else (False, why).

    Parameters
    ----------
    result : TrialResult
        An :func:`autopilot_test` run.
    tolerance_deg : float, optional
        The largest heading error allowed over the last tenth of the run, in deg; default 0.5.

    Returns
    -------
    tuple of (bool, str)
        The verdict and a sentence saying it (with the reason when the heading is not held).
    """
    m = result.metrics
    error = m["heading_error_deg"]
    if error <= tolerance_deg:
        return True, f"holds the heading within {error:.3f} deg (tolerance {tolerance_deg:g} deg)"
    if m["rudder_at_limit_pct"] > 50.0:
        return False, (f"cannot hold the heading: the rudder is at its limit {m['rudder_at_limit_pct']:.0f} % of "
                       f"the last tenth of the run and the error is {error:.2f} deg")
    return False, (f"does not hold the heading within {tolerance_deg:g} deg: error {error:.2f} deg over the last "
                   f"tenth of the run (a longer duration_s or other gains may settle it)")
