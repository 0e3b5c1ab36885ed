"""Plots of the course. Each takes ``ax=None`` (a new figure if None) and returns what it drew.

Tracks put east (y0) on the horizontal axis and north (x0) on the vertical one, with equal aspect.
Nothing here changes matplotlib's global settings.
"""
import math

import matplotlib.pyplot as plt
import numpy as np


def _axes(ax, figsize=(7, 6)):
    """Return ax, or a fresh Axes on a new figure."""
    if ax is None:
        _, ax = plt.subplots(figsize=figsize)
    return ax


def hull_outline(x0_m, y0_m, heading_rad, L_m, B_m):
    """Return (east, north) arrays of a simple waterline outline of the ship at a position."""
    # Ship axes (x forward, y starboard): a box with a rounded bow, to scale.
    bow = np.linspace(-math.pi / 2, math.pi / 2, 15)
    xs = np.concatenate([[-L_m / 2, 0.3 * L_m], 0.3 * L_m + 0.2 * L_m * np.cos(bow),
                         [0.3 * L_m, -L_m / 2, -L_m / 2]])
    ys = np.concatenate([[-B_m / 2, -B_m / 2], B_m / 2 * np.sin(bow), [B_m / 2, B_m / 2, -B_m / 2]])
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    north = x0_m + xs * c - ys * s
    east = y0_m + xs * s + ys * c
    return east, north


def track(series, ax=None, L_m=None, B_m=None, outline_every_s=None, label=None, **style):
    """Plot a trajectory (east horizontal, north vertical, equal aspect); return the Axes.

    ``series`` holds a simulated trial's ``x0_m``/``y0_m`` or a trial record's ``north_m``/``east_m``.
    With L_m, B_m and outline_every_s the ship's outline is drawn to scale at those intervals.
    """
    ax = _axes(ax)
    north, east = ("x0_m", "y0_m") if "x0_m" in series else ("north_m", "east_m")
    line, = ax.plot(series[east], series[north], label=label, **style)
    if outline_every_s and L_m and B_m:
        times = np.arange(series.index[0], series.index[-1] + 1e-9, outline_every_s)
        rows = series.iloc[np.searchsorted(series.index, times).clip(0, len(series) - 1)]
        for _, row in rows.iterrows():
            e, n = hull_outline(row[north], row[east], math.radians(row["heading_deg"]), L_m, B_m)
            ax.fill(e, n, color=line.get_color(), alpha=0.25, lw=0.8)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east y0 [m]")
    ax.set_ylabel("north x0 [m]")
    ax.grid(True, alpha=0.3)
    return ax


def circle_marks(result, ax):
    """Mark execute, advance, transfer and tactical diameter of a circle test on a track Axes."""
    m, marks = result.metrics, result.marks
    execute, at_90, at_180 = marks["execute"], marks["turned_90"], marks["turned_180"]
    xe, ye = execute.x0_m, execute.y0_m
    x90, y90, x180, y180 = at_90.x0_m, at_90.y0_m, at_180.x0_m, at_180.y0_m
    psi = math.radians(execute.heading_deg)
    along = np.array([math.sin(psi), math.cos(psi)])  # (east, north) of the approach heading
    side = 1.0 if result.turn_side == "starboard" else -1.0
    across = side * np.array([math.cos(psi), -math.sin(psi)])
    start = np.array([ye, xe])
    foot90 = start + m["advance_m"] * along
    ax.plot(*start, "ks", label="rudder execute")
    ax.annotate("", xy=foot90, xytext=start, arrowprops=dict(arrowstyle="<->", color="C2"))
    ax.text(*(start + 0.5 * m["advance_m"] * along), f"  advance\n  {m['advance_m']:.0f} m",
            color="C2", va="center")
    ax.annotate("", xy=(y90, x90), xytext=foot90, arrowprops=dict(arrowstyle="<->", color="C1"))
    ax.text(*((foot90 + np.array([y90, x90])) / 2), f"transfer\n{m['transfer_m']:.0f} m",
            color="C1", ha="center", va="bottom")
    foot180 = start + m["tactical_diameter_m"] * across
    ax.annotate("", xy=foot180, xytext=start, arrowprops=dict(arrowstyle="<->", color="C3"))
    ax.text(*((start + foot180) / 2), f"tactical diameter {m['tactical_diameter_m']:.0f} m",
            color="C3", ha="center", va="top")
    ax.plot([y90], [x90], "o", color="C1", label="90° heading change")
    ax.plot([y180], [x180], "o", color="C3", label="180° heading change")
    return ax


