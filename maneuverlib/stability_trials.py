"""Course-stability trials by simulation (docs/model.md §11): direct and reverse spiral, pull-out.

The trials measure the steady-turn curve (:mod:`maneuverlib.steady_turn`) as it is measured at sea:

- the direct (Dieudonne) spiral steps the rudder and waits for a steady yaw rate; it follows the
  stable branches and jumps between them at the folds, drawing a hysteresis loop;
- the reverse (Bech) spiral holds a commanded yaw rate with a controller and records the mean
  rudder; it also maps the unstable middle branch;
- the pull-out puts the rudder amidships after a steady turn and follows the yaw rate to its limit.

Each returns a :class:`~maneuverlib.results.TrialResult` whose ``points`` is the table of measured
points. Sign convention as everywhere in the course: positive rudder turns to port, so ``r < 0``.
"""
import math
from collections.abc import Sequence

import numpy as np
import pandas as pd

from . import validate
from .docstrings import shared_doc
from .environment import Environment
from .results import TrialResult, mark_at
from .ship import Ship
from .simulate import ATOL, RTOL, Phase, Trajectory, run_phase
from .steady_hold import STEADY_TOL_PRIME, hold_until_steady, is_steady, steadiness
from .steady_turn import AUTO_LIMIT_DEG_S
from .trial_base import environment_setting, initial_state, trial_setup
from .units import DEFAULT_RUDDER_RATE_DEG_S

# What the module offers: its trials, their defaults, and (from steady_hold) the steadiness rule.
__all__ = ["spiral_test", "pullout_test", "reverse_spiral_test", "default_reverse_rates_deg_s", "is_steady",
           "steadiness", "DEFAULT_SPIRAL_STEPS_DEG", "DEFAULT_REVERSE_RATES_DEG_S", "DEFAULT_GAIN_S",
           "DEFAULT_INTEGRAL_TIME_S"]

# Two legs of a direct spiral that differ by more than this in r' at one rudder angle are on
# different branches: 50 times the steadiness tolerance, far below any branch-to-branch distance.
HYSTERESIS_PRIME = 50 * STEADY_TOL_PRIME

# The reverse spiral's PI controller and its settling rule, in L/V (300 s, 150 s and 10 s at 15 kn).
# Higher gains (11 L/V / 2.2 L/V and up) start a limit cycle with the rate-limited gear on the
# unstable branch.
DEFAULT_GAIN_LV = 6.6
DEFAULT_INTEGRAL_TIME_LV = 3.3
DEFAULT_CONTROLLER_STEP_LV = 0.22
# The same controller in seconds, as it was given at 15 kn (notebook 09's autopilot starts from it).
DEFAULT_GAIN_S = 300.0
DEFAULT_INTEGRAL_TIME_S = 150.0
REVERSE_TOL_PRIME = 1.6e-3  # the yaw rate stays this close to its target over the window (r')
REVERSE_RUDDER_SETTLE_DEG = 0.01  # and the window's mean rudder moves less than this
REFERENCE_SPEED_KN = 15.0  # the speed at which DEFAULT_REVERSE_RATES_DEG_S are given

DEFAULT_SPIRAL_STEPS_DEG = (10.0, 8.0, 6.0, 5.0, 4.5, 4.0, 3.5, 3.0, 2.5, 2.0, 1.5, 1.0, 0.5, 0.0, -0.5,
                            -1.0, -1.5, -2.0, -2.5, -3.0, -3.5, -4.0, -4.5, -5.0, -5.5, -6.0, -8.0, -10.0)
DEFAULT_REVERSE_RATES_DEG_S = tuple(np.round(np.arange(-0.28, 0.2801, 0.04), 2))


def _steady_row(leg: str, rudder_deg: float, state: np.ndarray, held: float, steady: bool) -> dict:
    """Return one row of a spiral's points: the steady turn at the end of a hold."""
    u, v, r = state[0], state[1], state[2]
    return {"leg": leg, "rudder_deg": float(rudder_deg), "r_deg_s": math.degrees(r), "u_m_s": float(u),
            "v_m_s": float(v), "speed_m_s": math.hypot(u, v), "drift_deg": math.degrees(math.atan2(-v, u)),
            "hold_s": float(held), "steady": bool(steady)}


