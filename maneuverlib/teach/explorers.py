"""Instructor explorers: controls that rerun a trial and redraw its plot, metrics and IMO verdict.

Each explorer is a small object with its controls, one persistent matplotlib Figure on an Agg
canvas, an image of it, a metrics area and ``update()``; ``.widget`` is what a notebook displays.

Why it is fast enough to follow a drag (numbers in the issue note, `make bench`): the axes and
every line, marker and label are made once; an update moves them (``set_data``, ``set_position``)
and renders the canvas to a PNG of fixed size, with no ``tight_layout`` and no tight bounding box.
Sliders send values while they move (``continuous_update=True``); inside a kernel an update is
run from the event loop a few milliseconds after a change, and changes that arrive while one runs
are merged into the next, so a fast drag never queues work and the last value always wins.

An error (a setting the model cannot run) replaces the plot by a placeholder of the same size that
says why. ``present=True`` is the presentation mode: larger type for a projector.
"""
import asyncio
import html
import io
import math
import time

import ipywidgets as widgets
import matplotlib
import numpy as np
from IPython.display import display
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from PIL import Image

from .. import criteria, variants
from ..maneuvers import circle_test, neutral_rudder, straight_run, zigzag_test
from ..ship import DERIVATIVE_GROUPS, modified, ship_or_default
from ..units import DEFAULT_RUDDER_RATE_DEG_S, MAX_RUDDER_DEG, knots_to_m_s

EXPECTED_ERRORS = (ValueError, RuntimeError)  # ModelValidityError is a ValueError
COALESCE_S = 0.01  # wait this long after a change, so that changes queued behind it merge into one run
DPI = 100
KEPT_COLOR = "0.6"  # the kept run, in grey
IMO_COLOR = "#c62828"
# Type sizes in points at DPI = 100 (1 pt = 1.39 px): 12 pt is 16.7 px, the projector minimum.
FONT_PT = {False: 10.0, True: 12.5}
FONT_PX = {False: 14, True: 17}  # the HTML: controls and metrics
COLUMN_PX = {False: 400, True: 450}  # the controls column
# An "overshoot" larger than this is a swing the rudder did not check: outside what a zig-zag measures.
MEANINGFUL_OVERSHOOT_DEG = 90.0


def _slider(description, value, low, high, step, unit, fmt=".1f", integer=False):
    """Return a slider that sends its value while it moves (the explorer merges fast changes)."""
    kind = widgets.IntSlider if integer else widgets.FloatSlider
    label = f"{description} [{unit}]" if unit else description
    return kind(value=value, min=low, max=high, step=step, description=label, continuous_update=True,
                readout_format="d" if integer else fmt, style={"description_width": "165px"},
                layout=widgets.Layout(width="390px"))


def _checkbox(description, value=False):
    """Return a checkbox aligned with the sliders' labels."""
    return widgets.Checkbox(value=value, description=description, indent=False,
                            layout=widgets.Layout(width="auto", margin="2px 0 2px 170px"))


def _toggle(description, options, value):
    """Return toggle buttons with a label aligned with the sliders'."""
    return widgets.ToggleButtons(options=options, value=value, description=description,
                                 style={"description_width": "165px", "button_width": "100px"})


def _button(description, tooltip=""):
    """Return a compact button."""
    return widgets.Button(description=description, tooltip=tooltip or description,
                          layout=widgets.Layout(width="auto"))


def _error_html(error):
    """Return an HTML snippet that explains an error in one readable line."""
    return (f"<div class='explorer-error' style='color:#b00020'><b>Cannot run this setting:</b> "
            f"{html.escape(str(error))}</div>")


def _number(value, decimals=0):
    """Return a number with a fixed count of decimals and a true minus sign."""
    return f"{value:.{decimals}f}".replace("-", "−")


def _table_html(rows, caption, kept_rows=None, headers=("this run", "kept")):
    """Return an HTML table of (name, value) rows; with kept_rows a second column of the kept run."""
    kept = dict(kept_rows or [])
    head = ""
    if kept_rows:
        head = (f"<tr><th></th><th style='text-align:right'>{headers[0]}</th>"
                f"<th style='text-align:right;color:#777'>{headers[1]}</th></tr>")
    body = []
    for name, value in rows:
        cells = f"<td>{html.escape(name)}</td><td style='text-align:right'>{value}</td>"
        if kept_rows:
            cells += f"<td style='text-align:right;color:#777'>{kept.get(name, '')}</td>"
        body.append(f"<tr>{cells}</tr>")
    return (f"<table class='explorer-table'><caption style='text-align:left'><b>{html.escape(caption)}"
            f"</b></caption>{head}{''.join(body)}</table>")


def _criteria_html(found):
    """Return HTML lines of IMO criteria: value, limit and pass/fail."""
    lines = []
    for c in found:
        color = "#1b5e20" if c.passed else "#b00020"
        lines.append(f"<div style='color:{color}'>{html.escape(c.name)}: {c.value:.2f} {c.unit} "
                     f"(limit {c.limit:.2f}) <b>{'pass' if c.passed else 'FAIL'}</b></div>")
    return "".join(lines)