def zigzag(result, axes=None):
    """Plot heading and rudder against time with reversals and overshoots marked; return the Axes."""
    ax = _axes(axes, figsize=(10, 4))
    s = result.series
    ax.plot(s.index, s["heading_deg"], label="heading change ψ [deg]")
    ax.plot(s.index, s["rudder_deg"], "--", label="rudder angle δ [deg] (+ = port)")
    check = result.settings["heading_deg"]
    for level in (check, -check):
        ax.axhline(level, color="gray", lw=0.7, ls=":")
    for t in result.metrics["reversal_times_s"]:
        ax.axvline(t, color="gray", lw=0.5)
    for k, overshoot in enumerate(result.metrics["overshoots_deg"], start=1):
        mark = result.marks[f"extreme_{k}"]
        t, heading = mark.t_s, mark.heading_deg
        ax.plot(t, heading, "v" if heading < 0 else "^", color="C3")
        ax.annotate(f"overshoot {k}: {overshoot:.1f}°", (t, heading), textcoords="offset points",
                    xytext=(5, -14 if heading < 0 else 6), fontsize=8, color="C3")
    t1 = result.metrics["initial_turning_time_s"]
    ax.annotate(f"initial turning time {t1:.0f} s", (t1, -check), textcoords="offset points",
                xytext=(8, 12), fontsize=8)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("angle [deg]")
    ax.margins(y=0.15)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return ax


def record_circle(evaluation, ax=None):
    """Plot a turning-circle record as it was read: raw and smoothed track, execute, approach line,
    90 and 180 deg points and the advance, transfer and tactical-diameter arrows; return the Axes."""
    ax = _axes(ax, figsize=(7, 7))
    d = evaluation.record.data
    ax.plot(d["raw_east_m"], d["raw_north_m"], ".", ms=2, color="0.6", label="recorded positions")
    track(d, ax=ax, label="smoothed track", color="C0")
    execute = evaluation.marks["execute"]
    psi = math.radians(execute.heading_deg)
    reach = 1.2 * max(evaluation.metrics["advance_m"], evaluation.metrics["tactical_diameter_m"])
    ax.plot([execute.y0_m - 0.3 * reach * math.sin(psi), execute.y0_m + reach * math.sin(psi)],
            [execute.x0_m - 0.3 * reach * math.cos(psi), execute.x0_m + reach * math.cos(psi)],
            ":", color="k", lw=0.8, label=f"approach heading {execute.heading_deg % 360:.1f}°")
    circle_marks(evaluation, ax)
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_title(f"Turning circle to {evaluation.turn_side}, execute at {execute.t_s:.1f} s")
    ax.legend(loc="best", fontsize=9)
    return ax


def record_zigzag(evaluation, fit=None, fig=None):
    """Plot a zig-zag record as it was read: heading change and rudder, raw and smoothed, both
    "positive to port", with the execute, the reversals and each overshoot as a span beyond the
    check heading; with a NomotoFit its heading is drawn too. Return the Figure."""
    if fig is None:
        fig = plt.figure(figsize=(10, 6))
    top, bottom = fig.subplots(2, 1, sharex=True)
    d = evaluation.record.data
    m, marks = evaluation.metrics, evaluation.marks
    psi0 = marks["execute"].heading_deg
    t = d.index.to_numpy()
    top.plot(t, -(d["raw_heading_deg"] - psi0), ".", ms=2, color="0.6", label="heading change, recorded")
    top.plot(t, -(d["heading_deg"] - psi0), color="C0", label="heading change (+ = port), smoothed")
    if fit is not None:
        top.plot(fit.heading_fit.index, -(fit.heading_fit - psi0), "--", color="C4",
                 label=f"Nomoto fit: K = {fit.K_per_s:.3g} 1/s, T = {fit.T_s:.3g} s")
    check = evaluation.settings["heading_deg"]
    for level in (check, -check):
        top.axhline(level, color="gray", lw=0.7, ls=":")
    for k in range(1, len(m["overshoots_deg"]) + 1):
        extreme = marks[f"extreme_{k}"]
        value = -(extreme.heading_deg - psi0)
        level = math.copysign(check, value)
        top.vlines(extreme.t_s, level, value, color="C3", lw=3, alpha=0.7,
                   label="overshoot" if k == 1 else None)
        top.annotate(f"{m['overshoots_deg'][k - 1]:.1f}°", (extreme.t_s, value), textcoords="offset points",
                     xytext=(6, -12 if value < 0 else 4), fontsize=9, color="C3")
    bottom.plot(t, d["raw_rudder_deg"], ".", ms=2, color="0.6", label="rudder angle, recorded")
    bottom.plot(t, d["rudder_deg"], color="C1", label="rudder angle (+ = port), smoothed")
    for ax in (top, bottom):
        ax.axvline(m["execute_s"], color="k", lw=1, label="execute" if ax is top else None)
        for k, tr in enumerate(m["reversal_times_s"]):
            ax.axvline(m["execute_s"] + tr, color="gray", lw=0.6, ls="--",
                       label="reversal" if (k == 0 and ax is top) else None)
        ax.set_ylabel("angle to port [deg]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9)
    bottom.set_xlabel("time t [s]")
    top.set_title(f"Zig-zag {check:g}/{check:g}, first rudder to {evaluation.turn_side}, "
                  f"execute at {m['execute_s']:.1f} s")
    fig.tight_layout()
    return fig
