"""Notebooks 06 and 07's explorers: the turning circle and the zig-zag, with the IMO verdicts."""
import math

import numpy as np
from matplotlib.collections import LineCollection

from .. import criteria
from ..maneuvers import circle_test, zigzag_test
from ..units import DEFAULT_RUDDER_RATE_DEG_S, MAX_RUDDER_DEG, knots_to_m_s
from . import controls as ui
from .explorer_base import IMO_COLOR, Explorer, KeptLines, imo_turning_box, track_axes

# An "overshoot" larger than this is a swing the rudder did not check: outside what a zig-zag measures.
MEANINGFUL_OVERSHOOT_DEG = 90.0


class CircleExplorer(Explorer):
    """Notebook 06: the turning circle with its marks, a metrics table and the IMO turning verdict."""

    title = "Turning circle explorer"
    size_px = (640, 520)
    caption = "turning circle"

    def make_controls(self):
        return {
            "rudder_deg": ui.slider("rudder angle", MAX_RUDDER_DEG, 5.0, MAX_RUDDER_DEG, 1.0, "deg", ".0f"),
            "speed_kn": ui.slider("approach speed", 15.0, 4.0, 20.0, 0.5, "kn"),
            "rate_deg_s": ui.slider("rudder rate", DEFAULT_RUDDER_RATE_DEG_S, 0.5, 10.0, 0.01, "deg/s", ".2f"),
            "instant": ui.checkbox("instantaneous rudder"),
            "execute_s": ui.slider("rudder execute at", 60.0, 0.0, 300.0, 10.0, "s", ".0f"),
            "run_LV": ui.slider("run after execute", 20, 16, 40, 1, "L/V", integer=True),
            "side": ui.toggle("turn to", ["port", "starboard"], "port"),
        }

    def build(self, figure):
        figure.subplots_adjust(left=0.17, right=0.97, bottom=0.11)
        ax = self.ax = figure.add_subplot()
        track_axes(ax)
        ax.set_title("track from the approach to the end of the run")
        self.kept_track = KeptLines(ax, 1)
        self.imo_box, = ax.plot([], [], ls="--", color=IMO_COLOR, lw=1.5, label="IMO limits")
        self.track_line, = ax.plot([], [], color="C0", lw=2.0)
        self.execute_mark, = ax.plot([], [], "ks", ms=7, label="execute")
        self.mark_90, = ax.plot([], [], "o", color="C1", ms=8, label="turned 90°")
        self.mark_180, = ax.plot([], [], "o", color="C3", ms=8, label="turned 180°")
        arrow = dict(arrowstyle="<->", lw=1.5)
        self.advance_arrow = ax.annotate("", xy=(0, 0), xytext=(0, 0), arrowprops=dict(arrow, color="C2"))
        self.transfer_arrow = ax.annotate("", xy=(0, 0), xytext=(0, 0), arrowprops=dict(arrow, color="C1"))
        self.diameter_arrow = ax.annotate("", xy=(0, 0), xytext=(0, 0), arrowprops=dict(arrow, color="C3"))
        # A long run laps over the labels: a light box keeps them readable where the track crosses.
        box = dict(facecolor="white", edgecolor="none", alpha=0.75, pad=1.0)
        self.advance_text = ax.text(0, 0, "", color="C2", va="center", bbox=box)
        self.transfer_text = ax.text(0, 0, "", color="C1", ha="center", va="bottom", bbox=box)
        # Inside the loop, over its arrow: below it the track comes back across.
        self.diameter_text = ax.text(0, 0, "", color="C3", ha="center", va="bottom", bbox=box)
        self.legend(3, 0.82, follow=self.kept_track.lines)
        self.animate(*self.kept_track.lines, self.imo_box, self.track_line, self.execute_mark, self.mark_90,
                     self.mark_180, self.advance_arrow, self.transfer_arrow, self.diameter_arrow,
                     self.advance_text, self.transfer_text, self.diameter_text)
        self.scaled_axes = [ax]

    def autoscale(self, ax):
        (x0, y0), (x1, y1) = ax.dataLim.get_points()
        ax.update_datalim([(x0, y1 + 0.08 * (y1 - y0))])   # room above the circle for the transfer label
        super().autoscale(ax)

    def _limits_hold(self, ax):
        if not super()._limits_hold(ax):
            return False
        (_, y0), (_, y1) = ax.dataLim.get_points()
        return y1 + 0.05 * (y1 - y0) <= ax.get_ylim()[1]   # the transfer label still has room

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
        self.diameter_text.set_position(tuple((start + foot180) / 2 + 0.1 * L * along))
        self.diameter_text.set_text(f"tactical diameter\n{m['tactical_diameter_m']:.0f} m")
        self.imo_box.set_data(*imo_turning_box(execute, L, result.turn_side))
        judged = values["rudder_deg"] == MAX_RUDDER_DEG
        self.imo_box.set_visible(judged)
        rows = [(name, f"{m[key]:.0f} m = {m[key] / L:.2f} L") for name, key in
                [("advance", "advance_m"), ("transfer", "transfer_m"), ("tactical diameter", "tactical_diameter_m")]]
        rows += [("time to 90° [s]", ui.number(m["time_to_90_s"])),
                 ("steady speed / approach", ui.number(m["steady_speed_ratio"], 2)),
                 ("steady drift [deg]", ui.number(m["steady_drift_deg"], 1))]
        duration = result.settings["duration_s"]
        note = ui.note_html(f"run {duration - values['execute_s']:.0f} s after execute")
        if judged:
            verdicts = ui.criteria_html(criteria.judge(L, knots_to_m_s(values["speed_kn"]), circle=m))
        else:
            verdicts = ui.note_html("IMO judges the 35° circle (its limits are drawn then)")
        return rows, verdicts, note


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
            "rudder_deg": ui.slider("rudder angle", 10.0, 5.0, 30.0, 1.0, "deg", ".0f"),
            "heading_deg": ui.slider("check heading", 10.0, 5.0, 30.0, 1.0, "deg", ".0f"),
            "speed_kn": ui.slider("approach speed", 15.0, 4.0, 20.0, 0.5, "kn"),
            "rate_deg_s": ui.slider("rudder rate", DEFAULT_RUDDER_RATE_DEG_S, 0.5, 10.0, 0.01, "deg/s", ".2f"),
            "instant": ui.checkbox("instantaneous rudder"),
            "reversals": ui.slider("reversals", 3, 2, self.max_reversals, 1, "", integer=True),
            "first_rudder": ui.toggle("first rudder to", ["port", "starboard"], "port"),
        }

    def extra_buttons(self):
        presets = []
        for angle in (10, 20):
            button = ui.button(f"{angle}/{angle}", f"the IMO {angle}/{angle} zig-zag")
            button.on_click(lambda _b, a=angle: self.set_values(rudder_deg=float(a), heading_deg=float(a)))
            presets.append(button)
        return presets

    def build(self, figure):
        figure.subplots_adjust(left=0.13, right=0.95, bottom=0.12)  # room for the last time label
        ax = self.ax = figure.add_subplot()
        self.kept_heading = KeptLines(ax, 1)
        self.heading_line, = ax.plot([], [], color="C0", lw=2.0, label="heading change (+ = port)")
        self.rudder_line, = ax.plot([], [], "--", color="C1", lw=1.8, label="rudder angle (+ = port)")
        self.check_lines = [ax.axhline(0.0, color="gray", lw=1.0, ls=":") for _ in range(2)]
        self.spans = LineCollection([], colors="C3", lw=4.0, alpha=0.6, label="overshoot")
        ax.add_collection(self.spans)
        self.span_texts = [ax.annotate("", (0, 0), xytext=(0, 0), textcoords="offset points", color="C3",
                                       ha="center") for _ in range(self.max_reversals)]
        # Each limit is drawn over the swing it judges only: the later extremes have none.
        self.imo_lines = [ax.plot([], [], color=IMO_COLOR, lw=1.5, ls="--", label="IMO limits" if k == 0 else None)[0]
                          for k in range(2)]
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set(xlabel="time t [s]", ylabel="angle to port [deg]", title="heading and rudder")
        ax.grid(True, alpha=0.3)
        self.legend(3, 0.80, follow=self.kept_heading.lines)
        self.animate(*self.kept_heading.lines, *self.check_lines, *self.imo_lines, self.heading_line,
                     self.rudder_line, self.spans, *self.span_texts)
        self.scaled_axes = [ax]

    def caption_for(self, values):
        return (f"{values['rudder_deg']:g}/{values['heading_deg']:g} zig-zag at {values['speed_kn']:g} kn, "
                f"{values['first_rudder']} first")

    def autoscale(self, ax):
        before = ax.get_xlim(), ax.get_ylim()
        (x0, y0), (x1, y1) = ax.dataLim.get_points()
        ax.update_datalim([(x1 + 0.05 * (x1 - x0), y0)])   # room for the label of an extreme at the end
        ax.autoscale_view(scaley=False)
        low, high = ax.dataLim.intervaly  # includes the visible IMO lines
        reach = 1.25 * max(abs(low), abs(high))  # room for the overshoot labels
        ax.set_ylim(-reach, reach)
        self.headroom(ax, before)

    def _limits_hold(self, ax):
        if not super()._limits_hold(ax):
            return False
        low, high = ax.dataLim.intervaly
        (x0, x1), (_, reach) = ax.dataLim.intervalx, ax.get_ylim()
        # the overshoot labels still have room above and below, and beside the last extreme
        return 1.15 * max(abs(low), abs(high)) <= reach and x1 + 0.03 * (x1 - x0) <= ax.get_xlim()[1]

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
        # Overshoot k is the swing between rudder reversals k and k + 1: its limit is drawn there.
        end_s = t[-1]
        for k, line in enumerate(self.imo_lines):
            line.set_visible(k < len(limits))
            if k < len(limits):
                window = [result.marks[f"reversal_{k + j}"].t_s if f"reversal_{k + j}" in result.marks else end_s
                          for j in (1, 2)]
                line.set_data(window, [limits[k], limits[k]])
        psi0 = result.marks["execute"].heading_deg
        y0, y1 = self.ax.get_ylim()
        label_deg = (1.3 * self.figure.dpi * self.rc["font.size"] / 72 + 6) * abs(y1 - y0) / self.ax.bbox.height
        segments = []
        for k, text in enumerate(self.span_texts, start=1):
            mark = result.marks.get(f"extreme_{k}")
            if mark is None:
                text.set_visible(False)
                continue
            extreme = -(mark.heading_deg - psi0)
            level = math.copysign(check, extreme)
            segments.append([(mark.t_s, level), (mark.t_s, extreme)])
            # The label sits just beyond the extreme, off the curve - or beyond the limit line the
            # extreme stays within, where the line leaves no room for it below.
            anchor = extreme
            if (k <= len(limits) and limits[k - 1] * extreme > 0
                    and 0 < abs(limits[k - 1]) - abs(extreme) < label_deg):
                anchor = limits[k - 1]
            text.xy = (mark.t_s, anchor)
            text.xyann = (0, 6 if extreme > 0 else -6)
            text.set_va("bottom" if extreme > 0 else "top")
            text.set_text(f"{m['overshoots_deg'][k - 1]:.1f}°")
            text.set_visible(True)
        self.spans.set_segments(segments)
        rows = [(f"overshoot {k} [deg]", ui.number(x, 1)) for k, x in enumerate(m["overshoots_deg"], 1)]
        rows += [("initial turning time [s]", ui.number(m["initial_turning_time_s"])),
                 ("period [s]", "—" if math.isnan(m["period_s"]) else ui.number(m["period_s"])),
                 ("L/V [s]", ui.number(L / V, 1))]
        warning = ""
        worst = max(m["overshoots_deg"])
        if worst > MEANINGFUL_OVERSHOOT_DEG:
            warning = (f"<div class='explorer-warning' style='color:#b00020'><b>Not a zig-zag result:</b> the "
                       f"{values['rudder_deg']:g}° rudder did not check the swing - the heading ran {worst:.0f}° "
                       f"past the check heading before the yaw reversed. Use more rudder.</div>")
        if standard and values["rudder_deg"] == 10 and len(m["overshoots_deg"]) >= 2:
            verdict = ui.criteria_html(criteria.judge(L, V, zigzag_10=m))
        elif standard and values["rudder_deg"] == 20:
            verdict = ui.criteria_html(criteria.judge(L, V, zigzag_20=m))
        else:
            verdict = ui.note_html("IMO yaw-checking criteria are set for the 10/10 and 20/20 tests.")
        return rows, warning + verdict, ""
