"""Instructor explorers: sliders that rerun a trial and redraw its plot, metrics and IMO verdict.

Each explorer is a small object with the controls, one reused matplotlib Figure, an output area
and ``update()``; ``.widget`` is what a notebook displays. Sliders use ``continuous_update=False``
so a drag runs one simulation, not dozens. Errors (an impossible combination) appear as a short
message in the output area instead of a traceback.
"""
import html
import time

import ipywidgets as widgets
import pandas as pd
from IPython.display import display
from matplotlib.figure import Figure

from .. import criteria, plots, variants
from ..maneuvers import circle_test, straight_run, zigzag_test
from ..ship import DERIVATIVE_GROUPS, modified, ship_or_default
from ..units import DEFAULT_RUDDER_RATE_DEG_S, MAX_RUDDER_DEG, knots_to_m_s

EXPECTED_ERRORS = (ValueError, RuntimeError)  # ModelValidityError is a ValueError


def _slider(description, value, low, high, step, unit, float_=True):
    """Return a slider that fires only on release (continuous_update=False)."""
    kind = widgets.FloatSlider if float_ else widgets.IntSlider
    return kind(value=value, min=low, max=high, step=step, description=f"{description} [{unit}]",
                continuous_update=False, style={"description_width": "150px"},
                layout=widgets.Layout(width="420px"), readout_format=".2f" if float_ else "d")


def _error_html(error):
    """Return an HTML snippet that explains an error in one readable line."""
    return (f"<div class='explorer-error' style='color:#b00020'><b>Cannot run this setting:</b> "
            f"{html.escape(str(error))}</div>")


class Explorer:
    """Base of the explorers: controls, one Figure, a plot area, a metrics area and update()."""

    figsize = (7.5, 5.5)

    def __init__(self, ship, controls, name):
        self.ship = ship_or_default(ship)
        self.controls = controls
        self.figure = Figure(figsize=self.figsize, dpi=80)
        self.plot = widgets.Output(layout=widgets.Layout(min_height="300px"))
        self.plot.add_class("explorer-plot")
        self.metrics = widgets.HTML()
        self.metrics.add_class("explorer-metrics")
        self.status = widgets.HTML()
        self.status.add_class("explorer-status")
        self.last_update_s = float("nan")
        for control in controls.values():
            control.observe(self._on_change, names="value")
        box = widgets.VBox([widgets.HTML(f"<b>{html.escape(name)}</b>"), *controls.values(),
                            self.status, widgets.HBox([self.plot, self.metrics])])
        box.add_class("maneuver-explorer")
        self.widget = box
        self.update()

    def values(self):
        """Return the current control values by name."""
        return {key: control.value for key, control in self.controls.items()}

    def _on_change(self, change):
        self.update()

    def update(self):
        """Rerun the trial for the current settings and redraw; return the time taken (s)."""
        start = time.perf_counter()
        try:
            self.figure.clear()
            metrics_html = self.draw(self.figure, **self.values())
        except EXPECTED_ERRORS as error:
            self.figure.clear()
            metrics_html = _error_html(error)
        self.metrics.value = metrics_html
        with self.plot:
            self.plot.clear_output(wait=True)
            if self.figure.axes:
                display(self.figure)
        self.last_update_s = time.perf_counter() - start
        self.status.value = f"<small>updated in {1e3 * self.last_update_s:.0f} ms</small>"
        return self.last_update_s

    def draw(self, figure, **values):
        """Draw the plot on figure and return the metrics as HTML (subclasses)."""
        raise NotImplementedError

    def _ipython_display_(self):
        display(self.widget)


def _table_html(rows, caption):
    """Return an HTML table of (name, value) rows with a caption."""
    body = "".join(f"<tr><td>{html.escape(str(k))}</td><td style='text-align:right'>{v}</td></tr>"
                   for k, v in rows)
    return f"<table class='explorer-table'><caption><b>{html.escape(caption)}</b></caption>{body}</table>"


def _criteria_html(found):
    """Return HTML lines of IMO criteria: value, limit and pass/fail."""
    lines = []
    for c in found:
        color = "#1b5e20" if c.passed else "#b00020"
        lines.append(f"<div style='color:{color}'>{html.escape(c.name)}: {c.value:.2f} {c.unit} "
                     f"(limit {c.limit:.2f}) <b>{'pass' if c.passed else 'FAIL'}</b></div>")
    return "".join(lines)


