"""What every simulated trial starts from: validated inputs, the prepared model (in an environment,
if one is given), the straight-ahead state, and the one-line message of a turn that failed.

Shared by :mod:`maneuverlib.maneuvers`, :mod:`maneuverlib.crash_stop`,
:mod:`maneuverlib.stability_trials` and :mod:`maneuverlib.autopilot`.
"""
import functools
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from . import validate
from .abs_model import Model, prepare
from .environment import Environment, EnvironmentModel, environment_or_none, prepare_in
from .rudder import SteeringGear
from .ship import Ship, ship_or_default
from .simulate import Trajectory
from .steady_turn import neutral_rudder
from .units import knots_to_m_s, rudder_range_text


@functools.lru_cache(maxsize=16)
def _prepared(ship):
    """Return prepare(ship), once per ship: inverting the mass matrix was about 2 % of a turning circle."""
    return prepare(ship)


def trial_setup(ship: Ship | None, speed_kn: float, rate_deg_s: float | None,
                environment: Environment | None = None) -> tuple[Ship, Model | EnvironmentModel, float, SteeringGear]:
    """Return (ship, model, u_c in m/s, gear) after validating the common trial inputs; the model
    is in the environment (a current, a wind) when one is given (docs/model.md §15)."""
    ship = ship_or_default(ship)
    speed = validate.speed_kn("speed_kn", speed_kn)
    gear = SteeringGear(rate_deg_s=rate_deg_s)
    model = prepare_in(_prepared(ship), environment_or_none(environment, speed))
    return ship, model, knots_to_m_s(speed), gear


def environment_setting(environment: Environment | None) -> dict[str, Any]:
    """Return {"environment": environment} for a trial's settings, or {} in calm conditions."""
    return {} if environment is None else {"environment": environment}


def l_over_v_s(ship: Ship, u_c: float) -> float:
    """Return L/V in s: the time to sail one ship length at u_c (m/s)."""
    return ship.L_m / u_c


def turn_failure(ship: Ship, speed_kn: float, rudder_deg: float, wanted: float, turned_deg: float, target_deg: float,
                 elapsed_s: float, l_over_v: float, what: str) -> str:
    """Return the message of a turn that did not reach target_deg: the wrong side (with the neutral
    rudder) or too slow. ``wanted`` is -1 for port, +1 starboard; turned_deg is signed to that side."""
    side = side_name(wanted)
    try:
        neutral = neutral_rudder(ship, speed_kn).rudder_deg if turned_deg < 0 else None
    except (RuntimeError, ValueError):  # e.g. a variant without rudder forces has no neutral rudder
        neutral = None
    if neutral is not None:
        bound = f"{'>' if wanted < 0 else '<'} {neutral:+.2f} deg"
        if (rudder_deg - neutral) * -wanted > 0:  # positive rudder turns to port (wanted = -1)
            return (f"with {rudder_deg:+g} deg rudder the ship turns to {side_name(-wanted)}: it is "
                    f"course-unstable, and this rudder, only {abs(rudder_deg - neutral):.2f} deg to {side} "
                    f"of the neutral rudder {neutral:+.2f} deg, cannot turn it to {side}; use a larger "
                    f"|rudder_deg| ({what})")
        return (f"with {rudder_deg:+g} deg rudder the ship turns to {side_name(-wanted)}: the neutral rudder "
                f"is {neutral:+.2f} deg, so a {side} turn needs rudder_deg {bound} ({what})")
    if turned_deg < 0:  # it turned the other way, and no rudder within the limits holds it straight
        return (f"with {rudder_deg:+g} deg rudder the ship turned {-turned_deg:.1f} deg to {side_name(-wanted)}, not "
                f"to {side}, in {elapsed_s:.0f} s ({elapsed_s / l_over_v:.0f} L/V): no rudder angle holds this "
                f"ship on a straight course (no neutral rudder; are its rudder derivatives Yd, Nd zero?), "
                f"so no rudder turns it to {side} ({what})")
    return (f"the heading changed only {turned_deg:.1f} deg of {target_deg:g} deg to {side} in "
            f"{elapsed_s:.0f} s ({elapsed_s / l_over_v:.0f} L/V) with {rudder_deg:+g} deg rudder ({what}); "
            f"a larger |rudder_deg| turns faster")


def steadiness(trajectory: Trajectory, t_end: float, window_s: float) -> tuple[float, float]:
    """Return (yaw-rate change, speed change) over [t_end - window_s, t_end], each as a fraction of
    its value at t_end: (max - min) / |final| of r and of U = sqrt(u^2 + v^2)."""
    _, states = trajectory.states_at(np.linspace(max(t_end - window_s, trajectory.pieces[0][0]), t_end, 201))
    r, speed = states[:, 2], np.hypot(states[:, 0], states[:, 1])
    r_change = np.ptp(r) / abs(r[-1]) if r[-1] != 0 else math.inf
    return float(r_change), float(np.ptp(speed) / speed[-1])


def turning_command(gear: SteeringGear, rudder_deg: float, trial: str) -> tuple[float, float]:
    """Return (command in rad, turn): turn = -1 for a port turn (heading decreasing), +1 starboard."""
    command = gear.command_rad(rudder_deg)
    if command == 0:
        raise validate.InputError(f"rudder_deg must not be 0 for {trial} (the limits are "
                         f"{rudder_range_text(gear.max_rudder_deg)}, without 0)")
    return command, (-1.0 if command > 0 else 1.0)  # positive rudder turns to port


def side_name(turn: float) -> str:
    """Return "port" for turn = -1 (heading decreasing) and "starboard" for +1."""
    return "port" if turn < 0 else "starboard"


def initial_state(u_c: float) -> np.ndarray:
    """Return the state of a ship running straight ahead at u = u_c, rudder amidships."""
    return np.array([u_c, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])


def heading_change(psi_ref: float, turn: float, angle_deg: float) -> Callable[[float, np.ndarray], float]:
    """Return fn(t, state) that crosses zero when the heading has turned angle_deg to the turn side."""
    target = psi_ref + turn * math.radians(angle_deg)
    return lambda t, y: y[5] - target
