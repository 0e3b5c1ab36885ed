"""A heading autopilot (docs/model.md §16): PID on the heading, through the rate-limited steering gear.

The controller, in the course's rudder sign (positive rudder turns to port), with the heading
error e = psi - psi_d wrapped to (-180, 180] deg:

    delta_c = Kp e + Kd r + Ki integral(e dt),   clipped to the gear's limit (35 deg)

and the integral is held while the command is clipped or the error is larger than
INTEGRATION_BAND_DEG: conditional integration (K. J. Astrom and T. Hagglund, Advanced PID Control,
ISA 2006, ch. 3.5), the anti-windup that keeps a course change from winding the integral up.
A sampled controller, as a ship's autopilot is: every ``step_s`` it sets a new command, and the
steering gear (docs/model.md §6) moves the rudder towards it at its rate.

Tuning: pole placement on the first-order Nomoto model T r' + r = K delta that notebook 03
identifies (T. I. Fossen, Handbook of Marine Craft Hydrodynamics and Motion Control, 2nd ed.,
Wiley 2021, ch. 15, motion control systems: PID pole placement for the Nomoto model). The closed loop
T psi'' + (1 - K Kd) psi' - K Kp (psi - psi_d) = 0 gets the natural frequency w_n and damping zeta:

    Kp = -T w_n^2 / K,   Kd = (1 - 2 zeta w_n T) / K,   Ki = w_n Kp / 10.

For the course-unstable VLCC T < 0: without Kd the damping term 1/T is negative whatever Kp is.
"""
import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import RK45, OdeSolution
from scipy.optimize import brentq, fsolve

from . import validate
from .abs_model import ModelValidityError, hull_forces, prepare
from .environment import EnvironmentModel
from .linear import nomoto
from .results import TrialResult
from .ship import ship_or_default
from .sideslip import reference_resistance
from .simulate import ATOL, RTOL, U_MIN_M_S, StepOutput, Trajectory
from .trial_base import environment_setting, initial_state, trial_setup
from .units import DEFAULT_RUDDER_RATE_DEG_S, KNOT_M_S, knots_to_m_s
from .wind import wind_loads

# Fossen recommends 0.8 <= zeta <= 1; w_n sets how fast the heading answers. At 0.03 rad/s the
# VLCC at 15 kn gets Kp = 6 (6 deg of rudder per deg of error): course changes of 20 and 90 deg
# settle in about 300 s with overshoots under 0.5 deg, and the gear's rate keeps up.
DEFAULT_NATURAL_FREQUENCY_RAD_S = 0.03
DEFAULT_DAMPING = 1.0
DEFAULT_STEP_S = 2.0  # the controller's sampling period: w_n * step = 0.06, fast against the loop
# The integral acts only within this heading error: a 3 deg band left course changes with
# overshoots of 0.1-0.35 deg; integrating all along a 20 deg change overshot by 2.4 deg.
INTEGRATION_BAND_DEG = 3.0
INTEGRATION_BAND_RAD = math.radians(INTEGRATION_BAND_DEG)
SETTLING_BAND = 0.02  # settled within 2 % of the heading change, as python-control's step_info
TARGET_HEADING_RANGE_DEG = (-180.0, 180.0)
FREQUENCY_RANGE_RAD_S = (1e-3, 0.5)
DAMPING_RANGE = (0.1, 3.0)
STEP_RANGE_S = (0.1, 30.0)
HOLD_TOLERANCE_DEG = 0.5  # the course-keeping test: the heading held within this


@dataclass(frozen=True)
class PIDGains:
    """Gains of the heading PID in the course's sign: rudder (rad) per heading error (rad), per
    yaw rate (rad/s) and per integral of the error (rad s)."""

    kp: float
    kd_s: float
    ki_per_s: float


def nomoto_gains(ship=None, speed_kn=15.0, natural_frequency_rad_s=DEFAULT_NATURAL_FREQUENCY_RAD_S,
                 damping=DEFAULT_DAMPING):
    """Return the PIDGains placing the closed loop of the first-order Nomoto model at w_n, zeta."""
    ship = ship_or_default(ship)
    speed = knots_to_m_s(validate.speed_kn("speed_kn", speed_kn))
    wn = validate.in_range("natural_frequency_rad_s", natural_frequency_rad_s, *FREQUENCY_RANGE_RAD_S, "rad/s")
    zeta = validate.in_range("damping", damping, *DAMPING_RANGE)
    constants = nomoto(ship).in_seconds(speed, ship.L_m)
    K, T = constants.K_per_s, constants.T_s
    kp = -T * wn**2 / K
    return PIDGains(kp=kp, kd_s=(1.0 - 2.0 * zeta * wn * T) / K, ki_per_s=wn * kp / 10.0)