def _style_html(present):
    """Return the explorers' CSS (scoped to their box): fixed widths, aligned labels, type sizes."""
    px = FONT_PX[present]
    return (f"<style>.maneuver-explorer.present-{present} .widget-label, "
            f".maneuver-explorer.present-{present} .widget-readout, "
            f".maneuver-explorer.present-{present} .widget-toggle-button, "
            f".maneuver-explorer.present-{present} .widget-button, "
            f".maneuver-explorer.present-{present} .widget-checkbox label, "
            f".maneuver-explorer.present-{present} .explorer-metrics {{font-size:{px}px}} "
            f".maneuver-explorer .explorer-table td, .maneuver-explorer .explorer-table th "
            f"{{padding:0 10px 0 0;line-height:1.3}} "
            f".maneuver-explorer .explorer-placeholder {{display:flex;align-items:center;"
            f"justify-content:center;border:1px dashed #b00020;box-sizing:border-box;padding:24px;"
            f"font-size:{px + 2}px;color:#b00020;text-align:center}}</style>")


class Explorer:
    """Base of the explorers: controls, one persistent Figure, its image, metrics, reset and keep.

    Subclasses give ``title``, ``size_px``, ``make_controls()``, ``build(figure)`` (make the axes
    and artists once), ``run(**values)`` (the trial, or a ValueError) and ``show(result, values)``
    (move the artists; return (rows, extra HTML) for the metrics); ``kept_lines(result)`` gives the
    lines a kept run leaves in grey.
    """

    title = ""
    size_px = (640, 480)
    metrics_below_plot = False

    def __init__(self, ship=None, present=False):
        self.ship = ship_or_default(ship)
        self.present = bool(present)
        self.rc = {"font.size": FONT_PT[self.present], "axes.titlesize": "medium",
                   "legend.fontsize": "medium", "axes.labelsize": "medium"}
        self.controls = self.make_controls()
        if self.present:  # wider labels for the larger type
            for control in self.controls.values():
                if isinstance(control, (widgets.FloatSlider, widgets.IntSlider, widgets.ToggleButtons)):
                    control.style.description_width = "215px"
                if isinstance(control, (widgets.FloatSlider, widgets.IntSlider)):
                    control.layout.width = "440px"
                elif isinstance(control, widgets.Checkbox) and self.metrics_below_plot is False:
                    control.layout.margin = "2px 0 2px 220px"
        self.defaults = {key: control.value for key, control in self.controls.items()}
        width, height = self.size_px
        self.figure = Figure(figsize=(width / DPI, height / DPI), dpi=DPI)
        self.canvas = FigureCanvasAgg(self.figure)
        self.animated, self.scaled_axes, self._background, self.full_redraws = [], [], None, 0
        with matplotlib.rc_context(self.rc):
            self.build(self.figure)
        layout = widgets.Layout(width=f"{width}px", height=f"{height}px", flex="0 0 auto")
        self.image = widgets.Image(format="png", layout=layout)
        self.image.add_class("explorer-plot")
        self.placeholder = widgets.HTML(layout=widgets.Layout(width=f"{width}px", height=f"{height}px",
                                                              display="none"))
        self.placeholder.add_class("explorer-placeholder")
        self.metrics = widgets.HTML(layout=widgets.Layout(min_height="190px",
                                                          width=f"{COLUMN_PX[self.present] - 10}px"))
        self.metrics.add_class("explorer-metrics")
        self.status = widgets.HTML()
        self.status.add_class("explorer-status")
        self.reset_button = _button("reset", "set every control back to its default")
        self.keep_button = _button("keep this run", "keep this run in grey for comparison")
        self.clear_button = _button("clear kept", "remove the kept run")
        self.reset_button.on_click(lambda _b: self.reset())
        self.keep_button.on_click(lambda _b: self.keep())
        self.clear_button.on_click(lambda _b: self.clear_kept())
        self.result, self.kept, self.kept_rows, self._rows = None, None, None, None
        self.last_update_s = float("nan")
        self._holding, self._scheduled = False, False
        for control in self.controls.values():
            control.observe(self._on_change, names="value")
        buttons = widgets.HBox([self.reset_button, self.keep_button, self.clear_button, *self.extra_buttons()],
                               layout=widgets.Layout(flex_flow="row wrap", margin="4px 0 4px 0"))
        self.rows = self.control_rows()
        title = widgets.HTML(f"<b>{html.escape(self.title)}</b>")
        plot = [self.image, self.placeholder]
        if self.metrics_below_plot:  # a tall column of controls: the numbers go under the plot
            self.metrics.layout = widgets.Layout(width=f"{width}px")
            column = widgets.VBox([title, *self.rows, buttons, self.status],
                                  layout=widgets.Layout(width=f"{COLUMN_PX[self.present]}px", flex="0 0 auto"))
            right = widgets.VBox([*plot, self.metrics], layout=widgets.Layout(flex="0 0 auto"))
        else:
            column = widgets.VBox([title, *self.rows, buttons, self.metrics, self.status],
                                  layout=widgets.Layout(width=f"{COLUMN_PX[self.present]}px", flex="0 0 auto"))
            right = widgets.VBox(plot, layout=widgets.Layout(flex="0 0 auto"))
        box = widgets.HBox([widgets.HTML(_style_html(self.present)), column, right],
                           layout=widgets.Layout(align_items="flex-start"))
        box.add_class("maneuver-explorer")
        box.add_class(f"present-{self.present}")
        self.widget = box
        self.update()

    # --- to be given by the subclasses -------------------------------------------------------
    def make_controls(self):
        """Return the controls by name (subclasses)."""
        raise NotImplementedError

    def control_rows(self):
        """Return the widgets of the controls column, in order (default: the controls)."""
        return list(self.controls.values())

    def extra_buttons(self):
        """Return preset buttons (subclasses)."""
        return []

    def build(self, figure):
        """Make the axes and artists once (subclasses)."""
        raise NotImplementedError

    def run(self, **values):
        """Return the trial result for the control values (subclasses)."""
        raise NotImplementedError

    def show(self, result, values):
        """Move the artists to result; return (rows, extra HTML) for the metrics (subclasses)."""
        raise NotImplementedError

    def kept_lines(self, result):
        """Return the (x, y) lines a kept run leaves on the plot (subclasses)."""
        return []

    def show_kept(self, lines):
        """Draw the kept lines in grey, or hide them when lines is empty (subclasses)."""

    caption = ""

    # --- the machinery -------------------------------------------------------------------------
    def values(self):
        """Return the current control values by name."""
        return {key: control.value for key, control in self.controls.items()}

    def set_values(self, **values):
        """Set several controls at once, then update once."""
        self._holding = True
        try:
            for key, value in values.items():
                self.controls[key].value = value
        finally:
            self._holding = False
        return self.update()

    def reset(self):
        """Set every control back to its default and update."""
        return self.set_values(**self.defaults)

    def keep(self):
        """Keep the current run: its lines stay on the plot in grey and its numbers in the table."""
        if self.result is None:
            return
        self.kept, self.kept_rows = self.kept_lines(self.result), self._rows
        self.update()

    def clear_kept(self):
        """Forget the kept run."""
        self.kept, self.kept_rows = None, None
        self.update()

    def _on_change(self, change):
        if self._holding:
            return
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:  # no event loop (a script, a test): update now
            self.update()
            return
        if not self._scheduled:  # one update at a time; it reads the newest values when it runs
            self._scheduled = True
            loop.call_later(COALESCE_S, self._scheduled_update)

    def _scheduled_update(self):
        self._scheduled = False
        self.update()

    def update(self):
        """Rerun the trial for the current settings and redraw; return the time taken (s)."""
        start = time.perf_counter()
        values = self.values()
        try:
            result = self.run(**values)
            with matplotlib.rc_context(self.rc):
                self.show_kept(self.kept or [])
                rows, extra = self.show(result, values)
                png = self._render()
        except EXPECTED_ERRORS as error:
            self.result, self._rows = None, None
            self.placeholder.value = (f"<div><b>This setting cannot run</b><br><br>{html.escape(str(error))}"
                                      f"<br><br>Change a control or press <i>reset</i>.</div>")
            self.placeholder.layout.display = "flex"
            self.image.layout.display = "none"
            self.metrics.value = _error_html(error)
        else:
            self.result, self._rows = result, rows
            # The numbers first, then the plot: when the browser shows the new plot, they are there.
            self.metrics.value = _table_html(rows, self.caption_for(values), self.kept_rows) + extra
            self.image.value = png
            self.image.layout.display = ""
            self.placeholder.layout.display = "none"
        self.last_update_s = time.perf_counter() - start
        self.status.value = f"<small style='color:#777'>updated in {1e3 * self.last_update_s:.0f} ms</small>"
        return self.last_update_s

    def caption_for(self, values):
        """Return the caption of the metrics table (subclasses may add the settings)."""
        return self.caption

    def autoscale(self, ax):
        """Set ax's limits to fit its data (subclasses may make them symmetric)."""
        ax.autoscale_view()

    def _limits_hold(self, ax):
        """Return True if the current limits of ax still frame its data well (no new background)."""
        ax.relim(visible_only=True)
        bx0, by0, bx1, by1 = ax.dataLim.extents
        if not all(math.isfinite(v) for v in (bx0, by0, bx1, by1)):
            return True
        (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
        inside = x0 <= bx0 and bx1 <= x1 and y0 <= by0 and by1 <= y1
        fill_x, fill_y = (bx1 - bx0) / (x1 - x0), (by1 - by0) / (y1 - y0)
        if ax.get_aspect() == 1.0:  # equal aspect: one direction fills, the other follows the shape
            return inside and max(fill_x, fill_y) >= 0.6
        return inside and min(fill_x, fill_y) >= 0.5

    def _render(self):
        """Return the figure as PNG bytes.

        The static part (axes, ticks, labels, legend) is drawn only when the limits must change;
        otherwise the saved background is restored and only the animated artists are drawn on it.
        """
        stale = [ax for ax in self.scaled_axes if not self._limits_hold(ax)]
        if stale or self._background is None:
            for ax in stale:
                self.autoscale(ax)
            self.canvas.draw()  # draws everything but the animated artists
            self._background = self.canvas.copy_from_bbox(self.figure.bbox)
            self.full_redraws += 1
        else:
            self.canvas.restore_region(self._background)
        for artist in self.animated:
            if artist.get_visible():
                artist.axes.draw_artist(artist)
        rgba = np.asarray(self.canvas.buffer_rgba())
        out = io.BytesIO()
        Image.fromarray(rgba[..., :3]).save(out, format="png", compress_level=1)
        return out.getvalue()

    def animate(self, *artists):
        """Mark artists as the moving part of the plot: drawn on every update over the background."""
        for artist in artists:
            artist.set_animated(True)
            self.animated.append(artist)

    def _ipython_display_(self):
        display(self.widget)


def _track_axes(ax):
    """Set up an Axes for tracks: east horizontal, north vertical, equal aspect."""
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east y0 [m]")
    ax.set_ylabel("north x0 [m]")
    ax.grid(True, alpha=0.3)


class _KeptLines:
    """Grey lines on an Axes for a kept run."""

    def __init__(self, ax, count, label="kept run (grey)"):
        self.lines = [ax.plot([], [], color=KEPT_COLOR, lw=2.0, label=label if k == 0 else None,
                              zorder=1)[0] for k in range(count)]

    def show(self, data):
        for k, line in enumerate(self.lines):
            if k < len(data):
                line.set_data(*data[k])
                line.set_visible(True)
            else:
                line.set_data([], [])
                line.set_visible(False)


def _legend_above(figure, ncol, top):
    """Put the figure's legend in a band above the axes (it never covers the data)."""
    handles, labels = [], []
    for ax in figure.axes:
        h, l = ax.get_legend_handles_labels()
        handles += h
        labels += l
    figure.legend(handles, labels, loc="upper center", ncol=ncol, frameon=False, bbox_to_anchor=(0.5, 1.0),
                  handlelength=1.6, columnspacing=1.2, borderaxespad=0.2)
    figure.subplots_adjust(top=top)


def _imo_turning_box(execute, L_m, turn_side):
    """Return (east, north) of the IMO turning limits from the execute mark: the advance line
    4.5 L ahead and the tactical-diameter line 5 L to the side of the turn."""
    psi = math.radians(execute.heading_deg)
    along = np.array([math.sin(psi), math.cos(psi)])
    side = 1.0 if turn_side == "starboard" else -1.0
    across = side * np.array([math.cos(psi), -math.sin(psi)])
    start = np.array([execute.y0_m, execute.x0_m])
    corner = start + 4.5 * L_m * along + 5.0 * L_m * across
    points = np.array([start + 4.5 * L_m * along, corner, start + 5.0 * L_m * across,
                       start + 5.0 * L_m * across - 1.0 * L_m * along])
    return points[:, 0], points[:, 1]


class RunExplorer(Explorer):
    """Notebook 04: a straight-start run with a fixed rudder; track and yaw rate."""

    title = "ABS model: a run with a fixed rudder"
    size_px = (700, 470)
    caption = "end of the run"

    def make_controls(self):
        return {
            "rudder_deg": _slider("rudder (+ = port)", 0.0, -MAX_RUDDER_DEG, MAX_RUDDER_DEG, 0.01, "deg", ".2f"),
            "speed_kn": _slider("command speed", 15.0, 4.0, 20.0, 0.5, "kn"),
            "duration_s": _slider("duration", 1000, 100, 3000, 100, "s", integer=True),
            "execute_s": _slider("rudder execute at", 0.0, 0.0, 300.0, 10.0, "s", ".0f"),
            "rate_deg_s": _slider("rudder rate", DEFAULT_RUDDER_RATE_DEG_S, 0.5, 10.0, 0.01, "deg/s", ".2f"),
            "instant": _checkbox("instantaneous rudder", True),
        }

    def extra_buttons(self):
        button = _button("neutral rudder", "the rudder angle that holds a straight course at this speed")
        button.on_click(lambda _b: self.neutral())
        return [button]

    def neutral(self):
        """Set the rudder to the neutral rudder of the current speed (to the slider's 0.01 deg)."""
        angle = neutral_rudder(self.ship, speed_kn=self.controls["speed_kn"].value).rudder_deg
        return self.set_values(rudder_deg=round(angle, 2))

    def build(self, figure):
        figure.subplots_adjust(left=0.13, right=0.98, bottom=0.12, wspace=0.42)
        self.ax_track, self.ax_rate = figure.subplots(1, 2)
        _track_axes(self.ax_track)
        self.ax_rate.set(xlabel="time t [s]", ylabel="yaw rate r [deg/s]  (− = to port)")
        self.ax_rate.grid(True, alpha=0.3)
        self.kept_track = _KeptLines(self.ax_track, 1)
        self.kept_rate = _KeptLines(self.ax_rate, 1, label=None)
        self.track_line, = self.ax_track.plot([], [], color="C0", lw=2.0, label="this run")
        self.start_mark, = self.ax_track.plot([0.0], [0.0], "ks", ms=7, label="start")
        self.execute_mark, = self.ax_track.plot([], [], "k^", ms=8, label="execute")
        self.rate_line, = self.ax_rate.plot([], [], color="C0", lw=2.0)
        self.ax_rate.axhline(0.0, color="k", lw=0.8)
        _legend_above(figure, 4, 0.9)
        self.animate(*self.kept_track.lines, *self.kept_rate.lines, self.track_line, self.start_mark,
                     self.execute_mark, self.rate_line)
        self.scaled_axes = [self.ax_track, self.ax_rate]

    def run(self, rudder_deg, speed_kn, duration_s, execute_s, rate_deg_s, instant):
        return straight_run(self.ship, speed_kn=speed_kn, rudder_deg=rudder_deg, duration_s=duration_s,
                            execute_s=execute_s, rate_deg_s=None if instant else rate_deg_s,
                            sample_s=max(1.0, duration_s / 500))

    def kept_lines(self, result):
        s = result.series
        return [(s["y0_m"].to_numpy(), s["x0_m"].to_numpy()), (s.index.to_numpy(), s["r_deg_s"].to_numpy())]

    def show_kept(self, lines):
        self.kept_track.show(lines[:1])
        self.kept_rate.show(lines[1:])

    def show(self, result, values):
        s = result.series
        self.track_line.set_data(s["y0_m"].to_numpy(), s["x0_m"].to_numpy())
        self.rate_line.set_data(s.index.to_numpy(), s["r_deg_s"].to_numpy())
        execute = result.marks["execute"]
        self.execute_mark.set_data([execute.y0_m], [execute.x0_m])
        self.execute_mark.set_visible(values["execute_s"] > 0)
        m = result.metrics
        rows = [("yaw rate [deg/s]", _number(m["r_deg_s"], 3)), ("surge u [m/s]", _number(m["u_m_s"], 2)),
                ("sway v [m/s]", _number(m["v_m_s"], 2)), ("heading [deg]", _number(m["heading_deg"], 0))]
        return rows, f"<div><small>after {values['duration_s']} s; heading + = starboard</small></div>"


class CircleExplorer(Explorer):
    """Notebook 06: the turning circle with its marks, a metrics table and the IMO turning verdict."""

    title = "Turning circle explorer"
    size_px = (640, 520)
    caption = "turning circle"

    def make_controls(self):
        return {
            "rudder_deg": _slider("rudder angle", MAX_RUDDER_DEG, 5.0, MAX_RUDDER_DEG, 1.0, "deg", ".0f"),
            "speed_kn": _slider("approach speed", 15.0, 4.0, 20.0, 0.5, "kn"),
            "rate_deg_s": _slider("rudder rate", DEFAULT_RUDDER_RATE_DEG_S, 0.5, 10.0, 0.01, "deg/s", ".2f"),
            "instant": _checkbox("instantaneous rudder"),
            "execute_s": _slider("rudder execute at", 60.0, 0.0, 300.0, 10.0, "s", ".0f"),
            "run_LV": _slider("run after execute", 20, 16, 40, 1, "L/V", integer=True),
            "side": _toggle("turn to", ["port", "starboard"], "port"),
        }

    def build(self, figure):
        figure.subplots_adjust(left=0.17, right=0.97, bottom=0.11)
        ax = self.ax = figure.add_subplot()
        _track_axes(ax)
        self.kept_track = _KeptLines(ax, 1)
        self.imo_box, = ax.plot([], [], ls="--", color=IMO_COLOR, lw=1.5, label="IMO limits")
        self.track_line, = ax.plot([], [], color="C0", lw=2.0)
        self.execute_mark, = ax.plot([], [], "ks", ms=7, label="execute")
        self.mark_90, = ax.plot([], [], "o", color="C1", ms=8, label="turned 90°")
        self.mark_180, = ax.plot([], [], "o", color="C3", ms=8, label="turned 180°")
        arrow = dict(arrowstyle="<->", lw=1.5)
        self.advance_arrow = ax.annotate("", xy=(0, 0), xytext=(0, 0), arrowprops=dict(arrow, color="C2"))
        self.transfer_arrow = ax.annotate("", xy=(0, 0), xytext=(0, 0), arrowprops=dict(arrow, color="C1"))
        self.diameter_arrow = ax.annotate("", xy=(0, 0), xytext=(0, 0), arrowprops=dict(arrow, color="C3"))
        self.advance_text = ax.text(0, 0, "", color="C2", va="center")
        self.transfer_text = ax.text(0, 0, "", color="C1", ha="center", va="bottom")
        self.diameter_text = ax.text(0, 0, "", color="C3", ha="center", va="top")
        _legend_above(figure, 3, 0.86)
        self.animate(*self.kept_track.lines, self.imo_box, self.track_line, self.execute_mark, self.mark_90,
                     self.mark_180, self.advance_arrow, self.transfer_arrow, self.diameter_arrow,
                     self.advance_text, self.transfer_text, self.diameter_text)
        self.scaled_axes = [ax]

    def caption_for(self, values):
        return f"{values['rudder_deg']:g}° to {values['side']} at {values['speed_kn']:g} kn"

    def duration_s(self, speed_kn, execute_s, run_LV):
        """Return the run's duration (s): execute time plus run_LV times L/V, so it follows the speed."""
        return execute_s + run_LV * self.ship.L_m / knots_to_m_s(speed_kn)

    def run(self, rudder_deg, speed_kn, rate_deg_s, instant, execute_s, run_LV, side):
        rudder = rudder_deg if side == "port" else -rudder_deg
        return circle_test(self.ship, speed_kn=speed_kn, rudder_deg=rudder, execute_s=execute_s,
                           rate_deg_s=None if instant else rate_deg_s,
                           duration_s=self.duration_s(speed_kn, execute_s, run_LV), sample_s=2.0)

    def kept_lines(self, result):
        s = result.series
        return [(s["y0_m"].to_numpy(), s["x0_m"].to_numpy())]

    def show_kept(self, lines):
        self.kept_track.show(lines)

    def show(self, result, values):
        s, m, L = result.series, result.metrics, self.ship.L_m
        self.track_line.set_data(s["y0_m"].to_numpy(), s["x0_m"].to_numpy())
        execute, at_90, at_180 = (result.marks[k] for k in ("execute", "turned_90", "turned_180"))
        psi = math.radians(execute.heading_deg)
        along = np.array([math.sin(psi), math.cos(psi)])
        side = 1.0 if result.turn_side == "starboard" else -1.0
        across = side * np.array([math.cos(psi), -math.sin(psi)])
        start = np.array([execute.y0_m, execute.x0_m])
        foot90 = start + m["advance_m"] * along
        foot180 = start + m["tactical_diameter_m"] * across
        p90, p180 = np.array([at_90.y0_m, at_90.x0_m]), np.array([at_180.y0_m, at_180.x0_m])
        self.execute_mark.set_data([start[0]], [start[1]])
        self.mark_90.set_data([p90[0]], [p90[1]])
        self.mark_180.set_data([p180[0]], [p180[1]])
        for arrow, a, b in ((self.advance_arrow, start, foot90), (self.transfer_arrow, foot90, p90),
                            (self.diameter_arrow, start, foot180)):
            arrow.xy, arrow.xyann = tuple(b), tuple(a)
        self.advance_text.set_position(tuple(start + 0.5 * m["advance_m"] * along - 0.1 * L * across))
        self.advance_text.set_text(f"advance\n{m['advance_m']:.0f} m")
        self.advance_text.set_ha("left" if side < 0 else "right")
        self.transfer_text.set_position(tuple((foot90 + p90) / 2 + 0.12 * L * along))
        self.transfer_text.set_text(f"transfer {m['transfer_m']:.0f} m")
        self.diameter_text.set_position(tuple((start + foot180) / 2 - 0.15 * L * along))
        self.diameter_text.set_text(f"tactical diameter {m['tactical_diameter_m']:.0f} m")
        self.imo_box.set_data(*_imo_turning_box(execute, L, result.turn_side))
        judged = values["rudder_deg"] == MAX_RUDDER_DEG
        self.imo_box.set_visible(judged)
        rows = [(name, f"{m[key]:.0f} m = {m[key] / L:.2f} L") for name, key in
                [("advance", "advance_m"), ("transfer", "transfer_m"), ("tactical diameter", "tactical_diameter_m")]]
        rows += [("time to 90° [s]", _number(m["time_to_90_s"])),
                 ("steady speed / approach", _number(m["steady_speed_ratio"], 2)),
                 ("steady drift [deg]", _number(m["steady_drift_deg"], 1))]
        duration = result.settings["duration_s"]
        extra = f"<div><small>run {duration - values['execute_s']:.0f} s after execute</small></div>"
        if judged:
            found = criteria.judge(L, knots_to_m_s(values["speed_kn"]), circle=m)
            extra = "<br>" + _criteria_html(found) + extra
        else:
            extra = "<br><div><small>IMO judges the 35° circle (its limits are drawn then)</small></div>" + extra
        return rows, extra


class ZigzagExplorer(Explorer):
    """Notebook 07: heading change and rudder against time, overshoots and the IMO yaw-checking verdict.

    Both curves are drawn "positive to port": the heading change to port and the rudder angle.
    """

    title = "Zig-zag explorer"
    size_px = (680, 470)
    caption = "zig-zag"
    max_reversals = 6

    def make_controls(self):
        return {
            "rudder_deg": _slider("rudder angle", 10.0, 5.0, 30.0, 1.0, "deg", ".0f"),
            "heading_deg": _slider("check heading", 10.0, 5.0, 30.0, 1.0, "deg", ".0f"),
            "speed_kn": _slider("approach speed", 15.0, 4.0, 20.0, 0.5, "kn"),
            "rate_deg_s": _slider("rudder rate", DEFAULT_RUDDER_RATE_DEG_S, 0.5, 10.0, 0.01, "deg/s", ".2f"),
            "instant": _checkbox("instantaneous rudder"),
            "reversals": _slider("reversals", 3, 2, self.max_reversals, 1, "", integer=True),
            "first_rudder": _toggle("first rudder to", ["port", "starboard"], "port"),
        }

    def extra_buttons(self):
        presets = []
        for angle in (10, 20):
            button = _button(f"{angle}/{angle}", f"the IMO {angle}/{angle} zig-zag")
            button.on_click(lambda _b, a=angle: self.set_values(rudder_deg=float(a), heading_deg=float(a)))
            presets.append(button)
        return presets

    def build(self, figure):
        figure.subplots_adjust(left=0.13, right=0.98, bottom=0.12)
        ax = self.ax = figure.add_subplot()
        self.kept_heading = _KeptLines(ax, 1)
        self.heading_line, = ax.plot([], [], color="C0", lw=2.0, label="heading change (+ = port)")
        self.rudder_line, = ax.plot([], [], "--", color="C1", lw=1.8, label="rudder angle (+ = port)")
        self.check_lines = [ax.axhline(0.0, color="gray", lw=1.0, ls=":") for _ in range(2)]
        self.spans = LineCollection([], colors="C3", lw=4.0, alpha=0.6, label="overshoot")
        ax.add_collection(self.spans)
        self.span_texts = [ax.annotate("", (0, 0), xytext=(0, 0), textcoords="offset points", color="C3",
                                       ha="center") for _ in range(self.max_reversals)]
        self.imo_lines = [ax.axhline(0.0, color=IMO_COLOR, lw=1.5, ls="--", label="IMO limits" if k == 0 else None)
                          for k in range(2)]
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set(xlabel="time t [s]", ylabel="angle to port [deg]")
        ax.grid(True, alpha=0.3)
        _legend_above(figure, 3, 0.84)
        self.animate(*self.kept_heading.lines, *self.check_lines, *self.imo_lines, self.heading_line,
                     self.rudder_line, self.spans, *self.span_texts)
        self.scaled_axes = [ax]

    def caption_for(self, values):
        return (f"{values['rudder_deg']:g}/{values['heading_deg']:g} zig-zag at {values['speed_kn']:g} kn, "
                f"{values['first_rudder']} first")

    def autoscale(self, ax):
        ax.autoscale_view(scaley=False)
        low, high = ax.dataLim.intervaly  # includes the visible IMO lines
        reach = 1.15 * max(abs(low), abs(high))  # room for the overshoot labels
        ax.set_ylim(-reach, reach)

    def run(self, rudder_deg, heading_deg, speed_kn, rate_deg_s, instant, reversals, first_rudder):
        return zigzag_test(self.ship, speed_kn=speed_kn, rudder_deg=rudder_deg, heading_deg=heading_deg,
                           rate_deg_s=None if instant else rate_deg_s, reversals=reversals, sample_s=2.0,
                           first_rudder=first_rudder)

    @staticmethod
    def _to_port(result):
        s = result.series
        return s.index.to_numpy(), -(s["heading_deg"].to_numpy() - s["heading_deg"].iloc[0])

    def kept_lines(self, result):
        return [self._to_port(result)]

    def show_kept(self, lines):
        self.kept_heading.show(lines)

    def show(self, result, values):
        m, L, V = result.metrics, self.ship.L_m, knots_to_m_s(values["speed_kn"])
        t, to_port = self._to_port(result)
        self.heading_line.set_data(t, to_port)
        self.rudder_line.set_data(t, result.series["rudder_deg"].to_numpy())
        check = values["heading_deg"]
        for line, level in zip(self.check_lines, (check, -check)):
            line.set_ydata([level, level])
        psi0 = result.marks["execute"].heading_deg
        segments = []
        for k, text in enumerate(self.span_texts, start=1):
            mark = result.marks.get(f"extreme_{k}")
            if mark is None:
                text.set_visible(False)
                continue
            extreme = -(mark.heading_deg - psi0)
            level = math.copysign(check, extreme)
            segments.append([(mark.t_s, level), (mark.t_s, extreme)])
            text.xy = (mark.t_s, extreme)  # the label sits just beyond the extreme, off the curve
            text.xyann = (0, 6 if extreme > 0 else -6)
            text.set_va("bottom" if extreme > 0 else "top")
            text.set_text(f"{m['overshoots_deg'][k - 1]:.1f}°")
            text.set_visible(True)
        self.spans.set_segments(segments)
        # The IMO limits: levels that the heading extremes must stay within (10/10 and 20/20 only).
        sign = 1.0 if values["first_rudder"] == "port" else -1.0
        standard = values["rudder_deg"] == values["heading_deg"] and values["rudder_deg"] in (10, 20)
        limits = []
        if standard and values["rudder_deg"] == 10:
            lv = L / V
            limits = [sign * (check + criteria.first_overshoot_limit_deg(lv)),
                      -sign * (check + criteria.second_overshoot_limit_deg(lv))]
        elif standard:
            limits = [sign * (check + 25.0)]
        for k, line in enumerate(self.imo_lines):
            line.set_visible(k < len(limits))
            if k < len(limits):
                line.set_ydata([limits[k], limits[k]])
        rows = [(f"overshoot {k} [deg]", _number(x, 1)) for k, x in enumerate(m["overshoots_deg"], 1)]
        rows += [("initial turning time [s]", _number(m["initial_turning_time_s"])),
                 ("period [s]", "—" if math.isnan(m["period_s"]) else _number(m["period_s"])),
                 ("L/V [s]", _number(L / V, 1))]
        warning = ""
        worst = max(m["overshoots_deg"])
        if worst > MEANINGFUL_OVERSHOOT_DEG:
            warning = (f"<div class='explorer-warning' style='color:#b00020'><b>Not a zig-zag result:</b> the "
                       f"{values['rudder_deg']:g}° rudder did not check the swing - the heading ran {worst:.0f}° "
                       f"past the check heading before the yaw reversed. Use more rudder.</div>")
        if standard and values["rudder_deg"] == 10 and len(m["overshoots_deg"]) >= 2:
            verdict = _criteria_html(criteria.judge(L, V, zigzag_10=m))
        elif standard and values["rudder_deg"] == 20:
            verdict = _criteria_html(criteria.judge(L, V, zigzag_20=m))
        else:
            verdict = "<div><small>IMO yaw-checking criteria are set for the 10/10 and 20/20 tests.</small></div>"
        return rows, "<br>" + warning + verdict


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
        controls = {f"off_{group}": _checkbox(f"{GROUP_NAMES[group]} off") for group in GROUP_NAMES}
        for name in self.scaled:
            controls[f"{name}_scale"] = _slider(f"scale {name}", 1.0, 0.5, 1.5, 0.05, "", ".2f")
        controls["mass_scale"] = _slider("scale m′, Iz′", 1.0, 0.7, 1.3, 0.05, "", ".2f")
        return controls

    def control_rows(self):
        rows = []
        for key, control in self.controls.items():
            if key.startswith("off_"):
                names = ", ".join(DERIVATIVE_GROUPS[key[4:]])
                control.layout = widgets.Layout(width="215px" if self.present else "165px", margin="1px 0 1px 4px")
                rows.append(widgets.HBox([control, widgets.HTML(f"<div style='color:#555;font-size:90%;"
                                                                f"line-height:1.25'>{names}</div>",
                                                                layout=widgets.Layout(width="230px"))]))
            else:
                rows.append(control)
        return rows

    def build(self, figure):
        figure.subplots_adjust(left=0.14, right=0.97, bottom=0.15, wspace=0.3)
        self.ax_track, self.ax_bars = figure.subplots(1, 2, gridspec_kw={"width_ratios": [1.15, 1]})
        _track_axes(self.ax_track)
        s = self._default_circle.series
        self.kept_track = _KeptLines(self.ax_track, 1)
        self.ax_track.plot(s["y0_m"], s["x0_m"], color="k", ls=":", lw=1.5, label="default")
        self.track_line, = self.ax_track.plot([], [], color="C0", lw=2.0, label="variant")
        self.imo_box, = self.ax_track.plot(*_imo_turning_box(self._default_circle.marks["execute"], self.ship.L_m,
                                                             "port"), ls="--", color=IMO_COLOR, lw=1.5,
                                           label="IMO limits")
        _legend_above(figure, 4, 0.88)
        names = [VARIANT_METRIC_NAMES[k].replace(" [deg]", "").replace(" / L", "") for k in self._default]
        y = np.arange(len(names))[::-1] * 1.6
        self.bars = self.ax_bars.barh(y, np.zeros(len(names)), height=0.6, color="C0")
        # The names sit above their bars, inside the axes: no wide margin for long tick labels.
        for name, level in zip(names, y):
            self.ax_bars.text(0.02, level + 0.38, name, transform=self.ax_bars.get_yaxis_transform(),
                              va="bottom", ha="left")
        self.ax_bars.set_yticks([])
        self.ax_bars.set_ylim(y[-1] - 0.6, y[0] + 1.3)
        self.ax_bars.axvline(0, color="k", lw=0.8)
        self.ax_bars.set(xlabel="change from default [%]")
        self.ax_bars.grid(True, axis="x", alpha=0.3)
        self.animate(*self.kept_track.lines, self.track_line, *self.bars)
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
        for bar, x in zip(self.bars, change):
            bar.set_width(x)
            bar.set_color("C0" if x <= 0 else "C3")
        # The bars' scale moves in steps (5, 10, 20, 50 ... %) and shrinks only when the bars would
        # look tiny on it, so that most updates keep the background.
        largest = 1.1 * max(abs(x) for x in change)
        if largest > self._bar_reach or 0 < largest < self._bar_reach / 10:
            self._bar_reach = next(r for r in (5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1e3, 1e4, 1e5)
                                   if r >= largest or r == 1e5)
        decimals = {"advance_L": 2, "tactical_diameter_L": 2, "steady_speed_ratio": 2,
                    "overshoot_1_deg": 1, "overshoot_2_deg": 1}
        rows = [(VARIANT_METRIC_NAMES[k], f"{_number(metrics[k], decimals[k])} "
                 f"<span style='color:#777'>({_number(self._default[k], decimals[k])}, "
                 f"{'+' if x >= 0 else ''}{_number(x, 0)} %)</span>") for k, x in zip(self._default, change)]
        return rows, "<div><small>variant (default, change %)</small></div>"
