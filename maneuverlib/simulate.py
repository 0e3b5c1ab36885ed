"""Time integration of the ABS model in phases of constant rudder command (scipy's solve_ivp).

A maneuver is a chain of phases. Within a phase the command is constant; the steering gear ramps
the rudder at its rate and an event ends the ramp exactly at the command, so the right-hand side is
smooth inside every call of the integrator. Crossings of interest (a heading change, a zero yaw
rate) are found by event location, never by reading samples.
"""
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from scipy.integrate import RK45, DenseOutput, OdeSolution, quad
from scipy.optimize import brentq

from .abs_model import STATE_NAMES, Model, ModelValidityError
from .environment import EnvironmentModel
from .rudder import SteeringGear

# RK45 (Dormand-Prince, as MATLAB's ode45). These tolerances make the trial metrics converge to
# well under 0.1 % (tests/test_maneuvers.py tightens them tenfold and checks).
RTOL, ATOL = 1e-6, 1e-8
U_MIN_M_S = 0.01  # below this surge speed the simulation stops: the model needs u > 0
_EPS = np.finfo(float).eps


@dataclass(frozen=True)
class Crossing:
    """An event to locate: fn(t, state) crosses zero in the given direction (0 = either)."""

    name: str
    fn: Callable[[float, np.ndarray], float]
    direction: int = 0