@shared_doc
def spiral_test(ship: Ship | None = None, speed_kn: float = 15.0,
                rudder_steps_deg: Sequence[float] = DEFAULT_SPIRAL_STEPS_DEG,
                rate_deg_s: float | None = DEFAULT_RUDDER_RATE_DEG_S, window_s: float | None = None,
                tol_deg_s: float | None = None, max_hold_s: float | None = None, sample_s: float = 5.0,
                rtol: float = RTOL, atol: float = ATOL, environment: Environment | None = None) -> TrialResult:
    """Return a TrialResult of the direct (Dieudonne) spiral.

    From the straight course the rudder goes to the first of ``rudder_steps_deg`` (one extreme) and
    is held until the turn is steady; then it steps through the sequence to the other extreme
    ("down" leg) and back ("up" leg). Each step is held until the yaw rate is steady: it stayed
    within ``tol_deg_s`` over the whole of the last ``window_s`` seconds. The defaults (None) are in
    the ship's own time, the same at every speed: 6.6 L/V and 1.6e-4 in r' = r L / V (0.0002 deg/s
    over 300 s at 15 kn). A step not steady after ``max_hold_s`` (default 450 L/V) is kept with
    ``steady = False`` and counted in the metric ``unsteady_points``. ``points`` holds, per step,
    the leg, the rudder, the steady yaw rate, speed and drift, and the time the step took.

    The loop is the range of rudder angles where the two legs disagree (by more than 0.008 in r'):
    there the ship keeps turning to the side it came from. Metrics: ``jump_rudder_down_deg`` and
    ``jump_rudder_up_deg``, the rudder angles at which the yaw rate jumped to the other side on the
    way down and on the way up (each within one step past its fold; NaN without a loop);
    ``loop_width_deg``, their distance (0 without a loop); ``loop_height_deg_s``, the difference
    of the two legs' yaw rates at zero rudder (NaN if the sequence misses 0); ``total_time_s``;
    and the point lists ``rudder_deg``, ``yaw_rate_deg_s`` (both legs, in trial order).

    Parameters
    ----------
    {{ship}}
    {{speed_kn}}
    rudder_steps_deg : sequence of float, optional
        At least 3 rudder angles in deg (positive to port, within +-35), strictly falling or rising,
        from one extreme to the other; default 10 to -10 deg, finer near zero.
    {{hold_settings}}

    Returns
    -------
    TrialResult
        ``kind`` "spiral"; ``points`` one row per step; ``metrics`` as above; ``marks``
        ``jump_down``, ``jump_up``.

    Raises
    ------
    {{trial_raises}}

    Examples
    --------
    >>> from maneuverlib import spiral_test
    >>> spiral = spiral_test(speed_kn=15)
    >>> spiral.metrics["loop_width_deg"], spiral.metrics["unsteady_points"]
    (7.5, 0)
    """
    ship, model, u_c, gear = trial_setup(ship, speed_kn, rate_deg_s, environment)
    window, tol, max_hold = steadiness(ship, u_c, window_s, tol_deg_s, max_hold_s)
    steps = [float(x) for x in np.atleast_1d(rudder_steps_deg).tolist()]
    for x in steps:
        gear.command_rad(x, "rudder_steps_deg")  # each step within the rudder's limits
    diffs = np.diff(steps)
    if len(steps) < 3 or not (np.all(diffs < 0) or np.all(diffs > 0)):
        raise validate.InputError(f"rudder_steps_deg must be at least 3 angles in strictly falling or rising order "
                         f"(from one extreme to the other), got {list(steps)}")
    first, back = ("down", "up") if diffs[0] < 0 else ("up", "down")
    sequence = [(first, x) for x in steps] + [(back, x) for x in steps[-2::-1]]
    trajectory = Trajectory()
    t, state = 0.0, initial_state(u_c)
    rows, starts = [], []
    for leg, rudder in sequence:
        starts.append(t)
        t, state, held, steady = hold_until_steady(model, trajectory, t, state, u_c, math.radians(rudder), gear,
                                                    window, tol, max_hold, rtol, atol)
        rows.append(_steady_row(leg, rudder, state, held, steady))
    points = pd.DataFrame(rows)
    metrics, jump_rows = _loop_metrics(points, math.degrees(HYSTERESIS_PRIME * u_c / ship.L_m))
    marks = {}
    for leg, row in jump_rows.items():
        marks[f"jump_{leg}"] = mark_at(starts[row], trajectory.state_at(starts[row]))
    metrics.update(total_time_s=float(t), unsteady_points=int((~points["steady"]).sum()),
                   rudder_deg=points["rudder_deg"].tolist(), yaw_rate_deg_s=points["r_deg_s"].tolist())
    settings = dict(speed_kn=speed_kn, rudder_steps_deg=list(steps), rate_deg_s=rate_deg_s, window_s=window,
                    tol_deg_s=math.degrees(tol), max_hold_s=max_hold, **environment_setting(environment))
    return TrialResult("spiral", settings, trajectory.frame(sample_s), metrics, marks, L_m=ship.L_m,
                       points=points)


