"""Notebook 09's explorer: the heading autopilot in a wind and a current, with its gains.

One of the explorers of :mod:`maneuverlib.teach.explorers` (persistent figure, reset / keep /
clear kept, presentation mode, placeholder on error). Each update runs a 600 s autopilot trial
(hundreds of controller steps through the steering gear), so the sliders send their value when
released (``continuous_update=False``), not while they move.
"""
from ..autopilot import PIDGains, autopilot_test, nomoto_gains
from ..environment import Environment
from . import controls as ui
from .explorer_base import Explorer, KeptLines

DURATION_S = 600.0


class AutopilotExplorer(Explorer):
    """Wind speed and direction, current, course change, the tuning (w_n, zeta) and the D term."""

    title = "Heading autopilot in wind and current"
    size_px = (680, 470)
    metrics_below_plot = True
    caption = "last tenth of the run"

    def make_controls(self):
        controls = {
            "wind_kn": ui.slider("wind", 30.0, 0.0, 60.0, 5.0, "kn", ".0f"),
            "wind_from_deg": ui.slider("wind from", 90.0, 0.0, 345.0, 15.0, "deg", ".0f"),
            "current_kn": ui.slider("current", 0.0, 0.0, 3.0, 0.5, "kn"),
            "current_to_deg": ui.slider("current sets to", 270.0, 0.0, 345.0, 15.0, "deg", ".0f"),
            "change_deg": ui.slider("course change (+ = stbd)", 0.0, -90.0, 90.0, 10.0, "deg", ".0f"),
            "omega_rad_s": ui.slider("natural frequency w_n", 0.03, 0.01, 0.06, 0.005, "rad/s", ".3f"),
            "damping": ui.slider("damping zeta", 1.0, 0.5, 1.5, 0.1, "", ".1f"),
            "derivative": ui.checkbox("derivative term on", True),
        }
        for control in controls.values():
            if hasattr(control, "continuous_update"):
                control.continuous_update = False
        return controls

    def build(self, figure):
        figure.subplots_adjust(left=0.12, right=0.98, bottom=0.12, hspace=0.35)
        self.ax_error, self.ax_rudder = figure.subplots(2, 1, sharex=True)
        self.ax_error.set(ylabel="heading error [deg]\n(+ = starboard)")
        self.ax_rudder.set(xlabel="time t [s]", ylabel="rudder [deg]\n(+ = port)")
        for ax in (self.ax_error, self.ax_rudder):
            ax.grid(True, alpha=0.3)
            ax.axhline(0.0, color="k", lw=0.6)
        self.kept = None
        self.kept_error = KeptLines(self.ax_error, 1)
        self.kept_rudder = KeptLines(self.ax_rudder, 1, label=None)
        self.error_line, = self.ax_error.plot([], [], color="C0", lw=2.0, label="heading error, this run")
        self.rudder_line, = self.ax_rudder.plot([], [], color="C1", lw=2.0, label="rudder, this run")
        self.legend(3, 0.9, follow=self.kept_error.lines)
        self.animate(*self.kept_error.lines, *self.kept_rudder.lines, self.error_line, self.rudder_line)
        self.scaled_axes = [self.ax_error, self.ax_rudder]

    def run(self, wind_kn, wind_from_deg, current_kn, current_to_deg, change_deg, omega_rad_s, damping, derivative):
        environment = Environment(current_kn=current_kn, current_to_deg=current_to_deg, wind_kn=wind_kn,
                                  wind_from_deg=wind_from_deg)
        gains = nomoto_gains(self.ship, 15.0, omega_rad_s, damping)
        if not derivative:
            gains = PIDGains(kp=gains.kp, kd_s=0.0, ki_per_s=gains.ki_per_s)
        return autopilot_test(self.ship, heading_deg=change_deg, duration_s=DURATION_S, environment=environment,
                              gains=gains, sample_s=5.0)

    def _lines(self, result):
        s = result.series
        target = result.settings["heading_deg"]
        t = s.index.to_numpy()
        error = (s["heading_deg"].to_numpy() - target + 180.0) % 360.0 - 180.0
        return [(t, error), (t, s["rudder_deg"].to_numpy())]

    def kept_lines(self, result):
        return self._lines(result)

    def show_kept(self, lines):
        self.kept_error.show(lines[:1])
        self.kept_rudder.show(lines[1:])

    def show(self, result, values):
        (t, error), (_, rudder) = self._lines(result)
        self.error_line.set_data(t, error)
        self.rudder_line.set_data(t, rudder)
        m = result.metrics
        rows = [("heading error, largest [deg]", ui.number(m["heading_error_deg"], 3)),
                ("steady rudder [deg]", ui.number(m["steady_rudder_deg"], 2)),
                ("drift through the water [deg]", ui.number(m["steady_drift_deg"], 2)),
                ("drift over ground [deg]", ui.number(m["steady_ground_drift_deg"], 2)),
                ("extra thrust [% of R]", ui.number(m["extra_thrust_pct"], 1)),
                ("rudder at its limit [%]", ui.number(m["rudder_at_limit_pct"], 0))]
        if values["change_deg"]:
            settling = m["settling_time_s"]
            rows += [("overshoot [deg]", ui.number(m["overshoot_deg"], 2)),
                     ("settling time [s]", "not settled" if settling != settling else ui.number(settling, 0))]
        return rows, "", ""