@dataclass
class Trajectory:
    """Pieces of dense output glued in time order, plus the located crossings by name."""

    pieces: list = field(default_factory=list)  # (t_start, t_end, OdeSolution)
    crossings: dict = field(default_factory=dict)  # name -> list of (t, state)

    @property
    def t_end(self) -> float:
        """Return the last time covered (s)."""
        return self.pieces[-1][1]

    def state_at(self, t: float) -> np.ndarray:
        """Return the state vector at time t (s) from the dense output."""
        for start, end, sol in self.pieces:
            if t <= end:
                return sol(max(t, start))
        return self.pieces[-1][2](self.t_end)

    def first(self, name: str) -> tuple[float, np.ndarray] | None:
        """Return (t, state) of the first crossing called name, or None."""
        hits = self.crossings.get(name, [])
        return hits[0] if hits else None

    def track_length_m(self) -> float:
        """Return the distance sailed along the track (m): the integral of the speed over time."""
        total = 0.0
        for start, end, sol in self.pieces:
            speed = sol  # bound per piece: quad runs before the next piece replaces it
            total += quad(lambda s, f=speed: math.hypot(*f(s)[:2]), start, end, epsabs=1e-6, epsrel=1e-10)[0]
        return total

    def states_at(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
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

    def frame(self, sample_s: float = 1.0) -> pd.DataFrame:
        """Return the trajectory sampled every sample_s seconds (and at the end) as a DataFrame."""
        t = np.append(np.arange(self.pieces[0][0], self.t_end, sample_s), self.t_end)
        return to_frame(*self.states_at(t))


def to_frame(t: np.ndarray, states: np.ndarray) -> pd.DataFrame:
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
    gear: SteeringGear
    watch: tuple = ()
    stop: Crossing | None = None
    end_at_rest: bool = False
    max_step: float = math.inf


def _found(g, g_new, direction):
    """Return whether an event went from g to g_new through zero in its direction (as solve_ivp)."""
    if direction > 0:
        return g <= 0 <= g_new
    if direction < 0:
        return g >= 0 >= g_new
    return g <= 0 <= g_new or g >= 0 >= g_new


def _root(fn, dense, t_old, t):
    """Return the time in [t_old, t] where fn(t, dense(t)) is zero (brentq to 4 eps, as solve_ivp)."""
    return brentq(lambda s: fn(s, dense(s)), t_old, t, xtol=4 * _EPS, rtol=4 * _EPS)


class StepOutput(DenseOutput):
    """The dense output of one RK45 step - scipy's quartic interpolant of the step, evaluated as
    scipy's RkDenseOutput does - built the first time it is evaluated: most steps of a trial never
    are (its metrics come from events and the last state), and building each one cost about a
    twentieth of a trial."""

    def __init__(self, t_old, t, y_old, stages):
        super().__init__(t_old, t)
        self.h, self.y_old, self._stages, self._q = t - t_old, y_old, stages, None

    def _coefficients(self):
        if self._q is None:
            self._q = self._stages.T.dot(RK45.P)
        return self._q

    def __call__(self, t):
        """Return the state at t; a float t (the event search's) takes a shorter path to the same numbers."""
        if type(t) is not float:
            return super().__call__(t)
        q = self._coefficients()
        x = (t - self.t_old) / self.h
        powers = [x]
        for _ in range(q.shape[1] - 1):
            powers.append(powers[-1] * x)  # x, x^2, ... as the cumulative product below
        y = self.h * np.dot(q, np.array(powers))
        y += self.y_old
        return y

    def _call_impl(self, t):
        q = self._coefficients()
        x = (t - self.t_old) / self.h
        if t.ndim == 0:
            p = np.cumprod(np.tile(x, q.shape[1]))
        else:
            p = np.cumprod(np.tile(x, (q.shape[1], 1)), axis=0)
        y = self.h * np.dot(q, p)
        y += self.y_old[:, None] if y.ndim == 2 else self.y_old
        return y


def _integrate(model, t0, state0, t_end, args, watch, terminal, rtol, atol, max_step):
    """Step scipy's RK45 from (t0, state0) towards t_end; return (OdeSolution, t, state, hits, ended).

    What solve_ivp does with dense output and events, without its per-step bookkeeping: the same
    solver, the same steps, the same dense output and the same brentq root for a crossing (so the
    same numbers), but each event is one plain call per step. ``watch`` and ``terminal`` are lists of
    (fn, direction); hits[i] lists the (t, state) of watch[i]; ``ended`` is the index of the terminal
    event that ended the run, or None.
    """
    u_c, rate = args
    rhs = model.rhs
    solver = RK45(lambda t, y: rhs(t, y, u_c, rate), t0, state0, t_end, rtol=rtol, atol=atol,
                  max_step=max_step)
    events = [*watch, *terminal]
    n_watch = len(watch)
    g = [fn(t0, state0) for fn, _ in events]
    ts, interpolants, hits = [t0], [], [[] for _ in watch]
    t, state, ended = t0, state0, None
    while True:
        message = solver.step()
        if solver.status == "failed":
            raise RuntimeError(f"integration failed at t = {solver.t:.2f} s: {message}")
        t_old, t, state = solver.t_old, solver.t, solver.y
        dense = StepOutput(t_old, t, solver.y_old, solver.K.copy())
        interpolants.append(dense)
        g_new = [fn(t, state) for fn, _ in events]
        active = [i for i, (a, b, (_, d)) in enumerate(zip(g, g_new, events)) if _found(a, b, d)]
        if active:
            found = sorted((_root(events[i][0], dense, t_old, t), i) for i in active)
            for root, i in found:
                if i >= n_watch:  # the first terminal event ends the run; later crossings are not reached
                    t, state, ended = root, dense(root), i - n_watch
                    break
                hits[i].append((root, dense(root)))
        g = g_new
        if t == ts[-1]:  # a terminal event right at the start of the step: nothing new (as solve_ivp)
            interpolants.pop()
        else:
            ts.append(t)
        if ended is not None or solver.status == "finished":
            return OdeSolution(ts, interpolants), float(t), np.array(state, dtype=float), hits, ended


def run_phase(model: "Model | EnvironmentModel", trajectory: Trajectory, t0: float, state0: np.ndarray, phase: Phase,
              rtol: float = RTOL, atol: float = ATOL) -> tuple[float, np.ndarray, bool]:
    """Integrate a Phase from (t0, state0); return ``(t, state, stopped)`` at its end.

    Appends the dense output to ``trajectory`` and records every ``watch`` crossing; ``stopped``
    says whether ``phase.stop`` (or, with ``end_at_rest``, the ship coming to rest) ended it.
    If the surge speed falls to U_MIN_M_S the model's validity ends: ModelValidityError.
    """
    state = np.array(state0, dtype=float)
    command, gear, watch, stop = phase.command_rad, phase.gear, tuple(phase.watch), phase.stop
    if math.isinf(gear.rate_rad_s):
        state[6] = command
    watched = [(c.fn, c.direction) for c in watch]
    at_rest = (lambda _t, y: y[0] - U_MIN_M_S, -1)
    t = t0
    while t < phase.t_end:
        gap = command - state[6]
        ramping = abs(gap) > 1e-12
        rate = math.copysign(gear.rate_rad_s, gap) if ramping else 0.0
        terminal = [at_rest]
        if stop is not None:
            terminal.append((stop.fn, stop.direction))
        if ramping:
            terminal.append((lambda _t, y: y[6] - command, 0))
        sol, t_new, state, hits, ended = _integrate(model, t, state, phase.t_end, (phase.u_c, rate), watched,
                                                    terminal, rtol, atol, phase.max_step)
        trajectory.pieces.append((t, t_new, sol))
        for c, found in zip(watch, hits):
            trajectory.crossings.setdefault(c.name, []).extend(found)
        t = t_new
        if ended == 0:
            if phase.end_at_rest:
                return t, state, True
            raise ModelValidityError(
                f"surge speed fell to {U_MIN_M_S} m/s at t = {t:.1f} s: the ship has stopped, and "
                f"the ABS model is valid only for u > 0 (no astern motion); the simulation ends here")
        if stop is not None and ended == 1:
            return t, state, True
        if ramping and ended is not None:
            state[6] = command  # the gear stops exactly at the command
    return t, state, False
