"""The steady-turn curve (docs/model.md §11): every steady turn of a ship at one speed, solved without time integration.

A course-unstable ship has, over a range of small rudder angles, three steady turns for one rudder
angle: a port turn, a starboard turn and, between them, an unstable one that no fixed rudder holds.
The steady-turn curve ``r(delta)`` is then S-shaped; ``delta(r)`` stays single valued, which is why
the curve is solved with the yaw rate as the parameter. :mod:`maneuverlib.stability_trials`
measures the same curve by simulated trials.

Sign convention as everywhere in the course: positive rudder turns to port, so ``r < 0``.
"""
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from scipy.optimize import brentq, fsolve

from . import validate
from .abs_model import prepare
from .docstrings import shared_doc
from .ship import Ship, ship_or_default
from .units import knots_to_m_s

# Continuation of the steady-turn curve: the largest step in nondimensional yaw rate r' = r L / V
# between two solves (0.005 deg/s at 15 kn); in r' the curve is the same at every speed.
CURVE_STEP_PRIME = 0.004
CURVE_MAX_STEP_DEG_S = 0.005
AUTO_LIMIT_DEG_S = 2.0  # the automatic range never goes past this yaw rate
# A steady turn is solved when its scaled accelerations are all within RESIDUAL_TOL; Newton's steps
# stop below NEWTON_XTOL (x = [u/u_c, v/u_c, delta] is of order 1) after at most NEWTON_ITERATIONS.
RESIDUAL_TOL = 1e-10
NEWTON_STEP, NEWTON_XTOL, NEWTON_ITERATIONS = 1e-7, 1e-10, 8


@dataclass(frozen=True)
class Fold:
    """A fold of the steady-turn curve, where d delta / d r = 0: yaw rate (deg/s) and rudder (deg)."""

    yaw_rate_deg_s: float
    rudder_deg: float


@dataclass(frozen=True)
class SteadyTurnCurve:
    """The steady turns of a ship at one command speed.

    ``points`` (one row per yaw rate, ascending): ``r_deg_s``, ``rudder_deg``, ``u_m_s``, ``v_m_s``,
    ``speed_m_s``, ``drift_deg`` and ``stable`` (all eigenvalues of the 3x3 Jacobian of the surge,
    sway and yaw equations at a fixed rudder have negative real parts). ``folds`` lists the
    :class:`Fold` points in ascending yaw rate; ``zero_rudder_deg_s`` the yaw rates of the steady
    turns with the rudder amidships (one for a stable ship, three for an unstable one).
    """

    points: pd.DataFrame
    folds: tuple
    zero_rudder_deg_s: tuple
    speed_kn: float
    ship: Any = field(default=None, repr=False)  # the Ship the curve belongs to
    # ((r in rad/s, [u/u_c, v/u_c, delta]), ...): the dense continuation in ascending r
    walk: tuple = field(default=(), repr=False)

    def yaw_rates_at(self, rudder_deg: float) -> list[float]:
        """Return the yaw rates (deg/s, ascending) of every steady turn at rudder_deg on the curve."""
        target = math.radians(validate.finite("rudder_deg", rudder_deg))
        model, u_c = prepare(self.ship), knots_to_m_s(self.speed_kn)
        return _rudder_crossings(model, u_c, self.walk, target)

    @property
    def loop_width_deg(self) -> float:
        """Return the rudder range (deg) between the two folds, 0 when the curve has none."""
        if len(self.folds) < 2:
            return 0.0
        rudders = [f.rudder_deg for f in self.folds]
        return max(rudders) - min(rudders)


def _scaled_residual(model, u_c, r):
    """Return f(x) for x = [u/u_c, v/u_c, delta]: the accelerations made nondimensional by L/u_c^2."""
    length = model.ship.L_m
    scale = length / (u_c * u_c)
    accelerations = model.accelerations

    def residual(x):
        u = float(x[0]) * u_c
        if not u > 0:
            return [1e3, 1e3, 1e3]  # outside the model: push the solver back
        du, dv, dr = accelerations(u, float(x[1]) * u_c, r, float(x[2]), u_c)
        return [du * scale, dv * scale, dr * length * scale]
    return residual


