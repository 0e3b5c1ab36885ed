"""The steering gear (docs/model.md §6): the rudder angle moves at a constant rate to the command.

The rudder angle is part of the state. While it differs from the command it moves at
``rate_deg_s`` towards it; at the command it stops exactly (the simulator ends the ramp with an
event and pins the angle). ``rate_deg_s=None`` is the instantaneous limit.
"""
import math
from dataclasses import dataclass

from . import validate
from .units import DEFAULT_RUDDER_RATE_DEG_S, MAX_RUDDER_DEG


@dataclass(frozen=True)
class SteeringGear:
    """A steering gear: rate in deg/s (None for instantaneous) and the largest angle in deg."""

    rate_deg_s: float | None = DEFAULT_RUDDER_RATE_DEG_S
    max_rudder_deg: float = MAX_RUDDER_DEG

    def __post_init__(self):
        if self.rate_deg_s is not None:
            validate.in_range("rate_deg_s", self.rate_deg_s, 1e-3, 1e3, "deg/s")
        validate.in_range("max_rudder_deg", self.max_rudder_deg, 0.0, 90.0, "deg")

    @property
    def rate_rad_s(self) -> float:
        """The rudder rate in rad/s, or math.inf for an instantaneous rudder."""
        return math.inf if self.rate_deg_s is None else math.radians(self.rate_deg_s)

    def command_rad(self, rudder_deg: float, name: str = "rudder_deg") -> float:
        """Return a rudder command in rad, or raise InputError if |rudder_deg| exceeds the limit."""
        limit = self.max_rudder_deg
        return math.radians(validate.in_range(name, rudder_deg, -limit, limit, "deg"))

