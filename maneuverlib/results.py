"""What a trial returns: :class:`TrialResult` (series, metrics, marks) and its named instants, :class:`Mark`.

Every trial of the course - simulated (:mod:`maneuverlib.maneuvers`,
:mod:`maneuverlib.stability_trials`) or evaluated from a record (:mod:`maneuverlib.records`) - is
read the same way: ``metrics`` holds named numbers, ``marks`` named instants for the plots.
"""
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd


@dataclass(frozen=True)
class Mark:
    """A named instant of a trial, for plots: time (s), position (m) and heading (deg)."""

    t_s: float
    x0_m: float
    y0_m: float
    heading_deg: float


def mark_at(t: float, state: Sequence[float] | np.ndarray) -> Mark:
    """Return the Mark of a simulator state (u, v, r, x0, y0, psi, delta) at time t (s)."""
    return Mark(float(t), float(state[3]), float(state[4]), math.degrees(state[5]))


class _BuiltOnFirstRead:
    """A dataclass field that also accepts a zero-argument function: the first read calls it and
    keeps what it returns. ``TrialResult.series`` is one: a trial's metrics need no DataFrame, and
    building the frame took about a quarter of a turning circle's time."""

    def __set_name__(self, owner, name):
        self._slot = f"_{name}_value"

    def __get__(self, obj, owner=None):
        if obj is None:
            raise AttributeError("no default")  # tells dataclasses that the field is required
        value = obj.__dict__[self._slot]
        if callable(value) and not isinstance(value, pd.DataFrame):
            value = value()
            obj.__dict__[self._slot] = value
        return value

    def __set__(self, obj, value):
        obj.__dict__[self._slot] = value


@dataclass(frozen=True)
class TrialResult:
    """A simulated trial: its kind, settings, time series, metrics (numbers only) and marks.

    ``series`` is a DataFrame; a trial passes a function that builds it, and the frame is built
    the first time it is read (then kept). ``turn_side`` is "port" or "starboard": the side of the
    turn (circle, initial turning) or of the first rudder (zig-zag); empty where it does not apply.
    ``points`` is the table of measured points of a course-stability trial (one row per rudder
    step, yaw-rate target or pull-out side), None for the other trials.
    """

    kind: str
    settings: dict
    series: pd.DataFrame = _BuiltOnFirstRead()
    metrics: dict  # type: ignore[misc]  # series has no default: its descriptor says so at run time
    marks: dict = field(default_factory=dict)  # name -> Mark
    L_m: float = float("nan")
    turn_side: str = ""
    points: pd.DataFrame | None = None
