"""The naive reference of the benchmark: the circle and the zig-zag as a first version writes them.

The yardstick timed in the same run as the library's trials, so that a ratio survives a loaded
machine: the same model, ship and tolerances, but the textbook way - the mass matrix solved and the
force polynomial evaluated from the ship's record on every call (numpy throughout), the steering gear
inside the right-hand side (a clipped ramp, no phase boundary at its end), one ``solve_ivp`` per
rudder command with ``t_eval`` every second, and the zig-zag's overshoots read from those samples.
Its metrics are compared with the library's only to show that it computes the same trial.
"""
import math

import numpy as np
from scipy.integrate import solve_ivp

from maneuverlib import knots_to_m_s
from maneuverlib.abs_model import hull_forces, mass_matrix
from maneuverlib.geometry import turning_geometry
from maneuverlib.units import DEFAULT_RUDDER_RATE_DEG_S

RTOL, ATOL = 1e-6, 1e-8


def _rhs(t, y, ship, u_c, gear):
    """Return d(state)/dt: forces and mass matrix from the ship on every call, the gear's ramp here."""
    u, v, r, _, _, psi, _ = y
    t0, delta0, command, rate = gear
    ramp_end = t0 + abs(command - delta0) / rate
    delta = command if t >= ramp_end else delta0 + math.copysign(rate, command - delta0) * (t - t0)
    fx, fy, fn = hull_forces(ship, u, v, r, delta, u_c)
    m = ship.mass_kg
    accel = np.linalg.solve(mass_matrix(ship), np.array([fx + m * v * r, fy - m * u * r, fn]))
    delta_dot = 0.0 if t >= ramp_end else math.copysign(rate, command - delta0)
    return np.array([accel[0], accel[1], accel[2], u * math.cos(psi) - v * math.sin(psi),
                     u * math.sin(psi) + v * math.cos(psi), r, delta_dot])


def _solve(ship, y0, t0, t1, u_c, command, rate, events=None):
    """Return solve_ivp's result of one rudder command from t0 to t1, sampled every second."""
    t_eval = np.arange(math.ceil(t0), t1, 1.0)
    gear = (t0, y0[6], command, rate)
    return solve_ivp(_rhs, (t0, t1), y0, args=(ship, u_c, gear), t_eval=t_eval, events=events,
                     rtol=RTOL, atol=ATOL)


def circle(ship, duration_s, speed_kn=15.0, rudder_deg=35.0, execute_s=60.0):
    """Return the turning circle's advance, transfer and tactical diameter (m) and times to 90/180 deg."""
    u_c, rate = knots_to_m_s(speed_kn), math.radians(DEFAULT_RUDDER_RATE_DEG_S)
    straight = _solve(ship, [u_c, 0, 0, 0, 0, 0, 0.0], 0.0, execute_s, u_c, 0.0, rate)
    y_e = straight.y[:, -1]
    x_e, yy_e, psi_e = y_e[3], y_e[4], y_e[5]
    turn = -1.0 if rudder_deg > 0 else 1.0

    def turned(angle):
        def event(t, y, *args):
            return y[5] - (psi_e + turn * math.radians(angle))
        return event

    run = _solve(ship, y_e, execute_s, duration_s, u_c, math.radians(rudder_deg), rate,
                 events=[turned(90), turned(180)])
    (t90, s90), (t180, s180) = [(te[0], ye[0]) for te, ye in zip(run.t_events, run.y_events)]
    metrics = turning_geometry(x_e, yy_e, psi_e, s90[3], s90[4], s180[3], s180[4], turn)
    metrics.update(time_to_90_s=t90 - execute_s, time_to_180_s=t180 - execute_s)
    return metrics


def zigzag(ship, speed_kn=15.0, rudder_deg=10.0, heading_deg=10.0, reversals=4):
    """Return the zig-zag's overshoots (deg, from the 1 s samples) and reversal times (s)."""
    u_c, rate = knots_to_m_s(speed_kn), math.radians(DEFAULT_RUDDER_RATE_DEG_S)
    check = math.radians(heading_deg)
    y, t, side, command = np.array([u_c, 0, 0, 0, 0, 0, 0.0]), 0.0, -1.0, math.radians(rudder_deg)
    headings, reversal_times = [], []
    for _ in range(reversals):
        def reached(t, y, *args, target=side * check):
            return y[5] - target
        reached.terminal = True
        run = _solve(ship, y, t, t + 2000.0, u_c, command, rate, events=[reached])
        headings.append(run.y[5])
        t, y = run.t_events[0][0], run.y_events[0][0]
        reversal_times.append(t)
        command, side = -command, -side
    # the last reversal's run, to the heading's extreme (the yaw rate passes zero)
    def extreme(t, y, *args):
        return y[2]
    extreme.terminal = True
    run = _solve(ship, y, t, t + 2000.0, u_c, command, rate, events=[extreme])
    headings.append(run.y[5])
    overshoots = [math.degrees(np.max(np.abs(h)) - check) for h in headings[1:]]
    return {"overshoots_deg": overshoots, "reversal_times_s": reversal_times}
