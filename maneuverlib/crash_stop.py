"""The crash stop (docs/model.md §9): full astern from the approach, followed until the ship is at rest."""
import functools

from . import validate
from .docstrings import shared_doc
from .environment import Environment, through_water
from .results import TrialResult, mark_at
from .ship import Ship
from .simulate import ATOL, RTOL, U_MIN_M_S, Phase, Trajectory, run_phase
from .trial_base import environment_setting, initial_state, l_over_v_s, trial_setup
from .units import MAX_SPEED_KN, MIN_SPEED_KN, knots_to_m_s

CRASH_STOP_LIMIT_LV = 3000.0   # counted with the slower of approach and astern speed
# Largest step of the crash stop, in units of U_MIN L / V^2 (the time a deceleration of V^2 / L
# takes to remove the last U_MIN of speed, V the astern command): 0.5 s at -15 kn for the VLCC;
# shorter steps for a stronger astern command, longer ones for a weaker one.
CRASH_STOP_STEP = 8.5


@shared_doc
def crash_stop_test(ship: Ship | None = None, speed_kn: float = 15.0, astern_command_kn: float = -15.0,
                    rtol: float = RTOL, atol: float = ATOL, environment: Environment | None = None) -> TrialResult:
    """Return a TrialResult of a crash stop: at t = 0 the command speed jumps to astern_command_kn.

    The run ends when the surge speed falls to the model's validity limit (u -> 0): the ABS model
    knows no astern motion, so the stop is followed up to that instant and no further.

    Parameters
    ----------
    {{ship}}
    {{speed_kn}}
    astern_command_kn : float, optional
        The astern command speed in knots, -30 to -0.5; default -15.
    {{tolerances}}
    {{environment}}

    Returns
    -------
    TrialResult
        ``kind`` "crash_stop"; ``metrics``: ``track_reach_m`` (path length), ``head_reach_m``
        (along the approach heading), ``lateral_deviation_m`` and ``time_to_stop_s``; ``marks``:
        ``stopped``.

    Raises
    ------
    {{trial_raises}}

    Examples
    --------
    >>> from maneuverlib import crash_stop_test
    >>> round(crash_stop_test().metrics["track_reach_m"])
    1928
    """
    ship, model, u_c, gear = trial_setup(ship, speed_kn, None, environment)
    astern = validate.in_range("astern_command_kn", astern_command_kn, -MAX_SPEED_KN, -MIN_SPEED_KN, "kn")
    rtol, atol = validate.tolerances(rtol, atol)
    # The limit follows the slower of the two speeds; near rest (u << |u_c|) the deceleration
    # scales with the astern command's square, and so does the step that cannot overshoot u = 0.
    astern_m_s = knots_to_m_s(-astern)
    trajectory = Trajectory()
    # Short steps: no stage of an integrator step may reach u <= 0 before the rest event fires.
    phase = Phase(CRASH_STOP_LIMIT_LV * l_over_v_s(ship, min(u_c, astern_m_s)), -astern_m_s, 0.0, gear,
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
