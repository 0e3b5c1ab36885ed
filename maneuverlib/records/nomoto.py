"""Nomoto identification: K, T and the rudder offset of a first-order model fitted to a zig-zag record."""
import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from scipy.optimize import least_squares

from .. import validate
from .cleaning import Record, RecordError
from .evaluation import approach_speed_m_s, evaluate_zigzag
from .execute import detect_execute


@dataclass(frozen=True)
class NomotoFit:
    """First-order Nomoto model T r' + r = K (delta - offset) fitted to a record (delta positive to
    port, as in maneuverlib.linear.nomoto): K (1/s), T (s), the offset (deg), the same K', T' in
    ship lengths (nan without L), the RMS heading residual (deg), and the fitted heading series."""

    K_per_s: float
    T_s: float
    rudder_offset_deg: float
    K_prime: float
    T_prime: float
    rms_deg: float
    heading_fit: pd.Series = field(repr=False)


def nomoto_heading(t_s: ArrayLike, rudder_deg: ArrayLike, K_per_s: float, T_s: float, offset_deg: float = 0.0,
                   heading0_deg: float = 0.0, r0_deg_s: float = 0.0) -> np.ndarray:
    """Return the heading (deg) of the first-order Nomoto model driven by a sampled rudder (deg),
    integrated exactly for a rudder held between samples (uniform t_s)."""
    inv_t = 1.0 / T_s
    return _nomoto_response(np.asarray(t_s, float), np.radians(np.asarray(rudder_deg, float) - offset_deg),
                            K_per_s * inv_t, inv_t, math.radians(r0_deg_s), heading0_deg)


def _nomoto_response(t, delta_rad, gain, inv_t, r0, psi0_deg):
    """Return the heading (deg) of r' = -inv_t r + gain delta from r(0) = r0 (rad/s), integrated
    exactly with the rudder held at the mean of each pair of samples (a ramp keeps no lag)."""
    dt = float(t[1] - t[0])
    x = inv_t * dt
    u = 0.5 * (delta_rad[1:] + delta_rad[:-1])
    a = math.exp(-x)
    if abs(x) > 1e-6:
        phi = -math.expm1(-x) / x       # (1 - a) / x
        c = (1.0 - phi) / x
    else:
        phi, c = 1.0 - x / 2, 0.5 - x / 6
    from scipy.signal import lfilter  # here, not at the top: scipy.signal costs ~2 s per kernel
    r = lfilter([0.0, gain * dt * phi], [1.0, -a], np.append(u, 0.0), zi=[r0])[0]
    step = dt * (phi * r[:-1] + gain * dt * c * u)  # exact heading change over each interval
    return psi0_deg + np.degrees(np.concatenate([[0.0], np.cumsum(step)]))


def _check_reversing(record, before, after):
    """Raise RecordError unless the rudder after the execute goes to both sides of where it was
    before it (a zig-zag): a held rudder (a turning circle) does not determine K and T apart."""
    level = float(np.median(before[-20:])) if len(before) else float(after[0])
    up, down = float(np.max(after - level)), float(-np.min(after - level))
    if min(up, down) < 0.5 * max(up, down):
        far = level + (up if up >= down else -down)
        raise RecordError(f"{record.source}: a Nomoto fit needs a zig-zag, but after the execute the rudder goes "
                          f"from {level:+.1f} to {far:+.1f} deg and does not reverse (a turning circle?); a held "
                          "rudder cannot tell K from T")


