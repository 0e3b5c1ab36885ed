"""Notebook 04's explorer: a straight-start run with a fixed rudder, its track and yaw rate."""
import math

import pandas as pd

from ..maneuvers import Mark, TrialResult, neutral_rudder, straight_run
from ..ship import ship_or_default
from ..units import DEFAULT_RUDDER_RATE_DEG_S, MAX_RUDDER_DEG
from . import controls as ui
from .explorer_base import Explorer, KeptLines, legend_above, track_axes


class RunExplorer(Explorer):
    """Notebook 04: a straight-start run with a fixed rudder; track and yaw rate."""

    title = "ABS model: a run with a fixed rudder"
    size_px = (700, 470)
    caption = "end of the run"

    def make_controls(self):
        return {
            "rudder_deg": ui.slider("rudder (+ = port)", 0.0, -MAX_RUDDER_DEG, MAX_RUDDER_DEG, 0.01, "deg", ".2f"),
            "speed_kn": ui.slider("command speed", 15.0, 4.0, 20.0, 0.5, "kn"),
            "duration_s": ui.slider("duration", 1000, 100, 3000, 100, "s", integer=True),
            "execute_s": ui.slider("rudder execute at", 0.0, 0.0, 300.0, 10.0, "s", ".0f"),
            "rate_deg_s": ui.slider("rudder rate", DEFAULT_RUDDER_RATE_DEG_S, 0.5, 10.0, 0.01, "deg/s", ".2f"),
            "instant": ui.checkbox("instantaneous rudder", True),
        }

    def extra_buttons(self):
        button = ui.button("neutral rudder", "the rudder angle that holds a straight course at this speed")
        button.on_click(lambda _b: self.neutral())
        return [button]

    def neutral(self):
        """Set the rudder to the neutral rudder of the current speed (to the slider's 0.01 deg)."""
        angle = neutral_rudder(self.ship, speed_kn=self.controls["speed_kn"].value).rudder_deg
        return self.set_values(rudder_deg=round(angle, 2))

    def build(self, figure):
        figure.subplots_adjust(left=0.13, right=0.98, bottom=0.12, wspace=0.42)
        self.ax_track, self.ax_rate = figure.subplots(1, 2)
        track_axes(self.ax_track)
        self.ax_rate.set(xlabel="time t [s]", ylabel="yaw rate r [deg/s]  (− = to port)")
        self.ax_rate.grid(True, alpha=0.3)
        self.kept_track = KeptLines(self.ax_track, 1)
        self.kept_rate = KeptLines(self.ax_rate, 1, label=None)
        self.track_line, = self.ax_track.plot([], [], color="C0", lw=2.0, label="this run")
        self.start_mark, = self.ax_track.plot([0.0], [0.0], "ks", ms=7, label="start")
        self.execute_mark, = self.ax_track.plot([], [], "k^", ms=8, label="execute")
        self.rate_line, = self.ax_rate.plot([], [], color="C0", lw=2.0)
        self.ax_rate.axhline(0.0, color="k", lw=0.8)
        legend_above(figure, 4, 0.9)
        self.animate(*self.kept_track.lines, *self.kept_rate.lines, self.track_line, self.start_mark,
                     self.execute_mark, self.rate_line)
        self.scaled_axes = [self.ax_track, self.ax_rate]

    def run(self, rudder_deg, speed_kn, duration_s, execute_s, rate_deg_s, instant):
        return fixed_rudder_run(self.ship, speed_kn=speed_kn, rudder_deg=rudder_deg, duration_s=duration_s,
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
        rows = [("yaw rate [deg/s]", ui.number(m["r_deg_s"], 3)), ("surge u [m/s]", ui.number(m["u_m_s"], 2)),
                ("sway v [m/s]", ui.number(m["v_m_s"], 2)), ("heading [deg]", ui.number(m["heading_deg"], 0))]
        return rows, "", ui.note_html(f"after {values['duration_s']} s; heading + = starboard")


def fixed_rudder_run(ship=None, speed_kn=15.0, rudder_deg=0.0, duration_s=1000.0, execute_s=0.0, rate_deg_s=None,
                     sample_s=1.0):
    """Return a TrialResult of straight_run with the rudder executed at execute_s instead of t = 0.

    Until execute_s the rudder is amidships; the run continues from that state (the model does not
    depend on position or heading, so the second run is turned and moved onto the first's end).
    """
    ship = ship_or_default(ship)
    if not execute_s > 0:
        result = straight_run(ship, speed_kn=speed_kn, rudder_deg=rudder_deg, duration_s=duration_s,
                              rate_deg_s=rate_deg_s, sample_s=sample_s)
        execute = (0.0, 0.0, 0.0, 0.0)
    else:
        if not execute_s < duration_s:
            raise ValueError(f"execute_s must be less than duration_s = {duration_s:g} s, got {execute_s!r}")
        first = straight_run(ship, speed_kn=speed_kn, rudder_deg=0.0, duration_s=execute_s, sample_s=sample_s)
        f = first.metrics
        second = straight_run(ship, speed_kn=speed_kn, rudder_deg=rudder_deg, duration_s=duration_s - execute_s,
                              rate_deg_s=rate_deg_s, start=(f["u_m_s"], f["v_m_s"], math.radians(f["r_deg_s"])),
                              sample_s=sample_s)
        execute = (execute_s, f["x0_m"], f["y0_m"], f["heading_deg"])
        result = _joined(first, second, execute)
    marks = {"execute": Mark(*execute)}
    settings = dict(result.settings, duration_s=duration_s, execute_s=execute_s)
    return TrialResult("straight", settings, lambda: result.series, result.metrics, marks, L_m=ship.L_m)


def _joined(first, second, execute):
    """Return the TrialResult of second continued from first's end (time, position and heading)."""
    t_e, x_e, y_e, heading_e = execute
    psi = math.radians(heading_e)
    c, s = math.cos(psi), math.sin(psi)
    m = second.metrics
    metrics = dict(m, x0_m=x_e + m["x0_m"] * c - m["y0_m"] * s, y0_m=y_e + m["x0_m"] * s + m["y0_m"] * c,
                   heading_deg=heading_e + m["heading_deg"])

    def series():
        a, b = first.series, second.series.copy()
        x, y = b["x0_m"].to_numpy(), b["y0_m"].to_numpy()
        b["x0_m"], b["y0_m"] = x_e + x * c - y * s, y_e + x * s + y * c
        b["heading_deg"] = b["heading_deg"] + heading_e
        b.index = b.index + t_e
        return pd.concat([a.iloc[:-1], b])

    return TrialResult("straight", dict(second.settings), series, metrics, L_m=first.L_m)