def closed_loop_poles(ship=None, speed_kn=15.0, gains=None, order=1):
    """Return the roots (1/s) of the PD loop on Nomoto's model of the given order (1 or 2).

    First order: T s^2 + (1 - K Kd) s - K Kp = 0. Second order, r/delta = K (1 + T3 s) /
    ((1 + T1 s)(1 + T2 s)): T1 T2 s^3 + (T1 + T2 - K Kd T3) s^2 + (1 - K Kp T3 - K Kd) s - K Kp = 0.
    """
    ship = ship_or_default(ship)
    gains = nomoto_gains(ship, speed_kn) if gains is None else _check_gains(gains)
    order = validate.integer("order", order, 1, 2)
    c = nomoto(ship).in_seconds(knots_to_m_s(validate.speed_kn("speed_kn", speed_kn)), ship.L_m)
    K, kp, kd = c.K_per_s, gains.kp, gains.kd_s
    if order == 1:
        return np.roots([c.T_s, 1.0 - K * kd, -K * kp])
    return np.roots([c.T1_s * c.T2_s, c.T1_s + c.T2_s - K * kd * c.T3_s, 1.0 - K * kp * c.T3_s - K * kd, -K * kp])


def pid_step(gains, error_rad, yaw_rate_rad_s, integral_rad_s, dt_s, limit_rad):
    """Return (command in rad, next integral in rad s): one step of the clipped PID, no wind-up."""
    command = gains.kp * error_rad + gains.kd_s * yaw_rate_rad_s + gains.ki_per_s * integral_rad_s
    if abs(command) >= limit_rad:
        return math.copysign(limit_rad, command), integral_rad_s
    if abs(error_rad) > INTEGRATION_BAND_RAD:
        return command, integral_rad_s
    return command, integral_rad_s + error_rad * dt_s


def wrap_rad(angle):
    """Return angle (rad) wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _check_gains(gains):
    """Return gains, or raise InputError unless it is a PIDGains of finite numbers."""
    if not isinstance(gains, PIDGains):
        raise validate.InputError(f"gains must be a PIDGains(kp, kd_s, ki_per_s) or None, got {validate.shown(gains)}")
    for name in ("kp", "kd_s", "ki_per_s"):
        validate.in_range(f"gains.{name}", getattr(gains, name), -1e6, 1e6)
    return gains


def autopilot_test(ship=None, speed_kn=15.0, heading_deg=0.0, duration_s=1000.0, environment=None,
                   gains=None, natural_frequency_rad_s=DEFAULT_NATURAL_FREQUENCY_RAD_S,
                   damping=DEFAULT_DAMPING, rate_deg_s=DEFAULT_RUDDER_RATE_DEG_S, step_s=DEFAULT_STEP_S,
                   controller=pid_step, sample_s=1.0, rtol=RTOL, atol=ATOL):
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
    """
    ship, model, u_c, gear = trial_setup(ship, speed_kn, rate_deg_s, environment)
    target_deg = validate.in_range("heading_deg", heading_deg, *TARGET_HEADING_RANGE_DEG, "deg")
    duration = validate.in_range("duration_s", duration_s, 60.0, validate.DURATION_RANGE_S[1], "s")
    dt = validate.in_range("step_s", step_s, *STEP_RANGE_S, "s")
    validate.sample_s("sample_s", sample_s, duration)
    rtol, atol = validate.tolerances(rtol, atol)
    gains = _check_gains(nomoto_gains(ship, speed_kn, natural_frequency_rad_s, damping) if gains is None else gains)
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


def extra_thrust_n(model, state, u_c):
    """Return (extra thrust, wind's share) in N at a state: the surge force that the drift, the rudder
    and the wind take from the ship, against a straight run at the same u and propeller setting."""
    ship = model.ship
    u, v, r, delta = (float(x) for x in (state[0], state[1], state[2], state[6]))
    straight = hull_forces(ship, u, 0.0, 0.0, 0.0, u_c)[0]
    actual = hull_forces(ship, u, v, r, delta, u_c)[0] + ship.mass_kg * v * r
    wind_x = model.wind_body_loads(state)[0] if isinstance(model, EnvironmentModel) and model.loads else 0.0
    return float(straight - actual - wind_x), float(-wind_x)


@dataclass(frozen=True)
class SteadyCourse:
    """A straight course held in a steady wind and current (r = 0): the state and what holds it."""

    u_m_s: float
    v_m_s: float
    rudder_deg: float
    command_speed_kn: float
    wind_kn: float
    extra_thrust_n: float
    resistance_n: float

    @property
    def drift_deg(self):
        """The drift angle atan2(-v, u) in deg (positive: drifting to port)."""
        return math.degrees(math.atan2(-self.v_m_s, self.u_m_s))

    @property
    def speed_kn(self):
        """The speed through the water in kn."""
        return math.hypot(self.u_m_s, self.v_m_s) / KNOT_M_S

    @property
    def extra_thrust_pct(self):
        """The extra thrust in % of the resistance R at u (as notebook 05 measures its penalty)."""
        return 100.0 * self.extra_thrust_n / self.resistance_n