def _jacobian(func, x, f0, steps):
    """Return the 3x3 forward-difference Jacobian of func (a list of 3 floats -> 3 floats) at x, where
    func(x) = f0, with steps[k] the step of x[k]."""
    jacobian = np.empty((3, 3))
    for k, h in enumerate(steps):
        moved = list(x)
        moved[k] += h
        jacobian[:, k] = np.subtract(func(moved), f0) / h
    return jacobian


def _newton(residual, guess):
    """Return the root of residual near guess by Newton's method (chord: one Jacobian), or None.

    From the continuation's secant start it converges in two or three steps; fsolve, which builds
    its Jacobian again and takes more careful steps, is the fallback when it does not.
    """
    x = [float(g) for g in guess]
    f = residual(x)
    try:
        inverse = np.linalg.inv(_jacobian(residual, x, f, (NEWTON_STEP,) * 3)).tolist()
    except np.linalg.LinAlgError:
        return None
    for _ in range(NEWTON_ITERATIONS):
        step = [row[0] * f[0] + row[1] * f[1] + row[2] * f[2] for row in inverse]
        x = [xk - sk for xk, sk in zip(x, step)]
        f = residual(x)
        if all(abs(sk) < NEWTON_XTOL for sk in step):   # all(): a NaN never passes, max() may skip it
            return np.array(x) if all(abs(fk) <= RESIDUAL_TOL for fk in f) and x[0] > 0 else None
    return None


def _solve_steady(model, u_c, r, guess):
    """Return [u/u_c, v/u_c, delta] of the steady turn at yaw rate r (rad/s), or None if none is found."""
    residual = _scaled_residual(model, u_c, r)
    solution = _newton(residual, guess)
    if solution is not None:
        return solution
    solution, info, ok, _ = fsolve(residual, guess, full_output=True, xtol=1e-13)
    # The residual decides, not fsolve's flag: at full convergence it may report "no progress".
    if np.max(np.abs(info["fvec"])) > RESIDUAL_TOL or solution[0] <= 0:
        return None
    return solution


def _stable(model, u_c, turns):
    """Return, for each steady turn (u, v, r, delta), True if it is stable at a fixed rudder (the
    eigenvalues of the Jacobian of u_dot, v_dot, r_dot in u, v, r all have negative real parts)."""
    steps = (1e-6 * u_c, 1e-6 * u_c, 1e-6 * u_c / model.ship.L_m)
    jacobians = np.empty((len(turns), 3, 3))
    for n, (u, v, r, delta) in enumerate(turns):
        def accelerations(x, delta=delta):
            return model.accelerations(x[0], x[1], x[2], delta, u_c)
        jacobians[n] = _jacobian(accelerations, [u, v, r], accelerations([u, v, r]), steps)
    # one batched eigenvalue call: a call per 3x3 matrix costs more than the matrix
    return (np.linalg.eigvals(jacobians).real.max(axis=1) < 0).tolist() if len(turns) else []


def _continue(model, u_c, side, magnitudes, max_rudder_rad, auto):
    """Return {r: solution} along one side (side = -1 port, +1 starboard), stepping out from r = 0.

    ``magnitudes`` are the sizes of the yaw rates wanted on this side (rad/s). With ``auto`` the
    walk goes on, in steps of CURVE_STEP_PRIME in r', until the rudder passes its limit or no steady turn
    exists any more; otherwise a wanted yaw rate without a steady turn raises InputError.
    """
    far = math.radians(AUTO_LIMIT_DEG_S) if auto else max(magnitudes, default=0.0)
    # at most 0.005 deg/s (the step that follows the curve's bend at high speed) and CURVE_STEP_PRIME in r'
    step = min(CURVE_STEP_PRIME * u_c / model.ship.L_m, math.radians(CURVE_MAX_STEP_DEG_S))
    grid = np.arange(0.0, far + 1e-15, step)
    if len(magnitudes):
        # An asked rate within rounding of a grid point replaces it: two points 1e-19 rad/s apart would
        # make the secant below divide the solver's rounding by their gap.
        near = np.min(np.abs(grid[:, None] - np.asarray(magnitudes)[None, :]), axis=1) <= 1e-9 * step
        grid = np.union1d(grid[~near], magnitudes)
    found, guess = {}, np.array([1.0, 0.0, 0.0])
    for magnitude in grid:
        r = side * float(magnitude)
        if len(found) >= 2:  # start on the secant through the last two solutions: fewer solver steps
            (r_1, x_1), (r_2, x_2) = list(found.items())[-2:]
            if abs(r_2 - r_1) > 1e-3 * step:  # (two asked rates closer than that: the last solution)
                guess = x_2 + (x_2 - x_1) * (r - r_2) / (r_2 - r_1)
        solution = _solve_steady(model, u_c, r, guess)
        if solution is None or abs(solution[2]) > max_rudder_rad:
            if auto:
                break
            reach = math.degrees(side * grid[max(len(found) - 1, 0)])
            raise validate.InputError(
                f"yaw_rates_deg_s: no steady turn at r = {math.degrees(r):.4g} deg/s with the rudder "
                f"within +-{math.degrees(max_rudder_rad):g} deg; the steady yaw rates of this ship "
                f"reach about {reach:.3g} deg/s on this side")
        found[r] = guess = solution
    return found