def _loop_metrics(points, hysteresis_deg_s):
    """Return (the loop metrics of a direct spiral's points, {leg: row index of its jump}).

    The loop is where the two legs disagree: at those rudder angles the ship kept turning to the
    side it came from. The "down" leg (rudder decreasing) jumps at the first step below that range,
    the "up" leg at the first step above it.
    """
    first = points["leg"].iloc[0]
    turn = int(np.flatnonzero(points["leg"].to_numpy() == first)[-1])  # the far extreme: on both legs
    index = {leg: {x: k for k, x in points["rudder_deg"][points["leg"] == leg].items()} for leg in ("down", "up")}
    other = "up" if first == "down" else "down"
    index[other][float(points["rudder_deg"].iloc[turn])] = turn
    r = points["r_deg_s"].to_numpy()
    both = sorted(set(index["down"]) & set(index["up"]))
    loop = [x for x in both if abs(r[index["down"][x]] - r[index["up"][x]]) > hysteresis_deg_s]
    jumps, rows = {"down": float("nan"), "up": float("nan")}, {}
    if loop:
        below = [x for x in both if x < min(loop)]
        above = [x for x in both if x > max(loop)]
        if below:
            jumps["down"] = max(below)
            rows["down"] = index["down"][jumps["down"]]
        if above:
            jumps["up"] = min(above)
            rows["up"] = index["up"][jumps["up"]]
    width = jumps["up"] - jumps["down"] if len(rows) == 2 else (float("nan") if loop else 0.0)
    height = abs(r[index["up"][0.0]] - r[index["down"][0.0]]) if 0.0 in both else float("nan")
    metrics = {"loop_width_deg": float(width), "loop_height_deg_s": float(height),
               "jump_rudder_down_deg": float(jumps["down"]), "jump_rudder_up_deg": float(jumps["up"])}
    return metrics, rows


