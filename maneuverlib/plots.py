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


def first_lap(result):
    """Return the series of a circle test up to execute plus one full turn (360 deg of heading change)."""
    s = result.series
    execute = result.marks["execute"]
    turned = (s["heading_deg"] - execute.heading_deg).abs()
    after = s.index >= execute.t_s
    beyond = np.flatnonzero(after & (turned.to_numpy() >= 360.0))
    return s if len(beyond) == 0 else s.iloc[:beyond[0] + 1]


def steady_circle(result):
    """Return (east, north) of the centre and the diameter (m) of the steady turn at a circle's end."""
    last = result.series.iloc[-1]
    u, v, r = last["u_m_s"], last["v_m_s"], math.radians(last["r_deg_s"])
    course = math.radians(last["heading_deg"]) + math.atan2(v, u)  # direction of the velocity
    radius = math.hypot(u, v) / abs(r)
    towards = course + math.copysign(math.pi / 2, r)  # the centre lies on the side the ship turns to
    return (last["y0_m"] + radius * math.sin(towards), last["x0_m"] + radius * math.cos(towards)), 2 * radius


def circle_marks(result, ax, steady=True):
    """Mark execute, advance, transfer, tactical and steady diameters of a circle test; return the Axes.

    Advance and transfer are drawn to the 90 deg point, the tactical diameter from the approach line
    to the 180 deg point, and (with ``steady``, for a simulated trial whose series ends in the steady
    turn) the steady turning circle, dashed, around the centre of the final turn.
    """
    m, marks = result.metrics, result.marks
    execute, at_90, at_180 = marks["execute"], marks["turned_90"], marks["turned_180"]
    psi = math.radians(execute.heading_deg)
    along = np.array([math.sin(psi), math.cos(psi)])  # (east, north) of the approach heading
    start = np.array([execute.y0_m, execute.x0_m])
    p90, p180 = np.array([at_90.y0_m, at_90.x0_m]), np.array([at_180.y0_m, at_180.x0_m])
    foot90 = start + m["advance_m"] * along
    foot180 = start + float(np.dot(p180 - start, along)) * along  # the 180 deg point seen on the approach line
    ax.plot(*start, "ks", label="rudder execute")
    ax.annotate("", xy=foot90, xytext=start, arrowprops=dict(arrowstyle="<->", color="C2"))
    # The advance's label sits on the side away from the turn, clear of the track and the transfer label.
    away = -(p90 - foot90) / max(float(np.hypot(*(p90 - foot90))), 1e-9)
    ax.annotate(f"advance\n{m['advance_m']:.0f} m", start + 0.5 * m["advance_m"] * along,
                xytext=tuple(36 * away), textcoords="offset points", color="C2", va="center",
                ha="left" if away[0] >= 0 else "right", fontsize=10)
    ax.annotate("", xy=p90, xytext=foot90, arrowprops=dict(arrowstyle="<->", color="C1"))
    # At 90 deg the ship is as far along the approach heading as it gets: beyond p90 the track never goes.
    ax.annotate(f"transfer\n{m['transfer_m']:.0f} m", p90, xytext=tuple(22 * along),
                textcoords="offset points", color="C1",
                ha="center" if abs(along[0]) < 0.5 else ("left" if along[0] > 0 else "right"),
                va="center" if abs(along[1]) < 0.5 else ("bottom" if along[1] > 0 else "top"), fontsize=10,
                annotation_clip=False, clip_on=False)
    ax.annotate("", xy=p180, xytext=foot180, arrowprops=dict(arrowstyle="<->", color="C3"))
    ax.text(*((foot180 + p180) / 2), f"tactical diameter\n{m['tactical_diameter_m']:.0f} m",
            color="C3", ha="center", va="top", fontsize=10)
    if steady:
        (ce, cn), diameter = steady_circle(result)
        angle = np.linspace(0, 2 * math.pi, 181)
        ax.plot(ce + diameter / 2 * np.cos(angle), cn + diameter / 2 * np.sin(angle), color="C4", ls="--",
                lw=1.2, label=f"steady turning circle, diameter {m['steady_turning_diameter_m']:.0f} m")
    ax.plot([p90[0]], [p90[1]], "o", color="C1", label="90° heading change")
    ax.plot([p180[0]], [p180[1]], "o", color="C3", label="180° heading change")
    return ax


def zigzag(result, axes=None):
    """Plot heading change and rudder, both positive to port, with overshoot spans; return the Axes.

    One sign convention for both curves (docs/model.md §2): a positive rudder turns the ship to
    port, and the heading change to port is -(psi - psi0). Each overshoot is drawn as a vertical span
    from the check heading to the heading's extreme; the legend sits outside the plotting area.
    """
    ax = _axes(axes, figsize=(11, 4.5))
    s = result.series
    psi0 = result.marks["execute"].heading_deg
    ax.plot(s.index, -(s["heading_deg"] - psi0), color="C0", label="heading change (+ = port)")
    ax.plot(s.index, s["rudder_deg"], "--", color="C1", label="rudder angle (+ = port)")
    check = result.settings["heading_deg"]
    for level in (check, -check):
        ax.axhline(level, color="gray", lw=0.8, ls=":")
    ax.plot([], [], color="gray", lw=0.8, ls=":", label=f"check heading ±{check:g}°")
    for t in result.metrics["reversal_times_s"]:
        ax.axvline(t, color="gray", lw=0.5)
    for k, overshoot in enumerate(result.metrics["overshoots_deg"], start=1):
        mark = result.marks[f"extreme_{k}"]
        t, to_port = mark.t_s, -(mark.heading_deg - psi0)
        level = math.copysign(check, to_port)
        ax.plot([t, t], [level, to_port], color="C3", lw=3, solid_capstyle="butt",
                label="overshoot (beyond the check heading)" if k == 1 else None)
        ax.annotate(f"{overshoot:.1f}°", (t, to_port), textcoords="offset points", ha="center",
                    xytext=(0, 6 if to_port > 0 else -16), fontsize=10, color="C3")
    t1 = result.metrics["initial_turning_time_s"]
    ax.annotate(f"initial turning\ntime {t1:.0f} s", (t1, check), textcoords="offset points",
                xytext=(8, -6), ha="left", va="top", fontsize=9)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("angle to port [deg]")
    ax.margins(y=0.18)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9)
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
    circle_marks(evaluation, ax, steady=False)  # a record need not end in a steady turn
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
        # In the band that the margins keep free of data, above (port) or below (starboard) the extreme.
        top.text(extreme.t_s, 0.02 if value < 0 else 0.98, f"{m['overshoots_deg'][k - 1]:.1f}°",
                 transform=top.get_xaxis_transform(), ha="center", va="bottom" if value < 0 else "top",
                 fontsize=9, color="C3")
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
    top.margins(y=0.25)
    bottom.set_xlabel("time t [s]")
    top.set_title(f"Zig-zag {check:g}/{check:g}, first rudder to {evaluation.turn_side}, "
                  f"execute at {m['execute_s']:.1f} s")
    fig.tight_layout()
    return fig
