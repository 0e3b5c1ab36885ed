"""The base of the instructor explorers: controls that rerun a trial and redraw its plot and numbers.

Each explorer is a small object with its controls, one persistent matplotlib Figure on an Agg
canvas, an image of it, a metrics area with the verdicts and ``update()``; ``.widget`` is what a
notebook displays.

Why it is fast enough to follow a drag (``make bench``; tests/test_browser_latency.py times it in a
browser): the axes and every line, marker and label are made once; an update moves them
(``set_data``, ``set_position``) and renders the canvas to a PNG of fixed size (:func:`png_rgb`),
with no ``tight_layout`` and no tight bounding box; the static part (every tick label: a full draw
costs several updates) is drawn again only when the limits must change, and during a drag only when
the data leave them, which then grow with headroom. Sliders send values while they move
(``continuous_update=True``); inside a kernel a change runs its update at the event loop's next
turn, and changes that arrive while one runs are merged into the next (COALESCE_S), so a fast drag
never queues work and the last value always wins. A new explorer warms up (one update at a
neighbouring setting), so that the first press is as fast as the rest.

An error (a setting the model cannot run) replaces the plot by a placeholder of the same size that
says why. The *projector* toggle of every explorer (or ``present=True``) switches presentation mode:
larger type everywhere (no text under 16 px), for a class on a projector.
"""
import asyncio
import html
import itertools
import math
import struct
import time
import zlib

import ipywidgets as widgets
import matplotlib
import numpy as np
from IPython.display import display
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from ..ship import ship_or_default
from . import controls as ui

EXPECTED_ERRORS = (ValueError, RuntimeError)  # ModelValidityError is a ValueError
COALESCE_S = 0.01  # after a change that queued behind an update, wait this long: the others queued merge
DRAG_S = 0.3       # an update that starts within this time of the last one's end is part of a drag
HEADROOM = 0.4     # during a drag, limits that must grow get this much of the span beyond the data
KEPT_COLOR = "0.6"  # the kept run, in grey
IMO_COLOR = "#c62828"
_SCOPES = itertools.count(1)


def rc_params(present):
    """Return the matplotlib settings of an explorer's figure (notebook or projector type)."""
    return {"font.size": ui.FONT_PT[present], "axes.titlesize": "medium", "legend.fontsize": "medium",
            "axes.labelsize": "medium"}