class RunExplorer(Explorer):
    """Notebook 04: a straight-start run with a fixed rudder; track and yaw rate."""

    figsize = (9, 4.5)

    def __init__(self, ship=None):
        super().__init__(ship, {
            "rudder_deg": _slider("rudder (+ port)", 0.0, -MAX_RUDDER_DEG, MAX_RUDDER_DEG, 0.5, "deg"),
            "speed_kn": _slider("command speed", 15.0, 4.0, 20.0, 0.5, "kn"),
            "duration_s": _slider("duration", 1000, 100, 3000, 100, "s", float_=False),
        }, "ABS model: run with a fixed rudder")

    def draw(self, figure, rudder_deg, speed_kn, duration_s):
        result = straight_run(self.ship, speed_kn=speed_kn, rudder_deg=rudder_deg, duration_s=duration_s,
                              sample_s=max(1.0, duration_s / 600))
        ax1, ax2 = figure.subplots(1, 2)
        plots.track(result.series, ax=ax1)
        ax1.set_title("track")
        ax2.plot(result.series.index, result.series["r_deg_s"])
        ax2.set(xlabel="time t [s]", ylabel="yaw rate r [deg/s]", title="yaw rate (negative = to port)")
        ax2.grid(alpha=0.3)
        figure.tight_layout()
        m = result.metrics
        return _table_html([("final yaw rate [deg/s]", f"{m['r_deg_s']:.4f}"),
                            ("final u [m/s]", f"{m['u_m_s']:.3f}"),
                            ("final v [m/s]", f"{m['v_m_s']:.3f}"),
                            ("final heading [deg]", f"{m['heading_deg']:.1f}")], f"after {duration_s} s")


class CircleExplorer(Explorer):
    """Notebook 06: the turning circle with its marks, a metrics table and the IMO turning verdict."""

    def __init__(self, ship=None):
        super().__init__(ship, {
            "rudder_deg": _slider("rudder angle", MAX_RUDDER_DEG, 5.0, MAX_RUDDER_DEG, 1.0, "deg"),
            "speed_kn": _slider("approach speed", 15.0, 4.0, 20.0, 0.5, "kn"),
            "rate_deg_s": _slider("rudder rate", DEFAULT_RUDDER_RATE_DEG_S, 0.5, 10.0, 0.01, "deg/s"),
            "instant": widgets.Checkbox(value=False, description="instantaneous rudder"),
            "execute_s": _slider("execute time", 60.0, 0.0, 300.0, 10.0, "s"),
            "side": widgets.ToggleButtons(options=["port", "starboard"], value="port", description="turn to"),
        }, "Turning circle explorer")

    def draw(self, figure, rudder_deg, speed_kn, rate_deg_s, instant, execute_s, side):
        rudder = rudder_deg if side == "port" else -rudder_deg
        result = circle_test(self.ship, speed_kn=speed_kn, rudder_deg=rudder, execute_s=execute_s,
                             rate_deg_s=None if instant else rate_deg_s, duration_s=execute_s + 900.0,
                             sample_s=2.0)
        ax = figure.subplots()
        plots.track(result.series, ax=ax)
        plots.circle_marks(result, ax)
        ax.set_title(f"{rudder_deg:g}° to {side} at {speed_kn:g} kn")
        ax.legend(loc="lower right", fontsize=7)
        figure.tight_layout()
        m, L = result.metrics, self.ship.L_m
        rows = [(name, f"{m[key]:.1f} m = {m[key] / L:.3f} L") for name, key in
                [("advance", "advance_m"), ("transfer", "transfer_m"),
                 ("tactical diameter", "tactical_diameter_m")]]
        rows += [("time to 90° [s]", f"{m['time_to_90_s']:.1f}"),
                 ("steady speed ratio", f"{m['steady_speed_ratio']:.3f}"),
                 ("steady drift [deg]", f"{m['steady_drift_deg']:.2f}")]
        found = criteria.judge(L, knots_to_m_s(speed_kn), circle=m)
        note = "" if rudder_deg == MAX_RUDDER_DEG else "<div><small>(IMO judges the 35° circle)</small></div>"
        return _table_html(rows, "turning circle") + "<br>" + _criteria_html(found) + note


