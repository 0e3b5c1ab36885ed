"""Notebook 05's explorer: derivative groups off or scaled; the 35° circle and the 10/10 zig-zag
compared with the default ship."""
import ipywidgets as widgets
import numpy as np
from matplotlib.ticker import MaxNLocator

from .. import variants
from ..maneuvers import circle_test
from ..ship import DERIVATIVE_GROUPS, modified, ship_or_default
from . import controls as ui
from .explorer_base import IMO_COLOR, Explorer, KeptLines, imo_turning_box, track_axes

# Plain names for the comparison metrics of maneuverlib.variants (the table and the bars).
VARIANT_METRIC_NAMES = {"advance_L": "advance / L", "tactical_diameter_L": "tactical diameter / L",
                        "steady_speed_ratio": "steady speed ratio", "overshoot_1_deg": "10/10 overshoot 1 [deg]",
                        "overshoot_2_deg": "10/10 overshoot 2 [deg]"}
GROUP_NAMES = {"single_screw": "single screw", "propeller_loading": "propeller loading", "rudder": "rudder",
               "nonlinear_hull": "nonlinear hull"}


class VariantExplorer(Explorer):
    """Notebook 05: switch groups of derivatives off or scale some; compare with the default ship."""

    title = "Derivatives off or scaled: 35° circle and 10/10 zig-zag"
    size_px = (700, 400)
    metrics_below_plot = True
    caption = "trial metrics"
    scaled = ("Nv", "Nr", "Nd", "Yv", "Yr")

    def __init__(self, ship=None, present=False):
        ship = ship_or_default(ship)
        self._default_circle = circle_test(ship, sample_s=2.0)
        self._default = variants.trial_metrics(ship, circle=self._default_circle)
        super().__init__(ship, present)

    def make_controls(self):
        controls = {f"off_{group}": ui.checkbox(f"{GROUP_NAMES[group]} off") for group in GROUP_NAMES}
        for name in self.scaled:
            controls[f"{name}_scale"] = ui.slider(f"scale {name}", 1.0, 0.5, 1.5, 0.02, "", ".2f")
        controls["mass_scale"] = ui.slider("scale m′, Iz′", 1.0, 0.7, 1.3, 0.05, "", ".2f")
        return controls

    def control_rows(self):
        rows = []
        for key, control in self.controls.items():
            if key.startswith("off_"):
                names = ", ".join(DERIVATIVE_GROUPS[key[4:]])
                control.add_class("explorer-inline")
                control.layout = widgets.Layout(width="auto", margin="1px 8px 1px 4px", flex="0 0 auto")
                names_html = widgets.HTML(f"<div class='explorer-list' style='color:#555'>{names}</div>",
                                          layout=widgets.Layout(flex="1 1 0"))
                rows.append(widgets.HBox([control, names_html]))
            else:
                rows.append(control)
        return rows

    def build(self, figure):
        figure.subplots_adjust(left=0.14, right=0.94, bottom=0.15, wspace=0.3)
        self.ax_track, self.ax_bars = figure.subplots(1, 2, gridspec_kw={"width_ratios": [1.15, 1]})
        track_axes(self.ax_track)
        self.ax_track.set_title("35° circle")
        self.ax_bars.set_title("trial metrics")
        # A narrow panel beside the bars: three east labels; the bars' scale runs to ±10000 %.
        self.ax_track.xaxis.set_major_locator(MaxNLocator(nbins=3, steps=[1, 2, 2.5, 5, 10]))
        s = self._default_circle.series
        self.kept_track = KeptLines(self.ax_track, 1)
        self.ax_track.plot(s["y0_m"], s["x0_m"], color="k", ls=":", lw=1.5, label="default")
        self.track_line, = self.ax_track.plot([], [], color="C0", lw=2.0, label="variant")
        self.imo_box, = self.ax_track.plot(*imo_turning_box(self._default_circle.marks["execute"], self.ship.L_m,
                                                             "port"), ls="--", color=IMO_COLOR, lw=1.5,
                                           label="IMO limits")
        self.legend(4, 0.8, follow=self.kept_track.lines)
        names = [VARIANT_METRIC_NAMES[k].replace(" [deg]", "").replace(" / L", "") for k in self._default]
        y = np.arange(len(names))[::-1] * 1.6
        self.bars = self.ax_bars.barh(y, np.zeros(len(names)), height=0.6, color="C0")
        # The names sit above their bars, inside the axes: no wide margin for long tick labels.
        for name, level in zip(names, y):
            self.ax_bars.text(0.02, level + 0.38, name, transform=self.ax_bars.get_yaxis_transform(),
                              va="bottom", ha="left")
        self.ax_bars.set_yticks([])
        self.ax_bars.set_ylim(y[-1] - 0.6, y[0] + 1.3)
        # The zero line runs through the bars' rows only: the names above them stay clear of it.
        self.ax_bars.vlines(np.zeros(len(y)), y - 0.4, y + 0.36, color="k", lw=0.8)
        # Each change in numbers, on the other side of zero from its bar (the side that is free).
        self.bar_texts = [self.ax_bars.annotate("", (0.0, level), xytext=(0, 0), textcoords="offset points",
                                                va="center") for level in y]
        self.ax_bars.set(xlabel="change from default [%]")
        self.ax_bars.xaxis.set_major_locator(MaxNLocator(nbins=2, symmetric=True))
        self.ax_bars.grid(True, axis="x", alpha=0.3)
        self.animate(*self.kept_track.lines, self.track_line, *self.bars, *self.bar_texts)
        self.scaled_axes = [self.ax_track, self.ax_bars]
        self._bar_reach = 5.0

    def _limits_hold(self, ax):
        if ax is not self.ax_bars:
            return super()._limits_hold(ax)
        return self._bar_reach == self.ax_bars.get_xlim()[1]

    def autoscale(self, ax):
        if ax is self.ax_bars:
            ax.set_xlim(-self._bar_reach, self._bar_reach)
        else:
            super().autoscale(ax)

    def run(self, **values):
        scale = {key[4:]: 0.0 for key, on in values.items() if key.startswith("off_") and on}
        scale.update({name: values[f"{name}_scale"] for name in self.scaled})
        scale.update(m_prime=values["mass_scale"], Iz_prime=values["mass_scale"])
        variant = modified(self.ship, scale=scale)
        circle = circle_test(variant, sample_s=2.0)
        return circle, variants.trial_metrics(variant, circle=circle)

    def kept_lines(self, result):
        s = result[0].series
        return [(s["y0_m"].to_numpy(), s["x0_m"].to_numpy())]

    def show_kept(self, lines):
        self.kept_track.show(lines)

    def show(self, result, values):
        circle, metrics = result
        s = circle.series
        self.track_line.set_data(s["y0_m"].to_numpy(), s["x0_m"].to_numpy())
        change = [100 * (metrics[k] / self._default[k] - 1) for k in self._default]
        for bar, text, x in zip(self.bars, self.bar_texts, change):
            bar.set_width(x)
            bar.set_color("C0" if x <= 0 else "C3")
            text.set_text(f"{'+' if x >= 0 else ''}{ui.number(x, 0)} %")
            text.xyann = (-5, 0) if x >= 0 else (5, 0)
            text.set_ha("right" if x >= 0 else "left")
        # The bars' scale moves in steps (5, 10, 20, 50 ... %) and shrinks only when the bars would
        # look tiny on it, so that most updates keep the background.
        largest = 1.1 * max(abs(x) for x in change)
        if largest > self._bar_reach or 0 < largest < self._bar_reach / 10:
            self._bar_reach = next(r for r in (5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1e3, 1e4, 1e5)
                                   if r >= largest or r == 1e5)
        decimals = {"advance_L": 2, "tactical_diameter_L": 2, "steady_speed_ratio": 2,
                    "overshoot_1_deg": 1, "overshoot_2_deg": 1}
        rows = [(VARIANT_METRIC_NAMES[k], f"{ui.number(metrics[k], decimals[k])} "
                 f"<span style='color:#777'>({ui.number(self._default[k], decimals[k])}, "
                 f"{'+' if x >= 0 else ''}{ui.number(x, 0)} %)</span>") for k, x in zip(self._default, change)]
        names = [VARIANT_METRIC_NAMES[k].replace(" [deg]", "").replace(" / L", "") for k in self._default]
        k = int(np.argmax(np.abs(change)))
        if round(change[k]) == 0:
            verdict = ui.verdict_html("no metric changes by 1 % or more from the default ship")
        else:
            verdict = ui.verdict_html(f"largest change: {names[k]} {'+' if change[k] > 0 else ''}"
                                      f"{ui.number(change[k], 0)} %")
        return rows, verdict, ui.note_html("variant (default, change %)")
