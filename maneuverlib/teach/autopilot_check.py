"""Self-check of notebook 09's exercise: one step of the heading autopilot's PID.

Built like the checks of :mod:`maneuverlib.teach.selfcheck` (and reusing its comparison): the
reference is the library's own :func:`maneuverlib.heading_pid.pid_step`; each usual mistake (a sign,
degrees for radians, no saturation, no anti-windup) is written out, so that an answer making it
is told which one.
"""
import math

from .. import autopilot, heading_pid
from ..autopilot import INTEGRATION_BAND_RAD, nomoto_gains, pid_step
from .compare import compare

LIMIT_RAD = math.radians(35.0)


def _cases():
    """Return argument tuples (gains, error, yaw rate, integral, dt, limit) in rad, rad/s, rad s, s."""
    g = nomoto_gains()
    d = math.radians
    return [
        (g, d(1.0), 0.0, 0.0, 2.0, LIMIT_RAD),                 # a small error: P and I
        (g, d(-2.0), d(0.05), d(0.5), 2.0, LIMIT_RAD),          # all three terms
        (g, d(0.5), d(-0.02), d(-1.0), 1.0, LIMIT_RAD),
        (g, 0.0, d(0.02), 0.0, 2.0, LIMIT_RAD),                 # D alone: damping a starboard swing
        (g, d(5.0), 0.0, 0.0, 2.0, LIMIT_RAD),                  # beyond the integration band, not clipped
        (g, d(-4.0), d(0.01), d(0.2), 2.0, LIMIT_RAD),
        (g, d(20.0), 0.0, d(3.0), 2.0, LIMIT_RAD),              # clipped to port
        (g, d(-30.0), d(0.1), d(-3.0), 2.0, LIMIT_RAD),         # clipped to starboard
        (g, d(10.0), d(-0.3), 0.0, 2.0, LIMIT_RAD),             # the yaw rate wins: clipped the other way
        (g, d(2.0), 0.0, d(1.0), 2.0, d(10.0)),                 # another gear's limit
    ]


def _unclipped(g, e, r, z, dt, limit):
    return g.kp * e + g.kd_s * r + g.ki_per_s * z


def heading_pid_check(student):
    """Check a student's heading_pid(gains, error_rad, yaw_rate_rad_s, integral_rad_s, dt_s, limit_rad)."""
    def sign(g, e, r, z, dt, limit):
        command, integral = pid_step(g, e, r, z, dt, limit)
        return -command, integral

    def d_sign(g, e, r, z, dt, limit):
        return pid_step(g.__class__(kp=g.kp, kd_s=-g.kd_s, ki_per_s=g.ki_per_s), e, r, z, dt, limit)

    def degrees_out(g, e, r, z, dt, limit):
        command, integral = pid_step(g, e, r, z, dt, limit)
        return math.degrees(command), integral

    def degrees_in(g, e, r, z, dt, limit):
        return pid_step(g, math.degrees(e), math.degrees(r), z, dt, limit)

    def always_integrates(g, e, r, z, dt, limit):
        return max(-limit, min(limit, _unclipped(g, e, r, z, dt, limit))), z + e * dt

    def limit_in_degrees(g, e, r, z, dt, limit):
        return pid_step(g, e, r, z, dt, math.radians(limit))

    def no_saturation(g, e, r, z, dt, limit):
        z_next = z + e * dt if abs(e) <= INTEGRATION_BAND_RAD else z
        return _unclipped(g, e, r, z, dt, limit), z_next

    def no_anti_windup(g, e, r, z, dt, limit):
        command = max(-limit, min(limit, _unclipped(g, e, r, z, dt, limit)))
        return command, z + e * dt if abs(e) <= INTEGRATION_BAND_RAD else z

    def no_band(g, e, r, z, dt, limit):
        command = _unclipped(g, e, r, z, dt, limit)
        if abs(command) >= limit:
            return math.copysign(limit, command), z
        return command, z + e * dt

    def integral_first(g, e, r, z, dt, limit):
        return pid_step(g, e, r, z + e * dt if abs(e) <= INTEGRATION_BAND_RAD else z, 0.0, limit)

    mistakes = [
        ("the command's sign is reversed: positive rudder turns to port, so a heading to starboard of "
         "the target (error > 0) needs positive rudder", sign),
        ("the derivative term has the wrong sign: a swing to starboard (r > 0) needs port (positive) rudder "
         "to damp it", d_sign),
        ("the command is returned in degrees: everything is in radians here", degrees_out),
        ("the error and the yaw rate are converted to degrees: the gains are per radian, keep radians",
         degrees_in),
        ("limit_rad is converted again as if it were degrees: it is already in radians", limit_in_degrees),
        ("the command is not clipped to ±limit_rad (no saturation): the steering gear has ±35 deg", no_saturation),
        ("the integral still grows while the command is clipped (no anti-windup): hold it at the limit",
         no_anti_windup),
        ("the integral always grows (no anti-windup): hold it while the command is clipped, and while "
         "|error| exceeds the band (3 deg)", always_integrates),
        ("the integral grows at any error: hold it while |error| exceeds the band (3 deg), or a course "
         "change winds it up", no_band),
        ("the integral is updated before the command uses it: the command uses the integral so far", integral_first),
    ]
    return compare("heading_pid", student, pid_step, _cases(), mistakes, modules=(autopilot, heading_pid),
                    describe=lambda c: f"error {math.degrees(c[1]):g} deg, yaw rate {math.degrees(c[2]):g} deg/s, "
                                       f"integral {math.degrees(c[3]):g} deg s, limit {math.degrees(c[5]):g} deg")