class ZigzagExplorer(Explorer):
    """Notebook 07: heading and rudder against time, overshoots, and the IMO yaw-checking verdict."""

    figsize = (8.5, 4.5)

    def __init__(self, ship=None):
        super().__init__(ship, {
            "rudder_deg": _slider("rudder angle", 10.0, 5.0, 30.0, 1.0, "deg"),
            "heading_deg": _slider("check heading", 10.0, 5.0, 30.0, 1.0, "deg"),
            "speed_kn": _slider("approach speed", 15.0, 4.0, 20.0, 0.5, "kn"),
            "rate_deg_s": _slider("rudder rate", DEFAULT_RUDDER_RATE_DEG_S, 0.5, 10.0, 0.01, "deg/s"),
        }, "Zig-zag explorer")

    def draw(self, figure, rudder_deg, heading_deg, speed_kn, rate_deg_s):
        result = zigzag_test(self.ship, speed_kn=speed_kn, rudder_deg=rudder_deg, heading_deg=heading_deg,
                             rate_deg_s=rate_deg_s, reversals=3, sample_s=2.0)
        ax = figure.subplots()
        plots.zigzag(result, ax)
        ax.set_title(f"{rudder_deg:g}/{heading_deg:g} zig-zag at {speed_kn:g} kn")
        figure.tight_layout()
        m, L, V = result.metrics, self.ship.L_m, knots_to_m_s(speed_kn)
        rows = [(f"overshoot {k} [deg]", f"{x:.2f}") for k, x in enumerate(m["overshoots_deg"], 1)]
        rows += [("initial turning time [s]", f"{m['initial_turning_time_s']:.1f}"),
                 ("period [s]", f"{m['period_s']:.1f}"), ("L/V [s]", f"{L / V:.1f}")]
        if rudder_deg == heading_deg == 10:
            verdict = _criteria_html(criteria.judge(L, V, zigzag_10=m))
        elif rudder_deg == heading_deg == 20:
            verdict = _criteria_html(criteria.judge(L, V, zigzag_20=m))
        else:
            verdict = "<div><small>IMO yaw-checking criteria are set for the 10/10 and 20/20 tests.</small></div>"
        return _table_html(rows, "zig-zag") + "<br>" + verdict


class VariantExplorer(Explorer):
    """Notebook 05: switch groups of derivatives off or scale the mass; compare with the default."""

    figsize = (8.5, 4)

    def __init__(self, ship=None):
        ship = ship_or_default(ship)
        self._default_circle = circle_test(ship, sample_s=2.0)
        self._default = variants.trial_metrics(ship, circle=self._default_circle)
        controls = {f"off_{group}": widgets.Checkbox(value=False, description=f"{group} off")
                    for group in DERIVATIVE_GROUPS if group != "added_mass"}
        controls["Nv_scale"] = _slider("scale Nv", 1.0, 0.5, 1.5, 0.05, "-")
        controls["Nr_scale"] = _slider("scale Nr", 1.0, 0.5, 1.5, 0.05, "-")
        controls["mass_scale"] = _slider("scale m', Iz'", 1.0, 0.7, 1.3, 0.05, "-")
        super().__init__(ship, controls, "Switch derivatives off: circle and 10/10 zig-zag against the default")

    def draw(self, figure, Nv_scale, Nr_scale, mass_scale, **switches):
        scale = {key[4:]: 0.0 for key, on in switches.items() if on}
        scale.update(Nv=Nv_scale, Nr=Nr_scale, m_prime=mass_scale, Iz_prime=mass_scale)
        variant = modified(self.ship, scale=scale)
        circle = circle_test(variant, sample_s=2.0)
        metrics = variants.trial_metrics(variant, circle=circle)
        ax1, ax2 = figure.subplots(1, 2)
        plots.track(self._default_circle.series, ax=ax1, label="default", color="gray")
        plots.track(circle.series, ax=ax1, label="variant")
        ax1.legend(fontsize=7)
        ax1.set_title("35° port circle")
        names = list(metrics)
        ax2.barh(names, [100 * (metrics[k] / self._default[k] - 1) for k in names])
        ax2.axvline(0, color="k", lw=0.8)
        ax2.set(xlabel="change from default [%]", title="trial metrics")
        figure.tight_layout()
        table = pd.DataFrame({"default": self._default, "variant": metrics})
        table["change %"] = 100 * (table["variant"] / table["default"] - 1)
        return table.round(3).to_html(classes="explorer-table")
