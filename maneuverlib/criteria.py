"""The IMO maneuvering standards, Resolution MSC.137(76) (docs/model.md §9)."""
from dataclasses import dataclass

import pandas as pd

from . import validate
from .docstrings import shared_doc
from .maneuvers import circle_test, crash_stop_test, initial_turning_test, zigzag_test
from .ship import Ship, ship_or_default
from .units import DEFAULT_RUDDER_RATE_DEG_S, MAX_RUDDER_DEG, knots_to_m_s


@dataclass(frozen=True)
class Criterion:
    """One IMO criterion: what is judged, the value, its limit (same unit), and the verdict."""

    name: str
    value: float
    limit: float
    unit: str
    basis: str

    @property
    def passed(self) -> bool:
        """True when the value is within the limit."""
        return self.value <= self.limit


def _overshoot_limit_deg(l_over_v_s: float, short: float, long: float, offset: float, slope: float) -> float:
    """Return an IMO 10/10 overshoot limit (deg): ``short`` below L/V = 10 s, ``long`` from 30 s, and
    ``offset + slope * L/V`` between."""
    l_over_v_s = validate.positive("l_over_v_s", l_over_v_s)
    if l_over_v_s < 10:
        return short
    if l_over_v_s >= 30:
        return long
    return offset + slope * l_over_v_s


def first_overshoot_limit_deg(l_over_v_s: float) -> float:
    """Return the IMO limit (deg) of the 10/10 first overshoot for a given L/V in seconds."""
    return _overshoot_limit_deg(l_over_v_s, 10.0, 20.0, 5.0, 0.5)


def second_overshoot_limit_deg(l_over_v_s: float) -> float:
    """Return the IMO limit (deg) of the 10/10 second overshoot for a given L/V in seconds."""
    return _overshoot_limit_deg(l_over_v_s, 25.0, 40.0, 17.5, 0.75)


def judge(L_m: float, speed_m_s: float, circle: dict | None = None, initial_turning: dict | None = None,
          zigzag_10: dict | None = None, zigzag_20: dict | None = None,
          crash_stop: dict | None = None) -> list[Criterion]:
    """Return the list of Criterion (IMO MSC.137(76)) for whichever trials' metrics are given.

    Parameters
    ----------
    L_m : float
        Ship length in m (> 0).
    speed_m_s : float
        Approach speed in m/s (> 0); L/V sets the zig-zag limits.
    circle, initial_turning, zigzag_10, zigzag_20, crash_stop : dict or None, optional
        The ``metrics`` of those trials (simulated or from a record); None leaves a criterion out.

    Returns
    -------
    list of Criterion
        One per judged criterion: name, value, limit, unit, passed and basis.

    Raises
    ------
    InputError
        For a length or speed that is not positive, or metrics that are not a dict.
    """
    l_over_v = validate.positive("L_m", L_m) / validate.positive("speed_m_s", speed_m_s)
    for label, metrics in (("circle", circle), ("initial_turning", initial_turning), ("zigzag_10", zigzag_10),
                           ("zigzag_20", zigzag_20), ("crash_stop", crash_stop)):
        if metrics is not None and not isinstance(metrics, dict):
            raise validate.InputError(f"{label} must be a trial's metrics dict or None, got {validate.shown(metrics)}")
    found = []
    if circle is not None:
        found.append(Criterion("turning: advance", circle["advance_m"] / L_m, 4.5, "L",
                               "35 deg turning circle"))
        found.append(Criterion("turning: tactical diameter",
                               circle["tactical_diameter_m"] / L_m, 5.0, "L", "35 deg turning circle"))
    if initial_turning is not None:
        found.append(Criterion("initial turning: track to 10 deg heading change",
                               initial_turning["distance_m"] / L_m, 2.5, "L", "10 deg rudder"))
    if zigzag_10 is not None:
        found.append(Criterion("yaw checking: 10/10 first overshoot", zigzag_10["overshoots_deg"][0],
                               first_overshoot_limit_deg(l_over_v), "deg",
                               f"L/V = {l_over_v:.1f} s"))
        found.append(Criterion("yaw checking: 10/10 second overshoot",
                               zigzag_10["overshoots_deg"][1], second_overshoot_limit_deg(l_over_v),
                               "deg", f"L/V = {l_over_v:.1f} s"))
    if zigzag_20 is not None:
        found.append(Criterion("yaw checking: 20/20 first overshoot", zigzag_20["overshoots_deg"][0],
                               25.0, "deg", "20/20 zig-zag"))
    if crash_stop is not None:
        found.append(Criterion("stopping: track reach", crash_stop["track_reach_m"] / L_m, 15.0, "L",
                               "astern command = -approach speed; followed only until u -> 0 "
                               "(the model's limit)"))
    return found


