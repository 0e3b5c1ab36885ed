"""Notebook 08's instructor explorer: scale Nr or Nv and watch the spiral loop open and close.

Each update solves the steady-turn curve (no time simulation: 15-30 ms), so a slider moves the
S-curve, its folds and the loop while it is dragged. The explorer is one of the explorers of
:mod:`maneuverlib.teach.explorer_base` (persistent figure, reset / keep / clear kept, presentation
mode, placeholder on error). ``draw_steady_curve`` is the shared drawing of the curve in the
classic spiral diagram (yaw rate to port against rudder to port), used by the notebook's figures.
"""
import numpy as np
from matplotlib.patches import Rectangle

from ..linear import stability_index
from ..ship import modified, ship_or_default
from ..steady_turn import steady_turn_curve
from . import controls as ui
from .explorer_base import Explorer, KeptLines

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


def _scientific(value, decimals=2):
    """Return a number in scientific notation with a true minus sign (mantissa and exponent)."""
    return f"{value:.{decimals}e}".replace("-", "−")


def loop_height_deg_s(curve):
    """Return the loop height (deg/s): the two outer steady turns at zero rudder apart, 0 with only one."""
    rates = curve.zero_rudder_deg_s
    return float(max(rates) - min(rates)) if len(rates) >= 3 else 0.0