class Explorer:
    """Base of the explorers: controls, one persistent Figure, its image, metrics, reset and keep.

    Subclasses give ``title``, ``size_px``, ``make_controls()``, ``build(figure)`` (make the axes
    and artists once), ``run(**values)`` (the trial, or a ValueError) and ``show(result, values)``
    (move the artists; return (rows, verdicts HTML, note HTML): the verdicts are shown above the
    table, the note under it); ``kept_lines(result)`` gives the lines a kept run leaves in grey.
    """

    title = ""
    size_px = (640, 480)
    metrics_below_plot = False
    caption = ""

    def __init__(self, ship=None, present=False):
        self.ship = ship_or_default(ship)
        self.present = bool(present)
        self.rc = rc_params(self.present)
        self.scope = f"explorer-{next(_SCOPES)}"
        self.controls = self.make_controls()
        self.defaults = {key: control.value for key, control in self.controls.items()}
        width, height = self.size_px
        self.figure = Figure(figsize=(width / ui.DPI, height / ui.DPI), dpi=ui.DPI)
        self.canvas = FigureCanvasAgg(self.figure)
        self._build_figure()
        self.image = widgets.Image(format="png")
        self.image.add_class("explorer-plot")
        self.placeholder = widgets.HTML(layout=widgets.Layout(display="none"))
        self.placeholder.add_class("explorer-placeholder")
        self.metrics = widgets.HTML()
        self.metrics.add_class("explorer-metrics")
        self.status = widgets.HTML()
        self.status.add_class("explorer-status")
        self.reset_button = ui.button("reset", "set every control back to its default")
        self.keep_button = ui.button("keep this run", "keep this run in grey for comparison")
        self.clear_button = ui.button("clear kept", "remove the kept run")
        self.projector = widgets.ToggleButton(value=self.present, description="projector",
                                              tooltip="presentation mode: larger type for a projector",
                                              layout=widgets.Layout(width="auto"))
        self.projector.add_class("explorer-projector")
        self.reset_button.on_click(lambda _b: self.reset())
        self.keep_button.on_click(lambda _b: self.keep())
        self.clear_button.on_click(lambda _b: self.clear_kept())
        self.projector.observe(lambda change: self.set_present(change["new"]), names="value")
        self.result, self.kept, self.kept_rows, self._rows = None, None, None, None
        self.last_update_s = float("nan")
        self._holding, self._scheduled, self._dragging, self._last_end = False, False, False, -math.inf
        for control in self.controls.values():
            control.observe(self._on_change, names="value")
        buttons = widgets.HBox([self.reset_button, self.keep_button, self.clear_button, *self.extra_buttons(),
                                self.projector], layout=widgets.Layout(flex_flow="row wrap", margin="4px 0 4px 0"))
        self.rows = self.control_rows()
        self.title_html = widgets.HTML(f"<div class='explorer-title'>{html.escape(self.title)}</div>")
        column = widgets.VBox([self.title_html, *self.rows, buttons, self.status])
        column.add_class("explorer-controls")
        plot = widgets.VBox([self.image, self.placeholder])
        plot.add_class("explorer-plotbox")
        grid = widgets.Box([column, self.metrics, plot])
        grid.add_class("explorer-grid")
        self.style = widgets.HTML()
        self.widget = widgets.VBox([self.style, grid])
        self.widget.add_class("maneuver-explorer")
        self.widget.add_class(self.scope)
        self._apply_present()
        self.update()
        self.warm_up()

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
        """Move the artists to result; return (rows, verdicts HTML, note HTML) for the metrics (subclasses)."""
        raise NotImplementedError

    def kept_lines(self, result):
        """Return the (x, y) lines a kept run leaves on the plot (subclasses)."""
        return []

    def show_kept(self, lines):
        """Draw the kept lines in grey, or hide them when lines is empty (subclasses)."""

    def caption_for(self, values):
        """Return the caption of the metrics table (subclasses may add the settings)."""
        return self.caption

    def autoscale(self, ax):
        """Set ax's limits to fit its data (subclasses may make them symmetric)."""
        before = ax.get_xlim(), ax.get_ylim()
        ax.autoscale_view()
        self.headroom(ax, before)

    # --- the machinery -------------------------------------------------------------------------
    def values(self):
        """Return the current control values by name."""
        return {key: control.value for key, control in self.controls.items()}

    def set_values(self, **values):
        """Set several controls at once, then update once; return the update's time (s)."""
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

    def set_present(self, present):
        """Switch presentation mode (projector type) on or off: controls, numbers and plot follow."""
        present = bool(present)
        if present != self.present:
            self.present, self.rc = present, rc_params(present)
            self.figure.clear()
            self._build_figure()
            self._apply_present()
            self.update()
        self.projector.value = present

    def warm_up(self):
        """Run one update at a neighbouring setting of the first slider and come back, so that the
        code paths, caches and axis limits of a slider move are ready before the first press."""
        key = next((k for k, c in self.controls.items() if hasattr(c, "step")), None)
        if key is None:
            return
        slider = self.controls[key]
        step = -slider.step if slider.value + slider.step > slider.max else slider.step
        start = self.values()
        self._holding = True
        try:
            slider.value = slider.value + step
        finally:
            self._holding = False
        self.update()
        self.set_values(**start)

    def legend(self, ncol, top, follow=()):
        """Put the figure's legend in a band above the axes (call in ``build``). The artists of follow
        (a kept run) are listed only while they are shown: the legend is redone when they come and go,
        which costs a full draw - so not for an artist the main slider switches (the IMO limits)."""
        self._legend_layout, self._legend_follow, self._legend_shown = (ncol, top), set(follow), None

    def _legend_follows(self):
        """Redo the legend if the labelled artists shown have changed; return True if it was redone."""
        if self._legend_layout is None:
            return False
        shown = tuple((h, l) for ax in self.figure.axes for h, l in zip(*ax.get_legend_handles_labels())
                      if h.get_visible() or h not in self._legend_follow)
        if shown == self._legend_shown:
            return False
        for old in list(self.figure.legends):
            old.remove()
        legend_above(self.figure, *self._legend_layout, entries=shown)
        self._legend_shown = shown
        return True

    def _build_figure(self):
        self.animated, self.scaled_axes, self._background, self.full_redraws = [], [], None, 0
        self._legend_layout = None
        with matplotlib.rc_context(self.rc):
            self.build(self.figure)

    def _apply_present(self):
        for control in self.controls.values():
            ui.size(control, self.present)
        if self.present:
            self.widget.add_class("present")
        else:
            self.widget.remove_class("present")
        self.style.value = ui.explorer_css(self.scope, self.size_px, self.present, self.metrics_below_plot)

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
            # A change that waited while the last update ran (a drag) may have others queued behind
            # it: read them first. Any other change (a key press) runs at the loop's next turn.
            queued = time.perf_counter() - self._last_end < COALESCE_S
            loop.call_later(COALESCE_S if queued else 0.0, self._scheduled_update)

    def _in_drag(self):
        """Return True if the last update ended less than DRAG_S ago (the controls are moving)."""
        return time.perf_counter() - self._last_end < DRAG_S

    def _scheduled_update(self):
        self._scheduled = False
        self.update()

    def update(self):
        """Rerun the trial for the current settings and redraw; return the time taken (s)."""
        start = time.perf_counter()
        self._dragging = self._in_drag()
        values = self.values()
        try:
            result = self.run(**values)
            with matplotlib.rc_context(self.rc):
                self.show_kept(self.kept or [])
                rows, verdicts, note = self.show(result, values)
                png = self._render()
        except EXPECTED_ERRORS as error:
            self.result, self._rows = None, None
            self.placeholder.value = (f"<div><b>This setting cannot run</b><br><br>{html.escape(str(error))}"
                                      f"<br><br>Change a control or press <i>reset</i>.</div>")
            self.placeholder.layout.display = "flex"
            self.image.layout.display = "none"
            self.metrics.value = ui.error_html(error)
        else:
            self.result, self._rows = result, rows
            # The numbers first, then the plot: when the browser shows the new plot, they are there.
            # The verdicts lead: they are what a class looks for, and they stay above the fold.
            self.metrics.value = verdicts + ui.table_html(rows, self.caption_for(values), self.kept_rows) + note
            self.image.value = png
            self.image.layout.display = ""
            self.placeholder.layout.display = "none"
        self.last_update_s = time.perf_counter() - start
        self.status.value = f"updated in {1e3 * self.last_update_s:.0f} ms"
        self._last_end = time.perf_counter()
        return self.last_update_s

    def _limits_hold(self, ax):
        """Return True if the current limits of ax still frame its data well (no new background).

        During a drag the limits hold as long as the data are inside them: a full redraw (every
        tick label drawn again) costs several updates' time, and the drag's frames must keep coming.
        """
        ax.relim(visible_only=True)
        bx0, by0, bx1, by1 = ax.dataLim.extents
        if not all(math.isfinite(v) for v in (bx0, by0, bx1, by1)):
            return True
        (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
        inside = x0 <= bx0 and bx1 <= x1 and y0 <= by0 and by1 <= y1
        if self._dragging:
            return inside
        fill_x, fill_y = (bx1 - bx0) / (x1 - x0), (by1 - by0) / (y1 - y0)
        if ax.get_aspect() == 1.0:  # equal aspect: one direction fills, the other follows the shape
            return inside and max(fill_x, fill_y) >= 0.6
        return inside and min(fill_x, fill_y) >= 0.5

    def headroom(self, ax, before):
        """During a drag, widen ax's new limits by HEADROOM of their span on each side where they
        grew past the limits before (xlim, ylim), so that the next frames of the drag fit in them."""
        if not self._dragging:
            return
        for (low0, high0), (low, high), set_lim in ((before[0], ax.get_xlim(), ax.set_xlim),
                                                    (before[1], ax.get_ylim(), ax.set_ylim)):
            pad = HEADROOM * (high - low)
            set_lim(low - pad if low < low0 else low, high + pad if high > high0 else high, auto=None)

    def _render(self):
        """Return the figure as PNG bytes.

        The static part (axes, ticks, labels, legend) is drawn only when the limits must change;
        otherwise the saved background is restored and only the animated artists are drawn on it.
        """
        stale = [ax for ax in self.scaled_axes if not self._limits_hold(ax)]
        if self._legend_follows() or stale or self._background is None:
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
        width, height = self.canvas.get_width_height()
        return png_rgb(self.canvas.buffer_rgba(), width, height)

    def animate(self, *artists):
        """Mark artists as the moving part of the plot: drawn on every update over the background."""
        for artist in artists:
            artist.set_animated(True)
            self.animated.append(artist)

    def _ipython_display_(self):
        display(self.widget)


def _png_chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png_rgb(rgba, width, height):
    """Return PNG bytes of an opaque RGBA buffer (a canvas's), as RGB.

    Every row unfiltered and zlib's fastest level: a plot is mostly flat colour, so the file is about
    as small as with PNG's adaptive row filters (Pillow's), and it is made in a third of the time.
    """
    rows = np.empty((height, 1 + 3 * width), dtype=np.uint8)
    rows[:, 0] = 0   # filter type 0 (none) for every row
    # one strided copy of R, G, B into the rows (a view of them shaped as pixels), alpha left out
    rows[:, 1:].reshape(height, width, 3)[...] = np.asarray(rgba).reshape(height, width, 4)[:, :, :3]
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)  # 8-bit RGB, deflate, no interlace
    return (b"\x89PNG\r\n\x1a\n" + _png_chunk(b"IHDR", header) + _png_chunk(b"IDAT", zlib.compress(rows, 1))
            + _png_chunk(b"IEND", b""))