def _accelerations(model, u, v, delta, psi, u_c):
    """Return (u_dot, v_dot, r_dot) of model at r = 0 and heading psi (rad)."""
    return model.rhs(0.0, np.array([u, v, 0.0, 0.0, 0.0, psi, delta]), u_c, 0.0)[:3]


def _solve(residual, guess, what):
    """Return fsolve's solution of residual from guess, or raise InputError naming what failed."""
    try:
        solution, _, ok, message = fsolve(residual, guess, full_output=True, xtol=1e-12)
    except ModelValidityError:  # the iteration went astern: no straight course ahead exists nearby
        ok, message = 0, "the search reached u <= 0, where the model ends"
    if ok != 1 or max(abs(x) for x in residual(solution)) > 1e-6:
        raise validate.InputError(f"no steady straight course found ({what}): {message}")
    return solution


def steady_course(ship=None, speed_kn=15.0, heading_deg=0.0, environment=None):
    """Return the SteadyCourse at command speed_kn on heading_deg in environment (solved, not simulated)."""
    ship, model, u_c, _ = trial_setup(ship, speed_kn, None, environment)
    psi = math.radians(validate.in_range("heading_deg", heading_deg, *TARGET_HEADING_RANGE_DEG, "deg"))
    scale = np.array([100 / u_c, 100 / u_c, 100 * ship.L_m / u_c])

    def residual(x):
        return list(_accelerations(model, x[0] * u_c, x[1] * u_c, x[2], psi, u_c) * scale)

    x = _solve(residual, [1.0, 0.0, 0.0], f"speed_kn = {speed_kn!r}, heading_deg = {heading_deg!r}")
    u, v, delta = x[0] * u_c, x[1] * u_c, x[2]
    state = np.array([u, v, 0.0, 0.0, 0.0, psi, delta])
    wind = 0.0 if environment is None else environment.wind_kn
    return SteadyCourse(u, v, math.degrees(delta), speed_kn, wind, extra_thrust_n(model, state, u_c)[0],
                        reference_resistance(ship, u))


def wind_for_drift(ship=None, speed_kn=15.0, drift_deg=15.0, wind_from_deg=90.0):
    """Return the SteadyCourse of a ship heading north at u = speed_kn with drift_deg of drift, held
    by a true wind from wind_from_deg: the wind speed, rudder and propeller command solved for.

    As in notebook 05 the drift is set by v = -u tan(drift). The wind found may exceed any wind at
    sea (environment.MAX_WIND_KN): it is what the wind-load model says, not a trial's input.
    """
    ship = ship_or_default(ship)
    u = knots_to_m_s(validate.speed_kn("speed_kn", speed_kn))
    beta = math.radians(validate.in_range("drift_deg", drift_deg, -30.0, 30.0, "deg"))
    frm = math.radians(validate.in_range("wind_from_deg", wind_from_deg, 0.0, 360.0, "deg"))
    v = -u * math.tan(beta)
    base, loads = prepare(ship), wind_loads(ship)
    scale = np.array([100 / u, 100 / u, 100 * ship.L_m / u])

    def model_for(wind_m_s):
        return EnvironmentModel(base=base, current_n=0.0, current_e=0.0, wind_n=-wind_m_s * math.cos(frm),
                                wind_e=-wind_m_s * math.sin(frm), loads=loads)

    def residual(x):
        return list(_accelerations(model_for(x[0] * u), u, v, x[1], 0.0, x[2] * u) * scale)

    what = f"drift_deg = {drift_deg!r} at speed_kn = {speed_kn!r} with the wind from {wind_from_deg!r} deg"
    x = _solve(residual, [5.0, 0.0, 1.05], what)
    wind_m_s, delta, u_c = x[0] * u, x[1], x[2] * u
    state = np.array([u, v, 0.0, 0.0, 0.0, 0.0, delta])
    return SteadyCourse(u, v, math.degrees(delta), u_c / KNOT_M_S, wind_m_s / KNOT_M_S,
                        extra_thrust_n(model_for(wind_m_s), state, u_c)[0], reference_resistance(ship, u))


def holds_heading(result, tolerance_deg=HOLD_TOLERANCE_DEG):
    """Return (True, text) if an autopilot run held its heading within tolerance_deg, else (False, why)."""
    m = result.metrics
    error = m["heading_error_deg"]
    if error <= tolerance_deg:
        return True, f"holds the heading within {error:.3f} deg (tolerance {tolerance_deg:g} deg)"
    if m["rudder_at_limit_pct"] > 50.0:
        return False, (f"cannot hold the heading: the rudder is at its limit {m['rudder_at_limit_pct']:.0f} % of "
                       f"the last tenth of the run and the error is {error:.2f} deg")
    return False, (f"does not hold the heading within {tolerance_deg:g} deg: error {error:.2f} deg over the last "
                   f"tenth of the run (a longer duration_s or other gains may settle it)")

