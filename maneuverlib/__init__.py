"""maneuverlib: the library behind the ship-maneuverability notebook course.

From a falling ball (Exercises 1-2) to the nonlinear ABS model of a VLCC and the IMO trials.
Units: SI and radians inside; names at the boundary carry the unit (``speed_kn``, ``rudder_deg``).
Positive rudder turns the ship to port.
"""
from .abs_model import ModelValidityError, hull_forces, hull_forces_prime, prepare
from .balls import drop, throw
from .criteria import imo_criteria
from .maneuvers import circle_test, initial_turning_test, straight_run, zigzag_test
from .ship import load_ship, modified

__all__ = [
    "ModelValidityError", "circle_test", "drop", "hull_forces", "hull_forces_prime", "imo_criteria",
    "initial_turning_test", "load_ship", "modified", "prepare", "straight_run", "throw",
    "zigzag_test",
]