def track_axes(ax):
    """Set up an Axes for tracks: east horizontal, north vertical, equal aspect."""
    ax.set_aspect("equal", adjustable="datalim")
    # At most 5 ticks across: "−1500" labels of projector type side by side on a narrow axis collide.
    ax.xaxis.set_major_locator(MaxNLocator(nbins=4, steps=[1, 2, 2.5, 5, 10]))
    ax.set_xlabel("east y0 [m]")
    ax.set_ylabel("north x0 [m]")
    ax.grid(True, alpha=0.3)


class KeptLines:
    """Grey lines on an Axes for a kept run."""

    def __init__(self, ax, count, label="kept run (grey)"):
        self.lines = [ax.plot([], [], color=KEPT_COLOR, lw=2.0, label=label if k == 0 else None,
                              zorder=1)[0] for k in range(count)]

    def show(self, data):
        """Draw the lines of data (a list of (x, y)); hide the lines beyond it."""
        for k, line in enumerate(self.lines):
            if k < len(data):
                line.set_data(*data[k])
                line.set_visible(True)
            else:
                line.set_data([], [])
                line.set_visible(False)


def legend_above(figure, ncol, top, entries=None):
    """Put the figure's legend in a band above the axes (it never covers the data).

    entries: the (artist, label) pairs to list; by default every labelled artist of the axes.
    """
    if entries is None:
        entries = [(h, l) for ax in figure.axes for h, l in zip(*ax.get_legend_handles_labels())]
    handles, labels = [h for h, _ in entries], [l for _, l in entries]
    figure.legend(handles, labels, loc="upper center", ncol=ncol, frameon=False, bbox_to_anchor=(0.5, 1.0),
                  handlelength=1.6, columnspacing=1.2, borderaxespad=0.2)
    figure.subplots_adjust(top=top)


def imo_turning_box(execute, L_m, turn_side):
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
