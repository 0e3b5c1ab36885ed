"""Notebook 04's explorer: a straight-start run with a fixed rudder, its track and yaw rate."""
from ..maneuvers import neutral_rudder, straight_run
from ..units import DEFAULT_RUDDER_RATE_DEG_S, MAX_RUDDER_DEG
from . import controls as ui
from .explorer_base import Explorer, KeptLines, track_axes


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
        self.ax_track.set_title("track")
        self.ax_rate.set(xlabel="time t [s]", ylabel="yaw rate r [deg/s]  (− = to port)", title="yaw rate")
        self.ax_rate.grid(True, alpha=0.3)
        self.kept_track = KeptLines(self.ax_track, 1)
        self.kept_rate = KeptLines(self.ax_rate, 1, label=None)
        self.track_line, = self.ax_track.plot([], [], color="C0", lw=2.0, label="this run")
        self.start_mark, = self.ax_track.plot([0.0], [0.0], "ks", ms=7, label="start")
        self.execute_mark, = self.ax_track.plot([], [], "k^", ms=8, label="execute")
        self.rate_line, = self.ax_rate.plot([], [], color="C0", lw=2.0)
        self.ax_rate.axhline(0.0, color="k", lw=0.8)
        self.legend(4, 0.84, follow=[*self.kept_track.lines, self.execute_mark])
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
        rows = [("yaw rate [deg/s]", ui.number(m["r_deg_s"], 3)), ("surge u [m/s]", ui.number(m["u_m_s"], 2)),
                ("sway v [m/s]", ui.number(m["v_m_s"], 2)), ("heading [deg]", ui.number(m["heading_deg"], 0))]
        return rows, "", ui.note_html(f"after {values['duration_s']} s; heading + = starboard")