def fit_nomoto(record: Record, execute_s: float | None = None, until_s: float | None = None, L_m: float | None = None,
               speed_m_s: float | None = None) -> NomotoFit:
    """Return the NomotoFit of a zig-zag record from the execute to until_s (default: the third
    reversal, one period, or the record's end): K, T and the rudder offset by least squares on the
    heading of the simulated response (scipy.optimize.least_squares), started from the best of a
    scan in 1/T on which K and the offset are solved linearly.

    Parameters
    ----------
    record : Record
        A cleaned zig-zag record with a ``rudder_deg`` column.
    execute_s : float or None, optional
        The execute in s; None, the default, detects it.
    until_s : float or None, optional
        End of the fitted part in s; None, the default, takes the third reversal (one period) or
        the record's end.
    L_m : float or None, optional
        Ship length in m, for the nondimensional K' and T'; None leaves them NaN.
    speed_m_s : float or None, optional
        Approach speed in m/s for K' and T'; None, the default, reads it from the record.

    Returns
    -------
    NomotoFit
        ``K_per_s``, ``T_s``, ``rudder_offset_deg``, ``K_prime``, ``T_prime``, ``rms_deg`` and the
        fitted ``heading_fit``.

    Raises
    ------
    RecordError
        For a record without a rudder column, one whose rudder does not reverse, or one that cannot
        be evaluated.
    """
    d = record.data
    if "rudder_deg" not in d:
        raise RecordError(f"{record.source}: no rudder_deg column: a Nomoto fit needs the rudder")
    if execute_s is None:
        try:
            t_e = detect_execute(record, "zigzag").t_s
        except RecordError:  # not a zig-zag's rudder: find its one movement, and say below why it cannot be fitted
            t_e = detect_execute(record, "circle").t_s
    else:
        t_e = validate.finite("execute_s", execute_s)
    if until_s is None:
        try:
            reversals = evaluate_zigzag(record, execute_s=t_e).metrics["reversal_times_s"]
        except RecordError:
            reversals = []
        until_s = t_e + reversals[2] if len(reversals) >= 3 else float(d.index[-1])
    # An unstable ship's open-loop response drifts away from the record over many periods: one
    # period holds what a first-order model can say.
    part = d.loc[t_e:until_s]
    _check_reversing(record, d.loc[:t_e, "raw_rudder_deg"].to_numpy(), part["raw_rudder_deg"].to_numpy())
    t = part.index.to_numpy()
    delta = np.radians(part["raw_rudder_deg"].to_numpy())
    psi = part["raw_heading_deg"].to_numpy()
    smooth = np.radians(part["heading_deg"].to_numpy())
    dt = record.dt_s
    r = np.gradient(smooth, dt)
    r0, psi0 = float(r[0]), float(part["heading_deg"].iloc[0])
    # For a fixed T the heading is linear in K/T and in (K/T) * offset: scan 1/T on both sides of
    # zero (an unstable ship has T < 0), solve those two linearly, and polish the best by least squares.
    ones = np.ones_like(delta)

    def linear_start(inv_t):
        free = _nomoto_response(t, 0 * delta, 0.0, inv_t, r0, psi0)
        basis = np.column_stack([_nomoto_response(t, delta, 1.0, inv_t, 0.0, 0.0),
                                 _nomoto_response(t, ones, 1.0, inv_t, 0.0, 0.0)])
        (g, h), *_ = np.linalg.lstsq(basis, psi - free, rcond=None)
        cost = float(np.sum((basis @ [g, h] + free - psi) ** 2))
        return cost, [g, inv_t, -h / g if g else 0.0]

    span = max(t[-1] - t[0], 10 * dt)
    grid = [sign / (span * f) for sign in (1, -1) for f in (3.0, 1.0, 0.3, 0.1, 0.03, 0.01)]
    start = min((linear_start(x) for x in grid), key=lambda c: c[0])[1]

    def residual(p):
        return _nomoto_response(t, delta - p[2], p[0], p[1], r0, psi0) - psi

    scale = np.array([abs(start[0]) or 1e-4, abs(start[1]), 0.01])
    sol = least_squares(residual, start, x_scale=scale, method="lm")
    gain, inv_t, off = sol.x
    K, T = gain / inv_t, 1.0 / inv_t
    if abs(T) < 2 * dt:  # the fit has nothing to tell T from: refuse rather than return it
        raise RecordError(f"{record.source}: the Nomoto fit gives T = {T:.3g} s, shorter than two samples "
                          f"({2 * dt:.3g} s): the record does not determine T")
    if speed_m_s is None:
        speed_m_s = approach_speed_m_s(record, t_e)
    time = (L_m / speed_m_s) if L_m else float("nan")
    fit = pd.Series(_nomoto_response(t, delta - off, gain, inv_t, r0, psi0), index=part.index,
                    name="heading_deg")
    return NomotoFit(K_per_s=float(K), T_s=float(T), rudder_offset_deg=math.degrees(off),
                     K_prime=float(K * time), T_prime=float(T / time),
                     rms_deg=float(np.sqrt(np.mean(sol.fun ** 2))), heading_fit=fit)