@shared_doc
def pullout_test(ship: Ship | None = None, speed_kn: float = 15.0, rudder_deg: float = 20.0,
                 rate_deg_s: float | None = DEFAULT_RUDDER_RATE_DEG_S, window_s: float | None = None,
                 tol_deg_s: float | None = None, max_hold_s: float | None = None, sample_s: float = 5.0,
                 rtol: float = RTOL, atol: float = ATOL, environment: Environment | None = None) -> TrialResult:
    """Return a TrialResult of the pull-out test, to port (+rudder_deg) and to starboard.

    On each side the ship turns steadily with the rudder at +-|rudder_deg| (held until steady, the
    criterion and defaults of spiral_test, in the ship's own time); then the rudder returns to zero
    and the yaw rate is followed until it is steady again; ``unsteady_points`` counts the sides
    that did not become steady within ``max_hold_s``. A course-stable ship ends with r = 0 on both
    sides; an unstable one keeps a residual turn on each side. ``series`` (index t_s from the
    rudder's return, column ``side``) holds both runs; ``points`` one row per side. Metrics:
    ``residual_yaw_rate_port_deg_s``, ``residual_yaw_rate_starboard_deg_s``, their difference
    ``residual_difference_deg_s`` (an estimate of the loop height), the steady rates before the
    return and the times the decay took.

    Parameters
    ----------
    {{ship}}
    {{speed_kn}}
    rudder_deg : float, optional
        Size of the rudder angle of the turns in deg, nonzero, at most 35; default 20.
    {{hold_settings}}

    Returns
    -------
    TrialResult
        ``kind`` "pullout"; ``series``, ``points`` (one row per side) and ``metrics`` as above;
        ``marks`` ``return_port``, ``return_starboard``.

    Raises
    ------
    {{trial_raises}}

    Examples
    --------
    >>> from maneuverlib import pullout_test
    >>> pullout = pullout_test(rudder_deg=20)
    >>> round(pullout.metrics["residual_difference_deg_s"], 3)
    0.482
    """
    ship, model, u_c, gear = trial_setup(ship, speed_kn, rate_deg_s, environment)
    window, tol, max_hold = steadiness(ship, u_c, window_s, tol_deg_s, max_hold_s)
    size = abs(validate.finite("rudder_deg", rudder_deg))
    if size == 0:
        raise validate.InputError("rudder_deg must not be 0 for a pull-out (the turn before the return), "
                         f"at most {gear.max_rudder_deg:g} deg, got {rudder_deg!r}")
    gear.command_rad(size)
    frames, rows, marks, metrics = [], [], {}, {}
    for side, rudder in (("port", size), ("starboard", -size)):
        approach = Trajectory()
        t, state, held_turn, steady_turn = hold_until_steady(model, approach, 0.0, initial_state(u_c), u_c,
                                                              math.radians(rudder), gear, window, tol, max_hold,
                                                              rtol, atol)
        marks[f"return_{side}"] = mark_at(t, state)
        before = math.degrees(state[2])
        decay = Trajectory()
        t_end, state, held, steady = hold_until_steady(model, decay, t, state, u_c, 0.0, gear, window, tol,
                                                        max_hold, rtol, atol)
        frame = decay.frame(sample_s)
        frame.index = pd.Index(frame.index - t, name="t_s")
        frame["side"] = side
        frames.append(frame)
        residual = math.degrees(state[2])
        rows.append({"side": side, "rudder_deg": rudder, "r_before_deg_s": before, "r_deg_s": residual,
                     "decay_s": held, "steady": bool(steady and steady_turn)})
        metrics[f"residual_yaw_rate_{side}_deg_s"] = residual
        metrics[f"turn_yaw_rate_{side}_deg_s"] = before
        metrics[f"decay_time_{side}_s"] = float(held)
    metrics["residual_difference_deg_s"] = (metrics["residual_yaw_rate_starboard_deg_s"]
                                            - metrics["residual_yaw_rate_port_deg_s"])
    metrics["unsteady_points"] = int(sum(not row["steady"] for row in rows))
    settings = dict(speed_kn=speed_kn, rudder_deg=size, rate_deg_s=rate_deg_s, window_s=window,
                    tol_deg_s=math.degrees(tol), max_hold_s=max_hold, **environment_setting(environment))
    return TrialResult("pullout", settings, pd.concat(frames), metrics, marks, L_m=ship.L_m,
                       points=pd.DataFrame(rows))


def default_reverse_rates_deg_s(speed_kn: float) -> tuple[float, ...]:
    """Return the reverse spiral's default yaw rates (deg/s) at speed_kn: DEFAULT_REVERSE_RATES_DEG_S
    (given at 15 kn) scaled with the speed, so that they are the same turns in r' at every speed.

    Parameters
    ----------
    speed_kn : float
        Approach (command) speed in knots, 0.5 to 30 kn.

    Returns
    -------
    tuple of float
        The yaw rates in deg/s, to 4 significant digits.

    Examples
    --------
    >>> default_reverse_rates_deg_s(7.5)[:3]
    (-0.14, -0.12, -0.1)
    """
    factor = validate.speed_kn("speed_kn", speed_kn) / REFERENCE_SPEED_KN
    return tuple(float(f"{x * factor:.4g}") for x in DEFAULT_REVERSE_RATES_DEG_S)


