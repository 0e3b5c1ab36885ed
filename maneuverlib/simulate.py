"""Time integration of the ABS model in phases of constant rudder command (scipy's solve_ivp).

A maneuver is a chain of phases. Within a phase the command is constant; the steering gear ramps
the rudder at its rate and an event ends the ramp exactly at the command, so the right-hand side is
smooth inside every call of the integrator. Crossings of interest (a heading change, a zero yaw
rate) are found by event location, never by reading samples.
"""
import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.integrate import quad, solve_ivp

from .abs_model import STATE_NAMES, ModelValidityError

# RK45 (Dormand-Prince, as MATLAB's ode45). These tolerances make the trial metrics converge to
# well under 0.1 % (tests/test_maneuvers.py tightens them tenfold and checks).
RTOL, ATOL = 1e-6, 1e-8
U_MIN_M_S = 0.01  # below this surge speed the simulation stops: the model needs u > 0


@dataclass(frozen=True)
class Crossing:
    """An event to locate: fn(t, state) crosses zero in the given direction (0 = either)."""

    name: str
    fn: object
    direction: int = 0


@dataclass
class Trajectory:
    """Pieces of dense output glued in time order, plus the located crossings by name."""

    pieces: list = field(default_factory=list)  # (t_start, t_end, OdeSolution)
    crossings: dict = field(default_factory=dict)  # name -> list of (t, state)

    @property
    def t_end(self):
        """Return the last time covered (s)."""
        return self.pieces[-1][1]

    def state_at(self, t):
        """Return the state vector at time t (s) from the dense output."""
        for start, end, sol in self.pieces:
            if t <= end:
                return sol(max(t, start))
        return self.pieces[-1][2](self.t_end)

    def first(self, name):
        """Return (t, state) of the first crossing called name, or None."""
        hits = self.crossings.get(name, [])
        return hits[0] if hits else None

    def track_length_m(self):
        """Return the distance sailed along the track (m): the integral of the speed over time."""
        total = 0.0
        for start, end, sol in self.pieces:
            speed = sol  # bound per piece: quad runs before the next piece replaces it
            total += quad(lambda s, f=speed: math.hypot(*f(s)[:2]), start, end, epsabs=1e-6, epsrel=1e-10)[0]
        return total

    def states_at(self, t):
        """Return (times, states): the states (rows) at the increasing times t (s) inside the run,
        each piece of dense output evaluated once for all its times."""
        t = np.asarray(t, dtype=float)
        states = np.empty((len(t), len(STATE_NAMES)))
        k = 0
        for start, end, sol in self.pieces:
            sel = (t >= start) & (t <= end)
            sel[:k] = False
            n = int(sel.sum())
            if n:
                states[k:k + n] = sol(t[sel]).T
                k += n
        return t[:k], states[:k]

    def frame(self, sample_s=1.0):
        """Return the trajectory sampled every sample_s seconds (and at the end) as a DataFrame."""
        t = np.append(np.arange(self.pieces[0][0], self.t_end, sample_s), self.t_end)
        return to_frame(*self.states_at(t))


def to_frame(t, states):
    """Return states (rows of [u, v, r, x0, y0, psi, delta]) as a DataFrame in SI and degrees."""
    u, v, r, x0, y0, psi, delta = states.T
    return pd.DataFrame({
        "u_m_s": u,
        "v_m_s": v,
        "speed_m_s": np.hypot(u, v),
        "r_deg_s": np.degrees(r),
        "x0_m": x0,
        "y0_m": y0,
        "heading_deg": np.degrees(psi),
        "drift_deg": np.degrees(np.arctan2(-v, u)),
        "rudder_deg": np.degrees(delta),
    }, index=pd.Index(t, name="t_s"))


def _scipy_event(fn, direction, terminal):
    """Wrap fn(t, state) as a solve_ivp event (solve_ivp also passes the rhs arguments)."""
    def event(t, y, *args):
        return fn(t, y)
    event.direction = direction
    event.terminal = terminal
    return event


@dataclass(frozen=True)
class Phase:
    """One phase of a maneuver: a constant rudder command (rad) and command speed u_c (m/s) until
    t_end (s) or the ``stop`` crossing; ``watch`` crossings are recorded on the way.

    With ``end_at_rest=True`` (a crash stop) the phase ends where the surge speed reaches
    U_MIN_M_S instead of raising ModelValidityError. ``max_step`` bounds the integrator's step (s).
    """

    t_end: float
    u_c: float
    command_rad: float
    gear: object
    watch: tuple = ()
    stop: Crossing | None = None
    end_at_rest: bool = False
    max_step: float = math.inf


def run_phase(model, trajectory, t0, state0, phase, rtol=RTOL, atol=ATOL):
    """Integrate a Phase from (t0, state0); return ``(t, state, stopped)`` at its end.

    Appends the dense output to ``trajectory`` and records every ``watch`` crossing; ``stopped``
    says whether ``phase.stop`` (or, with ``end_at_rest``, the ship coming to rest) ended it.
    If the surge speed falls to U_MIN_M_S the model's validity ends: ModelValidityError.
    """
    state = np.array(state0, dtype=float)
    command, gear, watch, stop = phase.command_rad, phase.gear, tuple(phase.watch), phase.stop
    if math.isinf(gear.rate_rad_s):
        state[6] = command
    t = t0
    while t < phase.t_end:
        gap = command - state[6]
        ramping = abs(gap) > 1e-12
        rate = math.copysign(gear.rate_rad_s, gap) if ramping else 0.0
        events = [_scipy_event(c.fn, c.direction, False) for c in watch]
        events.append(_scipy_event(lambda _t, y: y[0] - U_MIN_M_S, -1, True))
        if stop is not None:
            events.append(_scipy_event(stop.fn, stop.direction, True))
        if ramping:
            events.append(_scipy_event(lambda _t, y: y[6] - command, 0, True))
        sol = solve_ivp(model.rhs, (t, phase.t_end), state, args=(phase.u_c, rate), events=events,
                        dense_output=True, rtol=rtol, atol=atol, max_step=phase.max_step)
        if sol.status == -1:
            raise RuntimeError(f"integration failed at t = {sol.t[-1]:.2f} s: {sol.message}")
        trajectory.pieces.append((t, float(sol.t[-1]), sol.sol))
        for c, times, states in zip(watch, sol.t_events, sol.y_events):
            trajectory.crossings.setdefault(c.name, []).extend(zip(times, states))
        t, state = float(sol.t[-1]), sol.y[:, -1].copy()
        if len(sol.t_events[len(watch)]):
            if phase.end_at_rest:
                return t, state, True
            raise ModelValidityError(
                f"surge speed fell to {U_MIN_M_S} m/s at t = {t:.1f} s: the ship has stopped, and "
                f"the ABS model is valid only for u > 0 (no astern motion); the simulation ends here")
        if stop is not None and len(sol.t_events[len(watch) + 1]):
            return t, state, True
        if ramping and sol.status == 1:
            state[6] = command  # the gear stops exactly at the command
    return t, state, False
