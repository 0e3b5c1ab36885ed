"""Notebook 08's instructor explorer: scale Nr or Nv and watch the spiral loop open and close.

Each update solves the steady-turn curve (no time simulation: about 30 ms), so a slider moves the
S-curve, its folds and the loop at once. ``draw_steady_curve`` is the shared drawing of the curve
in the classic spiral diagram (yaw rate to port against rudder to port), used by the notebook too.
"""
import html

import ipywidgets as widgets
import numpy as np

from ..course_stability import steady_turn_curve
from ..linear import stability_index
from ..ship import modified
from .explorers import Explorer

PORT_LABEL_RUDDER = "rudder angle δ [deg] (+ = port)"
PORT_LABEL_YAW = "yaw rate to port −r [deg/s]"


def draw_steady_curve(ax, curve, label="steady turns", color="C0", details=True):
    """Draw a SteadyTurnCurve on ax (stable branches solid, unstable dashed); return the lines drawn.

    Axes in the course's "positive to port" convention: rudder to port against yaw rate to port
    (-r), so that a port turn lies in the first quadrant, as in the classic spiral diagram. With
    ``details`` the unstable branch and the folds get legend entries and the folds a marker.
    """
    p = curve.points
    x, y, stable = p["rudder_deg"].to_numpy(), -p["r_deg_s"].to_numpy(), p["stable"].to_numpy()
    lines, labelled = [], set()
    # Split the curve where its stability changes, so that each piece has one line style.
    for part in np.split(np.arange(len(p)), np.flatnonzero(stable[1:] != stable[:-1]) + 1):
        is_stable = bool(stable[part[0]])
        ends = np.arange(max(part[0] - 1, 0), part[-1] + 1)  # overlap one point: no gaps
        name = label if is_stable else (f"{label}: unstable branch" if details else None)
        lines += ax.plot(x[ends], y[ends], color=color, ls="-" if is_stable else "--", lw=1.8 if is_stable else 1.2,
                         label=None if name in labelled else name)
        labelled.add(name)
    if details and curve.folds:
        lines += ax.plot([f.rudder_deg for f in curve.folds], [-f.yaw_rate_deg_s for f in curve.folds], "o",
                         color=color, ms=5, label=f"{label}: folds")
    ax.axhline(0, color="k", lw=0.6)
    ax.axvline(0, color="k", lw=0.6)
    ax.set(xlabel=PORT_LABEL_RUDDER, ylabel=PORT_LABEL_YAW)
    ax.grid(alpha=0.3)
    return lines


def _slider(description, value, low, high, step):
    """Return a slider that fires on release only (one curve per drag, not dozens)."""
    return widgets.FloatSlider(value=value, min=low, max=high, step=step, description=description,
                               continuous_update=False, style={"description_width": "150px"},
                               layout=widgets.Layout(width="420px"), readout_format=".2f")


def _rows_html(rows, caption):
    """Return an HTML table of (name, value) rows with a caption."""
    body = "".join(f"<tr><td>{html.escape(str(k))}</td><td style='text-align:right'>{html.escape(str(v))}</td></tr>"
                   for k, v in rows)
    return f"<table class='explorer-table'><caption><b>{html.escape(caption)}</b></caption>{body}</table>"


class StabilityExplorer(Explorer):
    """Scale the yaw damping Nr and the sway-yaw coupling Nv; draw the steady-turn curve and its loop."""

    figsize = (7.5, 5.0)

    def __init__(self, ship=None, speed_kn=15.0):
        self.speed_kn = speed_kn
        self._reference = None
        controls = {
            "Nr_scale": _slider("scale Nr [-]", 1.0, 0.5, 4.0, 0.1),
            "Nv_scale": _slider("scale Nv [-]", 1.0, 0.2, 1.5, 0.05),
            "single_screw": widgets.Checkbox(value=True, description="single-screw asymmetry"),
        }
        super().__init__(ship, controls, "Course stability: the steady-turn curve and the spiral loop")

    def variant(self, Nr_scale, Nv_scale, single_screw):
        """Return the ship with the sliders' scalings applied."""
        scale = {"Nr": Nr_scale, "Nv": Nv_scale}
        if not single_screw:
            scale["single_screw"] = 0.0
        return modified(self.ship, scale=scale)

    def draw(self, figure, Nr_scale, Nv_scale, single_screw):
        if self._reference is None:  # the unmodified ship, drawn in grey under every variant
            self._reference = steady_turn_curve(self.ship, speed_kn=self.speed_kn)
        ship = self.variant(Nr_scale, Nv_scale, single_screw)
        curve = steady_turn_curve(ship, speed_kn=self.speed_kn)
        ax = figure.subplots()
        draw_steady_curve(ax, self._reference, label="default ship", color="0.6", details=False)
        draw_steady_curve(ax, curve, label="variant", color="C0")
        if len(curve.folds) == 2:
            low, high = sorted(f.rudder_deg for f in curve.folds)
            ax.axvspan(low, high, color="C1", alpha=0.15, label="loop: two steady turns")
        ax.set_xlim(-12, 12)
        ax.set_ylim(-0.35, 0.35)
        ax.set_title(f"Steady turns at {self.speed_kn:g} kn: Nr × {Nr_scale:.2f}, Nv × {Nv_scale:.2f}")
        ax.legend(loc="upper left", fontsize=9)
        figure.subplots_adjust(left=0.12, right=0.97, bottom=0.11, top=0.93)  # fixed: tight_layout costs ~40 ms
        c = stability_index(ship)
        rows = [("stability index C", f"{c:.3e} ({'stable' if c > 0 else 'unstable'})"),
                ("loop width [deg]", f"{curve.loop_width_deg:.2f}")]
        for k, fold in enumerate(curve.folds, 1):
            rows.append((f"fold {k}: rudder [deg], r [deg/s]", f"{fold.rudder_deg:.2f}, {fold.yaw_rate_deg_s:.3f}"))
        rates = ", ".join(f"{r:.3f}" for r in curve.zero_rudder_deg_s)
        rows.append(("steady r at zero rudder [deg/s]", rates or "none"))
        return _rows_html(rows, "steady-turn curve")