def _fold_between(model, u_c, r_low, r_high, guess):
    """Return the Fold where d delta / d r = 0 between two yaw rates (rad/s), by brentq on the slope."""
    h = 1e-4 * math.radians(1.0)  # 1e-4 deg/s: small against the curvature, large against xtol

    def slope(r):
        ahead = _solve_steady(model, u_c, r + h, guess)
        behind = _solve_steady(model, u_c, r - h, guess)
        return (ahead[2] - behind[2]) / (2 * h)

    r_fold = brentq(slope, r_low, r_high, xtol=1e-12)
    solution = _solve_steady(model, u_c, r_fold, guess)
    return Fold(math.degrees(r_fold), math.degrees(solution[2]))


def _rudder_crossings(model, u_c, walk, target):
    """Return the yaw rates (deg/s) where the walked curve passes delta = target (rad), by brentq."""
    r = np.array([w[0] for w in walk])
    gap = np.array([w[1][2] for w in walk]) - target
    rates = []
    for k in np.flatnonzero(gap[:-1] * gap[1:] <= 0):
        if gap[k] == 0 and k > 0:
            continue  # a walked point exactly on the target was counted with the previous interval
        guess = walk[k][1]

        def offset(rr, guess=guess):
            return _solve_steady(model, u_c, rr, guess)[2] - target
        rates.append(math.degrees(brentq(offset, r[k], r[k + 1], xtol=1e-12)) if gap[k + 1] != 0
                     else math.degrees(r[k + 1]))
    return tuple(rates)