class StabilityExplorer(Explorer):
    """Notebook 08: scale the yaw damping Nr and the sway-yaw coupling Nv, switch the single-screw
    asymmetry off; draw the steady-turn curve r(delta), its folds, the loop and its width and height.

    The axes are fixed (the loop of every slider setting fits), so the loop is seen to grow and
    shrink against one frame and an update never redraws the background.
    """

    title = "Course stability: the steady-turn curve and the spiral loop"
    size_px = (680, 470)
    rudder_lim_deg = 15.0   # the widest loop of the sliders' range has its folds at -14.5 and 13.6 deg
    yaw_lim_deg_s = 0.5     # and its zero-rudder turns at -0.47 and 0.46 deg/s

    def __init__(self, ship=None, present=False, speed_kn=15.0):
        # The unmodified ship, drawn under every variant for comparison (this also checks speed_kn).
        self._reference = steady_turn_curve(ship_or_default(ship), speed_kn=speed_kn)
        self.speed_kn = self._reference.speed_kn
        super().__init__(ship, present)

    def make_controls(self):
        return {
            "Nr_scale": ui.slider("scale Nr", 1.0, 0.5, 4.0, 0.1, "", ".2f"),
            "Nv_scale": ui.slider("scale Nv", 1.0, 0.2, 1.5, 0.05, "", ".2f"),
            "single_screw": ui.checkbox("single-screw asymmetry", True),
        }

    def variant(self, Nr_scale, Nv_scale, single_screw):
        """Return the ship with the sliders' scalings applied."""
        scale = {"Nr": Nr_scale, "Nv": Nv_scale}
        if not single_screw:
            scale["single_screw"] = 0.0
        return modified(self.ship, scale=scale)

    def build(self, figure):
        figure.subplots_adjust(left=0.13, right=0.98, bottom=0.12)
        ax = self.ax = figure.add_subplot()
        ax.plot(*self._port_axes(self._reference)[:2], color="k", ls=":", lw=1.5, label="default ship")
        self.kept_curve = KeptLines(ax, 1)
        self.loop_span = ax.add_patch(Rectangle((0.0, 0.0), 0.0, 1.0, transform=ax.get_xaxis_transform(),
                                                color="C1", alpha=0.15, lw=0, label="loop: two stable turns"))
        self.stable_line, = ax.plot([], [], color="C0", lw=2.0, label="stable steady turns")
        self.unstable_line, = ax.plot([], [], color="C0", ls="--", lw=1.3, label="unstable branch")
        self.fold_marks, = ax.plot([], [], "o", color="C3", ms=7, label="folds")
        self.height_arrow = ax.annotate("", xy=(0, 0), xytext=(0, 0),
                                        arrowprops=dict(arrowstyle="<->", lw=1.5, color="C2"))
        self.height_text = ax.text(0, 0, "", color="C2", ha="left", va="center",   # readable over a branch
                                   bbox=dict(facecolor="white", edgecolor="none", alpha=0.75, pad=1.0))
        ax.axhline(0, color="k", lw=0.6)
        ax.axvline(0, color="k", lw=0.6)
        ax.set(xlabel=PORT_LABEL_RUDDER, ylabel=PORT_LABEL_YAW, xlim=(-self.rudder_lim_deg, self.rudder_lim_deg),
               ylim=(-self.yaw_lim_deg_s, self.yaw_lim_deg_s))
        ax.grid(True, alpha=0.3)
        ax.set_title("steady turns at " + f"{self.speed_kn:g} kn")
        self.legend(3, 0.78, follow=self.kept_curve.lines)
        self.animate(*self.kept_curve.lines, self.loop_span, self.stable_line, self.unstable_line,
                     self.fold_marks, self.height_arrow, self.height_text)
        self.scaled_axes = []   # fixed limits

    def caption_for(self, values):
        screw = "on" if values["single_screw"] else "off"
        return (f"{self.speed_kn:g} kn: Nr × {values['Nr_scale']:.2f}, Nv × {values['Nv_scale']:.2f}, "
                f"single screw {screw}")

    def run(self, Nr_scale, Nv_scale, single_screw):
        ship = self.variant(Nr_scale, Nv_scale, single_screw)
        return steady_turn_curve(ship, speed_kn=self.speed_kn), stability_index(ship)

    def _port_axes(self, curve):
        """Return (rudder to port, yaw rate to port, stable) of the curve's points within the rudder axis
        (the curve's solver steps may pass the axis's end)."""
        p, lim = curve.points, self.rudder_lim_deg
        x, y, stable = p["rudder_deg"].to_numpy(), -p["r_deg_s"].to_numpy(), p["stable"].to_numpy(dtype=bool)
        inside = np.abs(x) <= lim
        # Where the curve leaves the axis, it ends on the axis's edge (interpolated), not one step short.
        cut = np.flatnonzero(inside[:-1] != inside[1:])
        if len(cut) == 0:
            return x[inside], y[inside], stable[inside]
        keep = np.flatnonzero(inside)
        edge_x = np.copysign(lim, np.where(inside[cut], x[cut + 1], x[cut]))
        edge_y = y[cut] + (y[cut + 1] - y[cut]) * (edge_x - x[cut]) / (x[cut + 1] - x[cut])
        edge_stable = np.where(inside[cut], stable[cut], stable[cut + 1])
        order = np.argsort(np.concatenate([keep, cut + 0.5]), kind="stable")
        return (np.concatenate([x[keep], edge_x])[order], np.concatenate([y[keep], edge_y])[order],
                np.concatenate([stable[keep], edge_stable])[order])

    def kept_lines(self, result):
        x, y, _ = self._port_axes(result[0])
        return [(x, y)]

    def show_kept(self, lines):
        self.kept_curve.show(lines)

    def show(self, result, values):
        curve, c = result
        x, y, stable = self._port_axes(curve)
        # The dashed branch reaches one point into the solid ones on either side: no gaps.
        near_unstable = ~stable
        near_unstable[:-1] |= ~stable[1:]
        near_unstable[1:] |= ~stable[:-1]
        self.stable_line.set_data(x, np.where(stable, y, np.nan))
        self.unstable_line.set_data(x, np.where(near_unstable, y, np.nan))
        folds = curve.folds
        self.fold_marks.set_data([f.rudder_deg for f in folds], [-f.yaw_rate_deg_s for f in folds])
        width, height = curve.loop_width_deg, loop_height_deg_s(curve)
        if len(folds) == 2:
            low = min(f.rudder_deg for f in folds)
            self.loop_span.set_x(low)
            self.loop_span.set_width(width)
        self.loop_span.set_visible(len(folds) == 2)
        if height > 0:
            top, bottom = -min(curve.zero_rudder_deg_s), -max(curve.zero_rudder_deg_s)
            self.height_arrow.xy, self.height_arrow.xyann = (0.0, top), (0.0, bottom)
            # Right of the arrow, below the upper branch: the unstable branch crosses zero rudder near r = 0.
            self.height_text.set_position((0.4, 0.55 * top))
            self.height_text.set_text(f"loop height\n{height:.3f} °/s")
        self.height_arrow.set_visible(height > 0)
        self.height_text.set_visible(height > 0)
        rows = [("stability index C", f"{_scientific(c)} ({'stable' if c > 0 else 'unstable'})"),
                ("loop width [deg]", ui.number(width, 2)),
                ("loop height [deg/s]", ui.number(height, 3))]
        # Always two fold rows, so that the table keeps its height while the loop closes.
        for k in (1, 2):
            fold = folds[k - 1] if k <= len(folds) else None
            value = "—" if fold is None else f"{ui.number(fold.rudder_deg, 2)}, {ui.number(fold.yaw_rate_deg_s, 3)}"
            rows.append((f"fold {k}: δ [deg], r [deg/s]", value))
        rates = ", ".join(ui.number(round(r, 3) + 0.0, 3) for r in curve.zero_rudder_deg_s)  # no "−0.000"
        rows.append(("r at zero rudder [deg/s]", rates or "none"))
        note = ui.note_html("solid: steady turns a fixed rudder holds; dashed: unstable ones it cannot. "
                            "r &lt; 0 is a turn to port (positive rudder turns to port).")
        return rows, "", note