def criteria_table(criteria: list[Criterion]) -> pd.DataFrame:
    """Return a DataFrame of criteria: value, limit, unit, margin and result (pass or FAIL).

    Parameters
    ----------
    criteria : list of Criterion
        As ``judge`` returns them.

    Returns
    -------
    pandas.DataFrame
        One row per criterion, indexed by its name.
    """
    rows = [{"criterion": c.name, "value": c.value, "limit": c.limit, "unit": c.unit,
             "margin": c.limit - c.value, "result": "pass" if c.passed else "FAIL", "basis": c.basis}
            for c in criteria]
    return pd.DataFrame(rows).set_index("criterion")


@dataclass(frozen=True)
class IMOAssessment:
    """The IMO trials of a ship: the judged criteria, the same as a table, and the trial results."""

    criteria: list
    table: pd.DataFrame
    trials: dict

    @property
    def passed(self) -> bool:
        """True when every criterion is met."""
        return all(c.passed for c in self.criteria)


@shared_doc
def imo_criteria(ship: Ship | None = None, speed_kn: float | None = None,
                 rate_deg_s: float | None = DEFAULT_RUDDER_RATE_DEG_S) -> IMOAssessment:
    """Run the IMO set of trials for ship and return an IMOAssessment.

    The trials: 35 deg turning circles to port and starboard (the worse side is judged), the
    10 deg initial turning test, 10/10 and 20/20 zig-zags, and a crash stop (astern command equal to
    minus the approach speed), which the ABS model can follow only until the ship is at rest
    (u -> 0): its track reach up to that instant is judged.

    Parameters
    ----------
    {{ship}}
    speed_kn : float or None, optional
        Approach speed in knots, 0.5 to 30; None, the default, is the ship's approach speed.
    rate_deg_s : float or None, optional
        Rudder rate of the steering gear in deg/s, 0.001 to 1000; default 2.32. None moves the rudder
        instantaneously.

    Returns
    -------
    IMOAssessment
        ``criteria``, ``table``, the trial results in ``trials``, and ``passed``.

    Raises
    ------
    InputError
        For an argument outside its range (the message names it, its value and the range), or a
        trial that cannot be completed with these settings (the message says why).
    ModelValidityError
        If the run leaves the model's range of validity (u <= 0).
    """
    ship = ship_or_default(ship)
    speed_kn = ship.approach_speed_kn if speed_kn is None else validate.speed_kn("speed_kn", speed_kn)
    port = circle_test(ship, speed_kn=speed_kn, rudder_deg=MAX_RUDDER_DEG, rate_deg_s=rate_deg_s)
    starboard = circle_test(ship, speed_kn=speed_kn, rudder_deg=-MAX_RUDDER_DEG, rate_deg_s=rate_deg_s)
    worse = max(port, starboard, key=lambda r: r.metrics["tactical_diameter_m"])
    initial = initial_turning_test(ship, speed_kn=speed_kn, rate_deg_s=rate_deg_s)
    z10 = zigzag_test(ship, speed_kn=speed_kn, rudder_deg=10, heading_deg=10, rate_deg_s=rate_deg_s,
                      reversals=3)
    z20 = zigzag_test(ship, speed_kn=speed_kn, rudder_deg=20, heading_deg=20, rate_deg_s=rate_deg_s,
                      reversals=2)
    stop = crash_stop_test(ship, speed_kn=speed_kn, astern_command_kn=-speed_kn)
    found = judge(ship.L_m, knots_to_m_s(speed_kn), worse.metrics, initial.metrics, z10.metrics,
                  z20.metrics, stop.metrics)
    trials = {"circle_port": port, "circle_starboard": starboard, "initial_turning": initial,
              "zigzag_10_10": z10, "zigzag_20_20": z20, "crash_stop": stop}
    return IMOAssessment(criteria=found, table=criteria_table(found), trials=trials)