@shared_doc
def reverse_spiral_test(ship: Ship | None = None, speed_kn: float = 15.0,
                        yaw_rates_deg_s: Sequence[float] | None = None,
                        rate_deg_s: float | None = DEFAULT_RUDDER_RATE_DEG_S, gain_s: float | None = None,
                        integral_time_s: float | None = None, controller_step_s: float | None = None,
                        window_s: float | None = None, tol_deg_s: float | None = None,
                        max_hold_s: float | None = None, sample_s: float = 5.0, rtol: float = RTOL,
                        atol: float = ATOL, environment: Environment | None = None) -> TrialResult:
    """Return a TrialResult of the reverse (Bech) spiral: the mean rudder that holds each yaw rate.

    ``yaw_rates_deg_s=None`` holds DEFAULT_REVERSE_RATES_DEG_S scaled from 15 kn to speed_kn (the
    same turns in r'). The controller's times default to the ship's own time: gain 6.6 L/V,
    integral time 3.3 L/V, step 0.22 L/V (300 s, 150 s, 10 s at 15 kn), and the band ``tol_deg_s``
    to 1.6e-3 in r' (0.002 deg/s at 15 kn). A sampled PI controller on the yaw rate steers through the
    rate-limited gear: every
    ``controller_step_s`` it sets the command ``gain_s * (e + integral(e) / integral_time_s)`` with
    ``e = r - r_target``, clipped to the rudder limit (the integral then stops: no wind-up). The
    targets are held in the given order, each starting from the last. A target is settled when over
    the last ``window_s`` the yaw rate stayed within ``tol_deg_s`` of it and the window's mean
    rudder moved less than 0.01 deg from the window before; that window's mean rudder and yaw rate
    are recorded. Metrics: the point lists ``rudder_deg``, ``yaw_rate_deg_s``, ``target_yaw_rate_deg_s``,
    ``total_time_s`` and ``unsteady_points`` (targets not settled within ``max_hold_s``).

    Parameters
    ----------
    {{ship}}
    {{speed_kn}}
    yaw_rates_deg_s : sequence of float or None, optional
        Target yaw rates in deg/s, at least one, each within +-2; None, the default, is -0.28 to
        0.28 deg/s in 0.04 steps at 15 kn, scaled with the speed.
    {{rate_deg_s}}
    gain_s, integral_time_s, controller_step_s : float or None, optional
        The PI controller's gain and integral time (s, 1 to 10^4) and sampling interval (s);
        None, the defaults, are 300 s, 150 s and 10 s at 15 kn, in the ship's own time.
    {{window_s}}
    tol_deg_s : float or None, optional
        Settled: the yaw rate stays this close (deg/s) to its target over the whole window; None,
        the default, is 1.6e-3 in r' = r L / V (0.002 deg/s at 15 kn).
    {{max_hold_s}}
    sample_s : float, optional
        Sampling interval of ``series`` in s, 0.01 to 600; default 5.
    {{tolerances}}
    {{environment}}

    Returns
    -------
    TrialResult
        ``kind`` "reverse_spiral"; ``points`` one row per target (mean yaw rate and rudder, time
        held, settled); ``metrics`` as above.

    Raises
    ------
    {{trial_raises}}

    Examples
    --------
    >>> from maneuverlib import reverse_spiral_test
    >>> reverse = reverse_spiral_test(yaw_rates_deg_s=[-0.2, 0.0, 0.2])
    >>> [round(x, 2) for x in reverse.metrics["rudder_deg"]]
    [-3.37, -0.87, 1.48]
    """
    ship, model, u_c, gear = trial_setup(ship, speed_kn, rate_deg_s, environment)
    window, tol, max_hold = steadiness(ship, u_c, window_s, tol_deg_s, max_hold_s, tol_prime=REVERSE_TOL_PRIME)
    l_over_v = ship.L_m / u_c

    def in_ship_time(name, value, default_lv, low_lv, high_lv):
        if value is None:
            return default_lv * l_over_v
        return validate.in_range(name, value, low_lv * l_over_v, high_lv * l_over_v,
                                 f"s ({low_lv:g} to {high_lv:g} L/V)")
    gain = in_ship_time("gain_s", gain_s, DEFAULT_GAIN_LV, 0.02, 200.0)
    integral_time = in_ship_time("integral_time_s", integral_time_s, DEFAULT_INTEGRAL_TIME_LV, 0.02, 200.0)
    dt = in_ship_time("controller_step_s", controller_step_s, DEFAULT_CONTROLLER_STEP_LV, 0.002, window / 4 / l_over_v)
    if yaw_rates_deg_s is None:
        yaw_rates_deg_s = default_reverse_rates_deg_s(speed_kn)
    targets = [validate.in_range("yaw_rates_deg_s", x, -AUTO_LIMIT_DEG_S, AUTO_LIMIT_DEG_S, "deg/s")
               for x in np.atleast_1d(yaw_rates_deg_s).tolist()]
    if not targets:
        raise validate.InputError("yaw_rates_deg_s must hold at least one yaw rate, got an empty sequence")
    limit = math.radians(gear.max_rudder_deg)
    per_window = max(int(round(window / dt)), 2)
    trajectory = Trajectory()
    t, state, integral = 0.0, initial_state(u_c), 0.0
    rows = []
    for target_deg in targets:
        target = math.radians(target_deg)
        start, rudders, rates, last_mean, settled, saturated = t, [], [], None, False, 0
        while t - start < max_hold:
            error = state[2] - target
            command = gain * (error + integral / integral_time)
            if abs(command) < limit:
                integral += error * dt
            else:
                command = math.copysign(limit, command)
                saturated += 1
            t, state, _ = run_phase(model, trajectory, t, state, Phase(t + dt, u_c, command, gear),
                                    rtol=rtol, atol=atol)
            rudders.append(state[6])
            rates.append(state[2])
            if len(rudders) == per_window:
                mean = float(np.mean(rudders))
                near = max(abs(x - target) for x in rates) < tol
                if near and last_mean is not None and abs(mean - last_mean) < math.radians(REVERSE_RUDDER_SETTLE_DEG):
                    settled = True
                    break
                if saturated == per_window and abs(rates[-1] - rates[0]) < tol:
                    raise validate.InputError(
                        f"yaw_rates_deg_s: the full rudder ({gear.max_rudder_deg:g} deg) holds only "
                        f"{math.degrees(rates[-1]):.3f} deg/s, not the target {target_deg:g} deg/s; "
                        f"choose yaw rates this ship can turn at")
                last_mean, rudders, rates, saturated = mean, [], [], 0
        rows.append({"target_r_deg_s": target_deg, "r_deg_s": math.degrees(float(np.mean(rates))),
                     "rudder_deg": math.degrees(float(np.mean(rudders))), "hold_s": t - start,
                     "steady": settled})
    points = pd.DataFrame(rows)
    metrics = {"rudder_deg": points["rudder_deg"].tolist(), "yaw_rate_deg_s": points["r_deg_s"].tolist(),
               "target_yaw_rate_deg_s": points["target_r_deg_s"].tolist(), "total_time_s": float(t),
               "unsteady_points": int((~points["steady"]).sum())}
    settings = dict(speed_kn=speed_kn, yaw_rates_deg_s=targets, rate_deg_s=rate_deg_s, gain_s=gain,
                    integral_time_s=integral_time, controller_step_s=dt, window_s=window,
                    tol_deg_s=math.degrees(tol), max_hold_s=max_hold, **environment_setting(environment))
    return TrialResult("reverse_spiral", settings, trajectory.frame(sample_s), metrics, L_m=ship.L_m,
                       points=points)
