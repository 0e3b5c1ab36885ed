"""Notebook 09's teaching aids: the PID self-check names each usual mistake; the explorer runs."""
import math

import pytest

from maneuverlib.autopilot import INTEGRATION_BAND_RAD, pid_step
from maneuverlib.teach.autopilot_check import heading_pid_check


def _pid(sign=1.0, degrees=False, clip=True, hold_clipped=True, band=True):
    def student(g, e, r, z, dt, limit):
        if degrees:
            e, r = math.degrees(e), math.degrees(r)
        command = sign * (g.kp * e + g.kd_s * r + g.ki_per_s * z)
        clipped = abs(command) >= limit
        if clip and clipped:
            command = math.copysign(limit, command)
        if (clipped and hold_clipped) or (band and abs(e) > INTEGRATION_BAND_RAD):
            return command, z
        return command, z + e * dt
    return student


def test_a_right_answer_passes_and_the_reference_itself_is_refused():
    assert heading_pid_check(pid_step).mistake == "delegation"   # the library's own: scores 0
    assert heading_pid_check(_pid())


@pytest.mark.parametrize("student, words", [
    (_pid(sign=-1.0), "sign is reversed"),
    (_pid(degrees=True), "converted to degrees"),
    (_pid(clip=False, hold_clipped=False), "not clipped"),
    (_pid(hold_clipped=False, band=False), "no anti-windup"),
    (_pid(band=False), "band"),
])
def test_each_usual_mistake_is_named(student, words):
    verdict = heading_pid_check(student)
    assert not verdict and words in verdict.message, verdict.message


def test_an_unwritten_answer_fails_with_the_placeholders_hint():
    def unwritten(*args):
        raise NotImplementedError("Write the PID step")
    verdict = heading_pid_check(unwritten)   # a check never raises: the cell's assert shows the verdict
    assert not verdict and verdict.message == "heading_pid is not written yet - Write the PID step."


def test_the_explorer_shows_course_keeping_and_a_course_change():
    from maneuverlib.teach.autopilot_explorer import AutopilotExplorer
    explorer = AutopilotExplorer()
    m = explorer.result.metrics
    assert m["heading_error_deg"] < 0.5 and f"{m['steady_rudder_deg']:.2f}" in explorer.metrics.value
    explorer.set_values(current_kn=3.0, change_deg=20.0)
    assert "overshoot" in explorer.metrics.value and explorer.image.layout.display == ""