@shared_doc
def steady_turn_curve(ship: Ship | None = None, speed_kn: float = 15.0,
                      yaw_rates_deg_s: Sequence[float] | None = None,
                      max_rudder_deg: float = 35.0) -> SteadyTurnCurve:
    """Return the SteadyTurnCurve: the steady turns solved from u_dot = v_dot = r_dot = 0.

    At each yaw rate r the surge speed u, the sway speed v and the rudder angle delta that make all
    three accelerations vanish are found by root finding, starting from the straight course and
    stepping outward in r (at most 0.004 in r' = r L / V a step, each solve starting on the secant
    through the last two), so that the unstable middle branch is followed like the stable ones.
    ``yaw_rates_deg_s=None`` walks out on both sides until the rudder passes ``max_rudder_deg`` or
    no steady turn exists. The folds are located by brentq on the slope d delta / d r, and the
    zero-rudder turns by brentq on delta.

    Parameters
    ----------
    {{ship}}
    {{speed_kn}}
    yaw_rates_deg_s : sequence of float or None, optional
        Yaw rates (deg/s, each within +-2) to tabulate; None, the default, walks out on both sides
        until the rudder passes ``max_rudder_deg`` or no steady turn exists.
    max_rudder_deg : float, optional
        Largest rudder angle of the curve in deg, 1 to 90; default 35.

    Returns
    -------
    SteadyTurnCurve
        ``points`` (r_deg_s, rudder_deg, u_m_s, v_m_s, speed_m_s, drift_deg, stable), ``folds``,
        ``zero_rudder_deg_s`` and ``loop_width_deg``.

    Raises
    ------
    InputError
        For an argument outside its range, or an asked-for yaw rate with no steady turn within
        the rudder limit.

    Examples
    --------
    >>> from maneuverlib import steady_turn_curve
    >>> curve = steady_turn_curve(speed_kn=15)
    >>> round(curve.loop_width_deg, 2), [round(r, 3) for r in curve.zero_rudder_deg_s]
    (7.16, [-0.254, 0.018, 0.228])
    """
    ship = ship_or_default(ship)
    u_c = knots_to_m_s(validate.speed_kn("speed_kn", speed_kn))
    max_rudder = math.radians(validate.in_range("max_rudder_deg", max_rudder_deg, 1.0, 90.0, "deg"))
    model = prepare(ship)
    auto = yaw_rates_deg_s is None
    targets: list[float] = []
    if yaw_rates_deg_s is not None:
        asked = [validate.in_range("yaw_rates_deg_s", x, -AUTO_LIMIT_DEG_S, AUTO_LIMIT_DEG_S, "deg/s")
                 for x in np.atleast_1d(yaw_rates_deg_s).tolist()]
        names = {math.radians(x): x for x in asked}  # report the rates exactly as asked
        targets = list(names)
        if not targets:
            raise validate.InputError("yaw_rates_deg_s must hold at least one yaw rate, got an empty sequence")
    solutions = {}
    for side in (-1.0, 1.0):
        wanted = [abs(t) for t in targets if t * side >= 0]
        if auto or wanted:
            solutions.update(_continue(model, u_c, side, wanted, max_rudder, auto))
    # The dense walk serves the folds and the zero-rudder turns; the table keeps the asked-for rates.
    walk = sorted(solutions)
    r_walk = np.array(walk)
    sol_walk = [solutions[r] for r in walk]
    delta_walk = np.array([s[2] for s in sol_walk])
    folds = []
    # the slope's sign between walked points; a change of delta within rounding (two asked rates very
    # close together) has none, so it makes no fold
    slope = np.diff(delta_walk)
    sign = np.where(np.abs(slope) > 1e-12, np.sign(slope), 0.0)
    for k in np.flatnonzero(sign[:-1] * sign[1:] < 0):
        folds.append(_fold_between(model, u_c, r_walk[k], r_walk[k + 2], sol_walk[k + 1]))
    walk_pairs = tuple((r, solutions[r]) for r in walk)
    zeros = _rudder_crossings(model, u_c, walk_pairs, 0.0)
    keep = walk if auto else sorted(set(targets))
    turns = [(solutions[r][0] * u_c, solutions[r][1] * u_c, r, solutions[r][2]) for r in keep]
    rows = [{"r_deg_s": math.degrees(r) if auto else names[r], "rudder_deg": math.degrees(delta),
             "u_m_s": u, "v_m_s": v, "speed_m_s": math.hypot(u, v), "drift_deg": math.degrees(math.atan2(-v, u)),
             "stable": stable}
            for (u, v, r, delta), stable in zip(turns, _stable(model, u_c, turns))]
    points = pd.DataFrame(rows)
    return SteadyTurnCurve(points=points, folds=tuple(folds), zero_rudder_deg_s=zeros, speed_kn=float(speed_kn),
                           ship=ship, walk=walk_pairs)


# ---------------------------------------------------------------------------------------------
# The straight course (r = 0): the neutral rudder


@dataclass(frozen=True)
class NeutralRudder:
    """The steady straight course: the rudder angle (deg) that holds it, and u, v there (m/s)."""

    rudder_deg: float
    u_m_s: float
    v_m_s: float


@shared_doc
def neutral_rudder(ship: Ship | None = None, speed_kn: float = 15.0) -> NeutralRudder:
    """Return the NeutralRudder of the steady straight course (r = 0) at command speed_kn.

    Solves u_dot = v_dot = r_dot = 0 with r = 0 for u, v and the rudder angle that cancels the
    single-screw asymmetry.

    Parameters
    ----------
    {{ship}}
    {{speed_kn}}

    Returns
    -------
    NeutralRudder
        ``rudder_deg`` (positive to port) and the ``u_m_s``, ``v_m_s`` of that course.

    Raises
    ------
    InputError
        For a bad argument, or when no steady straight course exists for this ship.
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
